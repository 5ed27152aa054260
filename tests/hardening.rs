//! The binary attacked as a tester would: full disks, hard kills and quit signals,
//! concurrent runs, special files as inputs, outputs that would overwrite inputs, hostile
//! dispersions and option values. Each case checks the exit code and the message.
#![cfg(feature = "rerun")]

#[cfg(feature = "rerun")]
use descent_record::rerun_sdk as rerun;
use std::path::{Path, PathBuf};
use std::process::{Command as Process, Stdio};
use std::time::{Duration, Instant};

use assert_cmd::Command;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

const BAKRY: &str = include_str!("../scenarios/bakry2022.toml");
const GRAM: &str = include_str!("../scenarios/atmospheres/mars_gram_2010_nominal.csv");

fn descent(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("descent").expect("the binary");
    cmd.env("NO_COLOR", "1").env_remove("RERUN").current_dir(dir);
    cmd
}

/// A folder with a copy of bakry2022.toml (with `extra` appended) and its table.
fn scenario_dir(extra: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("a temp folder");
    std::fs::create_dir(dir.path().join("atmospheres")).expect("a folder");
    std::fs::write(dir.path().join("atmospheres/mars_gram_2010_nominal.csv"), GRAM).expect("the table");
    let path = dir.path().join("case.toml");
    std::fs::write(&path, format!("{BAKRY}\n{extra}\n")).expect("the scenario");
    (dir, path)
}

fn stderr_of(output: &std::process::Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Rows of `/attitude/alpha_rad` in a recording, read until the first damaged message (a
/// file cut short by a kill has no footer and may end mid-message).
fn alpha_rows(path: &Path) -> usize {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("the recording"));
    let mut rows = 0;
    for message in DecoderApp::decode_lazy(file) {
        let Ok(LogMsg::ArrowMsg(_, arrow)) = message else {
            if message.is_err() {
                break;
            }
            continue;
        };
        let Ok(chunk) = Chunk::from_arrow_msg(&arrow) else { break };
        if chunk.entity_path().to_string() == "/attitude/alpha_rad" && !chunk.is_static() {
            rows += chunk.num_rows();
        }
    }
    rows
}

#[test]
fn a_full_disk_ends_the_run_at_once_with_exit_3_and_says_which_file() {
    let dir = tempfile::tempdir().expect("a temp folder");
    for output in [["--csv", "/dev/full"], ["--record", "/dev/full"]] {
        let start = Instant::now();
        let out =
            descent(dir.path()).args(["sim", "bakry2022", "--json"]).args(output).output().expect("runs");
        assert!(start.elapsed() < Duration::from_secs(20), "{output:?} took {:?}", start.elapsed());
        assert_eq!(out.status.code(), Some(3), "{output:?}: {}", stderr_of(&out));
        let stderr = stderr_of(&out);
        assert!(stderr.contains("/dev/full") && stderr.contains("No space left on device"), "{stderr}");
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the JSON summary");
        assert_eq!(json["end_reason"], "failed", "{output:?}");
        assert!(json["error"].as_str().is_some_and(|e| e.contains("No space left")), "{json}");
    }
}

#[test]
fn a_full_disk_under_a_campaign_csv_is_exit_3_naming_the_file() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let out = descent(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "3", "--quiet", "--csv", "/dev/full"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(3));
    assert!(stderr_of(&out).contains("/dev/full: No space left on device"), "{}", stderr_of(&out));
}

#[test]
fn a_hard_kill_keeps_the_series_flushed_up_to_the_last_second() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let record = dir.path().join("killed.rrd");
    let mut child = Process::new(assert_cmd::cargo::cargo_bin("descent"))
        .args(["sim", "bakry2022", "--set", "integrator.step_s=1e-5", "--quiet", "--record"])
        .arg(&record)
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("starts");
    std::thread::sleep(Duration::from_millis(3500));
    child.kill().expect("SIGKILL");
    child.wait().expect("ends");
    let rows = alpha_rows(&record);
    assert!(rows > 0, "a run killed after 3.5 s must have flushed some samples");
}

#[test]
fn sigquit_stops_the_run_like_sigterm() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let record = dir.path().join("quit.rrd");
    let child = Process::new(assert_cmd::cargo::cargo_bin("descent"))
        .args(["sim", "bakry2022", "--set", "integrator.step_s=1e-5", "--json", "--record"])
        .arg(&record)
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(Duration::from_millis(1500));
    let sent = Process::new("kill").args(["-QUIT", &child.id().to_string()]).status().expect("kill");
    assert!(sent.success());
    let out = child.wait_with_output().expect("ends");
    assert_eq!(out.status.code(), Some(130), "{}", stderr_of(&out));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the JSON summary");
    assert_eq!(json["end_reason"], "interrupted");
    assert!(alpha_rows(&record) > 0);
}

#[test]
fn two_runs_started_in_the_same_second_write_two_recordings() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let start = || {
        Process::new(assert_cmd::cargo::cargo_bin("descent"))
            .args(["sim", "bakry2022", "--quiet", "--set", "end.max_time_s=20"])
            .current_dir(dir.path())
            .spawn()
            .expect("starts")
    };
    let (mut a, mut b) = (start(), start());
    for child in [&mut a, &mut b] {
        // The time limit ends both runs (exit 1): what matters is that both complete.
        assert_eq!(child.wait().expect("ends").code(), Some(1));
    }
    let files: Vec<PathBuf> = std::fs::read_dir(dir.path().join("recordings"))
        .expect("the recordings folder")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "rrd"))
        .collect();
    assert_eq!(files.len(), 2, "{files:?}");
    for file in &files {
        assert!(alpha_rows(file) > 100, "{} is whole", file.display());
    }
}

#[test]
fn inputs_must_be_regular_files() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let fifo = dir.path().join("fifo.toml");
    assert!(Process::new("mkfifo").arg(&fifo).status().expect("mkfifo").success());
    let link = dir.path().join("zero.toml");
    std::os::unix::fs::symlink("/dev/zero", &link).expect("a link");
    let start = Instant::now();
    for input in [Path::new("/dev/zero"), &fifo, &link] {
        let out = descent(dir.path()).arg("check").arg(input).output().expect("runs");
        assert_eq!(out.status.code(), Some(2), "{}", input.display());
        assert!(stderr_of(&out).contains("regular file"), "{}", stderr_of(&out));
    }
    let out = descent(dir.path()).args(["replay", "/dev/urandom"]).output().expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let (table_dir, scenario) = scenario_dir("");
    let text = std::fs::read_to_string(&scenario).expect("the scenario");
    std::fs::write(&scenario, text.replace("atmospheres/mars_gram_2010_nominal.csv", "/dev/zero"))
        .expect("edit");
    let out = descent(table_dir.path()).arg("check").arg(&scenario).output().expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr_of(&out).contains("atmosphere.table"), "{}", stderr_of(&out));
    assert!(start.elapsed() < Duration::from_secs(20), "nothing blocks");
}

#[test]
fn outputs_may_not_overwrite_inputs_or_each_other() {
    let (dir, scenario) = scenario_dir("");
    let table = dir.path().join("atmospheres/mars_gram_2010_nominal.csv");
    let before = std::fs::read_to_string(&table).expect("the table");
    for args in [
        vec!["--csv".to_string(), scenario.display().to_string()],
        vec!["--record".to_string(), table.display().to_string()],
        vec!["--csv".into(), "same.out".into(), "--record".into(), "./same.out".into()],
    ] {
        let out = descent(dir.path()).arg("sim").arg(&scenario).args(&args).output().expect("runs");
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr_of(&out));
        assert!(stderr_of(&out).contains("would"), "{}", stderr_of(&out));
    }
    assert_eq!(std::fs::read_to_string(&table).expect("the table"), before, "the table is untouched");
    assert!(std::fs::read_to_string(&scenario).expect("the scenario").contains("[scenario]"));
}

#[test]
fn hostile_dispersions_are_load_errors_everywhere() {
    for spec in [
        "asymmetry.dy = { uniform = { min = -1e308, max = 1e308 } }",
        "asymmetry.dy = { normal = { sigma = 0.01, min = 0.2, max = 0.3 } }",
        "asymmetry.dy = { normal = { sigma = nan } }",
        "asymmetry.dy = { normal = { sigma = 0.01, mean = inf } }",
        "asymmetry.dy = {}",
        "jets.\"roll-\" = { fail_off = 1.5 }",
        "jets.\"roll-\" = { fail_off = 0.1, from_s = 20, to_s = 10 }",
    ] {
        let (dir, scenario) = scenario_dir(&format!("[dispersions]\n{spec}"));
        for command in [vec!["check"], vec!["sim", "--no-record"], vec!["mc", "--runs", "3"]] {
            let out = descent(dir.path())
                .args(&command[..1])
                .arg(&scenario)
                .args(&command[1..])
                .output()
                .expect("runs");
            assert_eq!(out.status.code(), Some(2), "{spec} / {command:?}: {}", stderr_of(&out));
            assert!(stderr_of(&out).contains("dispersions."), "{}", stderr_of(&out));
            assert!(!stderr_of(&out).contains("panicked"));
        }
    }
}

#[test]
fn campaign_options_out_of_range_are_refused() {
    let dir = tempfile::tempdir().expect("a temp folder");
    for args in [["--jobs", "0"], ["--jobs", "10000"], ["--min-pass-rate", "150"], ["--min-pass-rate", "nan"]]
    {
        let out = descent(dir.path())
            .args(["mc", "bakry2022-dispersed", "--runs", "2", "--quiet"])
            .args(args)
            .output()
            .expect("runs");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr_of(&out).contains(args[0]), "{}", stderr_of(&out));
    }
}

#[test]
fn ctrl_c_stops_a_long_campaign_within_a_second() {
    let dir = tempfile::tempdir().expect("a temp folder");
    let child = Process::new(assert_cmd::cargo::cargo_bin("descent"))
        .args(["mc", "bakry2022-dispersed", "--runs", "100000", "--jobs", "2"])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(Duration::from_secs(2));
    let sent = Instant::now();
    assert!(Process::new("kill").args(["-INT", &child.id().to_string()]).status().expect("kill").success());
    let out = child.wait_with_output().expect("ends");
    let took = sent.elapsed();
    assert_eq!(out.status.code(), Some(130), "{}", stderr_of(&out));
    assert!(took < Duration::from_millis(1500), "Ctrl-C took {took:?}");
    assert!(stderr_of(&out).contains("finished runs kept"), "{}", stderr_of(&out));
}

#[test]
fn four_thousand_set_events_load_and_fly_in_linear_time() {
    let events: String = (0..4000)
        .map(|i| {
            let (t, v) = (0.01 * f64::from(i + 1), 4.0 + 0.001 * f64::from(i));
            format!("[[events]]\ntime_s = {t}\naction = \"set\"\nkey = \"control.a_alpha\"\nvalue = {v}\n")
        })
        .collect();
    let (dir, scenario) = scenario_dir(&events);
    // Quadratic loading took minutes; linear takes well under a second in release builds.
    let start = Instant::now();
    descent(dir.path()).arg("check").arg(&scenario).assert().success();
    let check = start.elapsed();
    let start = Instant::now();
    descent(dir.path()).args(["sim", "--no-record", "--quiet"]).arg(&scenario).assert().success();
    let sim = start.elapsed();
    assert!(check < Duration::from_secs(10) && sim < Duration::from_secs(20), "check {check:?}, sim {sim:?}");
}

#[test]
fn messages_locate_nested_keys_and_never_echo_a_file_without_bound() {
    let (dir, scenario) = scenario_dir("");
    let text = std::fs::read_to_string(&scenario).expect("the scenario");
    // A range error under [thrusters.transverse] has its file:line:column.
    let edited = text.replacen("thrust_n = 2.0", "thrust_n = -2.0", 1);
    std::fs::write(&scenario, &edited).expect("edit");
    let out = descent(dir.path()).arg("check").arg(&scenario).output().expect("runs");
    let stderr = stderr_of(&out);
    assert!(stderr.contains("case.toml:") && stderr.contains("thrusters.transverse.thrust_n"), "{stderr}");
    // A missing section is named.
    let start = text.find("[planet]").expect("a planet section");
    let end = start + text[start..].find("[atmosphere]").expect("the next section");
    std::fs::write(&scenario, format!("{}{}", &text[..start], &text[end..])).expect("edit");
    let stderr = stderr_of(&descent(dir.path()).arg("check").arg(&scenario).output().expect("runs"));
    assert!(stderr.contains("planet: this section is missing"), "{stderr}");
    // A 1 MB value is not printed back, nor a control character raw.
    let long =
        text.replacen("method = \"fixed\"", &format!("method = \"{}\\u0007\"", "z".repeat(1_000_000)), 1);
    std::fs::write(&scenario, long).expect("edit");
    let out = descent(dir.path()).arg("check").arg(&scenario).output().expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stderr.len() < 2000, "{} bytes of message", out.stderr.len());
    let out = descent(dir.path()).arg("check").arg("/etc/passwd").output().expect("runs");
    assert!(out.stderr.len() < 600, "{}", stderr_of(&out));
}

#[test]
fn values_that_used_to_be_silently_accepted_are_refused() {
    let dir = tempfile::tempdir().expect("a temp folder");
    for (set, message) in [
        ("end.max_time_s=1e30", "at most 1e9 s"),
        ("integrator.rtol=1e-16", "integrator.rtol"),
        ("entry.velocity_m_s=1e30", "entry.velocity_m_s"),
        ("control.a_alpha=8\n9", "control character"),
        ("events=[{time_s = 2000.0, action = \"control_off\"}]", "must be within [0, end.max_time_s]"),
    ] {
        let out = descent(dir.path()).args(["check", "bakry2022", "--set", set]).output().expect("runs");
        assert_eq!(out.status.code(), Some(2), "{set:?}");
        assert!(stderr_of(&out).contains(message), "{set:?}: {}", stderr_of(&out));
    }
    let out = descent(dir.path())
        .args([
            "sweep",
            "bakry2022",
            "--set-range",
            "control.a_alpha=1,2",
            "--set-range",
            "control.a_alpha=3,4",
        ])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr_of(&out).contains("twice"));
    // A 300-character name is shortened in the default recording's file name.
    let name = "n".repeat(300);
    let out = descent(dir.path())
        .args([
            "sim",
            "bakry2022",
            "--quiet",
            "--set",
            &format!("scenario.name=\"{name}\""),
            "--set",
            "end.max_time_s=1",
        ])
        .output()
        .expect("runs");
    assert!(matches!(out.status.code(), Some(0 | 1)), "{}", stderr_of(&out));
    let files: Vec<_> = std::fs::read_dir(dir.path().join("recordings")).expect("recordings").collect();
    assert_eq!(files.len(), 1);
}

/// Starts `descent ARGS` with SIGINT ignored, as a script's background job starts, waits
/// `after`, sends SIGINT and returns how long the exit took and its code.
#[cfg(unix)]
fn interrupt_after(args: &[&str], after: Duration) -> (Duration, Option<i32>) {
    let dir = tempfile::tempdir().expect("a temp folder");
    let binary = assert_cmd::cargo::cargo_bin("descent");
    let child = Process::new("sh")
        .arg("-c")
        .arg("trap '' INT; exec \"$0\" \"$@\"")
        .arg(binary)
        .args(args)
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("starts");
    std::thread::sleep(after);
    let sent = Instant::now();
    assert!(Process::new("kill").args(["-INT", &child.id().to_string()]).status().expect("kill").success());
    let out = child.wait_with_output().expect("ends");
    (sent.elapsed(), out.status.code())
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_within_a_fraction_of_a_second_at_a_nanosecond_step() {
    let tiny = ["--set", "integrator.step_s=1e-9"];
    for (what, args) in [
        ("sim on the paper model", vec!["sim", "bakry2022", "--quiet", "--no-record"]),
        (
            "sim on the rigid body",
            vec!["sim", "bakry2022", "--quiet", "--no-record", "--set", "attitude.model=rigid_body"],
        ),
        ("mc", vec!["mc", "bakry2022-dispersed", "--runs", "100", "--jobs", "2", "--quiet"]),
    ] {
        let args: Vec<&str> = args.into_iter().chain(tiny).collect();
        let (took, code) = interrupt_after(&args, Duration::from_millis(1500));
        assert_eq!(code, Some(130), "{what}");
        // 50 ms of flight were checked at a time: 2.4 s to stop on the paper model, 15 s on
        // the rigid body, 25-30 s in mc. Now 20 000 steps at most: about 15 ms here.
        assert!(took < Duration::from_millis(300), "{what}: Ctrl-C took {took:?}");
    }
}

#[test]
fn text_from_files_reaches_the_terminal_escaped_and_cut() {
    let dir = tempfile::tempdir().expect("a temp folder");
    // A journal naming a jet with an escape sequence that would retitle and clear a terminal.
    let journal = dir.path().join("hostile.journal.toml");
    descent(dir.path())
        .args(["sim", "bakry2022", "--quiet", "--no-record", "--set", "end.max_time_s=1", "--journal"])
        .arg(&journal)
        .assert()
        .code(predicates::prelude::predicate::in_iter([0, 1]));
    let text = std::fs::read_to_string(&journal).expect("the journal");
    let hostile = "command = [{ t_ns = 0, action = \"jet_fault\", jet = \"\\u001b]0;PWNED\\u0007\\u001b[2J\", fault = \"failed_off\" }]";
    std::fs::write(&journal, text.replacen("\ncommand = []\n", &format!("\n{hostile}\n"), 1)).expect("edit");
    let out = descent(dir.path()).args(["replay", "--no-record"]).arg(&journal).output().expect("runs");
    assert!(!out.status.success());
    assert!(!out.stderr.contains(&0x1b) && !out.stderr.contains(&0x07), "{}", stderr_of(&out));
    assert!(stderr_of(&out).contains("PWNED"), "{}", stderr_of(&out));
    // A megabyte cell in a campaign CSV is not echoed whole.
    let csv = dir.path().join("mc.csv");
    descent(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "2", "--quiet", "--set", "end.max_time_s=1", "--csv"])
        .arg(&csv)
        .assert()
        .success();
    let text = std::fs::read_to_string(&csv).expect("the CSV");
    let (header, row) = text.split_once('\n').expect("a row");
    let at = header.split(',').position(|h| h == "end_time_s").expect("end_time_s");
    let mut cells: Vec<String> = row.lines().next().expect("row").split(',').map(str::to_string).collect();
    cells[at] = "9".repeat(1_000_000);
    std::fs::write(&csv, format!("{header}\n{}\n", cells.join(","))).expect("edit");
    let out = descent(dir.path()).arg("summarize").arg(&csv).output().expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stderr.len() < 10_000, "{} bytes of stderr", out.stderr.len());
}
