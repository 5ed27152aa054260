//! A Rerun recording of a run (.rrd file and/or a live viewer): time series on a
//! `sim_time` duration timeline (and a `step` sequence), jet edges and firings at their
//! exact times, a 3-D view of the capsule, the event log, the scenario and the summary,
//! and a default layout. The recorder keeps what the run reports as columns ([`Track`])
//! and sends them as columns (`send_columns`, a fraction of one `log` call per value).
//!
//! A console rewind abandons what was recorded after the time it goes back to. Rerun can
//! neither delete nor range-clear data, so the recorder writes the recording again, as a
//! new recording (of a new id): the flight up to the rewind, every abandoned branch under
//! `/rewind/<n>` and an event per rewind ([`super::rewrite`]). The file is written beside
//! the target and renamed over it; a live viewer is sent the new recording, which it
//! selects as it arrives. The flight then streams on into both.

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};

use super::columns::{Columns, text_columns};
use super::rewrite::{Branch, FileSwap, Replaced, Rewrite, Rewriting, Shape};
use super::rrd_file::SinkHealth;
use super::streams::{Identity, Output, Place, beside, open_outputs};
use super::track::{Cursor, Line, Track};
use super::{Recorder, statics};
use descent_core::integrate::seconds;
use descent_core::sim::{Command, Firing, JetEdge, Level, LogEntry, Observer, Sample, Summary};
use descent_scenario::Scenario;

pub use super::entities::{
    ALPHA_LIMIT, APPLICATION_ID, MARKS, OMEGA_X_LIMIT, REWIND_ROOT, REWINDS, STEP_TIMELINE, TIMELINE, branch,
    jet_entity,
};
pub use super::streams::{RerunError, RerunTarget, connect_url};

/// Samples gathered before they are sent as columns.
const BATCH_SAMPLES: usize = 2048;
/// Wall time between two flushes of the gathered series to the file: a run killed hard
/// loses at most this much.
const FLUSH_EVERY: std::time::Duration = std::time::Duration::from_secs(1);
/// Rows (samples, edges, firings, log lines; the flight's and the branches') kept for
/// rewinds, about 200 bytes a sample: 2^18 is some 50 MB, a whole flight (about 156 s)
/// sampled at every 1 ms step, or some 15 sampled every 10 ms. Past it the recorder stops
/// keeping, and a later rewind cannot set its branch apart (its event says so).
pub const KEEP_AT_MOST_ROWS: usize = 1 << 18;

/// The value of `RERUN` when it turns the SDK off (`off`, `0`, `false`, `no`).
pub fn disabled_by_env() -> Option<String> {
    std::env::var("RERUN")
        .ok()
        .filter(|value| matches!(value.to_ascii_lowercase().as_str(), "off" | "0" | "false" | "no"))
}

/// A recording in progress.
pub struct RerunRecorder {
    outputs: Vec<Output>,
    identity: Identity,
    shape: Arc<Shape>,
    /// The flight so far, and how much of it the outputs have.
    track: Track,
    sent: Cursor,
    branches: Vec<Arc<Branch>>,
    /// One line per rewind, at the time it went back to.
    rewinds: Vec<Line>,
    /// Documents attached so far (name, text).
    documents: Vec<(String, String)>,
    /// The latest rewrite, while it may still be under way.
    rewriting: Option<Rewriting>,
    /// The errors of rewrites (their threads keep them here).
    rewrite_errors: SinkHealth,
    /// Whether the flight is still kept (under `keep_at_most_rows`).
    keeping: bool,
    keep_at_most_rows: usize,
    error: Option<String>,
    last_flush: std::time::Instant,
    /// Where the file goes, for messages.
    pub path: Option<PathBuf>,
    /// What the external law logged, by name: its ticks and values (sent at the end under
    /// `/law/<name>`; a flight with an external law is never rewound).
    law: std::collections::BTreeMap<String, (Vec<i64>, Vec<f64>)>,
}

impl RerunRecorder {
    /// Opens the recording (creating the file's folder), and logs what does not change: the
    /// layout, the scenario, the capsule's shape and the series styles.
    pub fn start(scenario: &Scenario, target: &RerunTarget) -> Result<Self, RerunError> {
        if let Some(value) = disabled_by_env() {
            return Err(RerunError::Disabled(value));
        }
        let identity = Identity::new(format!("descent {}", scenario.config.name));
        let outputs = open_outputs(target, &identity)?;
        let shape = Shape::new(scenario);
        for output in &outputs {
            shape.log_static(&output.rec, &[], &[])?;
        }
        Ok(Self {
            outputs,
            identity,
            track: Track::new(shape.series.len()),
            shape: Arc::new(shape),
            sent: Cursor::default(),
            branches: Vec::new(),
            rewinds: Vec::new(),
            documents: Vec::new(),
            rewriting: None,
            rewrite_errors: SinkHealth::default(),
            keeping: target.rewindable,
            keep_at_most_rows: KEEP_AT_MOST_ROWS,
            error: None,
            last_flush: std::time::Instant::now(),
            path: target.path.clone(),
            law: std::collections::BTreeMap::new(),
        })
    }

    fn keep_error<T>(&mut self, result: Result<T, impl std::fmt::Display>) {
        if let Err(e) = result {
            self.error.get_or_insert_with(|| e.to_string());
        }
    }

    /// Whether a rewrite is still sending the recording into the new streams: what the
    /// flight logs meanwhile waits, so that it comes after (at equal times, the viewer shows
    /// the row logged last).
    fn history_pending(&self) -> bool {
        self.rewriting.as_ref().is_some_and(|r| !r.history_sent())
    }

    /// Waits for the latest rewrite to be over (before the end, or before sending what
    /// cannot wait).
    fn await_rewrite(&mut self) {
        if let Some(rewriting) = self.rewriting.take() {
            rewriting.join();
        }
    }

    /// Sends what the outputs do not have yet.
    fn send_pending(&mut self) {
        if self.history_pending() {
            return;
        }
        let columns = match self.shape.columns(&self.track, &self.sent, None) {
            Ok(columns) => columns,
            Err(e) => return self.keep_error(Err::<(), _>(e)),
        };
        self.send(&columns);
        self.sent = self.track.end();
        if !self.keeping {
            self.track.forget(&self.sent);
            self.sent = Cursor::default();
        }
    }

    fn send(&mut self, columns: &[Columns]) {
        let sent: Vec<_> = self.outputs.iter().map(|o| o.send(columns)).collect();
        sent.into_iter().for_each(|r| self.keep_error(r));
    }

    /// Sends what is pending and has the file written out (every second of wall time; a
    /// viewer takes its data as it comes). Not while a rewrite is under way: the flush would
    /// wait for the whole recording to be written.
    fn flush_to_file(&mut self) {
        self.last_flush = std::time::Instant::now();
        if self.rewriting.as_ref().is_some_and(|r| !r.is_done()) {
            return;
        }
        self.await_rewrite();
        self.send_pending();
        let flushed: Vec<_> = self.outputs.iter().filter(|o| !o.is_live()).map(Output::flush).collect();
        flushed.into_iter().for_each(|r| self.keep_error(r));
    }

    /// Stops keeping the flight once it is over the bound (a very long or finely sampled
    /// flight): memory stays bounded, and rewinds from then on cannot rewrite.
    fn check_bound(&mut self) {
        let rows = self.track.rows() + self.branches.iter().map(|b| b.track.rows()).sum::<usize>();
        if self.keeping && rows > self.keep_at_most_rows {
            self.keeping = false;
            self.branches.clear();
        }
    }

    /// A mark's log line came just before (the sim logs a command, then reports it), and
    /// nothing is sent in between: it goes to the marks instead of the log.
    fn mark(&mut self, t_ns: i64, command: &Command) {
        let unsent = self.track.lines.len() > self.sent.lines;
        match self.track.lines.last_mut() {
            Some(line) if unsent && line.t_ns == t_ns => line.mark = true,
            _ => self.track.lines.push(Line {
                t_ns,
                level: Level::Info,
                text: format!("operator: {}", command.describe()),
                mark: true,
            }),
        }
    }

    /// Writes the recording again as a new recording, into a new stream for each output
    /// (see the module docs); the old streams end once the new ones are complete. An
    /// output that cannot be replaced stays as it was, with the error kept (the flight
    /// driver then stops the flight).
    fn rewrite(&mut self, number: usize, note: &Line) {
        self.identity = self
            .identity
            .next(format!("descent {} (after rewind {number})", self.shape.scenario.config.name));
        let mut replaced = Vec::new();
        for old in std::mem::take(&mut self.outputs) {
            match self.replacement(&old.place, number) {
                Ok((output, file)) => {
                    replaced.push(Replaced { old, new: output.rec.clone(), file });
                    self.outputs.push(output);
                }
                Err(e) => {
                    self.error.get_or_insert_with(|| e.to_string());
                    self.outputs.push(old);
                }
            }
        }
        let job = Rewrite {
            shape: self.shape.clone(),
            flight: self.track.clone(),
            branches: self.branches.clone(),
            rewinds: self.rewinds.clone(),
            documents: self.documents.clone(),
        };
        let previous = self.rewriting.take();
        self.rewriting =
            Some(Rewriting::start(job, replaced, previous, note.clone(), self.rewrite_errors.clone()));
        self.sent = self.track.end();
    }

    /// A new stream to `place`; a file's writes beside the target until it is in place.
    fn replacement(&self, place: &Place, number: usize) -> Result<(Output, Option<FileSwap>), RerunError> {
        match place {
            Place::Live { url } => Ok((self.identity.live(url)?, None)),
            Place::File { path, .. } => {
                let temporary = beside(path, number);
                let (output, health) = self.identity.file_beside(&temporary, path)?;
                Ok((output, Some(FileSwap { health, temporary, path: path.clone() })))
            }
        }
    }

    /// Where a rewind cannot rewrite (the flight was not kept): the event says what the
    /// recording then holds.
    fn note_unkept_rewind(&mut self, line: Line) {
        self.await_rewrite();
        self.send_pending();
        match text_columns(REWINDS, &[&line], None) {
            Ok(columns) => self.send(&columns.into_iter().collect::<Vec<_>>()),
            Err(e) => self.keep_error(Err::<(), _>(e)),
        }
    }
}

/// The capsule's attitude in the world frame (x downrange, z up): the velocity is at the
/// flight-path angle γ below the horizon; the symmetry axis is tilted from it by α, in the
/// plane set by the aerodynamic roll angle φ = θ + π/2.
pub fn attitude_quaternion(flight_path_rad: f64, alpha_rad: f64, phase_rad: f64) -> UnitQuaternion<f64> {
    let roll_angle_rad = phase_rad + std::f64::consts::FRAC_PI_2;
    let velocity_frame = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -flight_path_rad);
    let roll = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), roll_angle_rad);
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), alpha_rad);
    velocity_frame * roll * tilt
}

fn xyzw(q: UnitQuaternion<f64>) -> [f32; 4] {
    let c = q.coords;
    [c.x as f32, c.y as f32, c.z as f32, c.w as f32]
}

/// The rewind's event: where the flight went back, and where what it abandoned is (or,
/// when the flight was over the bound of `over_rows` and not kept, that it is not apart).
fn rewind_line(number: usize, from_ns: i64, to_ns: i64, over_rows: Option<usize>) -> Line {
    let (from_s, to_s) = (seconds(from_ns), seconds(to_ns));
    let back = format!("rewind {number}: back from {from_s:.2} s to {to_s:.2} s");
    let text = match over_rows {
        None => format!("{back}; the abandoned branch is under {}", branch(number)),
        Some(rows) => format!(
            "{back}; the recording was too long to keep (over {rows} rows), so after {to_s:.2} s its \
             series hold the abandoned branch as well"
        ),
    };
    Line { t_ns: to_ns, level: Level::Warning, text, mark: false }
}

impl Observer for RerunRecorder {
    fn sample(&mut self, sample: &Sample) {
        let rows = &mut self.track.samples;
        for (series, column) in self.shape.series.iter().zip(&mut rows.values) {
            // A value that does not exist (n/a) is a NaN: the viewer draws a gap.
            column.push((series.read)(sample).unwrap_or(f64::NAN));
        }
        rows.t_ns.push(sample.t_ns);
        rows.steps.push(sample.step as i64);
        let x = &sample.state;
        // The rigid body's real orientation (its coning); the paper model's α and θ otherwise.
        let attitude = match &sample.body {
            Some(body) => {
                let [w, i, j, k] = body.local_attitude;
                UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, i, j, k))
            }
            None => attitude_quaternion(x.flight_path_rad, x.alpha_rad, x.phase_rad),
        };
        rows.attitude_xyzw.push(xyzw(attitude));
        // The velocity as a 3 m arrow along the flight path.
        let (sin_gamma, cos_gamma) = x.flight_path_rad.sin_cos();
        rows.velocity_m.push([3.0 * cos_gamma as f32, 0.0, 3.0 * sin_gamma as f32]);
        self.check_bound();
        if self.track.pending_samples(&self.sent) >= BATCH_SAMPLES {
            self.send_pending();
        }
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.flush_to_file();
        }
    }

    fn jet_edge(&mut self, edge: &JetEdge) {
        let rows = &mut self.track.jets[edge.jet.index()];
        rows.edge_ns.push(edge.t_ns);
        rows.edge_on.push(if edge.on { 1.0 } else { 0.0 });
    }

    fn firing(&mut self, firing: &Firing) {
        let Some(duration_ns) = firing.duration_ns else { return };
        let rows = &mut self.track.jets[firing.jet.index()];
        rows.firing_ns.push(firing.t_ns);
        rows.firing_duration_s.push(seconds(duration_ns));
        rows.firing_impulse_n_s.push(firing.impulse_n_s().unwrap_or_default());
    }

    fn log(&mut self, entry: &LogEntry) {
        let line = Line { t_ns: entry.t_ns, level: entry.level, text: entry.text.clone(), mark: false };
        self.track.lines.push(line);
    }

    /// Warnings and cautions, raised, acknowledged and cleared, are lines of the log
    /// (advisories are the engine's own log lines already).
    fn alarm(&mut self, t_ns: i64, alarm: &descent_core::sim::Alarm, change: descent_core::sim::AlarmChange) {
        use descent_core::sim::{AlarmChange, AlarmClass};
        let (level, class) = match alarm.class {
            AlarmClass::Warning => (Level::Error, "WARNING"),
            AlarmClass::Caution => (Level::Warning, "CAUTION"),
            AlarmClass::Advisory => return,
        };
        let what = match change {
            AlarmChange::Raised => "",
            AlarmChange::Acknowledged => " acknowledged",
            AlarmChange::Cleared => " cleared",
        };
        let text = format!("{class}{what}: {}", alarm.text);
        self.track.lines.push(Line { t_ns, level, text, mark: false });
    }

    fn command(&mut self, t_ns: i64, command: &Command) {
        if matches!(command, Command::Mark { .. }) {
            self.mark(t_ns, command);
        }
    }

    fn law(&mut self, t_ns: i64, reply: &descent_core::control::external::LawReply) {
        for (name, value) in &reply.log {
            let (times, values) = self.law.entry(name.clone()).or_default();
            times.push(t_ns);
            values.push(*value);
        }
    }
}

impl RerunRecorder {
    /// The external law's logged values as series under `/law/<name>`.
    fn send_law_series(&mut self) {
        let law = std::mem::take(&mut self.law);
        let mut columns = Vec::new();
        for (name, (times, values)) in &law {
            let scalars = rerun::Scalars::new(values.iter().copied());
            match scalars.columns_of_unit_batches() {
                Ok(components) => columns.push(super::columns::Columns {
                    path: format!("/law/{name}"),
                    times: vec![super::columns::duration_column(times)],
                    components: components.collect(),
                }),
                Err(e) => {
                    self.error.get_or_insert(e.to_string());
                }
            }
        }
        for output in &self.outputs {
            let sent = output.send(&columns);
            if let Err(e) = sent {
                self.error.get_or_insert(e.to_string());
            }
        }
    }
}

impl Recorder for RerunRecorder {
    fn error(&self) -> Option<String> {
        let file = self.outputs.iter().find_map(Output::file_error);
        file.or_else(|| self.rewrite_errors.error()).or_else(|| self.error.clone())
    }

    /// A static text document at `/<name>` (the journal goes to `/journal`).
    fn attach_document(&mut self, name: &str, text: &str) {
        // After the rewrite's own copy of the documents, so this one is the latest.
        self.await_rewrite();
        self.documents.retain(|(kept, _)| kept != name);
        self.documents.push((name.to_string(), text.to_string()));
        let logged: Vec<_> = self.outputs.iter().map(|o| statics::log_document(&o.rec, name, text)).collect();
        logged.into_iter().for_each(|r| self.keep_error(r));
    }

    /// The flight before `to_ns` stays; what came after goes to branch `number`, and the
    /// recording is written again (see the module docs).
    fn rewind(&mut self, number: usize, from_ns: i64, to_ns: i64) {
        let line = rewind_line(number, from_ns, to_ns, (!self.keeping).then_some(self.keep_at_most_rows));
        if !self.keeping {
            return self.note_unkept_rewind(line);
        }
        let abandoned = self.track.split_after(to_ns);
        self.branches.push(Arc::new(Branch { number, track: abandoned }));
        self.rewinds.push(line.clone());
        self.rewrite(number, &line);
        self.last_flush = std::time::Instant::now();
    }

    fn finish(&mut self, summary: &Summary) -> std::io::Result<()> {
        self.await_rewrite();
        self.send_pending();
        self.send_law_series();
        for output in std::mem::take(&mut self.outputs) {
            let logged = statics::log_summary(&output.rec, summary);
            self.keep_error(logged);
            // A live viewer that went away must not hang the end of the run.
            let flushed = output.flush();
            self.keep_error(flushed);
            if let Some(message) = output.file_error() {
                self.error.get_or_insert(message);
            }
            // Dropping the last handle writes the file's footer (its index).
            drop(output);
        }
        let rewrite_error = self.rewrite_errors.error();
        match rewrite_error.or_else(|| self.error.take()) {
            Some(message) => Err(std::io::Error::other(format!("recording: {message}"))),
            None => Ok(()),
        }
    }
}

impl Drop for RerunRecorder {
    /// A recording abandoned without `finish` (an error path) still gets its data and footer.
    fn drop(&mut self) {
        self.await_rewrite();
        self.send_pending();
        for output in std::mem::take(&mut self.outputs) {
            let _ = output.flush();
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn attitude_at_zero_alpha_points_the_axis_along_the_velocity() {
        let gamma = -0.17;
        let q = attitude_quaternion(gamma, 0.0, 1.234);
        let axis = q * Vector3::x();
        let velocity = Vector3::new(gamma.cos(), 0.0, gamma.sin());
        assert!((axis - velocity).norm() < 1e-12);
    }

    #[test]
    fn attitude_tilts_the_axis_by_alpha() {
        let (gamma, alpha) = (-0.3, 0.32);
        for phase in [0.0, 0.7, 2.0, -1.0] {
            let axis = attitude_quaternion(gamma, alpha, phase) * Vector3::x();
            let velocity = Vector3::new(gamma.cos(), 0.0, gamma.sin());
            assert!((axis.dot(&velocity).acos() - alpha).abs() < 1e-12);
        }
    }

    /// Entity path → text lines of every text log on the timeline in the file at `path`.
    fn text_logs(path: &Path) -> std::collections::BTreeMap<String, Vec<String>> {
        use rerun::external::re_log_encoding::DecoderApp;
        let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
        let text = rerun::TextLog::descriptor_text().component;
        let mut logs = std::collections::BTreeMap::<String, Vec<String>>::new();
        for message in DecoderApp::decode_lazy(file) {
            let rerun::log::LogMsg::ArrowMsg(_, arrow) = message.unwrap() else { continue };
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).unwrap();
            let lines = chunk.iter_slices::<String>(text).flatten().map(|s| s.to_string());
            logs.entry(chunk.entity_path().to_string()).or_default().extend(lines);
        }
        logs
    }

    /// Past its bound the recorder keeps only what it has not sent; a rewind then cannot
    /// set the branch apart, and its event says so.
    #[test]
    fn a_flight_too_long_to_keep_is_rewound_with_an_event_that_says_so() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("long.rrd");
        let scenario = descent_scenario::load("bakry2022", &[]).unwrap();
        let target = RerunTarget { path: Some(path.clone()), rewindable: true, ..RerunTarget::default() };
        let mut recorder = RerunRecorder::start(&scenario, &target).unwrap();
        recorder.keep_at_most_rows = 50;
        let mut sim = descent_core::sim::AnySim::new(scenario);
        sim.advance_to(descent_core::integrate::ticks(8.0), &mut recorder);
        assert!(!recorder.keeping, "80 samples are over the bound of 50 rows");
        recorder.rewind(1, sim.t_ns(), descent_core::integrate::ticks(5.0));
        assert_eq!(recorder.track.rows(), 0, "all sent, nothing kept");
        assert!(recorder.branches.is_empty());
        recorder.finish(&sim.summary()).unwrap();
        let logs = text_logs(&path);
        let rewinds = &logs[REWINDS];
        assert_eq!(rewinds.len(), 1, "{rewinds:?}");
        assert!(
            rewinds[0].contains("back from 8.00 s to 5.00 s") && rewinds[0].contains("too long"),
            "{rewinds:?}"
        );
        assert!(!logs.keys().any(|e| e.starts_with(REWIND_ROOT)), "{logs:?}");
    }
}
