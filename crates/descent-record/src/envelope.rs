//! A campaign's envelope as one Rerun recording: the percentile bands of |α|(t) and
//! ω_x(t) over all its runs, the deploy criteria, and the worst runs overlaid under
//! `/runs/<index>/…`, in two time series views.

use std::path::Path;

use rerun::blueprint::components::{Corner2D, PanelState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, SelectionPanel, TimePanel, TimeSeriesView, Vertical,
};
use rerun::external::re_sdk_types::blueprint::archetypes::PlotLegend;
use rerun::{RecordingStreamBuilder, TimeColumn};

use super::blueprint::{ViewProperties, view_path};
use super::entities::{APPLICATION_ID, TIMELINE};
use super::streams::RerunError;

/// One line of the envelope: values at times, under an entity path, with a name and colour.
pub struct Line<'a> {
    pub path: String,
    pub name: String,
    pub times_ns: &'a [i64],
    pub values: &'a [f64],
    pub color: [u8; 4],
    pub width: f32,
}

/// What the recording holds: the lines of each view and the criteria drawn across them.
pub struct EnvelopeRecording<'a> {
    /// The recording's name in the viewer.
    pub name: String,
    pub alpha: Vec<Line<'a>>,
    pub omega_x: Vec<Line<'a>>,
    pub alpha_max_rad: f64,
    pub omega_x_max_rad_s: f64,
}

/// The criteria's lines: α_max in α's view, ±ω_max in ω_x's.
const ALPHA_LIMIT: &str = "/criteria/alpha_max_rad";
const OMEGA_X_LIMITS: [&str; 2] = ["/criteria/omega_x_max_rad_s", "/criteria/minus_omega_x_max_rad_s"];
const LIMIT_COLOR: [u8; 4] = [230, 60, 60, 255];

/// Writes the recording to `path` (creating its folder), flushed and closed when this returns.
pub fn write(path: &Path, envelope: &EnvelopeRecording) -> Result<(), RerunError> {
    if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder)
            .map_err(|source| RerunError::Folder { path: folder.to_path_buf(), source })?;
    }
    let failed =
        |e: &dyn std::fmt::Display| RerunError::File { path: path.to_path_buf(), message: e.to_string() };
    let rec = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_name(envelope.name.clone())
        .save(path)
        .map_err(|e| failed(&e))?;
    rec.set_log_time_enabled(false);
    let end_ns =
        envelope.alpha.iter().chain(&envelope.omega_x).filter_map(|l| l.times_ns.last()).max().copied();
    let limits = [
        (ALPHA_LIMIT, "alpha max", envelope.alpha_max_rad),
        (OMEGA_X_LIMITS[0], "+omega_x max", envelope.omega_x_max_rad_s),
        (OMEGA_X_LIMITS[1], "-omega_x max", -envelope.omega_x_max_rad_s),
    ];
    let ends = [0, end_ns.unwrap_or(0)];
    for line in envelope.alpha.iter().chain(&envelope.omega_x) {
        log_line(&rec, line).map_err(|e| failed(&e))?;
    }
    for (path, name, value) in limits {
        let line = Line {
            path: path.into(),
            name: name.into(),
            times_ns: &ends,
            values: &[value, value],
            color: LIMIT_COLOR,
            width: 1.0,
        };
        log_line(&rec, &line).map_err(|e| failed(&e))?;
    }
    let (blueprint, properties) = layout(envelope);
    super::blueprint::send(&rec, &blueprint, &properties, rerun::blueprint::BlueprintActivation::default())
        .map_err(|e| failed(&e))?;
    rec.flush_blocking().map_err(|e| failed(&e))?;
    drop(rec);
    Ok(())
}

fn log_line(rec: &rerun::RecordingStream, line: &Line) -> Result<(), Box<dyn std::error::Error>> {
    rec.log_static(
        line.path.as_str(),
        &rerun::SeriesLines::new()
            .with_names([line.name.as_str()])
            .with_colors([line.color])
            .with_widths([line.width]),
    )?;
    let times = [TimeColumn::new_duration_nanos(TIMELINE, line.times_ns.iter().copied())];
    let scalars = rerun::Scalars::new(line.values.iter().copied());
    rec.send_columns(line.path.as_str(), times, scalars.columns_of_unit_batches()?)?;
    Ok(())
}

/// Two views, |α| above ω_x, each over the whole campaign's time and naming its lines.
fn layout(envelope: &EnvelopeRecording) -> (Blueprint, ViewProperties) {
    let mut properties = ViewProperties::default();
    let mut view = |name: &str, lines: &[Line], limits: &[&str]| -> ContainerLike {
        let contents = lines.iter().map(|l| l.path.clone()).chain(limits.iter().map(|l| l.to_string()));
        let view: ContainerLike = TimeSeriesView::new(name)
            .with_origin("/")
            .with_contents(contents.map(|e| format!("+ {e}")))
            .into();
        if let Some(path) = view_path(&view) {
            super::layout::show_whole_flight(&mut properties, &path);
            properties.add(&path, &PlotLegend::new().with_corner(Corner2D::RightTop));
        }
        view
    };
    let alpha = view("|alpha| (rad) over the campaign", &envelope.alpha, &[ALPHA_LIMIT]);
    let omega_x = view("omega_x (rad/s) over the campaign", &envelope.omega_x, &OMEGA_X_LIMITS);
    let blueprint = Blueprint::new(Vertical::new([alpha, omega_x]))
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_state(PanelState::Collapsed).with_timeline(TIMELINE));
    (blueprint, properties)
}
