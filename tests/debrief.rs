//! `descent debrief JOURNAL` end to end: a journal's flight flown again and scored (a table
//! with its `score` line, and JSON), the go/no-go call and an acknowledgement taken from the
//! journal, the same journal giving the same debrief, and a saved debrief checked bit for
//! bit (exit 3 when it differs).

use std::path::Path;

use assert_cmd::Command;

fn descent(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("descent").unwrap();
    cmd.env("NO_COLOR", "1").env_remove("RERUN").current_dir(dir);
    cmd
}

fn debrief_json(dir: &Path, journal: &Path) -> serde_json::Value {
    let out =
        descent(dir).arg("debrief").arg(journal).arg("--json").assert().success().get_output().stdout.clone();
    serde_json::from_slice(&out).unwrap()
}

fn debrief_text(dir: &Path, journal: &Path) -> (String, String) {
    let out = descent(dir).arg("debrief").arg(journal).assert().success().get_output().clone();
    (String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

/// The journal at `path` with `commands` (`[[command]]` tables) appended.
fn append_commands(path: &Path, commands: &str) {
    // A journal without commands says `command = []`: the tables replace it.
    let text = std::fs::read_to_string(path).unwrap().replace("command = []\n", "");
    std::fs::write(path, text + commands).unwrap();
}

fn ticks(seconds: f64) -> i64 {
    (seconds * 1e9).round() as i64
}

#[test]
fn a_journal_is_scored_from_its_commands_the_same_every_time_and_against_its_saved_debrief() {
    let dir = tempfile::tempdir().unwrap();
    let journal = dir.path().join("f.journal.toml");
    descent(dir.path())
        .args(["sim", "bakry2022-averaging", "--no-record", "--malfunction", "roll-minus-off", "--journal"])
        .arg(&journal)
        .assert()
        .code(predicates::ord::ge(0));

    // Nobody answered: the alarm went unacknowledged and the call was never made.
    let silent = debrief_json(dir.path(), &journal);
    let rules: Vec<&str> = silent["score"]["deductions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["rule"].as_str().unwrap())
        .collect();
    assert!(
        rules.iter().any(|r| r.contains("roll-minus-off: its alarm was never acknowledged")),
        "{rules:?}"
    );
    assert!(rules.iter().any(|r| r.contains("no go/no-go call")), "{rules:?}");
    let response = &silent["score"]["malfunctions"][0];
    assert_eq!(response["id"], "roll-minus-off");
    assert_eq!(response["cue_s"], 30.0);
    let asked_s = silent["score"]["go_no_go"]["asked_s"].as_f64().expect("the flight asked for the call");
    let truth = silent["score"]["go_no_go"]["truth"].as_str().unwrap().to_string();

    // Acknowledge 2 s after the cue and make the right call where it was asked.
    let commands = format!(
        "\n[[command]]\nt_ns = {}\naction = \"acknowledge\"\n\n[[command]]\nt_ns = {}\naction = \"go_no_go\"\ncall = \"{truth}\"\n",
        ticks(32.0),
        ticks(asked_s)
    );
    append_commands(&journal, &commands);
    let answered = debrief_json(dir.path(), &journal);
    assert_eq!(answered["score"]["malfunctions"][0]["ack_latency_s"], 2.0);
    assert_eq!(answered["score"]["malfunctions"][0]["met"], true);
    assert_eq!(answered["score"]["go_no_go"]["correct"], true);
    let score = answered["score"]["score"].as_u64().unwrap();
    assert!(score > silent["score"]["score"].as_u64().unwrap());

    let (table, said) = debrief_text(dir.path(), &journal);
    let score_line = table.lines().find(|l| l.starts_with("score")).expect("a line beginning `score`");
    assert_eq!(score_line, format!("score {score} / 100"));
    assert!(table.contains("go/no-go: asked at"), "{table}");
    assert!(said.contains("saved no debrief"), "{said}");
    assert_eq!(debrief_text(dir.path(), &journal).0, table, "the same journal, the same debrief");

    // A debrief saved in the journal is checked against the one made again.
    let lines: Vec<String> = table.lines().map(|l| format!("{l:?}")).collect();
    let saved = |score: u64| format!("\n[debrief]\nscore = {score}\ntable = [{}]\n", lines.join(", "));
    let with_saved = std::fs::read_to_string(&journal).unwrap();
    std::fs::write(&journal, with_saved.clone() + &saved(score)).unwrap();
    let (_, said) = debrief_text(dir.path(), &journal);
    assert!(said.contains("matches the debrief the console saved in the journal, bit for bit"), "{said}");
    std::fs::write(&journal, with_saved + &saved(score + 1)).unwrap();
    descent(dir.path())
        .arg("debrief")
        .arg(&journal)
        .assert()
        .code(3)
        .stderr(predicates::str::contains(format!("score {} there, {score} here", score + 1)));
}

#[test]
fn a_journal_that_is_not_one_or_a_call_the_flight_never_asked_for_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    descent(dir.path()).args(["debrief", "/dev/null"]).assert().code(2);
    descent(dir.path()).args(["debrief", "missing.journal.toml"]).assert().code(2);
    let journal = dir.path().join("f.journal.toml");
    descent(dir.path())
        .args(["sim", "bakry2022", "--no-record", "--set", "end.max_time_s=20", "--journal"])
        .arg(&journal)
        .assert()
        .code(1);
    let early = format!("\n[[command]]\nt_ns = {}\naction = \"go_no_go\"\ncall = \"go\"\n", ticks(5.0));
    append_commands(&journal, &early);
    descent(dir.path())
        .arg("debrief")
        .arg(&journal)
        .assert()
        .code(3)
        .stderr(predicates::str::contains("no go/no-go call has been asked for yet"));
}

#[test]
fn the_rehearsal_keys_are_checked_like_every_key() {
    let dir = tempfile::tempdir().unwrap();
    for (set, message) in [
        ("rehearsal.go_no_go_timeout_s=0", "within (0, 3600] s of wall time"),
        ("rehearsal.go_no_go_altitude_m=-1", ">= 0"),
        ("rehearsal.go_no_go_when=1", "unknown field"),
    ] {
        descent(dir.path())
            .args(["check", "bakry2022", "--set", set])
            .assert()
            .code(2)
            .stderr(predicates::str::contains(message));
    }
}
