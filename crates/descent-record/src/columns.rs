//! A [`Track`]'s rows as Rerun columns, ready for `send_columns`: the sample fields' series
//! on both timelines, jet edges and firings, log lines and marks — and, for the flight
//! itself (not an abandoned branch), the deploy criteria's limit lines, the capsule's
//! motion and the jets' plumes. Columns are built once and sent to every output, and they
//! serve both the live stream and a rewritten recording, so the two hold the same rows.

use rerun::{SerializationError, SerializedComponentColumn, TimeColumn};

use super::entities::{LOG, MARKS, STEP_TIMELINE, TIMELINE, jet_entity, jet_series};
use super::track::{Cursor, JetRows, Line, SampleRows, Track};
use descent_core::control::JetId;
use descent_core::sim::Level;

/// Marks are drawn in this colour (RGBA) in the event log.
const MARK_COLOR: u32 = 0x4FC3F7FF;
/// A plume's colour (RGBA).
const PLUME_COLOR: u32 = 0xFF8C1AFF;

/// One entity's rows.
#[derive(Clone, Debug)]
pub struct Columns {
    pub path: String,
    pub times: Vec<TimeColumn>,
    pub components: Vec<SerializedComponentColumn>,
}

/// A deploy criterion drawn as a constant series on the sample times: its entity, the
/// values of one row and their names.
pub struct LimitSeries {
    pub path: &'static str,
    pub row: Vec<f64>,
    pub names: Vec<&'static str>,
}

/// What the flight's own columns add to a branch's.
pub struct FlightExtras<'a> {
    pub limits: &'a [LimitSeries],
    /// Each jet's plume length (m), by jet index.
    pub plume_length_m: [f32; 4],
}

/// How to build the columns of one track: its series' paths (in the track's column order),
/// the prefix of every path (empty for the flight, `/rewind/<n>` for a branch) and, for
/// the flight, its extras.
pub struct TrackColumns<'a> {
    pub series: &'a [&'static str],
    pub prefix: &'a str,
    pub flight: Option<FlightExtras<'a>>,
}

type Built = Result<(), SerializationError>;

impl TrackColumns<'_> {
    /// The columns of `track`'s rows from `from` on (none for what has no new rows).
    pub fn columns(&self, track: &Track, from: &Cursor) -> Result<Vec<Columns>, SerializationError> {
        let mut out = Vec::new();
        self.sample_columns(&track.samples, from.samples, &mut out)?;
        for jet in JetId::ALL {
            let i = jet.index();
            self.jet_columns(jet, &track.jets[i], from.edges[i], from.firings[i], &mut out)?;
        }
        let lines = track.lines.get(from.lines..).unwrap_or_default();
        self.line_columns(lines, &mut out)?;
        Ok(out)
    }

    fn path(&self, path: &str) -> String {
        format!("{}{path}", self.prefix)
    }

    fn sample_columns(&self, samples: &SampleRows, from: usize, out: &mut Vec<Columns>) -> Built {
        let t_ns = samples.t_ns.get(from..).unwrap_or_default();
        if t_ns.is_empty() {
            return Ok(());
        }
        let times = vec![
            duration_column(t_ns),
            TimeColumn::new_sequence(STEP_TIMELINE, samples.steps[from..].iter().copied()),
        ];
        for (path, values) in self.series.iter().zip(&samples.values) {
            let scalars = rerun::Scalars::new(values[from..].iter().copied());
            out.push(self.entity(path, &times, scalars.columns_of_unit_batches()?));
        }
        let Some(extras) = &self.flight else { return Ok(()) };
        for limit in extras.limits {
            let width = limit.row.len();
            let values = rerun::Scalars::new(limit.row.iter().copied().cycle().take(t_ns.len() * width));
            out.push(self.entity(
                limit.path,
                &times,
                values.columns(std::iter::repeat_n(width, t_ns.len()))?,
            ));
        }
        let quaternions = samples.attitude_xyzw[from..].iter().map(|&q| rerun::Quaternion::from_xyzw(q));
        let transform = rerun::Transform3D::update_fields().with_many_quaternion(quaternions);
        out.push(self.entity("/world/capsule", &times, transform.columns_of_unit_batches()?));
        let arrows =
            rerun::Arrows3D::update_fields().with_vectors(samples.velocity_m[from..].iter().copied());
        out.push(self.entity("/world/velocity", &times, arrows.columns_of_unit_batches()?));
        Ok(())
    }

    fn jet_columns(
        &self,
        jet: JetId,
        rows: &JetRows,
        edge: usize,
        firing: usize,
        out: &mut Vec<Columns>,
    ) -> Built {
        let edge_ns = rows.edge_ns.get(edge..).unwrap_or_default();
        if !edge_ns.is_empty() {
            let times = vec![duration_column(edge_ns)];
            let values = rerun::Scalars::new(rows.edge_on[edge..].iter().copied());
            out.push(self.entity(&jet_series(jet, "on"), &times, values.columns_of_unit_batches()?));
            if let Some(extras) = &self.flight {
                let length_m = extras.plume_length_m[jet.index()];
                out.push(self.entity(
                    &plume_path(jet),
                    &times,
                    plume_columns(jet, length_m, &rows.edge_on[edge..])?,
                ));
            }
        }
        let firing_ns = rows.firing_ns.get(firing..).unwrap_or_default();
        if !firing_ns.is_empty() {
            let times = vec![duration_column(firing_ns)];
            let durations = rerun::Scalars::new(rows.firing_duration_s[firing..].iter().copied());
            out.push(self.entity(
                &jet_series(jet, "firing_duration_s"),
                &times,
                durations.columns_of_unit_batches()?,
            ));
            let impulses = rerun::Scalars::new(rows.firing_impulse_n_s[firing..].iter().copied());
            out.push(self.entity(
                &jet_series(jet, "firing_impulse_n_s"),
                &times,
                impulses.columns_of_unit_batches()?,
            ));
        }
        Ok(())
    }

    fn line_columns(&self, lines: &[Line], out: &mut Vec<Columns>) -> Built {
        let (marks, log): (Vec<&Line>, Vec<&Line>) = lines.iter().partition(|line| line.mark);
        for (path, lines, color) in [(LOG, log, None), (MARKS, marks, Some(MARK_COLOR))] {
            if let Some(columns) = text_columns(&self.path(path), &lines, color)? {
                out.push(columns);
            }
        }
        Ok(())
    }

    fn entity(
        &self,
        path: &str,
        times: &[TimeColumn],
        components: impl IntoIterator<Item = SerializedComponentColumn>,
    ) -> Columns {
        Columns { path: self.path(path), times: times.to_vec(), components: components.into_iter().collect() }
    }
}

/// Log lines at `path` (None when there are none), drawn in `color` if given.
pub fn text_columns(
    path: &str,
    lines: &[&Line],
    color: Option<u32>,
) -> Result<Option<Columns>, SerializationError> {
    if lines.is_empty() {
        return Ok(None);
    }
    let t_ns: Vec<i64> = lines.iter().map(|line| line.t_ns).collect();
    let mut text = rerun::TextLog::update_fields()
        .with_many_text(lines.iter().map(|line| line.text.as_str()))
        .with_many_level(lines.iter().map(|line| level(line.level)));
    if let Some(color) = color {
        text = text.with_many_color(std::iter::repeat_n(rerun::Color::from_u32(color), lines.len()));
    }
    let components = text.columns_of_unit_batches()?.collect();
    Ok(Some(Columns { path: path.to_string(), times: vec![duration_column(&t_ns)], components }))
}

fn level(level: Level) -> &'static str {
    match level {
        Level::Info => rerun::TextLogLevel::INFO,
        Level::Warning => rerun::TextLogLevel::WARN,
        Level::Error => rerun::TextLogLevel::ERROR,
    }
}

/// A jet's plume in the 3-D view.
pub fn plume_path(jet: JetId) -> String {
    format!("/world/capsule/plume/{}", jet_entity(jet))
}

/// One row per edge: an arrow while the jet fires, none (an empty row) once it stops.
fn plume_columns(
    jet: JetId,
    length_m: f32,
    edge_on: &[f64],
) -> Result<impl Iterator<Item = SerializedComponentColumn>, SerializationError> {
    let lengths: Vec<usize> = edge_on.iter().map(|&on| usize::from(on > 0.5)).collect();
    let firing = lengths.iter().sum::<usize>();
    let (origin, direction) = plume_geometry(jet);
    rerun::Arrows3D::update_fields()
        .with_vectors(std::iter::repeat_n(direction.map(|d| d * length_m), firing))
        .with_origins(std::iter::repeat_n(origin, firing))
        .with_colors(std::iter::repeat_n(PLUME_COLOR, firing))
        .with_labels(std::iter::repeat_n(jet.name(), firing))
        .columns(lengths)
}

/// Body-frame origin and exhaust direction of each jet's plume (illustrative placement:
/// roll jets tangential on the rim, transverse jets on the back cover).
fn plume_geometry(jet: JetId) -> ([f32; 3], [f32; 3]) {
    match jet {
        JetId::RollPlus => ([-0.3, 0.0, 1.0], [0.0, 1.0, 0.0]),
        JetId::RollMinus => ([-0.3, 0.0, 1.0], [0.0, -1.0, 0.0]),
        JetId::TransversePlus => ([-1.5, 0.0, 0.3], [0.0, 0.0, 1.0]),
        JetId::TransverseMinus => ([-1.5, 0.0, -0.3], [0.0, 0.0, -1.0]),
    }
}

pub fn duration_column(times_ns: &[i64]) -> TimeColumn {
    TimeColumn::new_duration_nanos(TIMELINE, times_ns.iter().copied())
}
