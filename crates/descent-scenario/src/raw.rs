//! The scenario file as written: serde structs that mirror the TOML one to one
//! (`deny_unknown_fields`), before any range check. Defaults are the README's.

use serde::{Deserialize, Serialize};

use descent_core::config::AlphaMeasure;
use descent_core::control::external::FaultPolicy;
use descent_core::control::{ControlMode, ThrusterMode};
use descent_core::integrate::Method;
use descent_core::motion::AttitudeModelKind;

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    /// A malfunction library file, relative to the scenario's folder.
    #[serde(default)]
    pub malfunctions: Option<String>,
    /// The scenario's own `[[malfunction]]` entries.
    #[serde(default)]
    pub malfunction: Vec<crate::library::RawMalfunction>,
    /// The scenario's own `[[procedure]]` entries.
    #[serde(default)]
    pub procedure: Vec<crate::library::RawProcedure>,
    pub scenario: RawMeta,
    pub planet: RawPlanet,
    pub atmosphere: RawAtmosphere,
    pub vehicle: RawVehicle,
    pub aero: RawAero,
    pub asymmetry: RawAsymmetry,
    pub entry: RawEntry,
    pub control: RawControl,
    pub thrusters: RawThrusters,
    pub integrator: RawIntegrator,
    pub end: RawEnd,
    pub criteria: RawCriteria,
    #[serde(default)]
    pub events: Vec<RawEvent>,
    #[serde(default)]
    pub output: RawOutput,
    #[serde(default)]
    pub attitude: RawAttitude,
    #[serde(default)]
    pub rehearsal: RawRehearsal,
    /// Monte Carlo dispersions (checked by the campaign driver, which owns their meaning).
    #[serde(default)]
    pub dispersions: Option<toml::Table>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawMeta {
    pub name: String,
    #[serde(default)]
    pub description: String,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlanet {
    pub radius_m: f64,
    pub surface_gravity_m_s2: f64,
    /// Mars's rotation about the entry plane's normal (six_dof only).
    #[serde(default)]
    pub rotation_rad_s: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AtmosphereModel {
    #[default]
    Table,
    Exponential,
    Glenn,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawAtmosphere {
    #[serde(default)]
    pub model: AtmosphereModel,
    /// CSV path relative to the scenario file's folder (`table` model).
    pub table: Option<String>,
    /// ρ0 of the `exponential` model.
    pub surface_density_kg_m3: Option<f64>,
    /// H_s of the `exponential` model.
    pub scale_height_m: Option<f64>,
    /// Constant temperature for the speed of sound of the `exponential` model.
    pub temperature_k: Option<f64>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawVehicle {
    pub mass_kg: f64,
    pub base_radius_m: f64,
    pub length_m: f64,
    pub inertia_axial_kg_m2: f64,
    pub inertia_transverse_kg_m2: f64,
    /// The centre of mass off the axis, body [y, z] in metres (six_dof only; mapped from
    /// the paper's Δ and ε when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cm_offset_m: Option<[f64; 2]>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawAero {
    pub cx1: f64,
    pub cy1: f64,
    pub mz1: f64,
    pub mz10: f64,
    #[serde(default)]
    pub my0_shape: f64,
    #[serde(default)]
    pub mz0_shape: f64,
    /// C_mq + C_mα̇ (rigid_body and six_dof; default 0, no damping).
    #[serde(default)]
    pub c_mq: f64,
    /// The shape asymmetry's moment coefficients [y, z] on q·S·L, not scaled by ε (six_dof
    /// only; ε·[my0_shape, mz0_shape] when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape_moment: Option<[f64; 2]>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawAsymmetry {
    pub dy: f64,
    pub dz: f64,
    pub epsilon: f64,
    pub k_alpha_bound: f64,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawEntry {
    pub velocity_m_s: f64,
    pub altitude_m: f64,
    pub flight_path_angle_rad: f64,
    pub alpha_rad: f64,
    pub phase_rad: f64,
    pub roll_rate_rad_s: f64,
    /// Which coning modes carry α at entry (a body's; the paper model reads none of these).
    #[serde(default)]
    pub attitude_mode: EntryAttitudeMode,
    #[serde(default = "default_nutation_fraction")]
    pub nutation_fraction: f64,
    #[serde(default)]
    pub mode_phase_rad: f64,
}

fn default_nutation_fraction() -> f64 {
    0.5
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum EntryAttitudeMode {
    #[default]
    Precession,
    Nutation,
    Mixed,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawControl {
    pub law: ControlMode,
    /// The laws' own keys (the Bellman weights, `[control.deadband]`…) are read by
    /// `scenario::laws` from each law's declared parameters.
    pub period_s: f64,
    /// Which channels the law commands (`both`, `roll`, `transverse`).
    #[serde(default)]
    pub channels: descent_core::control::Channels,
    /// `[control.external]`: how to reach an external law (`law = "external"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub external: Option<RawExternal>,
}

/// `[control.external]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawExternal {
    /// The command that starts the law (split as a shell would; run from the scenario's folder).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exec: Option<String>,
    /// `unix:PATH` or `tcp:127.0.0.1:PORT` of a law already running.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub connect: Option<String>,
    #[serde(default)]
    pub fault: FaultPolicy,
    /// The longest wait for an answer (s).
    #[serde(default = "default_law_timeout")]
    pub timeout_s: f64,
    /// The longest wait for the law's hello (s).
    #[serde(default = "default_law_start_timeout")]
    pub start_timeout_s: f64,
}

fn default_law_timeout() -> f64 {
    2.0
}
fn default_law_start_timeout() -> f64 {
    10.0
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawThrusters {
    #[serde(default = "default_thruster_mode")]
    pub mode: ThrusterMode,
    pub min_on_s: f64,
    pub isp_s: f64,
    pub roll: RawJetPair,
    pub transverse: RawJetPair,
}

fn default_thruster_mode() -> ThrusterMode {
    ThrusterMode::Pulse
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawJetPair {
    pub thrust_n: f64,
    pub arm_m: f64,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawIntegrator {
    #[serde(default = "default_method")]
    pub method: Method,
    pub step_s: f64,
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    #[serde(default = "default_atol")]
    pub atol: f64,
    #[serde(default = "default_min_step")]
    pub min_step_s: f64,
    #[serde(default = "default_max_step")]
    pub max_step_s: f64,
}

fn default_method() -> Method {
    Method::default()
}
fn default_rtol() -> f64 {
    1e-6
}
fn default_atol() -> f64 {
    1e-9
}
fn default_min_step() -> f64 {
    1e-6
}
fn default_max_step() -> f64 {
    0.1
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawEnd {
    pub parachute_altitude_m: f64,
    pub max_time_s: f64,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCriteria {
    pub alpha_max_rad: f64,
    pub omega_x_max_rad_s: f64,
    pub settle_alpha_rad: f64,
    pub settle_omega_x_rad_s: f64,
    pub deploy_mach_max: Option<f64>,
    pub deploy_dynamic_pressure_max_pa: Option<f64>,
    #[serde(default)]
    pub alpha_measure: AlphaMeasure,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    FailOff,
    StuckOn,
    Restore,
    ControlOff,
    ControlOn,
    Set,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawEvent {
    pub time_s: f64,
    pub action: EventKind,
    pub jet: Option<String>,
    pub key: Option<String>,
    pub value: Option<toml::Value>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    #[serde(default = "default_sample_every")]
    pub sample_every_s: f64,
}

fn default_sample_every() -> f64 {
    0.1
}

impl Default for RawOutput {
    fn default() -> Self {
        Self { sample_every_s: default_sample_every() }
    }
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawAttitude {
    #[serde(default)]
    pub model: AttitudeModelKind,
    #[serde(default = "default_transverse_gate")]
    pub transverse_gate_rad: f64,
}

/// `[rehearsal]`: what the console asks of the operator beside flying.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawRehearsal {
    #[serde(default = "default_go_no_go_altitude")]
    pub go_no_go_altitude_m: f64,
    #[serde(default = "default_go_no_go_timeout")]
    pub go_no_go_timeout_s: f64,
}

fn default_go_no_go_altitude() -> f64 {
    descent_core::config::Rehearsal::default().go_no_go_altitude_m
}

fn default_go_no_go_timeout() -> f64 {
    descent_core::config::Rehearsal::default().go_no_go_timeout_s
}

impl Default for RawRehearsal {
    fn default() -> Self {
        Self {
            go_no_go_altitude_m: default_go_no_go_altitude(),
            go_no_go_timeout_s: default_go_no_go_timeout(),
        }
    }
}

fn default_transverse_gate() -> f64 {
    0.5
}

impl Default for RawAttitude {
    fn default() -> Self {
        Self { model: AttitudeModelKind::DEFAULT, transverse_gate_rad: default_transverse_gate() }
    }
}
