//! Opening a run's outputs before it starts (so a bad path fails fast, exit 2): the CSV
//! and the Rerun recording with its default name.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::Failure;
use crate::cli::{OutputArgs, RecordArgs};
use crate::record::{CsvRecorder, Recorder};
use crate::scenario::Scenario;

/// The folder recordings go to by default.
pub const RECORDINGS_FOLDER: &str = "recordings";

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

pub fn open(scenario: &Scenario, output: &OutputArgs, default: RecordByDefault) -> Result<Outputs, Failure> {
    let mut outputs = Outputs { recorders: Vec::new(), recording_path: None, notes: Vec::new() };
    if let Some(path) = &output.csv {
        let csv = CsvRecorder::create(path)
            .with_context(|| format!("cannot write CSV to {}", path.display()))
            .map_err(Failure::setup)?;
        outputs.recorders.push(Box::new(csv));
    }
    open_recording(scenario, &output.recording, default, &mut outputs)?;
    Ok(outputs)
}

/// `recordings/<scenario>-<UTC time>.rrd`, with a counter if that name is taken.
pub fn default_recording_path(scenario_name: &str, folder: &Path) -> PathBuf {
    let stamp = jiff::Timestamp::now().strftime("%Y%m%dT%H%M%SZ").to_string();
    let safe: String = scenario_name
        .chars()
        .map(|c| if c.is_alphanumeric() || "-_.".contains(c) { c } else { '_' })
        .collect();
    let mut path = folder.join(format!("{safe}-{stamp}.rrd"));
    let mut n = 2;
    while path.exists() {
        path = folder.join(format!("{safe}-{stamp}-{n}.rrd"));
        n += 1;
    }
    path
}

#[cfg(feature = "rerun")]
fn open_recording(
    scenario: &Scenario,
    args: &RecordArgs,
    default: RecordByDefault,
    outputs: &mut Outputs,
) -> Result<(), Failure> {
    use crate::record::rerun::{RerunError, RerunRecorder, RerunTarget, connect_url};
    let explicit = args.record.is_some() || args.connect.is_some();
    let path = match (&args.record, &args.connect) {
        _ if args.no_record => None,
        (Some(path), _) => Some(path.clone()),
        // --connect alone streams to the viewer instead of the file.
        (None, Some(_)) => None,
        (None, None) if default == RecordByDefault::Yes => {
            Some(default_recording_path(&scenario.name, Path::new(RECORDINGS_FOLDER)))
        }
        (None, None) => None,
    };
    let connect_url = args.connect.as_deref().map(|a| connect_url(Some(a)));
    if path.is_none() && connect_url.is_none() {
        return Ok(());
    }
    let target = RerunTarget { path: path.clone(), connect_url };
    match RerunRecorder::start(scenario, &target) {
        Ok(recorder) => {
            outputs.recording_path = path;
            outputs.recorders.push(Box::new(recorder));
            Ok(())
        }
        Err(RerunError::Disabled(value)) if !explicit => {
            outputs.notes.push(format!("RERUN={value} is set: no recording written"));
            Ok(())
        }
        Err(e) => Err(Failure::setup(e)),
    }
}

#[cfg(not(feature = "rerun"))]
fn open_recording(
    _scenario: &Scenario,
    args: &RecordArgs,
    _default: RecordByDefault,
    outputs: &mut Outputs,
) -> Result<(), Failure> {
    if args.record.is_some() || args.connect.is_some() {
        return Err(Failure::setup(anyhow::anyhow!("this build has no Rerun support (feature `rerun`)")));
    }
    outputs.notes.push("built without the `rerun` feature: no recording written".to_string());
    Ok(())
}
