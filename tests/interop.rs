//! Recordings read by the official Python reader (rerun-sdk of the same version, in the
//! venv `.ci/setup-python` creates): α, ω_x and altitude equal the run's CSV to the last
//! bit, jet edges match the CSV's jet columns and the firings match the summary — after a
//! normal end, after SIGINT or SIGTERM mid-run, and after a run that diverged.
//!
//! They need that reader, so they are ignored by `cargo test` (which reports them as
//! ignored, never as passed); run them with
//! `DESCENT_PYTHON="$(.ci/setup-python | tail -n 1)" cargo test --locked --test interop -- --ignored`
//! (CI does). The Python is `$DESCENT_PYTHON`, else `.venv/bin/python`; without either they fail.
#![cfg(feature = "rerun")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

fn python() -> Option<PathBuf> {
    let candidate = std::env::var_os("DESCENT_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python"));
    assert!(
        candidate.exists(),
        "these tests need the Python reader: run .ci/setup-python (looked for {})",
        candidate.display()
    );
    Some(candidate)
}

/// Runs the checker on a run's three outputs and asserts it passes.
fn assert_reader_agrees(python: &Path, dir: &Path, stdout: &[u8]) {
    let summary = dir.join("summary.json");
    std::fs::write(&summary, stdout).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/check_recording.py");
    let out = Command::new(python)
        .arg(script)
        .arg(dir.join("run.rrd"))
        .arg(dir.join("run.csv"))
        .arg(&summary)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "checker failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn sim_args<'a>(dir: &'a Path, sets: &'a [&'a str]) -> Vec<String> {
    let mut args: Vec<String> =
        ["sim", "bakry2022-jet-failure", "--json"].iter().map(|s| s.to_string()).collect();
    args.extend(["--csv".into(), dir.join("run.csv").display().to_string()]);
    args.extend(["--record".into(), dir.join("run.rrd").display().to_string()]);
    for set in sets {
        args.extend(["--set".into(), set.to_string()]);
    }
    args
}

fn descent() -> Command {
    Command::new(assert_cmd::cargo::cargo_bin("descent"))
}

#[test]
#[ignore = "needs the official Python reader (see the module docs)"]
fn a_finished_run_reads_back_bit_exact() {
    let Some(python) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = descent().args(sim_args(dir.path(), &[])).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "the jet failure misses the criteria");
    assert_reader_agrees(&python, dir.path(), &out.stdout);
}

#[test]
#[ignore = "needs the official Python reader (see the module docs)"]
fn a_diverged_run_still_leaves_a_readable_recording() {
    let Some(python) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let sets = ["thrusters.mode=ideal", "asymmetry.epsilon=1000", "output.sample_every_s=0"];
    let out = descent().args(sim_args(dir.path(), &sets)).output().unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    assert_reader_agrees(&python, dir.path(), &out.stdout);
}

/// Starts a long run (1 µs steps), signals it after `after`, and returns its output.
fn interrupted(dir: &Path, signal: &str, after: Duration) -> Output {
    let sets = ["integrator.step_s=1e-6", "output.sample_every_s=0.001"];
    let child =
        descent().args(sim_args(dir, &sets)).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(after);
    let status = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    child.wait_with_output().unwrap()
}

#[cfg(unix)]
#[test]
#[ignore = "needs the official Python reader (see the module docs)"]
fn sigint_mid_run_leaves_a_complete_recording() {
    let Some(python) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = interrupted(dir.path(), "-INT", Duration::from_millis(2500));
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["end_reason"], "interrupted");
    assert!(summary["end_time_s"].as_f64().unwrap() > 0.0);
    assert_reader_agrees(&python, dir.path(), &out.stdout);
}

#[cfg(unix)]
#[test]
#[ignore = "needs the official Python reader (see the module docs)"]
fn sigterm_mid_run_leaves_a_complete_recording() {
    let Some(python) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = interrupted(dir.path(), "-TERM", Duration::from_millis(2500));
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    assert_reader_agrees(&python, dir.path(), &out.stdout);
}
