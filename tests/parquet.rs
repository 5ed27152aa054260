//! Campaign and sweep rows as Parquet: the same cells as the CSV of the same campaign,
//! `summarize` reading Parquet, CSV and a mix of them (told apart by content, not by name)
//! as one campaign and joining them into one Parquet file, a killed campaign leaving only
//! its `.partial` file (which `summarize` refuses), Ctrl-C finishing the file with the
//! runs flown, a full disk reported after the summary, and outputs that would overwrite an
//! input refused. pyarrow's reading of the same files is checked by tests/interop.rs.
#![cfg(feature = "parquet")]

use std::path::Path;
use std::process::Output;

use assert_cmd::Command;
use descent_record::parquet::{ParquetRows, partial_path};

/// Short flights keep the debug-build tests quick; the dispersions are the shipped ones.
const SHORT: [&str; 2] = ["--set", "end.max_time_s=25"];

fn descent(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("descent").unwrap();
    cmd.current_dir(dir).env_remove("RERUN");
    cmd
}

fn run(dir: &Path, args: &[&str]) -> Output {
    descent(dir).args(args).output().unwrap()
}

fn stdout_of(out: &Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// A campaign of the shipped dispersions (jet failures included) with extra arguments.
fn mc(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["mc", "bakry2022-dispersed", "--runs", "24", "--seed", "5", "--jobs", "2"];
    args.extend(SHORT);
    args.extend(extra);
    run(dir, &args)
}

/// Every cell of a Parquet file, as text, header first.
fn parquet_cells(path: &Path) -> Vec<Vec<String>> {
    let mut rows = ParquetRows::open(path, |_| true).unwrap();
    let mut cells = vec![rows.header().iter().map(str::to_string).collect()];
    while let Some(row) = rows.next_row() {
        cells.push(row.unwrap().iter().map(str::to_string).collect());
    }
    cells
}

fn csv_cells(path: &Path) -> Vec<Vec<String>> {
    let mut reader = csv::ReaderBuilder::new().has_headers(false).from_path(path).unwrap();
    reader.records().map(|r| r.unwrap().iter().map(str::to_string).collect()).collect()
}

/// The lines `summarize` prints of a whole campaign: `mc`'s, but its wall-time line.
fn without_wall_time(text: &str) -> String {
    text.lines().filter(|l| !l.contains(" s wall, ")).map(|l| format!("{l}\n")).collect()
}

#[test]
fn parquet_holds_the_csv_cells_and_summarizes_alone_mixed_or_joined_as_the_whole_campaign() {
    let dir = tempfile::tempdir().unwrap();
    let whole = stdout_of(&mc(dir.path(), &["--csv", "whole.csv", "--parquet", "whole.parquet"]));
    assert_eq!(parquet_cells(&dir.path().join("whole.parquet")), csv_cells(&dir.path().join("whole.csv")));
    assert!(!partial_path(&dir.path().join("whole.parquet")).exists(), "renamed when complete");
    // Shards as CSV and as Parquet, one of them under a name that says nothing of its format.
    stdout_of(&mc(dir.path(), &["--shard", "1/3", "--csv", "s1.csv", "--quiet"]));
    stdout_of(&mc(dir.path(), &["--shard", "2/3", "--parquet", "s2.rows", "--quiet"]));
    stdout_of(&mc(dir.path(), &["--shard", "3/3", "--parquet", "s3.parquet", "--quiet"]));
    let expected = without_wall_time(&whole);
    assert_eq!(stdout_of(&run(dir.path(), &["summarize", "whole.parquet"])), expected);
    let mixed = ["summarize", "s3.parquet", "s1.csv", "s2.rows", "--parquet", "joined.parquet"];
    assert_eq!(stdout_of(&run(dir.path(), &mixed)), expected);
    // The joined file holds every row in run order, as one campaign's CSV.
    assert_eq!(parquet_cells(&dir.path().join("joined.parquet")), csv_cells(&dir.path().join("whole.csv")));
    assert_eq!(stdout_of(&run(dir.path(), &["summarize", "joined.parquet"])), expected);
    let metadata = ParquetRows::open(&dir.path().join("s2.rows"), |_| false).unwrap().metadata().to_vec();
    for (key, value) in [
        ("descent.scenario", "bakry2022-dispersed"),
        ("descent.overrides", r#"["end.max_time_s=25"]"#),
        ("descent.seed", "5"),
        ("descent.runs", "24"),
        ("descent.shard", "2/3"),
    ] {
        assert!(metadata.contains(&(key.to_string(), value.to_string())), "{key} in {metadata:?}");
    }
    assert!(metadata.iter().any(|(k, v)| k == "descent.scenario_hash" && v.len() == 16), "{metadata:?}");
}

#[test]
fn a_sweep_writes_the_same_table_as_parquet() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "sweep",
        "bakry2022",
        "--set-range",
        "control.a_alpha=1:4:3",
        "--set-range",
        "integrator.method=fixed,rk4",
        "--set",
        "end.max_time_s=5",
        "--csv",
        "grid.csv",
        "--parquet",
        "grid.parquet",
    ];
    stdout_of(&run(dir.path(), &args));
    let cells = parquet_cells(&dir.path().join("grid.parquet"));
    assert_eq!(cells.len(), 7, "a header and 6 points");
    assert_eq!(cells, csv_cells(&dir.path().join("grid.csv")));
}

#[cfg(unix)]
#[test]
fn a_killed_campaign_leaves_only_its_partial_file_which_summarize_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rows.parquet");
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("descent"))
        .args(["mc", "bakry2022-dispersed", "--runs", "100000", "--seed", "3", "--jobs", "2"])
        .args(SHORT)
        .arg("--parquet")
        .arg(&path)
        .current_dir(dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let partial = partial_path(&path);
    let start = std::time::Instant::now();
    while !partial.exists() {
        assert!(start.elapsed() < std::time::Duration::from_secs(30), "no .partial file");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    // Runs finish before the kill (their rows wait for a whole row group to be written).
    std::thread::sleep(std::time::Duration::from_secs(2));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!path.exists(), "no file under the final name");
    let out = run(dir.path(), &["summarize", partial.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("an unfinished Parquet file"), "{stderr}");
    // Renamed, the cut-off file is still not taken for a table: it has no footer (or, before
    // its first row group, not even the magic bytes the writer buffers).
    let written = std::fs::metadata(&partial).unwrap().len();
    std::fs::rename(&partial, dir.path().join("renamed.parquet")).unwrap();
    let out = run(dir.path(), &["summarize", "renamed.parquet"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(written < 4 || stderr.contains("not a complete Parquet file"), "{written} bytes: {stderr}");
    std::fs::write(dir.path().join("cut.parquet"), b"PAR1\x15\x04\x15").unwrap();
    let out = run(dir.path(), &["summarize", "cut.parquet"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a complete Parquet file"));
}

#[cfg(unix)]
#[test]
fn ctrl_c_finishes_the_parquet_file_with_the_runs_flown() {
    let dir = tempfile::tempdir().unwrap();
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin("descent"))
        .args(["mc", "bakry2022-dispersed", "--runs", "100000", "--seed", "1", "--jobs", "2"])
        .args(["--parquet", "cut.parquet", "--csv", "cut.csv"])
        .args(SHORT)
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(3));
    // SAFETY: kill(2) on the child's own PID.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    let cells = parquet_cells(&dir.path().join("cut.parquet"));
    assert!(cells.len() > 1 && cells.len() < 100_001, "{} rows", cells.len() - 1);
    assert_eq!(cells, csv_cells(&dir.path().join("cut.csv")), "the same runs in both");
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_under_the_parquet_file_still_prints_the_summary_and_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    // The file is written through its .partial name: there, /dev/full refuses every write.
    std::os::unix::fs::symlink("/dev/full", dir.path().join("full.parquet.partial")).unwrap();
    let out = mc(dir.path(), &["--parquet", "full.parquet"]);
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stdout.contains("24 of 24 runs"), "{stdout}");
    assert!(stderr.contains("full.parquet.partial") && stderr.contains("No space left"), "{stderr}");
    assert!(!dir.path().join("full.parquet").exists());
}

#[test]
fn a_parquet_output_may_not_overwrite_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = include_str!("../scenarios/bakry2022-dispersed.toml");
    std::fs::write(dir.path().join("d.toml"), scenario).unwrap();
    std::fs::create_dir(dir.path().join("atmospheres")).unwrap();
    std::fs::write(
        dir.path().join("atmospheres/mars_gram_2010_nominal.csv"),
        include_str!("../scenarios/atmospheres/mars_gram_2010_nominal.csv"),
    )
    .unwrap();
    let out = run(dir.path(), &["mc", "d.toml", "--runs", "2", "--parquet", "./atmospheres/../d.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("would overwrite"));
    assert_eq!(std::fs::read_to_string(dir.path().join("d.toml")).unwrap(), scenario);
    let out = run(dir.path(), &["mc", "d.toml", "--runs", "2", "--csv", "x", "--parquet", "x"]);
    assert_eq!(out.status.code(), Some(2), "the same file twice");
    stdout_of(&run(dir.path(), &["mc", "d.toml", "--runs", "2", "--quiet", "--parquet", "r.parquet"]));
    let before = std::fs::read(dir.path().join("r.parquet")).unwrap();
    let out = run(dir.path(), &["summarize", "r.parquet", "--parquet", "r.parquet"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("would overwrite the input"));
    assert_eq!(std::fs::read(dir.path().join("r.parquet")).unwrap(), before);
}
