//! Golden outputs: the JSON summary, the CSV time series and the recording's series of
//! fixed cases, compared to fingerprints saved under `tests/golden/`. A refactoring of the
//! layers above the core must leave every output bit-identical, so any difference here
//! is a change of behaviour. `DESCENT_BLESS=1 cargo test --test golden` rewrites the
//! files: do that only for a deliberate change of numbers, and say so in the commit.
#![cfg(feature = "rerun")]

#[cfg(feature = "rerun")]
use descent_record::rerun_sdk as rerun;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

/// FNV-1a, 64 bits: a stable fingerprint of bytes (no dependency, no platform variance).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn scratch(case: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden").join(case);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn descent(dir: &Path) -> Command {
    let mut cmd = Command::cargo_bin("descent").expect("the descent binary");
    cmd.env("NO_COLOR", "1").env_remove("RERUN").current_dir(dir);
    cmd
}

/// One fingerprint line per CSV column: its name, its row count and the hash of its cells.
fn csv_fingerprint(text: &str) -> String {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a CSV header").split(',').collect();
    let mut columns: Vec<String> = vec![String::new(); header.len()];
    let mut rows = 0;
    for line in lines {
        rows += 1;
        for (i, cell) in line.split(',').enumerate() {
            let column = columns.get_mut(i).unwrap_or_else(|| panic!("row {rows} is longer than the header"));
            column.push_str(cell);
            column.push('\n');
        }
    }
    let mut out = format!("csv rows {rows}\n");
    for (name, cells) in header.iter().zip(&columns) {
        let _ = writeln!(out, "csv column {name} {:016x}", fnv1a(cells.as_bytes()));
    }
    out
}

/// Every temporal scalar series of a recording, decoded by the SDK: entity, rows, hash of
/// the (time, value bits) pairs in time order.
fn recording_fingerprint(path: &Path) -> String {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("the recording"));
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let mut series: BTreeMap<String, Vec<(i64, Vec<u64>)>> = BTreeMap::new();
    for message in DecoderApp::decode_lazy(file) {
        let LogMsg::ArrowMsg(store, arrow) = message.expect("a readable message") else { continue };
        if store.kind() != rerun::StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
        if chunk.is_static() {
            continue;
        }
        let Some(times) = chunk.timelines().get(&rerun::TimelineName::from("sim_time")) else { continue };
        let values: Vec<Vec<u64>> =
            chunk.iter_slices::<f64>(scalars).map(|v| v.iter().map(|x| x.to_bits()).collect()).collect();
        if values.is_empty() {
            continue;
        }
        let entity = chunk.entity_path().to_string();
        series.entry(entity).or_default().extend(times.times_raw().iter().copied().zip(values));
    }
    let mut out = String::new();
    for (entity, mut rows) in series {
        rows.sort_by_key(|(t, _)| *t);
        let mut bytes = Vec::new();
        for (t, values) in &rows {
            bytes.extend(t.to_le_bytes());
            values.iter().for_each(|v| bytes.extend(v.to_le_bytes()));
        }
        let _ = writeln!(out, "rrd {entity} rows {} {:016x}", rows.len(), fnv1a(&bytes));
    }
    out
}

/// Compares `actual` with `tests/golden/<case>.txt` (or writes it when blessing).
fn check(case: &str, actual: &str) {
    let path = golden_dir().join(format!("{case}.txt"));
    if std::env::var_os("DESCENT_BLESS").is_some() {
        std::fs::create_dir_all(golden_dir()).expect("golden folder");
        std::fs::write(&path, actual).expect("writing a golden file");
        return;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with DESCENT_BLESS=1)", path.display()));
    if expected != actual {
        let differing: Vec<String> = expected
            .lines()
            .zip(actual.lines())
            .filter(|(e, a)| e != a)
            .take(12)
            .map(|(e, a)| format!("  golden: {e}\n  now:    {a}"))
            .collect();
        panic!(
            "{case}: outputs differ from {} ({} vs {} lines)\n{}",
            path.display(),
            expected.lines().count(),
            actual.lines().count(),
            differing.join("\n")
        );
    }
}

/// A headless flight with `--json`, `--csv` and `--record`: its three outputs fingerprinted.
fn flight(case: &str, args: &[&str]) {
    let dir = scratch(case);
    let output = descent(&dir)
        .args(args)
        .args(["--json", "--csv", "run.csv", "--record", "run.rrd"])
        .output()
        .expect("running descent");
    assert!(
        matches!(output.status.code(), Some(0 | 1)),
        "{case}: exit {:?}\n{}",
        output.status.code(),
        String::from_utf8_lossy(&output.stderr)
    );
    let mut text = String::from_utf8(output.stdout).expect("UTF-8 JSON");
    text += &csv_fingerprint(&std::fs::read_to_string(dir.join("run.csv")).expect("the CSV"));
    text += &recording_fingerprint(&dir.join("run.rrd"));
    check(case, &text);
}

#[test]
fn bakry2022_pulse_fixed() {
    flight("bakry2022-pulse-fixed", &["sim", "bakry2022"]);
}

#[test]
fn bakry2022_pulse_variable() {
    flight("bakry2022-pulse-variable", &["sim", "bakry2022", "--set", "integrator.method=variable"]);
}

#[test]
fn bakry2022_ideal_fixed() {
    flight("bakry2022-ideal-fixed", &["sim", "bakry2022", "--set", "thrusters.mode=ideal"]);
}

#[test]
fn bakry2022_ideal_variable() {
    flight(
        "bakry2022-ideal-variable",
        &["sim", "bakry2022", "--set", "thrusters.mode=ideal", "--set", "integrator.method=variable"],
    );
}

#[test]
fn jet_failure() {
    flight("bakry2022-jet-failure", &["sim", "bakry2022-jet-failure"]);
}

#[test]
fn blunt() {
    flight("bakry2022-blunt", &["sim", "bakry2022-blunt"]);
}

#[test]
fn journal_replay() {
    let journal = golden_dir().join("flight.journal.toml");
    flight("journal-replay", &["replay", journal.to_str().expect("a UTF-8 path")]);
}

#[test]
fn campaign_of_100_runs() {
    let dir = scratch("campaign");
    descent(&dir)
        .args(["mc", "bakry2022-dispersed", "--runs", "100", "--seed", "7", "--jobs", "2", "--quiet"])
        .args(["--csv", "mc.csv"])
        .assert()
        .success();
    let csv = std::fs::read_to_string(dir.join("mc.csv")).expect("the campaign CSV");
    check("campaign-100", &csv_fingerprint(&csv));
}
