//! Recordings read by the official Python reader (rerun-sdk of the same version, in the
//! venv `.ci/setup-python` creates): α, ω_x and altitude equal the run's CSV to the last
//! bit, jet edges match the CSV's jet columns, the firings match the summary and the limit
//! lines the summary's criteria — after a normal end, after SIGINT or SIGTERM mid-run, after
//! a run that diverged, after a run streamed live to a viewer `--spawn` started, and after a
//! console rewind (the final flight on the flight's entities, the abandoned branch apart).
//!
//! They need that reader, so they are ignored by `cargo test` (which reports them as
//! ignored, never as passed); run them with
//! `DESCENT_PYTHON="$(.ci/setup-python | tail -n 1)" cargo test --release --locked --test interop -- --ignored`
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

/// Runs the checker on a run's three outputs, asserts it passes and returns its report.
fn assert_reader_agrees(python: &Path, dir: &Path, stdout: &[u8]) -> String {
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
    String::from_utf8_lossy(&out.stdout).into_owned()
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

/// The process group leader `descent --spawn` said it started (`… (pid N) …` on stderr).
fn spawned_viewer_pid(stderr: &str) -> Option<u32> {
    let line = stderr.lines().find(|l| l.contains("started the Rerun viewer"))?;
    let pid = line.split("(pid ").nth(1)?.split(')').next()?;
    pid.parse().ok()
}

/// A virtual X display for the viewer's window (Xvfb on a free display number), ended
/// with the test; None when Xvfb is not installed.
struct VirtualDisplay {
    xvfb: std::process::Child,
    name: String,
}

impl VirtualDisplay {
    fn start() -> Option<Self> {
        let number = (90..200).find(|n| !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists())?;
        let name = format!(":{number}");
        let xvfb = Command::new("Xvfb")
            .args([name.as_str(), "-screen", "0", "1600x1000x24"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .ok()?;
        let socket = format!("/tmp/.X11-unix/X{number}");
        for _ in 0..100 {
            if Path::new(&socket).exists() {
                return Some(Self { xvfb, name });
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        None
    }
}

impl Drop for VirtualDisplay {
    fn drop(&mut self) {
        let _ = self.xvfb.kill();
        let _ = self.xvfb.wait();
    }
}

/// `--spawn` with the venv's `rerun` first on PATH (under Xvfb, which `.ci/run` installs, or
/// the desktop's display): the viewer is started, the flight streams to it live and ends
/// normally, and the recording file is still written, complete.
#[cfg(unix)]
#[test]
#[ignore = "needs the official Python reader (see the module docs)"]
fn spawn_starts_the_viewer_and_the_flight_ends_normally() {
    let Some(python) = python() else { return };
    let bin = python.parent().expect("the venv's bin folder");
    assert!(bin.join("rerun").exists(), "the venv has no `rerun` viewer: run .ci/setup-python");
    let display = VirtualDisplay::start();
    let display_name = match &display {
        Some(d) => d.name.clone(),
        None => std::env::var("DISPLAY").expect("the viewer needs a display: install Xvfb (`.ci/run` does)"),
    };
    let path = std::env::join_paths(
        std::iter::once(bin.to_path_buf())
            .chain(std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut args = sim_args(dir.path(), &[]);
    args[1] = "bakry2022".into();
    args.push("--spawn".into());
    let out = descent().args(&args).env("PATH", path).env("DISPLAY", &display_name).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let viewer = spawned_viewer_pid(&stderr);
    if let Some(pid) = viewer {
        // The viewer's whole process group (the pip launcher and the viewer it runs).
        let _ = Command::new("kill").args(["-TERM", "--", &format!("-{pid}")]).status();
    }
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        viewer.is_some() || stderr.contains("is listening at"),
        "no viewer was started or found: {stderr}"
    );
    assert!(!stderr.contains("warning"), "the venv's viewer is the SDK's version: {stderr}");
    assert_reader_agrees(&python, dir.path(), &out.stdout);
}

/// The rewound flight's recording as a recorder that ignores the rewind would leave it
/// (the abandoned branch and the final flight on the same entities after the rewind).
struct KeepsBoth(descent_record::rerun::RerunRecorder);

impl descent_core::sim::Observer for KeepsBoth {
    fn sample(&mut self, sample: &descent_core::sim::Sample) {
        self.0.sample(sample)
    }
    fn jet_edge(&mut self, edge: &descent_core::sim::JetEdge) {
        self.0.jet_edge(edge)
    }
    fn firing(&mut self, firing: &descent_core::sim::Firing) {
        self.0.firing(firing)
    }
    fn log(&mut self, entry: &descent_core::sim::LogEntry) {
        self.0.log(entry)
    }
    fn command(&mut self, t_ns: i64, command: &descent_core::sim::Command) {
        self.0.command(t_ns, command)
    }
}

impl descent_record::Recorder for KeepsBoth {
    fn finish(&mut self, summary: &descent_core::sim::Summary) -> std::io::Result<()> {
        self.0.finish(summary)
    }
}

/// A console rewind through the library: bakry2022 flown to 40 s with manual control from
/// 30 s, back to 25 s, flown on with control off to 50 s, recorded to `run.rrd` (apart, or
/// as `KeepsBoth` leaves it); `run.csv` is the final flight's (a straight flight of its
/// commands) and the summary JSON the rewound flight's.
fn rewound_flight(dir: &Path, apart: bool) -> Vec<u8> {
    use descent::session::{Flight, Interrupt};
    use descent_core::control::ControlMode;
    use descent_core::integrate::ticks;
    use descent_core::sim::Command;
    use descent_record::Recorder;
    use descent_record::rerun::{RerunRecorder, RerunTarget};
    let scenario = descent_scenario::load("bakry2022", &[]).unwrap();
    let target = RerunTarget {
        path: Some(dir.join("run.rrd")),
        connect_url: None,
        exclusive: false,
        rewindable: true,
    };
    let recorder = RerunRecorder::start(&scenario, &target).unwrap();
    let recorder: Box<dyn Recorder> = if apart { Box::new(recorder) } else { Box::new(KeepsBoth(recorder)) };
    let never = Interrupt::never();
    let mut flight = Flight::new(scenario.clone(), (), vec![recorder]);
    flight.advance_to(ticks(30.0), &never).unwrap();
    flight.apply(Command::SetControl(ControlMode::Manual)).unwrap();
    flight.advance_to(ticks(40.0), &never).unwrap();
    flight.rewind(ticks(25.0), ()).unwrap();
    flight.apply(Command::SetControl(ControlMode::Off)).unwrap();
    flight.advance_to(ticks(50.0), &never).unwrap();
    let summary = flight.finish().summary;

    let csv =
        descent_record::CsvRecorder::create(&dir.join("run.csv"), scenario.config.attitude.model).unwrap();
    let mut straight = Flight::new(scenario, (), vec![Box::new(csv) as Box<dyn Recorder>]);
    straight.advance_to(ticks(25.0), &never).unwrap();
    straight.apply(Command::SetControl(ControlMode::Off)).unwrap();
    straight.advance_to(ticks(50.0), &never).unwrap();
    assert_eq!(straight.finish().summary, summary, "the straight flight is the final flight");
    serde_json::to_vec(&summary).unwrap()
}

/// After a console rewind the reader sees the final flight on the flight's entities, bit
/// for bit its CSV, and the abandoned branch apart under `/rewind/1` (check g); the same
/// flight recorded without setting the branch apart fails the check.
#[test]
#[ignore = "needs the official Python reader (see the module docs)"]
fn a_rewound_flight_reads_back_as_the_final_flight() {
    let Some(python) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let summary = rewound_flight(dir.path(), true);
    let report = assert_reader_agrees(&python, dir.path(), &summary);
    assert!(report.contains("1 abandoned branch(es) apart"), "check g saw no branch: {report}");

    let both = tempfile::tempdir().unwrap();
    let summary = rewound_flight(both.path(), false);
    std::fs::write(both.path().join("summary.json"), &summary).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/check_recording.py");
    let out = Command::new(&python)
        .arg(script)
        .args(["run.rrd", "run.csv", "summary.json"].map(|f| both.path().join(f)))
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success() && report.contains("FAIL b/attitude/alpha_rad"), "{report}");
}

/// Runs the pyarrow checker on a Parquet file against its CSV, with metadata it must hold.
#[cfg(feature = "parquet")]
fn pyarrow_check(python: &Path, parquet: &Path, csv: &Path, metadata: &[&str]) -> Output {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/check_parquet.py");
    Command::new(python).arg(script).arg(parquet).arg(csv).args(metadata).output().unwrap()
}

/// pyarrow reads a campaign's Parquet file (and a joined one) as the CSV of the same
/// campaign: every column, with its type, every value bit for bit, and the campaign in the
/// file's metadata; a file that differs from the CSV in one cell fails the check.
#[cfg(feature = "parquet")]
#[test]
#[ignore = "needs the official Python reader (see the module docs)"]
fn parquet_reads_in_pyarrow_as_the_csv_of_the_same_campaign() {
    let Some(python) = python() else { return };
    let dir = tempfile::tempdir().unwrap();
    let descent = |args: &[&str]| {
        let out =
            Command::new(env!("CARGO_BIN_EXE_descent")).args(args).current_dir(dir.path()).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    };
    let campaign = ["mc", "bakry2022-dispersed", "--runs", "40", "--seed", "11", "--quiet"];
    let short = ["--set", "end.max_time_s=30"];
    descent(&[&campaign[..], &short, &["--csv", "all.csv", "--parquet", "all.parquet"]].concat());
    descent(&[&campaign[..], &short, &["--shard", "1/2", "--parquet", "s1.parquet"]].concat());
    descent(&[&campaign[..], &short, &["--shard", "2/2", "--csv", "s2.csv"]].concat());
    descent(&["summarize", "s2.csv", "s1.parquet", "--parquet", "joined.parquet"]);
    let metadata = [
        "descent.scenario=bakry2022-dispersed",
        r#"descent.overrides=["end.max_time_s=30"]"#,
        "descent.seed=11",
    ];
    for file in ["all.parquet", "joined.parquet"] {
        let out = pyarrow_check(&python, &dir.path().join(file), &dir.path().join("all.csv"), &metadata);
        let report = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{file}: {report}{}", String::from_utf8_lossy(&out.stderr));
        assert!(report.contains("ok: 40 rows"), "{report}");
    }
    // Files the dataframe libraries write back (their compressions, int64 and large_string
    // columns) summarize as descent's own.
    let rewrite = r#"
import sys, pyarrow as pa, pyarrow.compute as pc, pyarrow.parquet as pq
t = pq.read_table(sys.argv[1])
pq.write_table(t, "snappy.parquet")
pq.write_table(t, "zstd.parquet", compression="zstd")
t = t.set_column(0, "run_index", pc.cast(t["run_index"], pa.int64()))
at = t.schema.get_field_index("error")
t = t.set_column(at, "error", pc.cast(t["error"], pa.large_string()))
pq.write_table(t, "retyped.parquet", compression="none")
"#;
    let out =
        Command::new(&python).args(["-c", rewrite, "all.parquet"]).current_dir(dir.path()).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary = |file: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_descent"))
            .args(["summarize", file])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(out.status.success(), "{file}: {}", String::from_utf8_lossy(&out.stderr));
        out.stdout
    };
    for file in ["snappy.parquet", "zstd.parquet", "retyped.parquet"] {
        assert_eq!(summary(file), summary("all.parquet"), "{file}");
    }
    // The check can fail: one cell changed in the CSV.
    let text = std::fs::read_to_string(dir.path().join("all.csv")).unwrap();
    let changed = text.replacen(",time_limit,", ",parachute,", 1);
    assert_ne!(changed, text);
    std::fs::write(dir.path().join("changed.csv"), changed).unwrap();
    let out = pyarrow_check(&python, &dir.path().join("all.parquet"), &dir.path().join("changed.csv"), &[]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stdout).contains("column end_reason"));
}
