//! Flight software in the loop: real law processes (the Python and Rust examples, and the
//! deliberately broken laws of examples/laws/broken.py) flown over descent-law/1 through the
//! binary. Bit-identity with the built-in law, each fault policy, timeouts, the tape in the
//! journal and its replay, --verify-law, law-check, campaigns on per-worker laws, reaping on
//! every way out, and hostile laws.

use std::path::{Path, PathBuf};
use std::process::{Command as Process, Stdio};
use std::time::{Duration, Instant};

use assert_cmd::Command;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/laws")
}

fn python_law(args: &str) -> String {
    format!("python3 {}/{args}", examples().display())
}

fn broken(kind: &str, at: u64) -> String {
    python_law(&format!("broken.py {kind} {at}"))
}

/// The Rust example law: built by `cargo test` beside the test binaries, or here when only
/// this test file was asked for.
fn rust_law() -> PathBuf {
    let deps = std::env::current_exe().expect("the test binary");
    let profile = deps.parent().and_then(Path::parent).expect("the profile folder");
    let law = profile.join("examples").join("bellman_law");
    if !law.exists() {
        let release = profile.file_name().is_some_and(|name| name == "release");
        let mut cargo = Process::new(env!("CARGO"));
        cargo.args(["build", "--example", "bellman_law", "--no-default-features"]);
        if release {
            cargo.arg("--release");
        }
        let built = cargo.current_dir(env!("CARGO_MANIFEST_DIR")).status().expect("cargo");
        assert!(built.success(), "building the Rust example law");
    }
    law
}

fn descent(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("descent").expect("the binary");
    cmd.env("NO_COLOR", "1").env_remove("RERUN").current_dir(dir);
    cmd
}

fn summary(output: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&output.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&output.stderr)))
}

fn sim(dir: &Path, args: &[&str]) -> std::process::Output {
    descent(dir).args(["sim", "bakry2022", "--no-record", "--json"]).args(args).output().expect("descent")
}

/// Processes whose command line holds `marker` (a law left behind).
fn processes_with(marker: &str) -> Vec<u32> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").expect("/proc").flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else { continue };
        let cmdline = std::fs::read(entry.path().join("cmdline")).unwrap_or_default();
        let cmdline = String::from_utf8_lossy(&cmdline).replace('\0', " ");
        if cmdline.contains(marker) && pid != std::process::id() {
            found.push(pid);
        }
    }
    found
}

#[test]
fn the_python_law_flies_the_built_in_laws_flight_to_the_bit() {
    let dir = tempfile::tempdir().unwrap();
    let outside = summary(&sim(dir.path(), &["--law-exec", &python_law("bellman.py")]));
    let inside = summary(&sim(dir.path(), &[]));
    for key in
        ["end_reason", "end_time_s", "alpha_end_rad", "omega_x_end_rad_s", "pulses", "propellant_kg", "steps"]
    {
        assert_eq!(outside[key], inside[key], "{key}");
    }
    assert_eq!(outside["control"], "external");
    assert_eq!(outside["alpha_avg_end_rad"], serde_json::Value::Null, "no gains, no averaged prediction");
}

#[test]
fn the_rust_law_flies_the_built_in_laws_flight_to_the_bit() {
    let law = rust_law();
    assert!(law.exists(), "{} (cargo test builds the examples)", law.display());
    let dir = tempfile::tempdir().unwrap();
    let outside = summary(&sim(dir.path(), &["--law-exec", law.to_str().unwrap()]));
    let inside = summary(&sim(dir.path(), &[]));
    for key in ["alpha_end_rad", "omega_x_end_rad_s", "pulses", "propellant_kg"] {
        assert_eq!(outside[key], inside[key], "{key}");
    }
}

#[test]
fn a_law_that_dies_at_period_10_aborts_holds_or_falls_back() {
    let dir = tempfile::tempdir().unwrap();
    let dies = broken("dies", 10);
    let aborted = sim(dir.path(), &["--law-exec", &dies]);
    assert_eq!(aborted.status.code(), Some(3));
    let s = summary(&aborted);
    assert_eq!(s["end_reason"], "law_fault");
    assert_eq!(s["end_time_s"], 2.25, "period 10 starts at 2.25 s");
    assert!(s["error"].as_str().unwrap().contains("closed its output"), "{s}");

    let held = summary(&sim(dir.path(), &["--law-exec", &dies, "--law-fault", "hold"]));
    assert_eq!(held["end_reason"], "parachute");
    assert_eq!(held["control"], "external");
    assert!(held["warnings"].to_string().len() > 2);

    let fallen_back = summary(&sim(dir.path(), &["--law-exec", &dies, "--law-fault", "fallback"]));
    assert_eq!(fallen_back["end_reason"], "parachute");
    assert_eq!(fallen_back["control"], "bellman");
}

#[test]
fn a_hanging_law_times_out_within_its_timeout_and_half_a_second() {
    let dir = tempfile::tempdir().unwrap();
    let started = Instant::now();
    let output = sim(dir.path(), &["--law-exec", &broken("hangs", 1), "--law-timeout", "1"]);
    let took = started.elapsed();
    assert_eq!(output.status.code(), Some(3));
    assert!(summary(&output)["error"].as_str().unwrap().contains("no answer within 1.000 s"));
    // The timeout, and then no more than the start of Python and of the flight: a law that
    // failed is not waited for again (no bye, no grace to exit).
    assert!(took >= Duration::from_secs(1) && took < Duration::from_millis(2500), "took {took:?}");
    assert!(processes_with("broken.py hangs 1").is_empty(), "the hanging law was reaped");
}

#[test]
fn a_journal_replays_without_the_law_and_verify_law_finds_the_first_difference() {
    let dir = tempfile::tempdir().unwrap();
    let journal = dir.path().join("flight.journal.toml");
    let flown =
        sim(dir.path(), &["--law-exec", &python_law("bellman.py"), "--journal", journal.to_str().unwrap()]);
    assert!(flown.status.success(), "{}", String::from_utf8_lossy(&flown.stderr));
    let text = std::fs::read_to_string(&journal).unwrap();
    assert_eq!(text.matches("[[law]]").count(), 626, "one tape line per control period");

    let replayed =
        descent(dir.path()).args(["replay", "flight.journal.toml", "--no-record"]).output().unwrap();
    assert!(replayed.status.success());
    assert!(String::from_utf8_lossy(&replayed.stderr).contains("matches the journal's flight bit for bit"));

    let same = descent(dir.path())
        .args([
            "replay",
            "flight.journal.toml",
            "--no-record",
            "--quiet",
            "--verify-law",
            &python_law("bellman.py"),
        ])
        .output()
        .unwrap();
    assert_eq!(same.status.code(), Some(0), "{}", String::from_utf8_lossy(&same.stderr));
    let changed = descent(dir.path())
        .args([
            "replay",
            "flight.journal.toml",
            "--no-record",
            "--quiet",
            "--verify-law",
            &broken("changed", 50),
        ])
        .output()
        .unwrap();
    assert_eq!(changed.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&changed.stderr).contains("period 50 (t = 12.25 s) differs"));
}

#[test]
fn law_check_passes_a_conforming_law_and_names_the_first_violation() {
    let dir = tempfile::tempdir().unwrap();
    let good = descent(dir.path()).args(["law-check", &python_law("bellman.py")]).output().unwrap();
    assert_eq!(good.status.code(), Some(0));
    let text = String::from_utf8_lossy(&good.stdout);
    assert!(text.contains("round trip median") && text.contains("conforms"), "{text}");
    let bad = descent(dir.path()).args(["law-check", &broken("wrong-seq", 7)]).output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stdout).contains("violation at period 7"));
}

#[test]
fn campaign_results_do_not_depend_on_the_workers_laws() {
    let dir = tempfile::tempdir().unwrap();
    let law = python_law("bellman.py");
    for jobs in ["1", "2"] {
        descent(dir.path())
            .args(["mc", "bakry2022-dispersed", "--runs", "6", "--seed", "3", "--quiet", "--jobs", jobs])
            .args(["--law-exec", &law, "--csv", &format!("mc-{jobs}.csv")])
            .assert()
            .success();
    }
    let one = std::fs::read(dir.path().join("mc-1.csv")).unwrap();
    let two = std::fs::read(dir.path().join("mc-2.csv")).unwrap();
    assert_eq!(one, two);
    let text = String::from_utf8_lossy(&one);
    // The law's columns, then the envelope's (added after every earlier column).
    let header = text.lines().next().unwrap();
    assert!(
        header.ends_with("law_name,law_version,alpha_envelope_end_rad,alpha_max_last_10s_rad"),
        "{header}"
    );
    assert!(text.lines().nth(1).unwrap().contains(",bellman.py,1,"));
}

fn signal_stops_within_a_moment(signal: i32) {
    let dir = tempfile::tempdir().unwrap();
    let marker = format!("broken.py hangs 3 {signal}");
    let mut child = Process::new(env!("CARGO_BIN_EXE_descent"))
        .args(["sim", "bakry2022", "--no-record", "--law-timeout", "60", "--law-exec"])
        .arg(format!("{} {signal}", broken("hangs", 3)))
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    assert!(!processes_with(&marker).is_empty(), "the law is running");
    let sent = Instant::now();
    // SAFETY: signals the child this test started.
    unsafe { libc::kill(child.id() as i32, signal) };
    let status = child.wait().unwrap();
    let took = sent.elapsed();
    assert_eq!(status.code(), Some(130));
    assert!(took < Duration::from_millis(400), "stopped {took:?} after the signal");
    assert!(processes_with(&marker).is_empty(), "no law left behind");
}

#[test]
fn ctrl_c_stops_a_flight_waiting_for_a_silent_law_and_reaps_it() {
    signal_stops_within_a_moment(libc::SIGINT);
}

#[test]
fn sigterm_stops_a_flight_waiting_for_a_silent_law_and_reaps_it() {
    signal_stops_within_a_moment(libc::SIGTERM);
}

#[test]
fn hostile_laws_are_faults_or_refusals_not_crashes() {
    let dir = tempfile::tempdir().unwrap();
    for (kind, says) in [
        ("garbage", "not JSON"),
        ("nan", "not JSON"),
        ("long", "longer than 1 MiB"),
        ("wrong-seq", "where period 10 was asked"),
    ] {
        let output = sim(dir.path(), &["--law-exec", &broken(kind, 10), "--law-timeout", "20"]);
        assert_eq!(output.status.code(), Some(3), "{kind}: {}", String::from_utf8_lossy(&output.stderr));
        let error = summary(&output)["error"].as_str().unwrap_or_default().to_string();
        assert!(error.contains(says), "{kind}: {error}");
    }
    let old = sim(dir.path(), &["--law-exec", &broken("old", 1)]);
    assert_eq!(old.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&old.stderr).contains("descent-law/0"));
    let far = sim(dir.path(), &["--law-connect", "tcp:192.0.2.1:7000"]);
    assert_eq!(far.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&far.stderr).contains("loopback"));
    let ideal = sim(dir.path(), &["--law-exec", &python_law("bellman.py"), "--set", "thrusters.mode=ideal"]);
    assert_eq!(ideal.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&ideal.stderr).contains("pulse"));
}

#[test]
fn a_law_already_running_on_a_unix_socket_flies_the_same_flight() {
    let dir = tempfile::tempdir().unwrap();
    let socket = dir.path().join("law.sock");
    let listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
    // The law behind the socket: the Python example, its stdin and stdout on the connection.
    let serve = std::thread::spawn(move || {
        let (stream, _) = listener.accept().unwrap();
        let input = stream.try_clone().unwrap();
        Process::new("python3")
            .arg(examples().join("bellman.py"))
            .stdin(Stdio::from(std::os::fd::OwnedFd::from(input)))
            .stdout(Stdio::from(std::os::fd::OwnedFd::from(stream)))
            .status()
            .unwrap()
    });
    let address = format!("unix:{}", socket.display());
    let connected = summary(&sim(dir.path(), &["--law-connect", &address]));
    let inside = summary(&sim(dir.path(), &[]));
    assert_eq!(connected["alpha_end_rad"], inside["alpha_end_rad"]);
    assert_eq!(connected["propellant_kg"], inside["propellant_kg"]);
    assert!(serve.join().unwrap().success());
}
