//! The binary end to end: exit codes, help, outputs and every bad-input case of the
//! scenario format, each with its message checked.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;

const BAKRY: &str = include_str!("../scenarios/bakry2022.toml");
const GRAM: &str = include_str!("../scenarios/atmospheres/mars_gram_2010_nominal.csv");

/// The binary, run in a scratch folder so default recordings do not land in the project.
fn descent() -> Command {
    let mut cmd = Command::cargo_bin("descent").unwrap();
    cmd.env("NO_COLOR", "1").env_remove("RERUN").current_dir(scratch_dir());
    cmd
}

/// `target/tmp/cli-scratch`, emptied once per test run.
fn scratch_dir() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-scratch");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    })
}

/// A folder holding a copy of bakry2022.toml (edited by `edit`) and its table.
fn scenario_dir(edit: impl Fn(&str) -> String) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("atmospheres")).unwrap();
    std::fs::write(dir.path().join("atmospheres/mars_gram_2010_nominal.csv"), GRAM).unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, edit(BAKRY)).unwrap();
    (dir, path)
}

fn arg(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The 1-based line of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn help_lists_the_exit_codes_and_subcommands() {
    descent().arg("--help").assert().success().stdout(
        predicate::str::contains("Exit codes:")
            .and(predicate::str::contains("130"))
            .and(predicate::str::contains("sim"))
            .and(predicate::str::contains("check"))
            .and(predicate::str::contains("compare"))
            .and(predicate::str::contains("scenarios")),
    );
    descent().args(["sim", "--help"]).assert().success().stdout(predicate::str::contains("--set"));
}

#[test]
fn usage_errors_exit_2() {
    descent().args(["sim"]).assert().code(2);
    descent().args(["frobnicate"]).assert().code(2);
}

#[test]
fn scenarios_lists_the_shipped_ones() {
    descent().arg("scenarios").assert().success().stdout(
        predicate::str::contains("bakry2022")
            .and(predicate::str::contains("bakry2022-blunt"))
            .and(predicate::str::contains("bakry2022-jet-failure")),
    );
}

#[test]
fn sim_meets_the_criteria_and_exits_0_with_a_summary() {
    descent()
        .args(["sim", "bakry2022"])
        .assert()
        .code(0)
        .stdout(predicate::str::contains("parachute").and(predicate::str::contains("criteria       MET")));
}

#[test]
fn a_failed_jet_misses_the_criteria_and_exits_1() {
    descent().args(["sim", "bakry2022-jet-failure", "--quiet"]).assert().code(1).stdout("");
}

#[test]
fn reaching_the_time_limit_exits_1() {
    let out = descent().args(["sim", "bakry2022", "--json", "--set", "end.max_time_s=50"]).assert().code(1);
    let json: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(json["end_reason"], "time_limit");
    assert_eq!(json["end_time_s"], 50.0);
}

#[test]
fn json_summary_has_the_documented_keys() {
    let out = descent().args(["sim", "bakry2022", "--json"]).assert().code(0);
    let json: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    for key in [
        "end_reason",
        "end_time_s",
        "end_altitude_m",
        "end_velocity_m_s",
        "mach_end",
        "dynamic_pressure_end_pa",
        "alpha_end_rad",
        "omega_x_end_rad_s",
        "alpha_first_below_s",
        "omega_x_first_below_s",
        "alpha_settle_s",
        "omega_x_settle_s",
        "peak_dynamic_pressure_pa",
        "peak_deceleration_g",
        "peak_k_alpha",
        "peak_k_omega",
        "k_alpha_bound_exceeded_at_s",
        "phase_rate_too_slow_at_s",
        "pulses",
        "jet_on_time_s",
        "propellant_kg_per_jet",
        "propellant_kg",
        "steps",
        "rejected_steps",
        "rhs_evaluations",
        "criteria_met",
        "warnings",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    assert_eq!(json["end_reason"], "parachute");
    assert_eq!(json["criteria_met"], true);
    for jet in ["roll+", "roll-", "transverse+", "transverse-"] {
        assert!(json["pulses"][jet].is_u64(), "{jet}");
        assert!(json["propellant_kg_per_jet"][jet].is_f64(), "{jet}");
    }
    assert!((json["end_altitude_m"].as_f64().unwrap() - 10_000.0).abs() <= 1e-3);
    // Never-settled times are null, not absent.
    assert!(json["alpha_settle_s"].is_null());
}

#[test]
fn csv_has_the_documented_columns_and_reads_back_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("nested/run.csv");
    let out = descent().args(["sim", "bakry2022", "--json", "--csv", arg(&csv)]).assert().code(0);
    let json: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with(
        "time_s,altitude_m,velocity_m_s,dynamic_pressure_pa,alpha_rad,omega_x_rad_s,theta_rad,k_alpha,k_omega,alpha_avg_rad,omega_x_avg_rad_s,roll+,roll-,transverse+,transverse-"
    ));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let first = &rows[0];
    assert_eq!(first[0], "0");
    assert_eq!(first[1], "100000");
    assert_eq!(first[4], "0.32");
    let last = rows.last().unwrap();
    // The final state is the summary's, to the last bit.
    assert_eq!(last[0].parse::<f64>().unwrap(), json["end_time_s"].as_f64().unwrap());
    assert_eq!(last[4].parse::<f64>().unwrap(), json["alpha_end_rad"].as_f64().unwrap());
    assert_eq!(last[5].parse::<f64>().unwrap(), json["omega_x_end_rad_s"].as_f64().unwrap());
    // About one sample per 0.1 s, each at the first step end at or after its multiple.
    let times: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!((times.len() as f64 - 1564.0).abs() < 3.0, "{} rows", times.len());
    for (k, t) in times.iter().enumerate().skip(1).take(100) {
        assert!((t - k as f64 * 0.1).abs() < 1.01e-3, "row {k} at {t}");
    }
}

#[test]
fn repeated_runs_are_bit_identical() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str| {
        let csv = dir.path().join(name);
        let out = descent()
            .args([
                "sim",
                "bakry2022-jet-failure",
                "--json",
                "--csv",
                arg(&csv),
                "--set",
                "integrator.method=variable",
            ])
            .assert()
            .code(1);
        (out.get_output().stdout.clone(), std::fs::read(csv).unwrap())
    };
    let (json_a, csv_a) = run("a.csv");
    let (json_b, csv_b) = run("b.csv");
    assert_eq!(json_a, json_b);
    assert_eq!(csv_a, csv_b);
}

#[test]
fn check_prints_the_resolved_parameters() {
    descent().args(["check", "bakry2022"]).assert().success().stdout(
        predicate::str::contains("m_A   = 56.568542")
            .and(predicate::str::contains("K_alpha = sqrt(a_alpha/b_alpha) = 200.000000"))
            .and(predicate::str::contains("2/(eps K) = 25.0000 s"))
            .and(predicate::str::contains("lambda_alpha")),
    );
}

#[test]
fn a_scenario_file_runs_with_its_table_relative_to_its_folder() {
    let (_dir, path) = scenario_dir(|t| t.to_string());
    descent().args(["sim", arg(&path), "--quiet"]).assert().code(0);
}

#[test]
fn an_unwritable_csv_path_is_refused_before_the_run() {
    descent()
        .args(["sim", "bakry2022", "--csv", "/proc/definitely/not/here.csv"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot write CSV to /proc/definitely/not/here.csv"));
}

// ----- bad input: each prints the file, line:column, the key and what is allowed; exit 2 -----

fn bad(edit: impl Fn(&str) -> String, expected: &[&str]) -> String {
    let (_dir, path) = scenario_dir(edit);
    let out = descent().args(["sim", arg(&path)]).assert().code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    for needle in expected {
        assert!(stderr.contains(needle), "stderr lacks `{needle}`:\n{stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[test]
fn missing_file() {
    descent()
        .args(["sim", "no/such/scenario.toml"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no/such/scenario.toml: cannot read"));
}

#[test]
fn unknown_builtin_name_lists_the_builtins() {
    descent()
        .args(["sim", "bakry2023"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("`bakry2023`").and(predicate::str::contains("bakry2022-blunt")));
}

#[test]
fn toml_syntax_error() {
    let line = line_of(BAKRY, "mass_kg");
    bad(
        |t| t.replace("mass_kg = 576.0", "mass_kg = = 576.0"),
        &[&format!("case.toml:{line}:"), "TOML syntax error"],
    );
}

#[test]
fn unknown_key() {
    let line = line_of(BAKRY, "mass_kg");
    bad(
        |t| t.replace("mass_kg = 576.0", "mass_kg = 576.0\nmas_kg = 1.0"),
        &[&format!("case.toml:{}:1: vehicle.mas_kg", line + 1), "unknown field `mas_kg`", "mass_kg"],
    );
}

#[test]
fn wrong_type() {
    let line = line_of(BAKRY, "mass_kg");
    bad(
        |t| t.replace("mass_kg = 576.0", "mass_kg = \"heavy\""),
        &[&format!("case.toml:{line}:1: vehicle.mass_kg"), "invalid type"],
    );
}

#[test]
fn unknown_enum_value_lists_the_allowed_ones() {
    bad(
        |t| t.replace("method = \"fixed\"", "method = \"rk45\""),
        &["integrator.method", "`fixed`", "`variable`"],
    );
}

#[test]
fn out_of_range_values_are_all_reported() {
    let stderr = bad(
        |t| t.replace("mass_kg = 576.0", "mass_kg = -5.0").replace("b_alpha = 0.0001", "b_alpha = 0.0"),
        &["2 problems", "vehicle.mass_kg: -5: must be > 0", "control.b_alpha: 0: must be > 0"],
    );
    let line = line_of(BAKRY, "mass_kg");
    assert!(stderr.contains(&format!("case.toml:{line}:1: vehicle.mass_kg")), "{stderr}");
}

#[test]
fn misordered_step_bounds() {
    bad(
        |t| t.replace("min_step_s = 1e-6", "min_step_s = 1.0"),
        &["integrator.min_step_s", "must not exceed integrator.max_step_s"],
    );
}

#[test]
fn negative_threshold() {
    bad(
        |t| t.replace("settle_alpha_rad = 0.01", "settle_alpha_rad = -0.01"),
        &["criteria.settle_alpha_rad", ">= 0"],
    );
}

#[test]
fn missing_atmosphere_table() {
    bad(
        |t| t.replace("mars_gram_2010_nominal.csv", "nope.csv"),
        &["atmosphere.table", "cannot read `atmospheres/nope.csv`"],
    );
}

fn with_table(csv: &'static str) -> impl Fn(&str) -> String {
    move |t: &str| {
        let dir = std::env::temp_dir().join(format!("descent-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path =
            dir.join(format!("{:x}.csv", csv.len() * 31 + csv.bytes().map(u64::from).sum::<u64>() as usize));
        std::fs::write(&path, csv).unwrap();
        t.replace("atmospheres/mars_gram_2010_nominal.csv", path.to_str().unwrap())
    }
}

#[test]
fn unsorted_atmosphere_table() {
    bad(
        with_table("altitude_m,density_kg_m3\n0,0.01\n200000,1e-12\n100000,1e-8\n"),
        &["atmosphere.table", "line 4", "altitudes must increase strictly"],
    );
}

#[test]
fn non_positive_density_in_the_table() {
    bad(
        with_table("altitude_m,density_kg_m3\n0,0.01\n200000,0\n"),
        &["atmosphere.table", "line 3", "must be > 0"],
    );
}

#[test]
fn a_table_that_does_not_cover_the_flight() {
    bad(
        with_table("altitude_m,density_kg_m3\n0,0.01\n50000,1e-5\n"),
        &["atmosphere.table", "covers 0 m to 50000 m", "from 100000 m down to 10000 m"],
    );
}

#[test]
fn glenn_atmosphere_refuses_a_start_above_its_ceiling() {
    bad(
        |t| {
            t.replace("model = \"table\"", "model = \"glenn\"")
                .replace("table = \"atmospheres/mars_gram_2010_nominal.csv\"", "")
        },
        &["entry.altitude_m", "only up to 40000 m"],
    );
}

#[test]
fn exponential_atmosphere_needs_its_parameters() {
    bad(
        |t| {
            t.replace("model = \"table\"", "model = \"exponential\"")
                .replace("table = \"atmospheres/mars_gram_2010_nominal.csv\"", "")
        },
        &["atmosphere.surface_density_kg_m3", "atmosphere.scale_height_m", "required"],
    );
}

#[test]
fn an_event_naming_an_unknown_jet() {
    bad(
        |t| format!("{t}\n[[events]]\ntime_s = 5.0\naction = \"fail_off\"\njet = \"roll\"\n"),
        &["events[0].jet", "unknown jet `roll`", "roll+"],
    );
}

#[test]
fn a_set_event_with_a_bad_value() {
    bad(
        |t| {
            format!(
                "{t}\n[[events]]\ntime_s = 5.0\naction = \"set\"\nkey = \"control.a_alpha\"\nvalue = -1.0\n"
            )
        },
        &["events[0].value", "control.a_alpha", "must be > 0"],
    );
}

#[test]
fn bad_overrides_name_the_set() {
    descent()
        .args(["sim", "bakry2022", "--set", "vehicle.mass_kg=-1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--set vehicle.mass_kg=-1: vehicle.mass_kg: -1: must be > 0"));
    descent()
        .args(["sim", "bakry2022", "--set", "vehicle.colour=red"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("unknown field `colour`"));
    descent()
        .args(["sim", "bakry2022", "--set", "novalue"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("KEY=VALUE"));
}

#[test]
fn a_diverging_run_exits_3() {
    descent()
        .args(["sim", "bakry2022", "--set", "thrusters.mode=ideal", "--set", "asymmetry.epsilon=1000"])
        .assert()
        .code(3)
        .stderr(predicate::str::contains("run failed").and(predicate::str::contains("non-finite")));
}

#[cfg(unix)]
#[test]
fn sigint_stops_the_run_keeps_the_csv_and_exits_130() {
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("interrupted.csv");
    let binary = assert_cmd::cargo::cargo_bin("descent");
    // A 1 µs step makes the descent take minutes.
    let child = std::process::Command::new(binary)
        .args([
            "sim",
            "bakry2022",
            "--json",
            "--csv",
            arg(&csv),
            "--set",
            "integrator.step_s=1e-6",
            "--set",
            "output.sample_every_s=0.001",
        ])
        .current_dir(scratch_dir())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let pid = child.id().to_string();
    assert!(std::process::Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["end_reason"], "interrupted");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.ends_with('\n'), "the last row is complete");
    let last_time: f64 = text.lines().last().unwrap().split(',').next().unwrap().parse().unwrap();
    assert_eq!(last_time, json["end_time_s"].as_f64().unwrap(), "the final state is the last row");
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
}

#[test]
fn compare_names_its_reference_and_json_is_an_array_of_rows() {
    let out = descent().args(["compare", "bakry2022", "--set", "end.max_time_s=3"]).assert().success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    assert!(text.contains("reference: classical RK4"), "{text}");
    assert!(text.contains("reference self-check"), "{text}");
    let out =
        descent().args(["compare", "bakry2022", "--json", "--set", "end.max_time_s=3"]).assert().success();
    let rows: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let rows = rows.as_array().expect("an array");
    assert_eq!(rows.len(), 12);
    for row in rows {
        for key in [
            "method",
            "reference",
            "alpha_error_rad",
            "omega_x_error_rad_s",
            "rhs_evaluations",
            "steps",
            "rejected_steps",
        ] {
            assert!(row.get(key).is_some(), "{key} in {row}");
        }
    }
    assert!(rows.iter().any(|r| r["method"] == "variable" && r["rtol"].is_f64()));
    assert!(rows.iter().any(|r| r["method"] == "fixed" && r["step_s"].is_f64()));
}

#[test]
fn connecting_to_a_viewer_that_is_not_there_fails_before_the_run() {
    // A port nothing listens on: bind one, note it, let it go.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    descent()
        .args(["sim", "bakry2022", "--connect", &format!("127.0.0.1:{port}")])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no Rerun viewer is listening"));
}

#[test]
fn a_recording_goes_to_recordings_by_default_and_record_chooses_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::cargo_bin("descent")
        .unwrap()
        .env_remove("RERUN")
        .current_dir(dir.path())
        .args(["sim", "bakry2022", "--quiet", "--set", "end.max_time_s=2"])
        .assert()
        .code(1);
    assert!(out.get_output().stderr.is_empty());
    let made: Vec<String> = std::fs::read_dir(dir.path().join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(made.len(), 1, "{made:?}");
    assert!(made[0].starts_with("bakry2022-") && made[0].ends_with("Z.rrd"), "{made:?}");
    let chosen = dir.path().join("new/folder/x.rrd");
    descent()
        .args(["sim", "bakry2022", "--quiet", "--set", "end.max_time_s=2", "--record"])
        .arg(&chosen)
        .assert()
        .code(1);
    assert!(std::fs::metadata(&chosen).unwrap().len() > 1000);
    descent()
        .args(["sim", "bakry2022", "--record", "/proc/nope/x.rrd"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("/proc/nope"));
    descent()
        .env("RERUN", "off")
        .args(["sim", "bakry2022", "--set", "end.max_time_s=2"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("RERUN=off is set: no recording written"));
}

#[test]
fn the_deadband_law_flies_and_has_no_averaged_prediction() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("deadband.csv");
    let out = descent()
        .args(["sim", "bakry2022", "--set", "control.law=deadband", "--no-record", "--json", "--csv"])
        .arg(&csv)
        .assert()
        .success();
    let json: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(json["control"], "deadband");
    assert_eq!(json["alpha_avg_end_rad"], serde_json::Value::Null);
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let avg = header.iter().position(|c| *c == "alpha_avg_rad").unwrap();
    let row: Vec<&str> = text.lines().nth(5).unwrap().split(',').collect();
    assert_eq!(row.len(), header.len());
    assert_eq!(row[avg], "", "the averaged prediction is an empty cell");
    descent()
        .args(["check", "bakry2022", "--set", "control.law=deadband"])
        .assert()
        .success()
        .stdout(predicate::str::contains("n/a (law has no gains)"))
        .stdout(predicate::str::contains("control.deadband.alpha_outer_rad"));
}

#[test]
fn deadband_keys_are_range_checked_and_unknown_ones_refused() {
    let cases: [(&[&str], &str); 5] = [
        (&["control.deadband.alpha_inner_rad=0.5"], "must be at most control.deadband.alpha_outer_rad"),
        // A value the scenario does not give obeys the rule an explicit one does.
        (
            &["criteria.settle_alpha_rad=0"],
            "control.deadband.alpha_outer_rad: 0 (not given: taken from criteria.settle_alpha_rad",
        ),
        (&["control.deadband.alpha_outer_rad=-1"], "must be > 0"),
        (&["control.deadband.omega_x_rate_gain_s=\"x\""], "expected a number"),
        (&["control.deadband.alpha_outr_rad=0.1"], "unknown key"),
    ];
    for (sets, message) in cases {
        let mut cmd = descent();
        cmd.args(["check", "bakry2022"]);
        for set in sets {
            cmd.args(["--set", set]);
        }
        let out = cmd.assert().code(2);
        let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
        assert!(stderr.contains(message), "{sets:?}: {stderr}");
        assert!(stderr.contains(sets[0].split('=').next().unwrap()), "names the key: {stderr}");
    }
    let in_file = bad(
        |t| format!("{t}\n[control.deadband]\nalpha_inner_rad = 0.02\n"),
        &["control.deadband.alpha_inner_rad", "must be at most"],
    );
    assert!(in_file.contains("case.toml:"), "{in_file}");
}

#[test]
fn compare_models_prints_every_model_s_column_and_writes_every_history() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("models.csv");
    let args = ["compare", "bakry2022", "--models", "--set", "end.max_time_s=20", "--csv"];
    let out = descent().args(args).arg(&csv).assert().success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    let header = text.lines().find(|l| l.contains("paper")).unwrap_or_default();
    assert!(header.contains("rigid_body") && header.contains("six_dof"), "{text}");
    for row in ["alpha at deploy", "omega_x at deploy", "first below", "settled", "pulses", "propellant"] {
        assert!(text.contains(row), "{row} in {text}");
    }
    assert!(text.contains("largest difference"), "{text}");
    let table = std::fs::read_to_string(&csv).unwrap();
    let mut lines = table.lines();
    assert_eq!(
        lines.next(),
        Some(
            "time_s,alpha_paper_rad,alpha_rigid_body_rad,alpha_six_dof_rad,\
             omega_x_paper_rad_s,omega_x_rigid_body_rad_s,omega_x_six_dof_rad_s"
        )
    );
    // 20 s at the 0.1 s sample grid: the entry, 200 grid points (the last at the time limit).
    assert_eq!(lines.count(), 201);
    let json =
        descent().args(["compare", "bakry2022", "--models", "--json", "--set", "end.max_time_s=20"]).assert();
    let report: serde_json::Value = serde_json::from_slice(&json.get_output().stdout).unwrap();
    assert_eq!(report["columns"][0]["model"], "paper");
    assert_eq!(report["columns"][1]["model"], "rigid_body");
    assert_eq!(report["columns"][2]["model"], "six_dof");
}

#[test]
fn a_rigid_body_csv_adds_the_body_rates_after_every_other_column() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("rigid.csv");
    let args = ["sim", "bakry2022", "--quiet", "--no-record", "--set", "attitude.model=rigid_body"];
    // A time limit is an end with the criteria not met: exit code 1.
    descent().args(args).args(["--set", "end.max_time_s=5", "--csv"]).arg(&csv).assert().code(1);
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.ends_with(",propellant_kg,body_rate_x_rad_s,body_rate_y_rad_s,body_rate_z_rad_s"),
        "{header}"
    );
    let first: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[first.len() - 3], "0.24", "the entry roll rate is the body roll rate");
}

/// `--spawn` without a `rerun` on PATH stops before the flight (exit 2, no summary, no
/// recording) and says how to install the viewer of the SDK's version.
#[test]
fn spawn_without_a_viewer_on_path_exits_2_with_the_install_command() {
    let empty = tempfile::tempdir().unwrap();
    let cwd = tempfile::tempdir().unwrap();
    descent()
        .current_dir(cwd.path())
        .env("PATH", empty.path())
        .args(["sim", "bakry2022", "--spawn"])
        .assert()
        .code(2)
        .stdout(predicate::str::is_empty())
        .stderr(
            predicate::str::contains("`rerun` on PATH")
                .and(predicate::str::contains("pip install rerun-sdk==0.36.3"))
                .and(predicate::str::contains("cargo install rerun-cli --version 0.36.3 --locked")),
        );
    assert!(!cwd.path().join("recordings").exists(), "no recording before the flight");
}

/// `descent run` of a campaign case without a terminal: the same summary as `descent sim`.
fn run_and_sim(extra: &[&str]) -> (std::process::Output, std::process::Output) {
    let case = ["bakry2022-dispersed", "--seed", "3", "--run-index", "5", "--no-record"];
    let short = ["--set", "end.max_time_s=40"];
    let run = descent().arg("run").args(case).args(short).args(extra).output().unwrap();
    let sim = descent().arg("sim").args(case).args(short).args(extra).output().unwrap();
    (run, sim)
}

#[test]
fn run_of_a_campaign_case_without_a_terminal_prints_what_sim_prints() {
    for extra in [&[][..], &["--json"][..]] {
        let (run, sim) = run_and_sim(extra);
        assert_eq!(run.status.code(), sim.status.code(), "{extra:?}");
        assert!(!sim.stdout.is_empty());
        assert_eq!(String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&sim.stdout), "{extra:?}");
        // The drawn values are told as `sim` tells them.
        let (run_err, sim_err) = (String::from_utf8_lossy(&run.stderr), String::from_utf8_lossy(&sim.stderr));
        let drawn = sim_err.lines().find(|l| l.contains("run 5 of seed 3")).unwrap();
        assert!(run_err.contains(drawn), "{run_err}");
        assert!(run_err.contains("running headless instead"), "{run_err}");
    }
}

#[test]
fn run_index_is_refused_with_replay_and_seed_needs_run_index() {
    descent().args(["run", "--seed", "3"]).assert().code(2);
    descent().args(["run", "--run-index", "1", "--replay", "x.journal.toml"]).assert().code(2);
}

#[test]
fn a_drill_needs_faults_to_hide() {
    descent()
        .args(["run", "bakry2022", "--drill", "--no-record"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--drill hides jet faults"));
    // A drill of a campaign case keeps its draw's faults from the user, even headless.
    let out = descent()
        .args(["run", "bakry2022-dispersed", "--seed", "3", "--run-index", "52", "--drill", "--no-record"])
        .args(["--set", "end.max_time_s=1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("hidden until they happen"), "{stderr}");
    assert!(!stderr.contains("transverse+") && !stderr.contains("48.7"), "{stderr}");
}

#[test]
fn a_campaign_cases_journal_replays_bit_for_bit_headless_and_in_run() {
    use descent::session::{Flight, Interrupt, campaign_case};
    use descent_core::control::{ControlMode, JetId};
    use descent_core::sim::Command as SimCommand;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.journal.toml");
    let base = descent_scenario::load(
        "bakry2022-dispersed",
        &[descent_scenario::Override::parse("end.max_time_s=60").unwrap()],
    )
    .unwrap();
    let case = campaign_case(&base, 3, 52, None).unwrap();
    let never = Interrupt::never();
    let mut flight = Flight::new(case, (), Vec::new()).journaled(path.clone(), String::new());
    flight.advance_to(descent_core::integrate::ticks(7.0) + 99, &never).unwrap();
    flight.apply(SimCommand::SetControl(ControlMode::Manual)).unwrap();
    flight.apply(SimCommand::Fire { jet: JetId::TransverseMinus, duration_ns: 40_000_000 }).unwrap();
    flight.apply(SimCommand::SetControl(ControlMode::BELLMAN)).unwrap();
    flight.run_to_end(&never).unwrap();
    flight.finish();
    for command in [&["replay"][..], &["run", "--replay"][..]] {
        descent()
            .args(command)
            .arg(arg(&path))
            .arg("--no-record")
            .assert()
            .code(predicate::in_iter([0, 1]))
            .stderr(predicate::str::contains("the replay matches the journal's flight bit for bit"));
    }
}

#[test]
fn mc_prints_the_console_command_of_its_worst_runs() {
    let out = descent()
        .args(["mc", "bakry2022-dispersed", "--runs", "3", "--seed", "3", "--set", "end.max_time_s=5"])
        .assert()
        .success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    for k in 0..3 {
        let command =
            format!("descent run bakry2022-dispersed --set end.max_time_s=5 --seed 3 --run-index {k}");
        assert!(text.contains(&command), "{command} in\n{text}");
    }
}

#[test]
fn run_help_documents_the_campaign_case_and_drill_flags() {
    descent().args(["run", "--help"]).assert().success().stdout(
        predicate::str::contains("--run-index")
            .and(predicate::str::contains("--seed"))
            .and(predicate::str::contains("--drill"))
            .and(predicate::str::contains("debrief"))
            .and(predicate::str::contains("Exit codes:")),
    );
}

#[test]
fn a_replay_that_fails_says_failed_with_its_error_in_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("refused.journal.toml");
    descent()
        .args(["sim", "bakry2022", "--quiet", "--no-record", "--set", "end.max_time_s=3", "--journal"])
        .arg(arg(&path))
        .assert()
        .code(predicate::in_iter([0, 1]));
    // A manual pulse while the Bellman law flies: the replay refuses it at t = 1 s.
    let text = std::fs::read_to_string(&path).unwrap();
    let fire = r#"command = [{ t_ns = 1000000000, action = "fire", jet = "roll+", duration_ns = 5000000 }]"#;
    assert!(text.contains("\ncommand = []\n"));
    std::fs::write(&path, text.replacen("\ncommand = []\n", &format!("\n{fire}\n"), 1)).unwrap();
    let out = descent().args(["replay", "--json", "--no-record"]).arg(arg(&path)).output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["end_reason"], "failed", "{stdout}");
    let error = summary["error"].as_str().unwrap_or_default();
    assert!(error.contains("the journal does not replay at t = 1 s") && error.contains("manual"), "{error}");
    assert!(stderr.contains("the journal does not replay"), "{stderr}");
}

#[test]
fn no_command_overwrites_its_own_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = include_str!("../scenarios/bakry2022-dispersed.toml");
    let table = include_str!("../scenarios/atmospheres/mars_gram_2010_nominal.csv");
    std::fs::create_dir(dir.path().join("atmospheres")).unwrap();
    std::fs::write(dir.path().join("d.toml"), scenario).unwrap();
    std::fs::write(dir.path().join("atmospheres/mars_gram_2010_nominal.csv"), table).unwrap();
    let journal = dir.path().join("j.journal.toml");
    descent()
        .args(["sim", "bakry2022", "--quiet", "--no-record", "--set", "end.max_time_s=1", "--journal"])
        .arg(arg(&journal))
        .assert()
        .code(predicate::in_iter([0, 1]));
    let journal_text = std::fs::read_to_string(&journal).unwrap();
    let cases: [&[&str]; 7] = [
        &["mc", "d.toml", "--runs", "2", "--csv", "d.toml"],
        &["mc", "d.toml", "--runs", "2", "--csv", "./atmospheres/../d.toml"],
        &["mc", "d.toml", "--runs", "2", "--csv", "atmospheres/mars_gram_2010_nominal.csv"],
        &["sweep", "d.toml", "--set-range", "control.a_alpha=1,2", "--csv", "d.toml"],
        &["compare", "d.toml", "--models", "--csv", "d.toml"],
        &["replay", "j.journal.toml", "--csv", "j.journal.toml"],
        &["replay", "j.journal.toml", "--record", "./j.journal.toml"],
    ];
    for args in cases {
        let out = descent().current_dir(dir.path()).args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("would overwrite the run's input"), "{args:?}: {stderr}");
    }
    assert_eq!(std::fs::read_to_string(dir.path().join("d.toml")).unwrap(), scenario);
    assert_eq!(
        std::fs::read_to_string(dir.path().join("atmospheres/mars_gram_2010_nominal.csv")).unwrap(),
        table
    );
    assert_eq!(std::fs::read_to_string(&journal).unwrap(), journal_text);
    // An output that cannot be written is refused before the flights, not after them.
    std::fs::create_dir(dir.path().join("a-folder")).unwrap();
    let out = descent()
        .current_dir(dir.path())
        .args(["compare", "d.toml", "--models", "--csv", "a-folder"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn journal_times_are_checked_each_with_its_own_message() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("times.journal.toml");
    descent()
        .args(["sim", "bakry2022", "--quiet", "--no-record", "--set", "end.max_time_s=3", "--journal"])
        .arg(arg(&path))
        .assert()
        .code(predicate::in_iter([0, 1]));
    let text = std::fs::read_to_string(&path).unwrap();
    let top = |line: &str| text.replacen("version = 1\n", &format!("version = 1\n{line}\n"), 1);
    let commands = |list: &str| text.replacen("\ncommand = []\n", &format!("\ncommand = [{list}]\n"), 1);
    let cases = [
        (top("interrupted_at_ns = -1"), 2, "interrupted_at_ns = -1: a time before the flight's start"),
        (top("quit_at_ns = -7"), 2, "quit_at_ns = -7"),
        (top("quit_at_ns = 5\ninterrupted_at_ns = 6"), 2, "a flight ends once"),
        (
            text.replacen("rewind = []", "rewind = [{ from_ns = 5, to_ns = 10, discarded = 0 }]", 1),
            2,
            "rewind 0",
        ),
        (
            text.replacen("rewind = []", "rewind = [{ from_ns = 5, to_ns = -1, discarded = 0 }]", 1),
            2,
            "rewind 0",
        ),
        (
            commands(r#"{ t_ns = -5, action = "mark", note = "early" }"#),
            2,
            "a time before the flight's start",
        ),
        // Marks at 1 s and at 10 s, after the 3 s flight's end: the second is not dropped unseen.
        (
            commands(
                r#"{ t_ns = 1000000000, action = "mark", note = "a" }, { t_ns = 10000000000, action = "mark", note = "b" }"#,
            ),
            3,
            "command 1 (t = 10000000000 ns): comes after the flight's end",
        ),
    ];
    for (edited, code, says) in cases {
        std::fs::write(&path, &edited).unwrap();
        let out = descent().args(["replay", "--no-record"]).arg(arg(&path)).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{says}: {stderr}");
        assert!(stderr.contains(says), "{says}: {stderr}");
    }
}

/// A `rerun` that is a wrapper script whose real viewer never listens: when `--spawn` gives
/// up on it, the whole process group goes, the wrapper's child included.
#[cfg(unix)]
#[test]
fn spawn_that_gives_up_leaves_no_process_of_the_viewer_behind() {
    use std::os::unix::fs::PermissionsExt;
    let bin = tempfile::tempdir().unwrap();
    let cwd = tempfile::tempdir().unwrap();
    let pid_file = cwd.path().join("viewer.pid");
    let script = format!(
        "#!/bin/sh\nif [ \"$1\" = --version ]; then echo 'rerun-cli 0.36.3'; exit 0; fi\n\
         sleep 300 &\necho $! > '{}'\nwait\n",
        pid_file.display()
    );
    let rerun = bin.path().join("rerun");
    std::fs::write(&rerun, script).unwrap();
    std::fs::set_permissions(&rerun, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:{}", bin.path().display(), std::env::var("PATH").unwrap_or_default());
    // The viewer's port must be free, or descent would use what listens there.
    assert!(
        std::net::TcpStream::connect(("127.0.0.1", 9876)).is_err(),
        "something listens on the viewer's port 9876: this test needs it free"
    );
    let out = descent()
        .current_dir(cwd.path())
        .env("PATH", path)
        .args(["sim", "bakry2022", "--spawn", "--no-record", "--set", "end.max_time_s=1"])
        .output()
        .unwrap();
    assert_ne!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let pid = std::fs::read_to_string(&pid_file).unwrap();
    let pid = pid.trim();
    std::thread::sleep(std::time::Duration::from_millis(200));
    let alive = std::path::Path::new(&format!("/proc/{pid}")).exists()
        && !std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default().contains(") Z ");
    assert!(!alive, "the wrapper's viewer {pid} still runs");
}

#[test]
fn a_body_no_rigid_body_can_be_is_refused_before_any_model_flies() {
    for model in ["paper", "rigid_body"] {
        let check: &[&str] = &["check", "bakry2022"];
        let sim: &[&str] = &["sim", "bakry2022", "--quiet", "--no-record"];
        for command in [check, sim] {
            let out = descent()
                .args(command)
                .arg("--set")
                .arg(format!("attitude.model={model}"))
                .args(["--set", "vehicle.inertia_axial_kg_m2=500"])
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{command:?} {model}: {stderr}");
            assert!(stderr.contains("vehicle.inertia_axial_kg_m2"), "{stderr}");
            assert!(stderr.contains("no rigid body has I_x > I_y + I_z"), "{stderr}");
        }
    }
}

#[test]
fn euler_inflating_a_bodys_coning_energy_is_warned_about_with_the_step_that_cures_it() {
    let rigid = ["--set", "attitude.model=rigid_body"];
    let out = descent().args(["check", "bakry2022-blunt"]).args(rigid).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains("warning: fixed Euler at h = 0.001 s multiplies the coning energy"), "{stdout}");
    assert!(stdout.contains("integrator.method = \"rk4\""), "{stdout}");

    let sim = |extra: &[&str]| {
        let out = descent().args(["sim", "bakry2022-blunt", "--no-record"]).args(extra).output().unwrap();
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let warned = sim(&rigid);
    assert!(warned.contains("warning:") && warned.contains("energy"), "{warned}");
    assert!(warned.contains("integrator.step_s <="), "{warned}");
    // The paper model has no oscillation to inflate; RK4 drains it; --quiet prints errors only.
    for quiet in [
        &[][..],
        &["--set", "attitude.model=rigid_body", "--set", "integrator.method=rk4"],
        &["--quiet", "--set", "attitude.model=rigid_body"],
    ] {
        let stderr = sim(quiet);
        assert!(!stderr.contains("energy"), "{quiet:?}: {stderr}");
    }
    let paper = descent().args(["check", "bakry2022-blunt"]).output().unwrap();
    assert!(!String::from_utf8_lossy(&paper.stdout).contains("energy"));
}

#[test]
fn a_run_index_of_a_scenario_without_dispersions_is_said_to_be_the_nominal_flight() {
    let out = descent()
        .args(["sim", "bakry2022", "--run-index", "5", "--no-record", "--set", "end.max_time_s=1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bakry2022 has no dispersions: run 5 is its nominal flight"), "{stderr}");
}

/// `study truth` flies 16 combinations four ways, prints one line each, and its CSV's `sets`
/// column reproduces a row's flight with `descent sim`.
#[test]
fn study_truth_prints_every_combination_and_its_rows_fly_again_with_sim() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("truth.csv");
    let short = ["--set", "end.max_time_s=20", "--set", "integrator.method=rk4"];
    let out =
        descent().args(["study", "truth", "bakry2022"]).args(short).arg("--csv").arg(&csv).assert().success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    let rows: Vec<&str> =
        text.lines().filter(|l| l.starts_with("paper ") || l.starts_with("documented ")).collect();
    assert_eq!(rows.len(), 16, "{text}");
    for model in ["rigid_body", "six_dof"] {
        assert_eq!(rows.iter().filter(|r| r.contains(model)).count(), 8, "{text}");
    }
    let table = std::fs::read_to_string(&csv).unwrap();
    let mut reader = csv::Reader::from_reader(table.as_bytes());
    let header = reader.headers().unwrap().clone();
    let records: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), 16);
    let column =
        |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("{name} in {header:?}"));
    // The last row: documented offsets, nutation entry, damped, six_dof.
    let last = &records[15];
    assert_eq!(&last[column("model")], "six_dof");
    assert_eq!(&last[column("offsets")], "documented");
    let sets: Vec<String> = last[column("sets")]
        .split("--set ")
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().trim_matches('\'').to_string())
        .collect();
    assert_eq!(sets.len(), 5, "{sets:?}");
    for (variant, extra) in [
        ("law", None),
        ("off", Some("control.law=off")),
        ("transverse_only", Some("control.channels=transverse")),
    ] {
        let mut sim = descent();
        sim.args(["sim", "bakry2022", "--json", "--no-record"]).args(short);
        for set in sets.iter().map(String::as_str).chain(extra) {
            sim.args(["--set", set]);
        }
        let flown = sim.assert();
        let report: serde_json::Value = serde_json::from_slice(&flown.get_output().stdout).unwrap();
        let expected: f64 = last[column(&format!("alpha_envelope_end_{variant}_rad"))].parse().unwrap();
        assert_eq!(report["alpha_envelope_end_rad"].as_f64(), Some(expected), "{variant}");
    }
}

#[test]
fn study_truth_refuses_a_broken_combination_a_scenario_without_a_law_and_an_unwritable_csv() {
    let broken =
        descent().args(["study", "truth", "bakry2022", "--set", "control.law=\"nope\""]).assert().code(2);
    assert!(!String::from_utf8_lossy(&broken.get_output().stderr).is_empty());
    let off = descent().args(["study", "truth", "bakry2022", "--set", "control.law=off"]).assert().code(2);
    assert!(String::from_utf8_lossy(&off.get_output().stderr).contains("control.law is off"));
    let dir = tempfile::tempdir().unwrap();
    let unwritable = dir.path().join("missing-dir-is-a-file");
    std::fs::write(&unwritable, "x").unwrap();
    let out = descent()
        .args(["study", "truth", "bakry2022", "--set", "end.max_time_s=1", "--csv"])
        .arg(unwritable.join("t.csv"))
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("t.csv"), "{stderr}");
}

/// `check` names the inputs the model flying does not read, rather than ignoring them.
#[test]
fn check_names_the_inputs_only_other_models_read() {
    let note = |model: &str| {
        let out = descent()
            .args(["check", "bakry2022", "--set", &format!("attitude.model={model}")])
            .args(["--set", "vehicle.cm_offset_m=[0.01, 0]", "--set", "aero.c_mq=-0.1"])
            .assert()
            .success();
        let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
        text.lines().find(|l| l.contains("does not read")).map(str::to_string)
    };
    assert_eq!(
        note("paper").as_deref(),
        Some("  note: attitude.model = \"paper\" does not read vehicle.cm_offset_m, aero.c_mq")
    );
    assert_eq!(
        note("rigid_body").as_deref(),
        Some("  note: attitude.model = \"rigid_body\" does not read vehicle.cm_offset_m")
    );
    assert_eq!(note("six_dof"), None);
}

/// A journal whose flight was killed has no recorded end: its headless replay says so.
#[test]
fn the_replay_of_a_journal_without_an_end_says_there_is_nothing_to_check() {
    let dir = tempfile::tempdir().unwrap();
    let journal = dir.path().join("k.journal.toml");
    descent()
        .args(["sim", "bakry2022", "--no-record", "--quiet", "--set", "end.max_time_s=5", "--journal"])
        .arg(&journal)
        .assert()
        .code(1);
    let text = std::fs::read_to_string(&journal).unwrap();
    let killed = &text[..text.find("[expected]").expect("an end recorded")];
    std::fs::write(&journal, killed).unwrap();
    descent()
        .arg("replay")
        .arg(&journal)
        .arg("--no-record")
        .assert()
        .code(1)
        .stderr(predicate::str::contains("the journal recorded no end (its flight was killed)"));
}
