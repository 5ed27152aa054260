//! The layout (blueprint) a recording opens with, and the view properties it needs: the
//! flight's time series in tabs, each over the whole flight, the capsule, the event log and
//! the documents. The views name their entities one by one, so the abandoned branches
//! under `/rewind/<n>` are in none of them; a recording with branches gets a tab group of
//! its own that sets each branch's α and ω_x beside the final flight's.

use rerun::EntityPath;
use rerun::blueprint::components::{Corner2D, PanelState, VisibleTimeRange};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Tabs, TextDocumentView,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::external::re_sdk_types::blueprint::archetypes::{PlotLegend, TimeAxis, VisibleTimeRanges};

use super::blueprint::{ViewProperties, view_path};
use super::entities::{
    ALPHA, ALPHA_LIMIT, LOG, OMEGA_X, OMEGA_X_LIMIT, REWIND_ROOT, REWINDS, STEP_TIMELINE, TIMELINE, branch,
    jet_series,
};
use descent_core::control::JetId;

/// Row shares of the left column (trajectory, attitude, jets, validity, control): α and ω_x,
/// what a rehearsal watches, get twice the height.
const ROW_SHARES: [f32; 5] = [1.0, 2.0, 1.0, 1.0, 1.0];

/// Builds time series views, each showing the whole flight.
#[derive(Default)]
struct Views {
    properties: ViewProperties,
}

impl Views {
    /// A time series view of `entities` (each one exactly, nothing under it).
    fn series(
        &mut self,
        name: &str,
        origin: &str,
        entities: &[String],
        legend: Option<Corner2D>,
    ) -> ContainerLike {
        let view: ContainerLike = TimeSeriesView::new(name)
            .with_origin(origin)
            .with_contents(entities.iter().map(|e| format!("+ {e}")))
            .into();
        if let Some(path) = view_path(&view) {
            show_whole_flight(&mut self.properties, &path);
            if let Some(corner) = legend {
                self.properties.add(&path, &PlotLegend::new().with_corner(corner));
            }
        }
        view
    }

    fn plain(&mut self, name: &str, entities: &[&str]) -> ContainerLike {
        self.series(name, "/", &owned(entities), None)
    }
}

fn owned(entities: &[&str]) -> Vec<String> {
    entities.iter().map(|e| e.to_string()).collect()
}

/// The layout a recording opens with: time series grouped in tabs on the left (one
/// quantity per view, so scales do not clash), each showing the whole flight, α and ω_x
/// larger and with the deploy criteria; the capsule, the event log (with the operator's
/// marks and the rewinds) and the documents on the right, and with `branches` (the numbers
/// of the rewinds so far) the rewinds' tabs beside the documents; the side panels and the
/// time panel collapsed to leave the plots the room; the time cursor follows the newest data.
pub fn default_blueprint(branches: &[usize]) -> (Blueprint, ViewProperties) {
    let mut views = Views::default();
    let left = Vertical::new([
        trajectory(&mut views),
        attitude(&mut views),
        views.series("Jets on/off", "/jets", &per_jet("on"), None),
        validity(&mut views),
        control(&mut views),
    ])
    .with_row_shares(ROW_SHARES);
    let mut documents = vec![
        TextDocumentView::new("Summary").with_origin("/summary").into(),
        TextDocumentView::new("Scenario").with_origin("/scenario").into(),
        TextDocumentView::new("Journal").with_origin("/journal").into(),
    ];
    documents.extend(rewinds(&mut views, branches));
    let right = Vertical::new([
        rerun::blueprint::Spatial3DView::new("Capsule").with_origin("/world").into(),
        TextLogView::new("Events")
            .with_origin("/")
            .with_contents([format!("+ {LOG}"), "+ /events/**".into()])
            .into(),
        Tabs::new(documents).into(),
    ]);
    let layout = Blueprint::new(Horizontal::new([left.into(), right.into()]))
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_state(PanelState::Collapsed)
                .with_timeline(TIMELINE)
                .with_play_state(rerun::blueprint::components::PlayState::Following),
        );
    (layout, views.properties)
}

fn per_jet(leaf: &str) -> Vec<String> {
    JetId::ALL.map(|jet| jet_series(jet, leaf)).to_vec()
}

fn trajectory(views: &mut Views) -> ContainerLike {
    Tabs::new([
        views.plain("Altitude (m)", &["/trajectory/altitude_m"]),
        views.plain("Speed (m/s)", &["/trajectory/velocity_m_s"]),
        views.plain("Dynamic pressure (Pa)", &["/trajectory/dynamic_pressure_pa"]),
        views.plain("Mach", &["/trajectory/mach"]),
        views.plain("Flight-path angle (rad)", &["/trajectory/flight_path_angle_rad"]),
    ])
    .into()
}

fn attitude(views: &mut Views) -> ContainerLike {
    // α and ω_x converge towards the bottom right: their legends go top right.
    let legend = Some(Corner2D::RightTop);
    Horizontal::new([
        views.series("alpha (rad)", "/", &owned(&[ALPHA, "/attitude/alpha_avg_rad", ALPHA_LIMIT]), legend),
        views.series(
            "omega_x (rad/s)",
            "/",
            &owned(&[OMEGA_X, "/attitude/omega_x_avg_rad_s", OMEGA_X_LIMIT]),
            legend,
        ),
    ])
    .into()
}

fn validity(views: &mut Views) -> ContainerLike {
    Tabs::new([
        views.plain("k_alpha and its bound", &["/validity/k_alpha", "/validity/k_alpha_bound"]),
        views.plain(
            "Phase rate vs eps*K (rad/s)",
            &["/validity/phase_rate_rad_s", "/validity/decay_limit_rad_s"],
        ),
        views.plain("k_omega", &["/validity/k_omega"]),
        views.plain("theta (rad)", &["/attitude/theta_rad"]),
    ])
    .into()
}

fn control(views: &mut Views) -> ContainerLike {
    Tabs::new([
        views.plain("Roll torque (N*m)", &["/control/torque/roll_cmd_n_m", "/control/torque/roll_n_m"]),
        views.plain(
            "Transverse torque (N*m)",
            &["/control/torque/transverse_cmd_n_m", "/control/torque/transverse_n_m"],
        ),
        views.plain("Propellant used (kg)", &["/control/propellant_kg"]),
        views.series("Firing durations (s)", "/jets", &per_jet("firing_duration_s"), None),
    ])
    .into()
}

/// With branches: α and ω_x of the final flight and of every abandoned branch, and the
/// branches' own event logs beside the rewinds. Apart from the flight's views, so these
/// never mix two flights on one line.
fn rewinds(views: &mut Views, branches: &[usize]) -> Vec<ContainerLike> {
    if branches.is_empty() {
        return Vec::new();
    }
    let beside = |series: &str| -> Vec<String> {
        std::iter::once(series.to_string())
            .chain(branches.iter().map(|&n| format!("{}{series}", branch(n))))
            .collect()
    };
    let legend = Some(Corner2D::RightTop);
    vec![
        views.series("Rewinds: alpha (rad)", "/", &beside(ALPHA), legend),
        views.series("Rewinds: omega_x (rad/s)", "/", &beside(OMEGA_X), legend),
        TextLogView::new("Rewinds: abandoned events")
            .with_origin("/")
            .with_contents([format!("+ {REWINDS}"), format!("+ {REWIND_ROOT}/**")])
            .into(),
    ]
}

/// Makes a time series view show the whole flight on both timelines: its time axis spans
/// the recording from start to end, and it queries all the data. (Without this the viewer
/// shows the cursor ± 30 s for any flight over a minute, and α's convergence is off screen.)
pub(crate) fn show_whole_flight(properties: &mut ViewProperties, view: &EntityPath) {
    let everything = rerun::datatypes::TimeRange::EVERYTHING;
    properties.add(view, &TimeAxis::new().with_view_range(everything));
    let ranges = [TIMELINE, STEP_TIMELINE].map(|timeline| {
        VisibleTimeRange(rerun::datatypes::VisibleTimeRange { timeline: timeline.into(), range: everything })
    });
    properties.add(view, &VisibleTimeRanges::new(ranges));
}
