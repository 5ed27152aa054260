//! Campaigns end to end: results independent of `--jobs` and of sharding, a single run
//! reproduced by its seed and index, dispersed values reaching the run, bad dispersion
//! specs refused, Ctrl-C keeping the finished runs, rows that reach the file as the campaign
//! flies (and survive `kill -9`), a full disk, and `summarize` refusing rows no campaign writes.

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;

const DISPERSED: &str = include_str!("../scenarios/bakry2022-dispersed.toml");
const GRAM: &str = include_str!("../scenarios/atmospheres/mars_gram_2010_nominal.csv");

/// Short flights keep the debug-build tests quick; the dispersions are the shipped ones.
const SHORT: [&str; 2] = ["--set", "end.max_time_s=25"];

fn descent(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("descent").unwrap();
    cmd.current_dir(dir).env_remove("RERUN");
    cmd
}

fn mc(dir: &Path, extra: &[&str]) -> (String, String) {
    let csv = dir.join(format!("mc-{}.csv", extra.join("_").replace(['/', '-', '='], "")));
    let mut args = vec!["mc", "bakry2022-dispersed", "--runs", "12", "--seed", "7", "--quiet", "--csv"];
    let csv_text = csv.display().to_string();
    args.push(&csv_text);
    args.extend(SHORT);
    args.extend(extra);
    descent(dir).args(&args).assert().success();
    (std::fs::read_to_string(&csv).unwrap(), csv_text)
}

#[test]
fn results_do_not_depend_on_jobs_or_shards() {
    let dir = tempfile::tempdir().unwrap();
    let (one, _) = mc(dir.path(), &["--jobs", "1"]);
    let (two, _) = mc(dir.path(), &["--jobs", "2"]);
    assert_eq!(one, two, "--jobs 1 and --jobs 2 give the same CSV");
    assert_eq!(one.lines().count(), 13, "a header and 12 rows");
    let indices: Vec<u64> =
        one.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(indices, (0..12).collect::<Vec<_>>(), "rows sorted by run index");

    let mut joined = String::new();
    for shard in ["1/3", "2/3", "3/3"] {
        let (part, _) = mc(dir.path(), &["--shard", shard]);
        let mut lines = part.lines();
        let header = lines.next().unwrap();
        if joined.is_empty() {
            joined.push_str(header);
            joined.push('\n');
        }
        for line in lines {
            joined.push_str(line);
            joined.push('\n');
        }
    }
    assert_eq!(joined, one, "concatenated shards = one campaign");
}

#[test]
fn a_run_is_reproduced_alone_from_its_seed_and_index() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, _) = mc(dir.path(), &[]);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1 + 5).unwrap().split(',').collect();
    let column = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    let mut args =
        vec!["sim", "bakry2022-dispersed", "--seed", "7", "--run-index", "5", "--json", "--no-record"];
    args.extend(SHORT);
    let out = descent(dir.path()).args(&args).output().unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["alpha_end_rad", "omega_x_end_rad_s", "end_time_s", "propellant_kg"] {
        let from_csv: f64 = column(key).parse().unwrap();
        assert_eq!(from_csv.to_bits(), summary[key].as_f64().unwrap().to_bits(), "{key}");
    }
    assert_eq!(column("end_reason"), summary["end_reason"].as_str().unwrap());
    // The drawn values are the CSV's (printed by `sim --run-index`).
    let stderr = String::from_utf8_lossy(&out.stderr);
    for key in ["asymmetry.dy", "entry.alpha_rad", "thrusters.roll.thrust_n"] {
        let value: f64 = column(key).parse().unwrap();
        assert!(stderr.contains(&format!("{key} = {value}")), "{key} = {value} in:\n{stderr}");
    }
}

#[test]
fn the_summary_reports_a_pass_rate_with_its_interval_and_the_worst_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = descent(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "6", "--seed", "3"])
        .args(SHORT)
        .assert()
        .success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    assert!(text.contains("pass rate"), "{text}");
    assert!(text.contains("95 % Wilson interval"), "{text}");
    assert!(text.contains("worst runs"), "{text}");
    // The reproduce command carries the campaign's --set overrides, so it flies the same run.
    let reproduce = format!("descent sim bakry2022-dispersed --set {} --seed 3 --run-index", SHORT[1]);
    assert!(text.contains(&reproduce), "{text}");
    // And each worst run with the command that flies it in the console.
    let console = format!("descent run bakry2022-dispersed --set {} --seed 3 --run-index", SHORT[1]);
    assert_eq!(text.matches(&console).count(), 5, "{text}");
    // Time-limited flights never reach the parachute: nobody passes.
    assert!(text.contains("pass rate 0.0 % (0 of 6)"), "{text}");
    descent(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "2", "--seed", "3", "--quiet", "--min-pass-rate", "50"])
        .args(SHORT)
        .assert()
        .code(1);
}

fn bad_dispersion(spec: &str, expected: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("atmospheres")).unwrap();
    std::fs::write(dir.path().join("atmospheres/mars_gram_2010_nominal.csv"), GRAM).unwrap();
    let text = DISPERSED.replace("asymmetry.dy = { normal = { sigma = 0.01, min = 0.0, max = 0.1 } }", spec);
    std::fs::write(dir.path().join("bad.toml"), text).unwrap();
    let out = descent(dir.path()).args(["mc", "bad.toml", "--runs", "2"]).assert().code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    for needle in expected {
        assert!(stderr.contains(needle), "`{needle}` missing in:\n{stderr}");
    }
}

#[test]
fn bad_dispersion_specs_are_refused_with_the_key() {
    bad_dispersion(
        "asymmetry.dq = { normal = { sigma = 0.01 } }",
        &["dispersions.asymmetry.dq", "not a key of the scenario"],
    );
    bad_dispersion(
        "asymmetry.dy = { normal = { sigma = -0.01 } }",
        &["dispersions.asymmetry.dy", "sigma = -0.01"],
    );
    bad_dispersion("asymmetry.dy = { uniform = { min = 2, max = 1 } }", &["must be below max"]);
    bad_dispersion(
        "integrator.method = { uniform = { min = 0, max = 1 } }",
        &["integrator.method", "not a number"],
    );
    bad_dispersion("asymmetry.dy = { gaussian = { sigma = 1 } }", &["dispersions.asymmetry.dy.gaussian"]);
}

#[test]
fn shard_and_run_count_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    descent(dir.path()).args(["mc", "bakry2022-dispersed", "--runs", "4", "--shard", "4/3"]).assert().code(2);
    descent(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "0"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--runs"));
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_the_finished_runs_and_prints_the_summary_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("interrupted.csv");
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin("descent"))
        .args(["mc", "bakry2022-dispersed", "--runs", "100000", "--seed", "1", "--jobs", "2", "--csv"])
        .arg(&csv)
        .args(["--set", "end.max_time_s=40"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Let some runs finish first; 100 000 runs cannot all finish in 3 s (400 once did on CI).
    let start = std::time::Instant::now();
    while start.elapsed() < std::time::Duration::from_secs(3) {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    assert!(
        std::process::Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("campaign bakry2022-dispersed"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<u64> =
        text.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert!(!rows.is_empty() && rows.len() < 100_000, "{} rows", rows.len());
    assert!(rows.windows(2).all(|w| w[0] < w[1]), "sorted by run index");
    assert!(text.ends_with('\n'));
    assert!(stdout.contains(&format!("{} of 100000 runs", rows.len())), "{stdout}");
}

#[test]
fn a_sweep_flies_its_grid() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sweep.csv");
    let out = descent(dir.path())
        .args(["sweep", "bakry2022", "--set-range", "control.a_alpha=log:1:16:3", "--set-range"])
        .args(["integrator.method=fixed,variable", "--csv"])
        .arg(&csv)
        .args(SHORT)
        .assert()
        .success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    assert!(text.contains("6 points"), "{text}");
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), 7);
    assert!(rows.lines().nth(1).unwrap().starts_with("1,fixed,"), "{rows}");
    assert!(rows.lines().nth(6).unwrap().starts_with("16,variable,"), "{rows}");
    descent(dir.path())
        .args(["sweep", "bakry2022", "--set-range", "vehicle.mass_kg=-1:1:3"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("vehicle.mass_kg"));
}

#[test]
fn summarize_reads_shards_in_any_order_as_the_whole_campaign() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let out = descent(dir.path())
            .args(["mc", "bakry2022-dispersed", "--runs", "30", "--seed", "9"])
            .args(args)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let whole = run(&["--csv", "whole.csv"]);
    for i in 1..=3 {
        run(&["--shard", &format!("{i}/3"), "--csv", &format!("s{i}.csv"), "--quiet"]);
    }
    let summarize = |files: &[&str]| descent(dir.path()).arg("summarize").args(files).output().unwrap();
    let out = summarize(&["s3.csv", "s1.csv", "s2.csv"]);
    assert!(out.status.success());
    let expected: String =
        whole.lines().filter(|l| !l.contains(" s wall, ")).map(|l| format!("{l}\n")).collect();
    assert_eq!(String::from_utf8(out.stdout).unwrap(), expected);
    // Every row names its campaign, identically in every shard.
    let text = std::fs::read_to_string(dir.path().join("s2.csv")).unwrap();
    let identity = "campaign_scenario,campaign_seed,campaign_runs,campaign_scenario_hash,campaign_name,\
                    campaign_alpha_max_rad,campaign_omega_x_max_rad_s,campaign_dispersed_keys,\
                    campaign_jets_with_failures,alpha_envelope_end_rad,alpha_max_last_10s_rad";
    assert!(text.lines().next().unwrap().ends_with(identity));
    // The identity's nine cells, before the two envelope cells that end every row.
    let last_cells = |l: &str| l.rsplitn(12, ',').skip(2).take(9).collect::<Vec<_>>().join(",");
    let first = last_cells(text.lines().nth(1).unwrap());
    assert!(
        first.ends_with(",bakry2022-dispersed,9,30") || first.contains(",30,9,bakry2022-dispersed"),
        "{first}"
    );
    assert!(text.lines().skip(1).all(|l| last_cells(l) == first));
    // Gaps and repeats.
    let out = summarize(&["s1.csv", "s3.csv"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("10 of 30 runs are missing: 10-19"));
    let out = summarize(&["s1.csv", "s1.csv"]);
    assert_eq!(out.status.code(), Some(2));
    let out = summarize(&["whole.csv", "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["runs"], 30);
    assert!(json["wilson_95_percent"].as_array().is_some_and(|a| a.len() == 2));
}

#[test]
fn a_campaign_flies_on_the_rigid_body_independent_of_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let rigid = ["--set", "attitude.model=rigid_body"];
    let (one, _) = mc(dir.path(), &[&["--jobs", "1"][..], &rigid[..]].concat());
    let (two, _) = mc(dir.path(), &[&["--jobs", "2"][..], &rigid[..]].concat());
    assert_eq!(one, two, "--jobs 1 and --jobs 2 give the same CSV on rigid_body");
    let (paper, _) = mc(dir.path(), &["--jobs", "2"]);
    assert_ne!(one, paper, "the rigid body flies differently from the paper model");
}

/// Starts a long campaign writing `csv` (run from `dir`).
#[cfg(unix)]
fn long_campaign(dir: &Path, csv: &Path) -> std::process::Child {
    std::process::Command::new(assert_cmd::cargo::cargo_bin("descent"))
        .args(["mc", "bakry2022-dispersed", "--runs", "100000", "--seed", "3", "--jobs", "2", "--csv"])
        .arg(csv)
        .args(SHORT)
        .current_dir(dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

#[cfg(unix)]
#[test]
fn rows_reach_the_file_as_the_campaign_flies_and_survive_a_kill_9() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("growing.csv");
    let mut child = long_campaign(dir.path(), &csv);
    // The file grows while the campaign flies: rows are there long before its end.
    let start = std::time::Instant::now();
    let rows_now = || std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count().saturating_sub(1));
    while rows_now() < 50 {
        assert!(start.elapsed() < std::time::Duration::from_secs(30), "no rows in the file after 30 s");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    assert!(child.wait().unwrap().code().is_none(), "killed by SIGKILL");
    let text = std::fs::read_to_string(&csv).unwrap();
    let whole = &text[..=text.rfind('\n').unwrap()];
    let indices: Vec<u64> =
        whole.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(
        indices,
        (0..indices.len() as u64).collect::<Vec<_>>(),
        "the rows so far, in order, with no gap"
    );
    // summarize reads what is there (a torn last line is left out, with a note) and says
    // which runs are missing.
    let out = descent(dir.path()).args(["summarize"]).arg(&csv).output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stdout.contains(&format!("{} of 100000 runs", indices.len())), "{stdout}");
    let missing = 100_000 - indices.len();
    assert!(
        stderr.contains(&format!("{missing} of 100000 runs are missing: {}-99999", indices.len())),
        "{stderr}"
    );
    if !text.ends_with('\n') {
        assert!(stderr.contains("last line is incomplete"), "{stderr}");
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_still_prints_the_summary_and_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    // /dev/full takes the header's creation and refuses every write with ENOSPC.
    let out = descent(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "6", "--seed", "1", "--csv", "/dev/full"])
        .args(SHORT)
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stdout.contains("campaign bakry2022-dispersed") && stdout.contains("6 of 6 runs"), "{stdout}");
    assert!(stderr.contains("/dev/full") && stderr.contains("No space left"), "{stderr}");
}

#[test]
fn summarize_refuses_rows_a_campaign_never_writes() {
    let dir = tempfile::tempdir().unwrap();
    let (text, _) = mc(dir.path(), &[]);
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let edit = |name: &str, value: &str| {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut cells: Vec<String> = lines[3].split(',').map(str::to_string).collect();
        cells[column(name)] = value.to_string();
        lines[3] = cells.join(",");
        lines.join("\n") + "\n"
    };
    for (name, value, says) in [
        ("end_reason", "running", "not an end reason a campaign writes"),
        ("end_reason", "interrupted", "not an end reason a campaign writes"),
        ("alpha_end_rad", "NaN", "`NaN` is not a finite number"),
        ("propellant_kg", "inf", "`inf` is not a finite number"),
        ("campaign_runs", "18446744073709551615", "campaign_runs `18446744073709551615` is outside"),
    ] {
        let path = dir.path().join("edited.csv");
        let edited = if name == "campaign_runs" {
            // The same on every row, to get past the check that they are one campaign.
            let at = column(name);
            let mut lines = text.lines().map(str::to_string);
            let header_line = lines.next().unwrap();
            let rows = lines.map(|l| {
                let mut cells: Vec<&str> = l.split(',').collect();
                cells[at] = value;
                cells.join(",")
            });
            std::iter::once(header_line).chain(rows).map(|l| l + "\n").collect()
        } else {
            edit(name, value)
        };
        std::fs::write(&path, edited).unwrap();
        let out = descent(dir.path()).arg("summarize").arg(&path).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}={value}: {stderr}");
        assert!(stderr.contains(says), "{name}={value}: {stderr}");
    }
}

#[cfg(unix)]
#[test]
fn a_finished_row_is_in_the_file_within_a_second_while_later_runs_fly() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("slow.csv");
    // Three runs of about a second each: a few hundred bytes that a buffer would keep to the end.
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("descent"))
        .args(["mc", "bakry2022-dispersed", "--runs", "3", "--seed", "3", "--jobs", "1", "--quiet", "--csv"])
        .arg(&csv)
        .args(SHORT)
        .args(["--set", "integrator.step_s=1e-6"])
        .current_dir(dir.path())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let rows_now = || std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count().saturating_sub(1));
    while rows_now() == 0 {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the campaign ended ({status}) before any row reached its file");
        }
        assert!(start.elapsed() < std::time::Duration::from_secs(300), "no row after 300 s");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(child.try_wait().unwrap().is_none(), "the first row came while later runs flew");
    assert!(child.wait().unwrap().success());
    assert_eq!(rows_now(), 3);
}

#[test]
fn shard_auto_reads_the_scheduler_and_flies_the_same_block_as_the_explicit_shard() {
    let dir = tempfile::tempdir().unwrap();
    let (explicit, _) = mc(dir.path(), &["--shard", "3/4"]);
    let csv = dir.path().join("auto.csv");
    let scheduler_vars =
        ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_STEP"];
    let mut cmd = descent(dir.path());
    for var in scheduler_vars.iter().chain(&["JOB_COMPLETION_INDEX", "AWS_BATCH_JOB_ARRAY_INDEX"]) {
        cmd.env_remove(var);
    }
    // --array=10-16:2 of four tasks: task 14 is the third.
    let out = cmd
        .args([
            "mc",
            "bakry2022-dispersed",
            "--runs",
            "12",
            "--seed",
            "7",
            "--quiet",
            "--shard",
            "auto",
            "--csv",
        ])
        .arg(&csv)
        .args(SHORT)
        .envs([
            ("SLURM_ARRAY_TASK_ID", "14"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ])
        .env("SLURM_ARRAY_TASK_STEP", "2")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("shard 3/4 from SLURM_ARRAY_TASK_ID=14"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), explicit);
    // With nothing set, auto is refused before any flight.
    let mut cmd = descent(dir.path());
    for var in scheduler_vars.iter().chain(&["JOB_COMPLETION_INDEX", "AWS_BATCH_JOB_ARRAY_INDEX"]) {
        cmd.env_remove(var);
    }
    cmd.args(["mc", "bakry2022-dispersed", "--runs", "12", "--shard", "auto"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("none of SLURM_ARRAY_TASK_ID"));
}

#[test]
fn summarize_needs_only_the_rows_and_refuses_shards_of_an_edited_scenario() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("atmospheres")).unwrap();
    std::fs::write(dir.path().join("atmospheres/mars_gram_2010_nominal.csv"), GRAM).unwrap();
    std::fs::write(dir.path().join("d.toml"), DISPERSED).unwrap();
    let shard = |i: u32| {
        let csv = dir.path().join(format!("shard-{i}.csv"));
        descent(dir.path())
            .args([
                "mc",
                "d.toml",
                "--runs",
                "8",
                "--seed",
                "5",
                "--quiet",
                "--shard",
                &format!("{i}/2"),
                "--csv",
            ])
            .arg(&csv)
            .args(SHORT)
            .assert()
            .success();
        csv
    };
    let (first, second) = (shard(1), shard(2));
    // From another folder, with the scenario file gone: the rows say everything.
    let elsewhere = tempfile::tempdir().unwrap();
    std::fs::rename(dir.path().join("d.toml"), dir.path().join("moved.toml")).unwrap();
    let out = descent(elsewhere.path()).arg("summarize").arg(&first).arg(&second).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("8 of 8 runs"));
    // The file edited between the shards (one comment more), under the same name.
    std::fs::write(dir.path().join("d.toml"), format!("# edited\n{DISPERSED}")).unwrap();
    let edited = shard(2);
    let out = descent(elsewhere.path()).arg("summarize").arg(&first).arg(&edited).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("different scenarios under one name") && stderr.contains("edited"), "{stderr}");
}

#[test]
fn summarize_missing_gives_the_command_that_flies_exactly_the_missing_runs() {
    let dir = tempfile::tempdir().unwrap();
    let (_, first) = mc(dir.path(), &["--shard", "1/3"]);
    let (_, last) = mc(dir.path(), &["--shard", "3/3"]);
    let (_, whole) = mc(dir.path(), &[]);
    let out = descent(dir.path()).args(["summarize", "--missing", &first, &last]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let command = stdout.lines().find(|l| l.starts_with("descent mc ")).unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        command.contains("--runs 12 --seed 7 --run-indices 4-7 --csv bakry2022-dispersed-missing.csv"),
        "{command}"
    );
    // Fly it as printed, then the three CSVs are the whole campaign.
    let words: Vec<&str> = command.split_whitespace().skip(1).collect();
    descent(dir.path()).args(&words).arg("--quiet").assert().success();
    let retried = dir.path().join("bakry2022-dispersed-missing.csv");
    let retried_text = std::fs::read_to_string(&retried).unwrap();
    let indices: Vec<&str> = retried_text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(indices, ["4", "5", "6", "7"]);
    let joined = descent(dir.path()).arg("summarize").args([&first, &last]).arg(&retried).output().unwrap();
    assert!(joined.status.success(), "{}", String::from_utf8_lossy(&joined.stderr));
    let alone = descent(dir.path()).args(["summarize", &whole]).output().unwrap();
    assert_eq!(String::from_utf8_lossy(&joined.stdout), String::from_utf8_lossy(&alone.stdout));
    // Indices beyond the campaign, or with --shard, are refused.
    descent(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "12", "--run-indices", "10-12"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("goes beyond the campaign's 12 runs"));
    descent(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "12", "--run-indices", "1", "--shard", "1/2"])
        .assert()
        .code(2);
}

#[test]
fn a_grid_beyond_the_cap_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let start = std::time::Instant::now();
    descent(dir.path())
        .args(["sweep", "bakry2022", "--set-range", "control.a_alpha=1:8:1000", "--set-range"])
        .arg("control.b_alpha=1:8:1000")
        .assert()
        .code(2)
        .stderr(predicate::str::contains("the grid has 1000 x 1000 points; a sweep flies at most 100000"));
    // It was 7.8 GB and 112 s of scenarios before any flight.
    assert!(start.elapsed() < std::time::Duration::from_secs(10));
}

#[cfg(unix)]
#[test]
fn printed_commands_run_as_printed_for_a_path_with_spaces_and_a_set_in_its_name() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("atmospheres")).unwrap();
    std::fs::write(dir.path().join("atmospheres/mars_gram_2010_nominal.csv"), GRAM).unwrap();
    std::fs::write(dir.path().join("my case --set x.toml"), DISPERSED).unwrap();
    let out = descent(dir.path())
        .args(["mc", "my case --set x.toml", "--runs", "2", "--seed", "2", "--csv", "out.csv"])
        .args(SHORT)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let printed =
        stdout.lines().find_map(|l| l.split_once("reproduce a run alone: ")).map(|(_, c)| c.to_string());
    let printed = printed.unwrap_or_else(|| panic!("{stdout}"));
    assert!(printed.starts_with("descent sim 'my case --set x.toml' --set end.max_time_s=25"), "{printed}");
    // The shell reads it back into the same words.
    let binary = assert_cmd::cargo::cargo_bin("descent");
    let status = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("{} --quiet --no-record", printed.replacen("descent", &binary.display().to_string(), 1)))
        .current_dir(dir.path())
        .status()
        .unwrap();
    assert!(matches!(status.code(), Some(0 | 1)), "{printed}: {status}");
    descent(dir.path()).args(["summarize", "out.csv"]).assert().success();
}
