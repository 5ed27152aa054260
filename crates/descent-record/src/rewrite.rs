//! What a rewind writes, and how: the whole recording as it stands — the static entries and
//! layout, the flight up to the rewind, every abandoned branch under `/rewind/<n>` and one
//! event per rewind — into new streams, on a thread of its own, so that the console's
//! rewind does not wait while the recording is built, encoded and written (tens of ms for a
//! whole flight). A file's new stream writes beside the target; the thread renames it over
//! the target once it is written. Also the recording's [`Shape`], what it holds besides its
//! rows, which the recorder and the thread share.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use rerun::blueprint::BlueprintActivation;
use rerun::{RecordingStream, SerializationError};

use super::columns::{Columns, FlightExtras, LimitSeries, TrackColumns, text_columns};
use super::entities::{REWINDS, branch};
use super::rrd_file::SinkHealth;
use super::streams::{Output, RerunError};
use super::track::{Cursor, Line, Track};
use super::{blueprint, fields, layout, statics};
use descent_core::control::JetId;
use descent_scenario::Scenario;

/// A series of the sample-field table: its entity, its name and how to read it.
pub struct Series {
    pub path: &'static str,
    pub label: &'static str,
    pub read: fields::Read,
}

/// What a recording holds besides its rows, fixed when it starts.
pub struct Shape {
    /// The scenario flown, for the static entries.
    pub scenario: Scenario,
    pub series: Vec<Series>,
    pub limits: [LimitSeries; 2],
    /// Each jet's plume length (m), by jet index.
    pub plume_length_m: [f32; 4],
}

impl Shape {
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            scenario: scenario.clone(),
            series: fields::series_for(scenario.config.attitude.model)
                .map(|(path, label, read)| Series { path, label, read })
                .collect(),
            limits: statics::limit_series(scenario),
            plume_length_m: JetId::ALL.map(|jet| plume_length_m(scenario.config.thrusters.thrust_n(jet))),
        }
    }

    /// The layout (with the rewinds' tabs for `branches`, their numbers), the scenario, the
    /// capsule, the styles of the flight's and every branch's series, and `documents`.
    pub fn log_static(
        &self,
        rec: &RecordingStream,
        branches: &[usize],
        documents: &[(String, String)],
    ) -> Result<(), RerunError> {
        let (layout, properties) = layout::default_blueprint(branches);
        let activation = BlueprintActivation { make_active: true, make_default: true };
        blueprint::send(rec, &layout, &properties, activation).map_err(RerunError::sdk)?;
        statics::log_world(rec, &self.scenario, &self.limits).map_err(RerunError::sdk)?;
        let series: Vec<_> = self.series.iter().map(|s| (s.path, s.label)).collect();
        statics::log_series_styles(rec, &series, None).map_err(RerunError::sdk)?;
        for &number in branches {
            statics::log_series_styles(rec, &series, Some(number)).map_err(RerunError::sdk)?;
        }
        for (name, text) in documents {
            statics::log_document(rec, name, text).map_err(RerunError::sdk)?;
        }
        Ok(())
    }

    /// The columns of `track` from `from` on: the flight's (`branch_number` None, with the
    /// limit lines, the capsule's motion and the plumes) or abandoned branch `branch_number`'s.
    pub fn columns(
        &self,
        track: &Track,
        from: &Cursor,
        branch_number: Option<usize>,
    ) -> Result<Vec<Columns>, SerializationError> {
        let series: Vec<&'static str> = self.series.iter().map(|s| s.path).collect();
        let prefix = branch_number.map(branch).unwrap_or_default();
        let flight = match branch_number {
            None => Some(FlightExtras { limits: &self.limits, plume_length_m: self.plume_length_m }),
            Some(_) => None,
        };
        TrackColumns { series: &series, prefix: &prefix, flight }.columns(track, from)
    }
}

fn plume_length_m(thrust_n: f64) -> f32 {
    (0.3 + 0.05 * thrust_n).min(1.5) as f32
}

/// What rewind `number` abandoned.
pub struct Branch {
    pub number: usize,
    pub track: Track,
}

/// Everything a rewrite writes: a copy of the recording as it stood at the rewind (the
/// flight flies on meanwhile).
pub struct Rewrite {
    pub shape: Arc<Shape>,
    pub flight: Track,
    pub branches: Vec<Arc<Branch>>,
    pub rewinds: Vec<Line>,
    pub documents: Vec<(String, String)>,
}

impl Rewrite {
    /// The whole recording, into `rec`.
    fn write_all(&self, rec: &RecordingStream) -> Result<(), RerunError> {
        let numbers: Vec<usize> = self.branches.iter().map(|b| b.number).collect();
        self.shape.log_static(rec, &numbers, &self.documents)?;
        let all = Cursor::default();
        let mut columns = self.shape.columns(&self.flight, &all, None).map_err(RerunError::sdk)?;
        for b in &self.branches {
            columns.extend(self.shape.columns(&b.track, &all, Some(b.number)).map_err(RerunError::sdk)?);
        }
        let rewinds: Vec<&Line> = self.rewinds.iter().collect();
        columns.extend(text_columns(REWINDS, &rewinds, None).map_err(RerunError::sdk)?);
        for c in &columns {
            rec.send_columns(c.path.as_str(), c.times.iter().cloned(), c.components.iter().cloned())
                .map_err(RerunError::sdk)?;
        }
        Ok(())
    }
}

/// Where a rewritten file is written and where it goes, and its health.
pub struct FileSwap {
    pub health: SinkHealth,
    pub temporary: PathBuf,
    pub path: PathBuf,
}

impl FileSwap {
    /// Once `rec` has written what it was sent, renames the file over the target; a failure
    /// becomes the file's error (which stops the flight).
    fn put_in_place(&self, rec: &RecordingStream) {
        let written = rec.flush_blocking().map_err(|e| format!("{}: {e}", self.temporary.display()));
        let placed = written.and_then(|()| match self.health.error() {
            // Kept already; the file stays where it is, with what it has.
            Some(_) => Ok(()),
            None => std::fs::rename(&self.temporary, &self.path).map_err(|e| {
                format!("cannot rename {} to {}: {e}", self.temporary.display(), self.path.display())
            }),
        });
        if let Err(message) = placed {
            self.health.fail(message);
        }
    }
}

/// An output a rewrite replaces: the old one, the new one's stream and, for a file, what
/// puts it in place.
pub struct Replaced {
    pub old: Output,
    pub new: RecordingStream,
    pub file: Option<FileSwap>,
}

impl Replaced {
    /// Puts a file in place, then lets the old stream go: a file's (finishing the old file,
    /// unlinked by then) at once; a viewer's, told first where the flight went, on a thread
    /// of its own, since a viewer that went away could hold up the flush that dropping a
    /// stream does.
    fn finish(self, note: &Line) {
        match &self.file {
            Some(swap) => swap.put_in_place(&self.new),
            None => {
                let moved = Line {
                    text: format!("{}; the flight goes on in a new recording", note.text),
                    ..note.clone()
                };
                if let Ok(Some(columns)) = text_columns(REWINDS, &[&moved], None) {
                    // The old recording is over: a viewer that cannot take this misses nothing else.
                    let _ = self.old.send(&[columns]);
                }
            }
        }
        if self.old.is_live() {
            let old = self.old;
            std::thread::spawn(move || drop(old));
        }
    }
}

/// A rewrite under way.
pub struct Rewriting {
    handle: std::thread::JoinHandle<()>,
    history_sent: Arc<AtomicBool>,
}

impl Rewriting {
    /// Writes `job` into each replaced output's new stream, then puts the files in place
    /// (after `previous`, so that renames come in order). Errors go to `errors`.
    pub fn start(
        job: Rewrite,
        replaced: Vec<Replaced>,
        previous: Option<Rewriting>,
        note: Line,
        errors: SinkHealth,
    ) -> Self {
        let history_sent = Arc::new(AtomicBool::new(false));
        let sent = history_sent.clone();
        let handle = std::thread::spawn(move || {
            if let Some(previous) = previous {
                previous.join();
            }
            for r in &replaced {
                if let Err(e) = job.write_all(&r.new) {
                    errors.fail(e.to_string());
                }
            }
            sent.store(true, Ordering::Release);
            for r in replaced {
                r.finish(&note);
            }
        });
        Self { handle, history_sent }
    }

    /// Whether the whole recording has gone into the new streams: what the flight logs
    /// from then on comes after it.
    pub fn history_sent(&self) -> bool {
        self.history_sent.load(Ordering::Acquire)
    }

    /// Whether the files are in place too.
    pub fn is_done(&self) -> bool {
        self.handle.is_finished()
    }

    pub fn join(self) {
        // A panic there has nothing to report beyond the errors it kept.
        let _ = self.handle.join();
    }
}
