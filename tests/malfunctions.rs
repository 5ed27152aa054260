//! Malfunctions end to end: `check` lists the library, `--malfunction` arms entries (and
//! refuses what cannot fly, exit 2), a flight's journal replays them bit for bit, and a bad
//! library is refused at its file, line and column.

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;

const BAKRY: &str = include_str!("../scenarios/bakry2022.toml");
const GRAM: &str = include_str!("../scenarios/atmospheres/mars_gram_2010_nominal.csv");
const LIBRARY: &str = include_str!("../scenarios/malfunctions/mars-edl.toml");

fn descent(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("descent").unwrap();
    cmd.env("NO_COLOR", "1").env_remove("RERUN").current_dir(dir);
    cmd
}

/// A folder with bakry2022 as `case.toml`, naming `lib.toml` (holding `library`) beside it.
fn scenario_with_library(library: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("atmospheres")).unwrap();
    std::fs::write(dir.path().join("atmospheres/mars_gram_2010_nominal.csv"), GRAM).unwrap();
    std::fs::write(dir.path().join("case.toml"), format!("malfunctions = \"lib.toml\"\n{BAKRY}")).unwrap();
    std::fs::write(dir.path().join("lib.toml"), library).unwrap();
    dir
}

fn json_of(output: &[u8]) -> serde_json::Value {
    serde_json::from_slice(output).unwrap()
}

#[test]
fn check_lists_the_library_with_triggers_actions_and_expected_responses() {
    let dir = tempfile::tempdir().unwrap();
    descent(dir.path()).args(["check", "bakry2022"]).assert().success().stdout(
        predicate::str::contains("malfunctions (fly them with --malfunction ID[,ID...]):")
            .and(predicate::str::contains("  roll-pair-lost: Both roll jets fail off"))
            .and(predicate::str::contains("at t = 45 s: roll+ fails off, roll- fails off; not recoverable"))
            .and(predicate::str::contains("when altitude_m < 20000: transverse- sticks on"))
            .and(predicate::str::contains("15 s after roll-minus-off: transverse+ sticks on"))
            .and(predicate::str::contains("expected: `control.law=off` within 30 s")),
    );
}

#[test]
fn an_armed_malfunction_flies_reports_its_start_and_replays_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let journal = dir.path().join("f.journal.toml");
    let ids = "roll-minus-off,transverse-plus-stuck-after-roll,transverse-minus-stuck-late";
    let out = descent(dir.path())
        .args(["sim", "bakry2022", "--no-record", "--json", "--malfunction", ids, "--journal"])
        .arg(&journal)
        .assert()
        .code(1)
        .get_output()
        .stdout
        .clone();
    let summary = json_of(&out);
    let started = &summary["malfunctions_started_s"];
    assert_eq!(started["roll-minus-off"], 30.0);
    assert_eq!(started["transverse-plus-stuck-after-roll"], 45.0, "15 s after the one it follows");
    let late = started["transverse-minus-stuck-late"].as_f64().unwrap();
    assert!(late > 100.0, "when altitude_m < 20000: {late}");
    assert_eq!(summary["stuck_on_events"]["transverse-"], 1);
    assert_eq!(summary["stuck_on_events"]["transverse+"], 1);
    let text = std::fs::read_to_string(&journal).unwrap();
    let armed = "malfunctions = [\"roll-minus-off\", \"transverse-minus-stuck-late\", \"transverse-plus-stuck-after-roll\"]";
    assert!(text.contains(armed), "in the library's order: {text}");
    descent(dir.path())
        .args(["replay", "--no-record"])
        .arg(&journal)
        .assert()
        .stderr(predicate::str::contains("matches the journal's flight bit for bit"));
    // The same flight without them is another flight.
    let nominal = descent(dir.path()).args(["sim", "bakry2022", "--no-record", "--json"]).output().unwrap();
    assert!(json_of(&nominal.stdout).get("malfunctions_started_s").is_none(), "absent when none is armed");
    assert_ne!(json_of(&nominal.stdout)["alpha_end_rad"], summary["alpha_end_rad"]);
}

#[test]
fn what_cannot_be_armed_is_refused_before_the_flight() {
    let dir = tempfile::tempdir().unwrap();
    let refused = |args: &[&str], wanted: &str| {
        descent(dir.path()).args(args).assert().code(2).stderr(predicate::str::contains(wanted));
    };
    refused(&["sim", "bakry2022", "--malfunction", "nope"], "no malfunction `nope` in bakry2022's library");
    refused(
        &["sim", "bakry2022", "--malfunction", "transverse-plus-stuck-after-roll"],
        "arm `roll-minus-off` too",
    );
    refused(
        &["sim", "bakry2022", "--set", "thrusters.mode=ideal", "--malfunction", "alpha-sensor-bias"],
        "needs thrusters.mode = \"pulse\"",
    );
    // Headless `run` (no terminal) takes the same flag, and a drill of malfunctions alone is one.
    descent(dir.path())
        .args(["run", "bakry2022", "--drill", "--malfunction", "roll-minus-off", "--no-record", "--quiet"])
        .assert()
        .code(1);
}

#[test]
fn a_bad_library_is_refused_at_its_line_and_column() {
    let bad = LIBRARY.replace("when = \"altitude_m < 20000\"", "when = \"altitud_m < 20000\"");
    let dir = scenario_with_library(&bad);
    let line = bad.lines().position(|l| l.contains("altitud_m")).unwrap() + 1;
    descent(dir.path()).args(["check", "case.toml"]).assert().code(2).stderr(
        predicate::str::contains(format!("lib.toml:{line}:"))
            .and(predicate::str::contains("malfunction[3].when: unknown quantity `altitud_m`")),
    );
    let unknown_after = LIBRARY.replace("after = \"roll-minus-off\"", "after = \"roll-minus-of\"");
    let dir = scenario_with_library(&unknown_after);
    descent(dir.path())
        .args(["check", "case.toml"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no malfunction `roll-minus-of`"));
    for input in ["fifo", "/dev/zero"] {
        let dir = scenario_with_library("");
        std::fs::remove_file(dir.path().join("lib.toml")).unwrap();
        if input == "fifo" {
            let made =
                std::process::Command::new("mkfifo").arg(dir.path().join("lib.toml")).status().unwrap();
            assert!(made.success());
        } else {
            std::os::unix::fs::symlink(input, dir.path().join("lib.toml")).unwrap();
        }
        descent(dir.path())
            .args(["check", "case.toml"])
            .timeout(std::time::Duration::from_secs(20))
            .assert()
            .code(2)
            .stderr(predicate::str::contains("case.toml:1:1: malfunctions: cannot read `lib.toml`"))
            .stderr(predicate::str::contains("not a regular file"));
    }
}

#[test]
fn check_lists_the_procedures_and_a_bad_one_is_refused_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    descent(dir.path()).args(["check", "bakry2022"]).assert().success().stdout(
        predicate::str::contains(
            "procedures (the console shows them when called; Enter or :step N checks a step):",
        )
        .and(predicate::str::contains("  jet-failed-off: Jet failed off, called by alarm jet_failed_off"))
        .and(predicate::str::contains("      1. Acknowledge the caution (a)")),
    );
    for (from, to, message) in [
        (
            "alarm = \"jet_stuck_on\"",
            "alarm = \"jet_stuck\"",
            "procedure[1].alarm: unknown alarm `jet_stuck`: one of",
        ),
        (
            "alarm = \"jet_stuck_on\"",
            "malfunction = \"roll-minus-of\"",
            "procedure[1].malfunction: no malfunction `roll-minus-of` in the library",
        ),
        (
            "alarm = \"jet_stuck_on\"",
            "alarm = \"jet_stuck_on\"\nmalfunction = \"roll-minus-off\"",
            "give exactly one caller",
        ),
        ("id = \"chute-envelope\"", "id = \"jet-stuck-on\"", "already the id of another procedure"),
    ] {
        let bad = LIBRARY.replacen(from, to, 1);
        let dir = scenario_with_library(&bad);
        descent(dir.path())
            .args(["check", "case.toml"])
            .assert()
            .code(2)
            .stderr(predicate::str::contains("lib.toml:").and(predicate::str::contains(message)));
    }
    let steps = "steps = [\n  \"Acknowledge the caution (a)\",\n  \"Read Mach and q at deploy in the alarm\",\n  \"Unless the prediction comes back inside, call no-go at 15 km (n)\",\n]";
    assert!(LIBRARY.contains(steps));
    let dir = scenario_with_library(&LIBRARY.replacen(steps, "steps = []", 1));
    descent(dir.path())
        .args(["check", "case.toml"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("procedure[3].steps: give 1 to 20 steps (0 given)"));
}
