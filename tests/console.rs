//! The console in a real terminal: tmux runs it, send-keys drives it, capture-pane reads
//! it. It pauses, steps, switches the integrator, fails a jet, survives a resize, asks
//! before it quits; `:control.law=off` stops the pulses; a rewind flies on and its journal
//! replays to the same end; a replay refuses flight keys until `t`; the terminal is left
//! in its normal mode. Without
//! tmux the tests are skipped with a message, except under CI, where that is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn tmux_available() -> bool {
    let found = Command::new("tmux").arg("-V").output().is_ok_and(|o| o.status.success());
    if !found {
        assert!(std::env::var_os("CI").is_none(), "CI needs tmux for the console tests");
        eprintln!("skipped: tmux is not installed");
    }
    found
}

/// A tmux session running one command, killed when dropped.
struct Pane {
    name: String,
}

impl Pane {
    fn start(name: &str, dir: &Path, width: u16, height: u16, command: &str) -> Self {
        let _ = Command::new("tmux").args(["kill-session", "-t", name]).output();
        let status = Command::new("tmux")
            .args(["new-session", "-d", "-s", name, "-x", &width.to_string(), "-y", &height.to_string()])
            .arg("-c")
            .arg(dir)
            .arg(command)
            .env_remove("NO_COLOR")
            .status()
            .unwrap();
        assert!(status.success());
        Self { name: name.to_string() }
    }

    fn keys(&self, keys: &[&str]) {
        for key in keys {
            let status = Command::new("tmux").args(["send-keys", "-t", &self.name, key]).status().unwrap();
            assert!(status.success());
        }
    }

    fn capture(&self) -> String {
        let out = Command::new("tmux").args(["capture-pane", "-p", "-t", &self.name]).output().unwrap();
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// The screen with its scrollback (what scrolled off after the console closed).
    fn capture_history(&self) -> String {
        let out = Command::new("tmux")
            .args(["capture-pane", "-p", "-S", "-200", "-t", &self.name])
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Waits until the screen satisfies `ready`, or fails with what it shows.
    fn wait_for(&self, what: &str, ready: impl Fn(&str) -> bool) -> String {
        let start = Instant::now();
        loop {
            let screen = self.capture();
            if ready(&screen) {
                return screen;
            }
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "waited for {what}; the screen shows:\n{screen}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn resize(&self, width: u16, height: u16) {
        let status = Command::new("tmux")
            .args(["resize-window", "-t", &self.name, "-x", &width.to_string(), "-y", &height.to_string()])
            .status()
            .unwrap();
        assert!(status.success());
    }
}

impl Drop for Pane {
    fn drop(&mut self) {
        let _ = Command::new("tmux").args(["kill-session", "-t", &self.name]).output();
    }
}

fn binary() -> PathBuf {
    assert_cmd::cargo::cargo_bin("descent")
}

/// The command the pane runs: the console, then the terminal's mode and the exit code
/// into files, then a pause so the pane stays readable.
fn console_command(dir: &Path, args: &str) -> String {
    format!(
        "{} run {args} --record {}/run.rrd; echo $? > {}/exit.txt; stty -a > {}/stty.txt; sleep 60",
        binary().display(),
        dir.display(),
        dir.display(),
        dir.display()
    )
}

/// The pid of the `descent` process whose command line names `marker` (not the shell
/// that started it, whose command line names it too).
fn console_pid(marker: &str) -> Option<u32> {
    let out = Command::new("pgrep").args(["-f", marker]).output().ok()?;
    String::from_utf8_lossy(&out.stdout).lines().filter_map(|l| l.trim().parse::<u32>().ok()).find(|pid| {
        std::fs::read_to_string(format!("/proc/{pid}/comm")).is_ok_and(|comm| comm.trim() == "descent")
    })
}

fn wait_for_file(path: &Path) -> String {
    let start = Instant::now();
    while !path.exists() {
        assert!(start.elapsed() < Duration::from_secs(20), "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(200));
    std::fs::read_to_string(path).unwrap()
}

/// The simulated time the header shows.
fn header_time(screen: &str) -> f64 {
    let line = screen.lines().next().unwrap_or_default();
    let after = line.split(" t ").nth(1).unwrap_or_default();
    after.split_whitespace().next().and_then(|t| t.parse().ok()).unwrap_or(f64::NAN)
}

fn assert_terminal_restored(dir: &Path) {
    let stty = wait_for_file(&dir.join("stty.txt"));
    for flag in ["icanon", "echo", "isig"] {
        assert!(stty.split_whitespace().any(|w| w == flag), "terminal left with -{flag}:\n{stty}");
    }
}

#[test]
fn the_console_pauses_steps_switches_fails_a_jet_resizes_quits_and_replays() {
    if !tmux_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pane = Pane::start(
        &format!("descent-console-{}", std::process::id()),
        dir.path(),
        120,
        40,
        &console_command(dir.path(), "bakry2022"),
    );
    pane.wait_for("the console running", |s| s.contains("RUNNING") && s.contains("event log"));

    pane.keys(&["Space"]);
    let paused = pane.wait_for("PAUSED", |s| s.contains("PAUSED"));
    let t0 = header_time(&paused);
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(header_time(&pane.capture()), t0, "paused means the clock stands still");

    pane.keys(&["."]);
    let stepped = pane.wait_for("one control period later", |s| header_time(s) > t0);
    assert!((header_time(&stepped) - t0 - 0.25).abs() < 1e-3, "{} -> {}", t0, header_time(&stepped));

    pane.keys(&["f"]);
    pane.wait_for("variable Euler", |s| s.contains("variable Euler"));

    pane.keys(&["j", "x"]);
    pane.wait_for("roll- failed off", |s| s.contains("FAIL") && s.contains("jet roll- failed off"));

    pane.keys(&["?"]);
    pane.wait_for("the help overlay", |s| s.contains("take over from a journal"));
    pane.keys(&["Escape"]);
    pane.wait_for("the help closed", |s| !s.contains("take over from a journal"));

    pane.resize(80, 24);
    pane.wait_for("a redraw at 80x24 that keeps help and quit", |s| {
        s.contains("? help  q quit") && s.lines().all(|l| l.chars().count() <= 80)
    });

    // `q` asks; another key cancels and does nothing else; `q q` quits.
    pane.keys(&["q"]);
    pane.wait_for("the quit question", |s| s.contains("quit? q/y"));
    pane.keys(&["x"]);
    pane.wait_for("the question gone", |s| !s.contains("quit? q/y") && s.contains("PAUSED"));
    assert!(!pane.capture().contains("transverse+ FAIL"), "the cancelling key failed no jet");
    pane.keys(&["q", "q"]);
    let exit = wait_for_file(&dir.path().join("exit.txt"));
    assert_eq!(exit.trim(), "1", "an operator's quit before deploy: criteria not met");
    assert_terminal_restored(dir.path());
    let after = pane.capture_history();
    assert!(after.contains("quit at t ="), "the summary is printed after the console closes:\n{after}");

    let journal = dir.path().join("run.journal.toml");
    assert!(journal.exists());
    let replay =
        Command::new(binary()).arg("replay").arg(&journal).args(["--no-record", "--json"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&replay.stderr);
    assert_eq!(replay.status.code(), Some(1), "the replay of a quit is a completed run: {stderr}");
    assert!(stderr.contains("matches the journal's flight bit for bit"), "{stderr}");
    let summary: serde_json::Value = serde_json::from_slice(&replay.stdout).unwrap();
    assert_eq!(summary["end_reason"], "quit");
    let text = std::fs::read_to_string(&journal).unwrap();
    assert!(text.contains("action = \"jet_fault\"") && text.contains("value = \"variable\""), "{text}");
}

/// The pulse counts in the jets panel, in order.
fn pulse_counts(screen: &str) -> Vec<u64> {
    screen
        .lines()
        .filter_map(|line| {
            let after = line.split(['│', '|']).find(|cell| {
                cell.trim_start().starts_with("roll") || cell.trim_start().starts_with("transverse")
            })?;
            after
                .split_whitespace()
                .find_map(|w| w.strip_suffix('p').or(Some(w)).and_then(|n| n.parse().ok()))
        })
        .collect()
}

#[test]
fn control_law_off_from_the_prompt_stops_the_pulses() {
    if !tmux_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pane = Pane::start(
        &format!("descent-law-off-{}", std::process::id()),
        dir.path(),
        160,
        48,
        &console_command(dir.path(), "bakry2022"),
    );
    pane.wait_for("the console running", |s| s.contains("RUNNING"));
    pane.keys(&["+", "+", "+"]);
    pane.wait_for("pulses", |s| pulse_counts(s).iter().sum::<u64>() > 10);
    pane.keys(&[":"]);
    pane.wait_for("the prompt", |s| s.contains("set key=value"));
    pane.keys(&["control.la", "Tab"]);
    pane.wait_for("completion", |s| s.contains("control.law="));
    pane.keys(&["off", "Enter"]);
    let off = pane.wait_for("control off", |s| s.contains("control off"));
    std::thread::sleep(Duration::from_millis(1500));
    let later = pane.capture();
    assert!(header_time(&later) > header_time(&off) + 5.0, "the flight went on");
    assert_eq!(pulse_counts(&later), pulse_counts(&off), "no pulse after control.law=off:\n{later}");
    pane.keys(&["q", "q"]);
    wait_for_file(&dir.path().join("exit.txt"));
}

#[test]
fn a_rewind_flies_on_and_its_journal_replays_to_the_same_end_and_a_replay_waits_for_t() {
    if !tmux_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pane = Pane::start(
        &format!("descent-rewind-{}", std::process::id()),
        dir.path(),
        120,
        40,
        &console_command(dir.path(), "bakry2022"),
    );
    pane.wait_for("the console running", |s| s.contains("RUNNING"));
    pane.keys(&["+", "+", "+", "+"]);
    pane.wait_for("t past 30 s", |s| header_time(s) > 30.0);
    pane.keys(&["j", "x", "2", "b"]);
    let rewound = pane.wait_for("the rewind", |s| s.contains("rewind 1: back") && s.contains("PAUSED"));
    let landed = header_time(&rewound);
    assert!(landed > 5.0, "{rewound}");
    pane.keys(&["Space"]);
    pane.wait_for("flying on", |s| header_time(s) > landed + 5.0);
    pane.keys(&["q", "q"]);
    assert_eq!(wait_for_file(&dir.path().join("exit.txt")).trim(), "1");
    let journal = dir.path().join("run.journal.toml");
    let text = std::fs::read_to_string(&journal).unwrap();
    assert!(text.contains("[[rewind]]"), "the journal records the rewind:\n{text}");
    let replay = Command::new(binary()).arg("replay").arg(&journal).arg("--no-record").output().unwrap();
    let stderr = String::from_utf8_lossy(&replay.stderr);
    assert!(stderr.contains("matches the journal's flight bit for bit"), "{stderr}");
    drop(pane);

    // The same journal in the console: flight keys wait for `t`.
    let again = tempfile::tempdir().unwrap();
    let command = format!(
        "{} run --replay {} --record {}/replay.rrd; echo $? > {}/exit.txt; sleep 60",
        binary().display(),
        journal.display(),
        again.path().display(),
        again.path().display()
    );
    let pane =
        Pane::start(&format!("descent-replay-{}", std::process::id()), again.path(), 120, 40, &command);
    pane.wait_for("the replay", |s| s.contains("REPLAY"));
    pane.keys(&["x"]);
    pane.wait_for("a refusal", |s| s.contains("press t to take over"));
    assert!(!pane.capture().contains(" FAIL"), "no jet failed before t");
    pane.keys(&["t"]);
    pane.wait_for("taken over", |s| s.contains("took over") && !s.contains(" REPLAY "));
    pane.keys(&["x"]);
    pane.wait_for("the jet failed", |s| s.contains(" FAIL"));
    pane.keys(&["q", "q"]);
    wait_for_file(&again.path().join("exit.txt"));
}

#[test]
fn sigterm_closes_the_console_cleanly() {
    if !tmux_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pane = Pane::start(
        &format!("descent-sigterm-{}", std::process::id()),
        dir.path(),
        100,
        30,
        &console_command(dir.path(), "bakry2022-jet-failure"),
    );
    pane.wait_for("the console running", |s| s.contains("RUNNING"));
    let record = format!("{}/run.rrd", dir.path().display());
    let console = console_pid(&record).expect("the console process");
    let status = Command::new("kill").args(["-TERM", &console.to_string()]).status().unwrap();
    assert!(status.success());
    let exit = wait_for_file(&dir.path().join("exit.txt"));
    assert_eq!(exit.trim(), "130");
    assert_terminal_restored(dir.path());
    assert!(dir.path().join("run.journal.toml").exists());
    assert!(std::fs::metadata(dir.path().join("run.rrd")).unwrap().len() > 1000);
}

#[test]
fn without_a_terminal_run_says_so_and_flies_headless() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(binary())
        .args(["run", "bakry2022", "--no-record", "--json"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a terminal"));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["end_reason"], "parachute");
}

#[test]
fn a_drill_hides_the_fault_until_it_happens_and_ends_with_a_debrief() {
    if !tmux_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // Run 52 of seed 3 draws transverse+ failing off at 48.7 s.
    let case = "bakry2022-dispersed --seed 3 --run-index 52 --drill --set end.max_time_s=60";
    let pane = Pane::start(
        &format!("descent-drill-{}", std::process::id()),
        dir.path(),
        120,
        40,
        &console_command(dir.path(), case),
    );
    let start = pane.wait_for("the console running", |s| s.contains("RUNNING") && s.contains("loaded"));
    assert!(
        start.contains("scheduled: jet faults the campaign") && start.contains("hidden until"),
        "{start}"
    );
    assert!(!start.contains("fails off") && !start.contains("48.7"), "{start}");
    pane.keys(&["+", "+", "+", "+", "+", "+", "+", "+"]);
    // Waiting for the whole table: a capture may catch a frame half drawn.
    pane.wait_for("the debrief in the outcome panel", |s| {
        s.contains("debrief, at end") && s.contains("law alone") && s.contains("time_limit")
    });
    pane.keys(&["q"]);
    let exit = wait_for_file(&dir.path().join("exit.txt"));
    assert_eq!(exit.trim(), "1", "the time limit comes before the parachute");
    let after = pane.capture_history();
    let summary = after.find("scenario bakry2022-dispersed: time limit").expect("the summary");
    assert!(after[summary..].contains("law alone"), "the debrief follows the summary:\n{after}");
    let journal = std::fs::read_to_string(dir.path().join("run.journal.toml")).unwrap();
    assert!(journal.contains("[campaign]") && journal.contains("run_index = 52"), "{journal}");
}

#[test]
fn a_campaign_case_shows_its_drawn_values_in_the_log() {
    if !tmux_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pane = Pane::start(
        &format!("descent-case-{}", std::process::id()),
        dir.path(),
        160,
        48,
        &console_command(dir.path(), "bakry2022-dispersed --seed 3 --run-index 5"),
    );
    let screen = pane.wait_for("the case's values", |s| s.contains("campaign run 5 of seed 3"));
    // The same values `descent sim` draws for that case.
    let sim = Command::new(binary())
        .args(["sim", "bakry2022-dispersed", "--seed", "3", "--run-index", "5", "--no-record", "--json"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let told = String::from_utf8_lossy(&sim.stderr);
    // `run 5 of seed 3 (run seed 0x…): KEY = VALUE, …`: the first key drawn.
    let first = told.split("): ").nth(1).and_then(|v| v.split(" = ").next()).unwrap_or_default().to_string();
    assert!(!first.is_empty() && screen.contains(&first), "{first} not in:\n{screen}");
    pane.keys(&["q", "q"]);
    wait_for_file(&dir.path().join("exit.txt"));
}

/// The console flown by the external Python law at x1 and at x100: lockstep with the law,
/// whatever the warp, so both flights end the same; the readouts name the law.
#[test]
fn an_external_law_flies_the_same_flight_at_x1_and_at_x100() {
    if !tmux_available() {
        return;
    }
    let law = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/laws/bellman.py");
    let mut ends = Vec::new();
    for (name, presses) in [("x1", 0), ("x100", 2)] {
        let dir = tempfile::tempdir().unwrap();
        let args = format!("bakry2022 --set end.max_time_s=6 --law-exec 'python3 {}'", law.display());
        let pane = Pane::start(
            &format!("descent-law-{name}-{}", std::process::id()),
            dir.path(),
            120,
            40,
            &console_command(dir.path(), &args),
        );
        let screen = pane.wait_for("the console with its law", |s| s.contains("RUNNING"));
        for _ in 0..presses {
            pane.keys(&["+"]);
        }
        let screen = if screen.contains("law bellman.py 1") {
            screen
        } else {
            pane.wait_for("the law in the readouts", |s| s.contains("law bellman.py 1"))
        };
        assert!(screen.contains("law bellman.py 1"), "{screen}");
        pane.wait_for("the end of the flight", |s| s.contains("ENDED"));
        pane.keys(&["q"]);
        assert_eq!(
            wait_for_file(&dir.path().join("exit.txt")).trim(),
            "1",
            "a time limit misses the criteria"
        );
        let journal = std::fs::read_to_string(dir.path().join("run.journal.toml")).unwrap();
        let expected = journal
            .split("[expected]")
            .nth(1)
            .unwrap_or_default()
            .split("[[")
            .next()
            .unwrap_or_default()
            .to_string();
        assert!(expected.contains("alpha_end_rad"), "{journal}");
        assert_eq!(journal.matches("[[law]]").count(), 24, "one tape line per period of 6 s");
        ends.push(expected);
    }
    assert_eq!(ends[0], ends[1], "the same end at x1 and x100");
}

/// The deploy call on `bakry2022-averaging` (whose own flight raises no caution or warning):
/// an armed jet failure lights MASTER CAUTION at its time and not before, the console stops
/// at 15 km and asks, `g` answers and the flight flies on; the call is journaled, the
/// console's debrief is saved in the journal and `descent debrief` makes the same one, and
/// the journal replays bit for bit.
#[test]
fn the_console_asks_for_the_deploy_call_and_its_debrief_is_the_journals() {
    if !tmux_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pane = Pane::start(
        &format!("descent-call-{}", std::process::id()),
        dir.path(),
        120,
        40,
        &console_command(dir.path(), "bakry2022-averaging --malfunction roll-minus-off"),
    );
    let start = pane.wait_for("the console running", |s| s.contains("RUNNING") && s.contains("loaded"));
    assert!(!start.contains("MASTER CAUTION"), "nothing lit before the failure at 30 s:\n{start}");
    pane.keys(&["+", "+", "+", "+"]);
    let lit = pane.wait_for("the caution", |s| s.contains("MASTER CAUTION"));
    assert!(header_time(&lit) >= 30.0, "not before its trigger:\n{lit}");
    // The caution calls its procedure; Enter checks its first step off.
    pane.wait_for("the procedure", |s| s.contains("Jet failed off (Enter: step 1)"));
    pane.keys(&["a", "Enter"]);
    pane.wait_for("a step checked", |s| s.contains("Jet failed off (Enter: step 2)"));
    let asked =
        pane.wait_for("the deploy question", |s| s.contains("DEPLOY: go / no-go?") && s.contains("PAUSED"));
    assert!(!asked.contains("MASTER CAUTION"), "acknowledged:\n{asked}");
    let asked_at = header_time(&asked);
    std::thread::sleep(Duration::from_millis(700));
    assert_eq!(header_time(&pane.capture()), asked_at, "the flight waits for the call");
    pane.keys(&["g"]);
    pane.wait_for("the debrief", |s| s.contains("DEPLOYED") && s.contains("score "));
    pane.keys(&["q"]);
    assert_eq!(wait_for_file(&dir.path().join("exit.txt")).trim(), "0");
    let after = pane.capture_history();
    let printed = after.lines().find(|l| l.starts_with("score ")).expect("the score printed").to_string();

    let journal = dir.path().join("run.journal.toml");
    let text = std::fs::read_to_string(&journal).unwrap();
    assert!(text.contains("action = \"go_no_go\"\ncall = \"go\""), "{text}");
    assert!(text.contains("action = \"check_step\"\nprocedure = \"jet-failed-off\"\nstep = 1"), "{text}");
    assert!(text.contains("[debrief]"), "{text}");
    let debrief = Command::new(binary()).arg("debrief").arg(&journal).output().unwrap();
    let (stdout, stderr) =
        (String::from_utf8_lossy(&debrief.stdout), String::from_utf8_lossy(&debrief.stderr));
    assert!(debrief.status.success(), "{stderr}");
    assert!(stderr.contains("matches the debrief the console saved in the journal, bit for bit"), "{stderr}");
    assert!(stdout.lines().any(|l| l == printed), "{printed} in\n{stdout}");
    assert!(stdout.contains("go/no-go: asked at") && stdout.contains(", go at "), "{stdout}");
    let replay = Command::new(binary()).arg("replay").arg(&journal).arg("--no-record").output().unwrap();
    let said = String::from_utf8_lossy(&replay.stderr);
    assert!(said.contains("matches the journal's flight bit for bit"), "{said}");
}

/// Without an answer the question times out and the flight flies on with no call.
#[test]
fn an_unanswered_deploy_call_times_out_and_the_flight_flies_on() {
    if !tmux_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pane = Pane::start(
        &format!("descent-nocall-{}", std::process::id()),
        dir.path(),
        120,
        40,
        &console_command(dir.path(), "bakry2022-averaging --set rehearsal.go_no_go_timeout_s=1"),
    );
    pane.wait_for("the console running", |s| s.contains("RUNNING"));
    pane.keys(&["+", "+", "+", "+", "+", "+"]);
    pane.wait_for("the question", |s| s.contains("DEPLOY: go / no-go?"));
    let ended = pane.wait_for("the end", |s| s.contains("DEPLOYED") && s.contains("score "));
    assert!(ended.contains("no go/no-go call"), "{ended}");
    pane.keys(&["q"]);
    wait_for_file(&dir.path().join("exit.txt"));
    let text = std::fs::read_to_string(dir.path().join("run.journal.toml")).unwrap();
    assert!(!text.contains("action = \"go_no_go\""), "no call journaled:\n{text}");
}
