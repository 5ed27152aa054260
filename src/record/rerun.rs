//! A Rerun recording of a run (.rrd file and/or a live viewer): time series on a
//! `sim_time` duration timeline (and a `step` sequence), jet edges and firings at their
//! exact times, a 3-D view of the capsule, the event log, the scenario and the summary,
//! and a default layout. Samples are buffered and sent as columns (`send_columns`), which
//! costs a fraction of one `log` call per value.

use std::path::{Path, PathBuf};

use nalgebra::{UnitQuaternion, Vector3};
use rerun::blueprint::components::{Corner2D, PanelState, VisibleTimeRange};
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Tabs,
    TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::external::re_sdk_types::blueprint::archetypes::{PlotLegend, TimeAxis, VisibleTimeRanges};
use rerun::{EntityPath, RecordingStream, RecordingStreamBuilder, TimeColumn};

use super::blueprint::{self, ViewProperties, view_path};
use super::rrd_file::{RrdFileSink, SinkHealth};
use super::{Recorder, fields};
use crate::control::JetId;
use crate::integrate::seconds;
use crate::scenario::Scenario;
use crate::sim::{Firing, JetEdge, Level, LogEntry, Observer, Sample, Summary};

/// The application id the viewer groups recordings under.
pub const APPLICATION_ID: &str = "descent";
/// The timeline all data is logged on (durations since entry).
pub const TIMELINE: &str = "sim_time";
/// The sequence timeline: the step count at each sample.
pub const STEP_TIMELINE: &str = "step";
/// Samples buffered before they are sent as columns.
const BATCH_SAMPLES: usize = 2048;
/// How long the end of a run waits for a live viewer to take the data.
const VIEWER_FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(10);
/// The deploy criterion on α, drawn as a line in α's view.
pub const ALPHA_LIMIT: &str = "/criteria/alpha_max_rad";
/// The deploy criterion on |ω_x|, drawn as two lines (±) in ω_x's view.
pub const OMEGA_X_LIMIT: &str = "/criteria/omega_x_max_rad_s";
/// Operator marks: text log entries of their own, so the event log shows them apart.
pub const MARKS: &str = "/events/marks";
/// How `Sim::apply` logs a mark: `operator: ` and the command's description (`mark: NOTE`).
const MARK_PREFIX: &str = "operator: mark: ";
/// Marks are drawn in this colour (RGBA) in the event log.
const MARK_COLOR: u32 = 0x4FC3F7FF;
/// The limit lines' colour (RGBA) and width (UI points): grey and thin beside the data.
const LIMIT_COLOR: u32 = 0x9E9E9EFF;
const LIMIT_WIDTH: f32 = 1.0;
/// Wall time between two flushes of the buffered series to the file: a run killed hard
/// loses at most this much.
const FLUSH_EVERY: std::time::Duration = std::time::Duration::from_secs(1);

/// Where a recording goes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RerunTarget {
    /// An .rrd file.
    pub path: Option<PathBuf>,
    /// A running viewer (`rerun+http://…/proxy`).
    pub connect_url: Option<String>,
    /// Create the file only if it does not exist yet (default names: two runs started in
    /// the same second must not write one file); otherwise an existing file is replaced.
    pub exclusive: bool,
}

/// Why a recording could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum RerunError {
    #[error("cannot create the folder {}: {source}", path.display())]
    Folder { path: PathBuf, source: std::io::Error },
    #[error("cannot write the recording {}: {message}", path.display())]
    File { path: PathBuf, message: String },
    #[error("the recording {} exists already", path.display())]
    Exists { path: PathBuf },
    #[error(
        "`{url}` is not a viewer address (expected HOST:PORT or rerun+http://HOST:PORT/proxy): {message}"
    )]
    Address { url: String, message: String },
    #[error("the Rerun SDK is disabled by the environment (RERUN={0}): no recording is written")]
    Disabled(String),
    #[error("no Rerun viewer is listening at {address} ({message}); start one first, e.g. `rerun`")]
    NoViewer { address: String, message: String },
    #[error("recording: {0}")]
    Sdk(String),
}

/// The value of `RERUN` when it turns the SDK off (`off`, `0`, `false`, `no`).
pub fn disabled_by_env() -> Option<String> {
    std::env::var("RERUN")
        .ok()
        .filter(|value| matches!(value.to_ascii_lowercase().as_str(), "off" | "0" | "false" | "no"))
}

/// Checks that something accepts connections at the viewer URL's host and port, so a
/// missing viewer is an error before the run rather than a flush that never ends.
fn check_viewer(url: &str) -> Result<(), RerunError> {
    let authority = url.split("://").nth(1).unwrap_or(url).split('/').next().unwrap_or_default();
    let no_viewer = |message: String| RerunError::NoViewer { address: authority.to_string(), message };
    let address = std::net::ToSocketAddrs::to_socket_addrs(authority)
        .map_err(|e| no_viewer(e.to_string()))?
        .next()
        .ok_or_else(|| no_viewer("the address does not resolve".into()))?;
    std::net::TcpStream::connect_timeout(&address, std::time::Duration::from_secs(2))
        .map(drop)
        .map_err(|e| no_viewer(e.to_string()))
}

/// Turns `--connect [ADDR]` into the viewer's proxy URL.
pub fn connect_url(address: Option<&str>) -> String {
    match address {
        None | Some("") => format!("rerun+http://127.0.0.1:{}/proxy", rerun::DEFAULT_SERVER_PORT),
        Some(a) if a.contains("://") => a.to_string(),
        Some(a) => format!("rerun+http://{a}/proxy"),
    }
}

/// A time series entity and its buffered values.
struct Series {
    path: &'static str,
    read: fields::Read,
    values: Vec<f64>,
}

/// A jet's entity name: `+`/`-` would need escaping in entity paths.
pub fn jet_entity(jet: JetId) -> &'static str {
    match jet {
        JetId::RollPlus => "roll_plus",
        JetId::RollMinus => "roll_minus",
        JetId::TransversePlus => "transverse_plus",
        JetId::TransverseMinus => "transverse_minus",
    }
}

/// A deploy criterion drawn as a constant series on the sample times: its entity, the
/// values of one row and their names.
struct LimitSeries {
    path: &'static str,
    row: Vec<f64>,
    names: Vec<&'static str>,
}

/// The α and ω_x deploy criteria of `scenario` (the summary judges |α| and |ω_x| against
/// them). α is a spatial angle of attack, whose equations hold for α ≥ 0 (a flight below
/// is flagged as leaving the model's branch), so it gets one line; ω_x is a signed rate, so
/// its magnitude criterion gets two, at ±.
fn limit_series(scenario: &Scenario) -> [LimitSeries; 2] {
    let criteria = &scenario.criteria;
    [
        LimitSeries { path: ALPHA_LIMIT, row: vec![criteria.alpha_max_rad], names: vec!["alpha limit"] },
        LimitSeries {
            path: OMEGA_X_LIMIT,
            row: vec![criteria.omega_x_max_rad_s, -criteria.omega_x_max_rad_s],
            names: vec!["omega_x limit", "-omega_x limit"],
        },
    ]
}

/// Buffered rows of one jet: on/off edges and firings.
#[derive(Default)]
struct JetBuffer {
    edge_ns: Vec<i64>,
    edge_on: Vec<f64>,
    firing_ns: Vec<i64>,
    firing_duration_s: Vec<f64>,
    firing_impulse_n_s: Vec<f64>,
}

/// A recording in progress.
pub struct RerunRecorder {
    rec: Option<RecordingStream>,
    series: Vec<Series>,
    limits: [LimitSeries; 2],
    sample_ns: Vec<i64>,
    sample_steps: Vec<i64>,
    attitude: Vec<rerun::Quaternion>,
    velocity: Vec<[f32; 3]>,
    jets: [JetBuffer; 4],
    plume_length_m: [f32; 4],
    error: Option<String>,
    /// The file sink's first write error.
    file_health: Option<SinkHealth>,
    last_flush: std::time::Instant,
    /// Streaming to a viewer (flushes must not wait for ever).
    live: bool,
    /// Where the file goes, for messages.
    pub path: Option<PathBuf>,
}

impl RerunRecorder {
    /// Opens the recording (creating the file's folder), and logs what does not change: the
    /// layout, the scenario, the capsule's shape and the series styles.
    pub fn start(scenario: &Scenario, target: &RerunTarget) -> Result<Self, RerunError> {
        if let Some(value) = disabled_by_env() {
            return Err(RerunError::Disabled(value));
        }
        let (rec, file_health) = open_stream(target)?;
        rec.set_log_time_enabled(false);
        let mut recorder = Self {
            rec: Some(rec),
            series: fields::series_for(scenario.attitude.model)
                .map(|(path, _, read)| Series { path, read, values: Vec::with_capacity(BATCH_SAMPLES) })
                .collect(),
            limits: limit_series(scenario),
            sample_ns: Vec::with_capacity(BATCH_SAMPLES),
            sample_steps: Vec::with_capacity(BATCH_SAMPLES),
            attitude: Vec::with_capacity(BATCH_SAMPLES),
            velocity: Vec::with_capacity(BATCH_SAMPLES),
            jets: Default::default(),
            plume_length_m: JetId::ALL.map(|jet| plume_length_m(scenario.thrusters.thrust_n(jet))),
            error: None,
            file_health,
            last_flush: std::time::Instant::now(),
            live: target.connect_url.is_some(),
            path: target.path.clone(),
        };
        recorder.log_static(scenario).map_err(|e| RerunError::Sdk(e.to_string()))?;
        Ok(recorder)
    }

    /// Sends what is buffered and has the SDK write it out (every second of wall time).
    fn flush_to_file(&mut self) {
        self.last_flush = std::time::Instant::now();
        self.flush_columns();
        if self.live {
            return;
        }
        if let Some(rec) = self.stream() {
            let flushed = rec.flush_blocking();
            self.keep_error(flushed);
        }
    }

    fn stream(&self) -> Option<&RecordingStream> {
        self.rec.as_ref()
    }

    fn keep_error<T>(&mut self, result: Result<T, impl std::fmt::Display>) {
        if let Err(e) = result {
            self.error.get_or_insert_with(|| e.to_string());
        }
    }

    fn log_static(&mut self, scenario: &Scenario) -> Result<(), RerunError> {
        self.log_layout()?;
        self.log_styles(scenario).map_err(|e| RerunError::Sdk(e.to_string()))
    }

    fn log_layout(&self) -> Result<(), RerunError> {
        let Some(rec) = self.stream() else { return Ok(()) };
        let (layout, properties) = default_blueprint();
        let activation = BlueprintActivation { make_active: true, make_default: true };
        blueprint::send(rec, &layout, &properties, activation).map_err(|e| RerunError::Sdk(e.to_string()))
    }

    /// The scenario, the capsule's shape and the series' names and styles.
    fn log_styles(&self, scenario: &Scenario) -> rerun::RecordingStreamResult<()> {
        let Some(rec) = self.stream() else { return Ok(()) };
        rec.log_static("/scenario", &rerun::TextDocument::from_markdown(scenario_markdown(scenario)))?;
        for (path, name, _) in fields::series_for(scenario.attitude.model) {
            rec.log_static(path, &rerun::SeriesLines::new().with_names([name]))?;
        }
        for limit in &self.limits {
            let count = limit.row.len();
            let lines = rerun::SeriesLines::new()
                .with_names(limit.names.iter().copied())
                .with_colors(std::iter::repeat_n(LIMIT_COLOR, count))
                .with_widths(std::iter::repeat_n(LIMIT_WIDTH, count));
            rec.log_static(limit.path, &lines)?;
        }
        for jet in JetId::ALL {
            let lines = rerun::SeriesLines::new()
                .with_names([format!("{jet} on")])
                .with_interpolation_mode(rerun::components::InterpolationMode::StepAfter);
            rec.log_static(format!("/jets/{}/on", jet_entity(jet)), &lines)?;
            rec.log_static(
                format!("/jets/{}/firing_duration_s", jet_entity(jet)),
                &rerun::SeriesPoints::new().with_names([format!("{jet} firing duration (s)")]),
            )?;
            rec.log_static(
                format!("/jets/{}/firing_impulse_n_s", jet_entity(jet)),
                &rerun::SeriesPoints::new().with_names([format!("{jet} firing impulse (N*s)")]),
            )?;
        }
        rec.log_static("/world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let cone = cone_mesh(scenario.model.vehicle.base_radius_m, scenario.model.vehicle.length_m);
        rec.log_static(
            "/world/capsule/body",
            &rerun::Mesh3D::new(cone.positions)
                .with_vertex_normals(cone.normals)
                .with_triangle_indices(cone.triangles)
                .with_albedo_factor(0xC8A064FF),
        )?;
        Ok(())
    }

    /// Sends the buffered samples, edges and firings as columns.
    fn flush_columns(&mut self) {
        let result = self.send_buffered();
        self.keep_error(result);
        self.sample_ns.clear();
        self.sample_steps.clear();
        self.attitude.clear();
        self.velocity.clear();
        for series in &mut self.series {
            series.values.clear();
        }
        for jet in &mut self.jets {
            *jet = JetBuffer::default();
        }
    }

    fn send_buffered(&self) -> rerun::RecordingStreamResult<()> {
        let Some(rec) = self.stream() else { return Ok(()) };
        if !self.sample_ns.is_empty() {
            let times = || {
                [
                    duration_column(&self.sample_ns),
                    TimeColumn::new_sequence(STEP_TIMELINE, self.sample_steps.iter().copied()),
                ]
            };
            for series in &self.series {
                let scalars = rerun::Scalars::new(series.values.iter().copied());
                rec.send_columns(series.path, times(), scalars.columns_of_unit_batches()?)?;
            }
            let transform =
                rerun::Transform3D::update_fields().with_many_quaternion(self.attitude.iter().copied());
            for limit in &self.limits {
                let rows = self.sample_ns.len();
                let values =
                    rerun::Scalars::new(limit.row.iter().copied().cycle().take(rows * limit.row.len()));
                let lengths = std::iter::repeat_n(limit.row.len(), rows);
                rec.send_columns(limit.path, times(), values.columns(lengths)?)?;
            }
            rec.send_columns("/world/capsule", times(), transform.columns_of_unit_batches()?)?;
            let arrows = rerun::Arrows3D::update_fields().with_vectors(self.velocity.iter().copied());
            rec.send_columns("/world/velocity", times(), arrows.columns_of_unit_batches()?)?;
        }
        for (jet, buffer) in JetId::ALL.iter().zip(&self.jets) {
            let name = jet_entity(*jet);
            if !buffer.edge_ns.is_empty() {
                let values = rerun::Scalars::new(buffer.edge_on.iter().copied());
                rec.send_columns(
                    format!("/jets/{name}/on"),
                    [duration_column(&buffer.edge_ns)],
                    values.columns_of_unit_batches()?,
                )?;
            }
            if !buffer.firing_ns.is_empty() {
                let times = || [duration_column(&buffer.firing_ns)];
                let durations = rerun::Scalars::new(buffer.firing_duration_s.iter().copied());
                rec.send_columns(
                    format!("/jets/{name}/firing_duration_s"),
                    times(),
                    durations.columns_of_unit_batches()?,
                )?;
                let impulses = rerun::Scalars::new(buffer.firing_impulse_n_s.iter().copied());
                rec.send_columns(
                    format!("/jets/{name}/firing_impulse_n_s"),
                    times(),
                    impulses.columns_of_unit_batches()?,
                )?;
            }
        }
        Ok(())
    }

    fn at_time(&self, t_ns: i64) -> Option<&RecordingStream> {
        let rec = self.stream()?;
        rec.set_duration_secs(TIMELINE, seconds(t_ns));
        Some(rec)
    }

    fn log_plume(&mut self, edge: &JetEdge) {
        let length = self.plume_length_m[edge.jet.index()];
        let Some(rec) = self.at_time(edge.t_ns) else { return };
        let path = format!("/world/capsule/plume/{}", jet_entity(edge.jet));
        let result = if edge.on {
            let (origin, direction) = plume_geometry(edge.jet);
            rec.log(
                path,
                &rerun::Arrows3D::from_vectors([direction.map(|d| d * length)])
                    .with_origins([origin])
                    .with_colors([0xFF8C1AFF])
                    .with_labels([edge.jet.name()]),
            )
        } else {
            rec.log(path, &rerun::Clear::flat())
        };
        self.keep_error(result);
    }
}

fn open_stream(target: &RerunTarget) -> Result<(RecordingStream, Option<SinkHealth>), RerunError> {
    let builder = RecordingStreamBuilder::new(APPLICATION_ID);
    let grpc = |url: &str| -> Result<rerun::sink::GrpcSink, RerunError> {
        let uri = url.parse().map_err(|e: rerun::external::re_uri::Error| RerunError::Address {
            url: url.to_string(),
            message: e.to_string(),
        })?;
        Ok(rerun::sink::GrpcSink::new(uri))
    };
    if let Some(url) = &target.connect_url {
        check_viewer(url)?;
    }
    let file = match &target.path {
        Some(path) => Some(file_sink(path, target.exclusive)?),
        None => None,
    };
    let health = file.as_ref().map(RrdFileSink::health);
    let mut sinks: Vec<Box<dyn rerun::sink::LogSink>> = Vec::new();
    if let Some(url) = &target.connect_url {
        sinks.push(Box::new(grpc(url)?));
    }
    if let Some(file) = file {
        sinks.push(Box::new(file));
    }
    let stream = builder.buffered().map_err(|e| RerunError::Sdk(e.to_string()))?;
    match sinks.len() {
        0 => {}
        1 => stream.set_sink(sinks.remove(0)),
        _ => stream.set_sink(Box::new(rerun::sink::MultiSink::new(sinks))),
    }
    Ok((stream, health))
}

/// Creates the recording file (and its folder) with the stream header written.
fn file_sink(path: &Path, exclusive: bool) -> Result<RrdFileSink, RerunError> {
    create_folder(path)?;
    let mut options = std::fs::OpenOptions::new();
    options.write(true);
    if exclusive {
        options.create_new(true);
    } else {
        options.create(true).truncate(true);
    }
    let file = options.open(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::AlreadyExists => RerunError::Exists { path: path.to_path_buf() },
        _ => RerunError::File { path: path.to_path_buf(), message: e.to_string() },
    })?;
    RrdFileSink::new(file, path).map_err(|e| RerunError::File { path: path.to_path_buf(), message: e.0 })
}

fn create_folder(path: &Path) -> Result<(), RerunError> {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(folder) => std::fs::create_dir_all(folder)
            .map_err(|source| RerunError::Folder { path: folder.to_path_buf(), source }),
        None => Ok(()),
    }
}

fn duration_column(times_ns: &[i64]) -> TimeColumn {
    TimeColumn::new_duration_nanos(TIMELINE, times_ns.iter().copied())
}

/// Row shares of the left column (trajectory, attitude, jets, validity, control): α and ω_x,
/// what a rehearsal watches, get twice the height.
const ROW_SHARES: [f32; 5] = [1.0, 2.0, 1.0, 1.0, 1.0];

/// The layout a recording opens with: time series grouped in tabs on the left (one
/// quantity per view, so scales do not clash), each showing the whole flight, α and ω_x
/// larger and with the deploy criteria; the capsule, the event log (with the operator's
/// marks) and the documents on the right; the side panels and the time panel collapsed to
/// leave the plots the room; the time cursor follows the newest data.
fn default_blueprint() -> (Blueprint, ViewProperties) {
    let mut properties = ViewProperties::default();
    let mut series = |name: &str, origin: &str, entities: &[String], legend: Option<Corner2D>| {
        let view: ContainerLike = TimeSeriesView::new(name)
            .with_origin(origin)
            .with_contents(entities.iter().map(|e| format!("+ {e}")))
            .into();
        if let Some(path) = view_path(&view) {
            show_whole_flight(&mut properties, &path);
            if let Some(corner) = legend {
                properties.add(&path, &PlotLegend::new().with_corner(corner));
            }
        }
        view
    };
    let owned = |entities: &[&str]| entities.iter().map(|e| e.to_string()).collect::<Vec<_>>();
    // α and ω_x converge towards the bottom right: their legends go top right.
    let legend = Some(Corner2D::RightTop);
    let attitude = Horizontal::new([
        series(
            "alpha (rad)",
            "/",
            &owned(&["/attitude/alpha_rad", "/attitude/alpha_avg_rad", ALPHA_LIMIT]),
            legend,
        ),
        series(
            "omega_x (rad/s)",
            "/",
            &owned(&["/attitude/omega_x_rad_s", "/attitude/omega_x_avg_rad_s", OMEGA_X_LIMIT]),
            legend,
        ),
    ]);
    let mut view = |name: &str, entities: &[&str]| series(name, "/", &owned(entities), None);
    let trajectory = Tabs::new([
        view("Altitude (m)", &["/trajectory/altitude_m"]),
        view("Speed (m/s)", &["/trajectory/velocity_m_s"]),
        view("Dynamic pressure (Pa)", &["/trajectory/dynamic_pressure_pa"]),
        view("Mach", &["/trajectory/mach"]),
        view("Flight-path angle (rad)", &["/trajectory/flight_path_angle_rad"]),
    ]);
    let validity = Tabs::new([
        view("k_alpha and its bound", &["/validity/k_alpha", "/validity/k_alpha_bound"]),
        view("Phase rate vs eps*K (rad/s)", &["/validity/phase_rate_rad_s", "/validity/decay_limit_rad_s"]),
        view("k_omega", &["/validity/k_omega"]),
        view("theta (rad)", &["/attitude/theta_rad"]),
    ]);
    let mut control = vec![
        view("Roll torque (N*m)", &["/control/torque/roll_cmd_n_m", "/control/torque/roll_n_m"]),
        view(
            "Transverse torque (N*m)",
            &["/control/torque/transverse_cmd_n_m", "/control/torque/transverse_n_m"],
        ),
        view("Propellant used (kg)", &["/control/propellant_kg"]),
    ];
    let per_jet = |leaf: &str| JetId::ALL.map(|jet| format!("/jets/{}/{leaf}", jet_entity(jet)));
    let jets = series("Jets on/off", "/jets", &per_jet("on"), None);
    control.push(series("Firing durations (s)", "/jets", &per_jet("firing_duration_s"), None));
    let layout = Blueprint::new(Horizontal::new([
        Vertical::new([trajectory.into(), attitude.into(), jets, validity.into(), Tabs::new(control).into()])
            .with_row_shares(ROW_SHARES)
            .into(),
        Vertical::new([
            rerun::blueprint::Spatial3DView::new("Capsule").with_origin("/world").into(),
            TextLogView::new("Events").with_origin("/").with_contents(["+ /log", "+ /events/**"]).into(),
            Tabs::new([
                TextDocumentView::new("Summary").with_origin("/summary").into(),
                TextDocumentView::new("Scenario").with_origin("/scenario").into(),
                TextDocumentView::new("Journal").with_origin("/journal").into(),
            ])
            .into(),
        ])
        .into(),
    ]))
    .with_auto_views(false)
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    .with_time_panel(
        TimePanel::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TIMELINE)
            .with_play_state(rerun::blueprint::components::PlayState::Following),
    );
    (layout, properties)
}

/// Makes a time series view show the whole flight on both timelines: its time axis spans
/// the recording from start to end, and it queries all the data. (Without this the viewer
/// shows the cursor ± 30 s for any flight over a minute, and α's convergence is off screen.)
fn show_whole_flight(properties: &mut ViewProperties, view: &EntityPath) {
    let everything = rerun::datatypes::TimeRange::EVERYTHING;
    properties.add(view, &TimeAxis::new().with_view_range(everything));
    let ranges = [TIMELINE, STEP_TIMELINE].map(|timeline| {
        VisibleTimeRange(rerun::datatypes::VisibleTimeRange { timeline: timeline.into(), range: everything })
    });
    properties.add(view, &VisibleTimeRanges::new(ranges));
}

fn scenario_markdown(scenario: &Scenario) -> String {
    let mut text = format!(
        "# Scenario `{}`\n\n{}\n\nFrom {}.\n",
        scenario.name,
        scenario.description,
        scenario.source.label()
    );
    if !scenario.overrides.is_empty() {
        text.push_str("\nOverrides:\n");
        for o in &scenario.overrides {
            text.push_str(&format!("- `{}`\n", o.text));
        }
    }
    text.push_str("\n```toml\n");
    text.push_str(&scenario.source.text);
    text.push_str("\n```\n");
    text
}

fn summary_markdown(summary: &Summary) -> String {
    let json = serde_json::to_string_pretty(summary).unwrap_or_default();
    format!("# Summary\n\n```text\n{summary}```\n\n```json\n{json}\n```\n")
}

/// A cone along the body x axis: the base (heat shield) at x = 0 facing the flow, the apex
/// at x = −L. Each triangle has its own vertices and normal so the facets shade.
fn cone_mesh(radius_m: f64, length_m: f64) -> ConeMesh {
    const RIM: usize = 32;
    let (r, l) = (radius_m, length_m);
    let rim = |i: usize| {
        let angle = (i % RIM) as f64 / RIM as f64 * std::f64::consts::TAU;
        Vector3::new(0.0, r * angle.cos(), r * angle.sin())
    };
    let (apex, centre) = (Vector3::new(-l, 0.0, 0.0), Vector3::zeros());
    let mut mesh = ConeMesh::default();
    for i in 0..RIM {
        let (a, b) = (rim(i), rim(i + 1));
        mesh.push([apex, b, a]);
        mesh.push([centre, a, b]);
    }
    mesh
}

/// Triangles with per-face normals.
#[derive(Default)]
struct ConeMesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl ConeMesh {
    fn push(&mut self, corners: [Vector3<f64>; 3]) {
        let normal = (corners[1] - corners[0]).cross(&(corners[2] - corners[0])).normalize();
        let first = self.positions.len() as u32;
        for corner in corners {
            self.positions.push([corner.x as f32, corner.y as f32, corner.z as f32]);
            self.normals.push([normal.x as f32, normal.y as f32, normal.z as f32]);
        }
        self.triangles.push([first, first + 1, first + 2]);
    }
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

fn plume_length_m(thrust_n: f64) -> f32 {
    (0.3 + 0.05 * thrust_n).min(1.5) as f32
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

fn to_rerun(q: UnitQuaternion<f64>) -> rerun::Quaternion {
    let c = q.coords;
    rerun::Quaternion::from_xyzw([c.x as f32, c.y as f32, c.z as f32, c.w as f32])
}

impl Observer for RerunRecorder {
    fn sample(&mut self, sample: &Sample) {
        for series in &mut self.series {
            // A value that does not exist (n/a) is a NaN: the viewer draws a gap.
            series.values.push((series.read)(sample).unwrap_or(f64::NAN));
        }
        self.sample_ns.push(sample.t_ns);
        self.sample_steps.push(sample.step as i64);
        let x = &sample.state;
        // The rigid body's real orientation (its coning); the paper model's α and θ otherwise.
        let attitude = match &sample.body {
            Some(body) => {
                let [w, i, j, k] = body.local_attitude;
                UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, i, j, k))
            }
            None => attitude_quaternion(x.flight_path_rad, x.alpha_rad, x.phase_rad),
        };
        self.attitude.push(to_rerun(attitude));
        // The velocity as a 3 m arrow along the flight path.
        let (sin_gamma, cos_gamma) = x.flight_path_rad.sin_cos();
        self.velocity.push([3.0 * cos_gamma as f32, 0.0, 3.0 * sin_gamma as f32]);
        if self.sample_ns.len() >= BATCH_SAMPLES {
            self.flush_columns();
        }
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.flush_to_file();
        }
    }

    fn jet_edge(&mut self, edge: &JetEdge) {
        let buffer = &mut self.jets[edge.jet.index()];
        buffer.edge_ns.push(edge.t_ns);
        buffer.edge_on.push(if edge.on { 1.0 } else { 0.0 });
        self.log_plume(edge);
    }

    fn firing(&mut self, firing: &Firing) {
        let Some(duration_ns) = firing.duration_ns else { return };
        let buffer = &mut self.jets[firing.jet.index()];
        buffer.firing_ns.push(firing.t_ns);
        buffer.firing_duration_s.push(seconds(duration_ns));
        buffer.firing_impulse_n_s.push(firing.impulse_n_s().unwrap_or_default());
    }

    fn log(&mut self, entry: &LogEntry) {
        let level = match entry.level {
            Level::Info => rerun::TextLogLevel::INFO,
            Level::Warning => rerun::TextLogLevel::WARN,
            Level::Error => rerun::TextLogLevel::ERROR,
        };
        let Some(rec) = self.at_time(entry.t_ns) else { return };
        let line = rerun::TextLog::new(entry.text.as_str()).with_level(level);
        let result = if entry.text.starts_with(MARK_PREFIX) {
            rec.log(MARKS, &line.with_color(rerun::Color::from_u32(MARK_COLOR)))
        } else {
            rec.log("/log", &line)
        };
        self.keep_error(result);
    }
}

impl Recorder for RerunRecorder {
    fn error(&self) -> Option<String> {
        let file = self.file_health.as_ref().and_then(SinkHealth::error);
        file.or_else(|| self.error.clone())
    }

    /// A static text document at `/<name>` (the journal goes to `/journal`).
    fn attach_document(&mut self, name: &str, text: &str) {
        let Some(rec) = self.stream() else { return };
        let document = rerun::TextDocument::from_markdown(format!("```toml\n{text}\n```"));
        let result = rec.log_static(format!("/{name}"), &document);
        self.keep_error(result);
    }

    fn finish(&mut self, summary: &Summary) -> std::io::Result<()> {
        self.flush_columns();
        if let Some(rec) = self.rec.take() {
            let result =
                rec.log_static("/summary", &rerun::TextDocument::from_markdown(summary_markdown(summary)));
            self.keep_error(result);
            // A live viewer that went away must not hang the end of the run.
            let flushed =
                if self.live { rec.flush_with_timeout(VIEWER_FLUSH_TIMEOUT) } else { rec.flush_blocking() };
            self.keep_error(flushed);
            // Dropping the last handle writes the file's footer (its index).
            drop(rec);
        }
        let file_error = self.file_health.as_ref().and_then(SinkHealth::error);
        match file_error.or_else(|| self.error.take()) {
            Some(message) => Err(std::io::Error::other(format!("recording: {message}"))),
            None => Ok(()),
        }
    }
}

impl Drop for RerunRecorder {
    /// A recording abandoned without `finish` (an error path) still gets its data and footer.
    fn drop(&mut self) {
        self.flush_columns();
        if let Some(rec) = self.rec.take() {
            let _ =
                if self.live { rec.flush_with_timeout(VIEWER_FLUSH_TIMEOUT) } else { rec.flush_blocking() };
        }
    }
}

#[cfg(test)]
mod tests {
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

    #[test]
    fn connect_addresses_become_proxy_urls() {
        assert_eq!(connect_url(Some("10.0.0.2:9876")), "rerun+http://10.0.0.2:9876/proxy");
        assert_eq!(connect_url(Some("rerun+http://h:1/proxy")), "rerun+http://h:1/proxy");
        assert!(connect_url(None).ends_with("/proxy"));
    }

    #[test]
    fn the_cone_mesh_faces_outwards() {
        let cone = cone_mesh(1.25, 2.0);
        assert_eq!(cone.triangles.len(), 64);
        assert!(cone.triangles.iter().flatten().all(|&i| (i as usize) < cone.positions.len()));
        // The base faces forward (+x), the sides away from the axis.
        for (triangle, _) in cone.triangles.iter().zip(0..) {
            let [a, b, c] = triangle.map(|i| Vector3::from(cone.positions[i as usize]).cast::<f64>());
            let centroid = (a + b + c) / 3.0;
            let n = Vector3::from(cone.normals[triangle[0] as usize]).cast::<f64>();
            let outward = if centroid.x.abs() < 1e-6 {
                Vector3::x()
            } else {
                Vector3::new(0.0, centroid.y, centroid.z)
            };
            assert!(n.dot(&outward) > 0.0, "{triangle:?}");
        }
    }
}
