//! Opening a run's outputs before it starts, so that a bad path fails fast (exit 2) and
//! nothing is truncated in vain: the CSV and the Rerun recording, with its default name
//! created atomically (two runs started in the same second get two files), streamed to a
//! viewer with `--connect` or to one `--spawn` starts. An output may
//! not be one of the run's inputs (the scenario file, its atmosphere table) nor another
//! output.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::Failure;
use super::options::{OutputOptions, RecordOptions};
use descent_record::{CsvRecorder, Recorder};
use descent_scenario::Scenario;

/// The folder recordings go to by default.
pub const RECORDINGS_FOLDER: &str = "recordings";

/// Characters of the scenario's name kept in a default file name (a long name must not
/// make a path the file system refuses).
const NAME_CHARS: usize = 64;

/// Whether a command records unless told otherwise (`sim`, `run`, `replay` do).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordByDefault {
    Yes,
    No,
}

/// The recorders a run writes to, and what to tell the user about them.
pub struct Outputs {
    pub recorders: Vec<Box<dyn Recorder>>,
    /// The recording file, if one is written.
    pub recording_path: Option<PathBuf>,
    /// Said once the run is over (e.g. why no recording was written).
    pub notes: Vec<String>,
}

pub fn open(
    scenario: &Scenario,
    output: &OutputOptions,
    default: RecordByDefault,
) -> Result<Outputs, Failure> {
    let explicit: Vec<(&str, &Path)> =
        [("CSV", output.csv.as_deref()), ("recording", output.recording.record.as_deref())]
            .into_iter()
            .filter_map(|(flag, path)| path.map(|p| (flag, p)))
            .collect();
    check_no_overwrite(scenario, &explicit)?;
    for (flag, path) in &explicit {
        probe_writable(path)
            .with_context(|| format!("cannot write {flag} to {}", path.display()))
            .map_err(Failure::setup)?;
    }
    let mut outputs = Outputs { recorders: Vec::new(), recording_path: None, notes: Vec::new() };
    open_recording(scenario, &output.recording, default, output.quiet, &mut outputs)?;
    if let Some(path) = &output.csv {
        let csv = CsvRecorder::create(path, scenario.config.attitude.model)
            .with_context(|| format!("cannot write CSV to {}", path.display()))
            .map_err(Failure::setup)?;
        outputs.recorders.push(Box::new(csv));
    }
    Ok(outputs)
}

/// The same file, as far as the file system can tell (an output that does not exist yet is
/// compared by its folder and name).
pub fn same_file(a: &Path, b: &Path) -> bool {
    let resolve = |p: &Path| -> Option<PathBuf> {
        if let Ok(full) = std::fs::canonicalize(p) {
            return Some(full);
        }
        let folder = p.parent().filter(|f| !f.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Some(std::fs::canonicalize(folder).ok()?.join(p.file_name()?))
    };
    matches!((resolve(a), resolve(b)), (Some(x), Some(y)) if x == y)
}

/// Refuses an output that names one of the run's inputs or another output.
fn check_no_overwrite(scenario: &Scenario, outputs: &[(&str, &Path)]) -> Result<(), Failure> {
    refuse_overwriting(scenario, &[], outputs)
}

/// Refuses (exit 2, before any file is truncated) an output that names one of the run's
/// inputs (the scenario file, its atmosphere table, and `more_inputs`: a journal being
/// replayed) or another output, by whatever path it is given.
pub fn refuse_overwriting(
    scenario: &Scenario,
    more_inputs: &[&Path],
    outputs: &[(&str, &Path)],
) -> Result<(), Failure> {
    let inputs: Vec<PathBuf> =
        scenario.input_files().into_iter().chain(more_inputs.iter().map(|p| p.to_path_buf())).collect();
    for (i, (flag, path)) in outputs.iter().enumerate() {
        for input in &inputs {
            if same_file(path, input) {
                return Err(Failure::setup(anyhow::anyhow!(
                    "the {flag} output {} would overwrite the run's input {}",
                    path.display(),
                    input.display()
                )));
            }
        }
        for (other_flag, other) in &outputs[i + 1..] {
            if same_file(path, other) {
                return Err(Failure::setup(anyhow::anyhow!(
                    "the {flag} and {other_flag} outputs would be the same file {}",
                    path.display()
                )));
            }
        }
    }
    Ok(())
}

/// Checks that `path` can be written without truncating anything: its folder can be
/// created, and an existing file opens for writing.
pub fn probe_writable(path: &Path) -> anyhow::Result<()> {
    if path.is_dir() {
        anyhow::bail!("is a folder");
    }
    if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder).with_context(|| format!("cannot create {}", folder.display()))?;
    }
    if path.exists() {
        std::fs::OpenOptions::new().append(true).open(path).context("cannot be written")?;
    }
    Ok(())
}

/// The scenario's name as a file-name part: safe characters only, at most `NAME_CHARS`.
fn file_stem_for(scenario_name: &str) -> String {
    scenario_name
        .chars()
        .map(|c| if c.is_alphanumeric() || "-_.".contains(c) { c } else { '_' })
        .take(NAME_CHARS)
        .collect()
}

/// `recordings/<scenario>-<UTC time>.rrd`, with a counter if that name is taken.
pub fn default_recording_path(scenario_name: &str, folder: &Path) -> PathBuf {
    let mut candidates = default_candidates(scenario_name, folder, "rrd");
    candidates.find(|path| !path.exists()).unwrap_or_else(|| folder.join("recording.rrd"))
}

/// The default names in the order they are tried: `<name>-<stamp>.<ext>`, then `-2`, `-3`…
fn default_candidates(scenario_name: &str, folder: &Path, extension: &str) -> impl Iterator<Item = PathBuf> {
    let stamp = jiff::Timestamp::now().strftime("%Y%m%dT%H%M%SZ").to_string();
    let stem = format!("{}-{stamp}", file_stem_for(scenario_name));
    let folder = folder.to_path_buf();
    let extension = extension.to_string();
    (1..=10_000_u32).map(move |n| {
        let name = if n == 1 { format!("{stem}.{extension}") } else { format!("{stem}-{n}.{extension}") };
        folder.join(name)
    })
}

#[cfg(feature = "rerun")]
fn open_recording(
    scenario: &Scenario,
    args: &RecordOptions,
    default: RecordByDefault,
    quiet: bool,
    outputs: &mut Outputs,
) -> Result<(), Failure> {
    use descent_record::rerun::{RerunError, RerunRecorder, RerunTarget, connect_url, disabled_by_env};
    let explicit = args.record.is_some() || args.connect.is_some() || args.spawn;
    // `--connect` streams instead of the default file; `--spawn` beside it.
    let by_default =
        !args.no_record && args.record.is_none() && args.connect.is_none() && default == RecordByDefault::Yes;
    let path = if args.no_record { None } else { args.record.clone() };
    if path.is_none() && !by_default && args.connect.is_none() && !args.spawn {
        return Ok(());
    }
    if let Some(value) = disabled_by_env() {
        if explicit {
            return Err(Failure::setup(RerunError::Disabled(value)));
        }
        outputs.notes.push(format!("RERUN={value} is set: no recording written"));
        return Ok(());
    }
    let connect_url = match (&args.connect, args.spawn) {
        (Some(address), _) => Some(connect_url(Some(address))),
        (None, true) => Some(spawn_viewer(quiet)?),
        (None, false) => None,
    };
    let started = if by_default {
        // Each candidate is created only if it does not exist: the first free one wins.
        let folder = Path::new(RECORDINGS_FOLDER);
        let mut result = Err(RerunError::Exists { path: folder.to_path_buf() });
        for path in default_candidates(&scenario.config.name, folder, "rrd") {
            let target = RerunTarget {
                path: Some(path.clone()),
                connect_url: connect_url.clone(),
                exclusive: true,
                rewindable: args.rewindable,
            };
            result = RerunRecorder::start(scenario, &target).map(|r| (r, Some(path)));
            if !matches!(result, Err(RerunError::Exists { .. })) {
                break;
            }
        }
        result
    } else {
        let target =
            RerunTarget { path: path.clone(), connect_url, exclusive: false, rewindable: args.rewindable };
        RerunRecorder::start(scenario, &target).map(|r| (r, path))
    };
    let (recorder, path) = started.map_err(Failure::setup)?;
    outputs.recording_path = path;
    outputs.recorders.push(Box::new(recorder));
    Ok(())
}

/// `--spawn`: starts the viewer on PATH at the default port (or finds one listening there)
/// and returns its URL; a viewer of another version is used with a warning.
#[cfg(feature = "rerun")]
fn spawn_viewer(quiet: bool) -> Result<String, Failure> {
    use descent_record::viewer::{self, Executable};
    let executable = Executable::find().map_err(Failure::setup)?;
    if let Some(warning) = executable.version_warning() {
        super::say(&format!("warning: {warning}"));
    }
    let started = viewer::start(&executable, viewer::DEFAULT_PORT).map_err(Failure::setup)?;
    match started.pid {
        _ if quiet => {}
        Some(pid) => super::say(&format!(
            "started the Rerun viewer {} (pid {pid}), streaming to it at {}",
            executable.path.display(),
            started.address
        )),
        None => super::say(&format!(
            "a Rerun viewer is listening at {} already: streaming to it",
            started.address
        )),
    }
    Ok(started.url)
}

#[cfg(not(feature = "rerun"))]
fn open_recording(
    _scenario: &Scenario,
    args: &RecordOptions,
    _default: RecordByDefault,
    _quiet: bool,
    outputs: &mut Outputs,
) -> Result<(), Failure> {
    if args.record.is_some() || args.connect.is_some() || args.spawn {
        return Err(Failure::setup(anyhow::anyhow!("this build has no Rerun support (feature `rerun`)")));
    }
    outputs.notes.push("built without the `rerun` feature: no recording written".to_string());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_scenario_names_are_shortened_in_default_file_names() {
        let name = "x".repeat(300);
        let path = default_recording_path(&name, Path::new("recordings"));
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(file.len() < 100, "{file}");
        assert!(file.starts_with(&"x".repeat(NAME_CHARS)));
    }

    #[test]
    fn an_output_that_does_not_exist_yet_is_compared_by_folder_and_name() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("run.csv");
        let b = dir.path().join(".").join("run.csv");
        assert!(same_file(&a, &b));
        assert!(!same_file(&a, &dir.path().join("other.csv")));
    }
}
