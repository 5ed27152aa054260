//! Scenarios: the TOML file (raw serde structs) → a checked [`Scenario`] with every value
//! range-checked, `--set` overrides, and the built-in scenarios embedded in the binary.

pub mod builtin;
mod checker;
pub mod dispersion;
pub mod doc;
mod error;
mod events;
pub mod laws;
mod load;
pub mod raw;
mod validate;

use std::path::PathBuf;
use std::sync::Arc;

pub use doc::{KeyError, KeyPath};
pub use error::{Location, NotAllowed, Problem, ScenarioError, TableReadError};
pub use events::{Faults, HIDDEN_DRAWN_FAULTS, HIDDEN_FAULT};
pub use load::{INPUT_LIMIT_BYTES, from_source, load, read_input, resolve_argument};

use crate::control::{ControlMode, JetId, LawValues, ThrusterMode};
use crate::integrate::{FixedEuler, Method, Rk4, Stepper, Tolerance, VariableEuler};
use crate::model::{AtmosphereTable, Model, State};

impl Scenario {
    /// The files this scenario was read from (the scenario file and its atmosphere table),
    /// so outputs can refuse to overwrite them. Built-in scenarios have none.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let Origin::File(path) = &self.source.origin else { return Vec::new() };
        let mut files = vec![path.clone()];
        if let Some(table) = self.doc.get("atmosphere").and_then(|a| a.get("table")).and_then(|t| t.as_str())
        {
            files.push(path.parent().unwrap_or(std::path::Path::new("")).join(table));
        }
        files
    }
}

/// Where a scenario's text came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    File(PathBuf),
    Builtin(&'static str),
}

/// A scenario's text and origin, as loaded.
#[derive(Clone, Debug)]
pub struct Source {
    pub origin: Origin,
    pub text: String,
}

impl Source {
    /// How errors name it: the path, or `built-in:NAME`.
    pub fn label(&self) -> String {
        match &self.origin {
            Origin::File(path) => path.display().to_string(),
            Origin::Builtin(name) => format!("built-in:{name}"),
        }
    }
}

/// A `--set KEY=VALUE` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    pub path: KeyPath,
    pub value: toml::Value,
    /// As typed, for messages and journals.
    pub text: String,
}

impl Override {
    /// Parses `KEY=VALUE`.
    pub fn parse(text: &str) -> Result<Self, KeyError> {
        if text.chars().any(char::is_control) {
            let shown: String = text.chars().flat_map(char::escape_debug).take(80).collect();
            return Err(KeyError(format!(
                "`{shown}`: a --set may not hold a newline or other control character"
            )));
        }
        let (key, value) = text.split_once('=').ok_or_else(|| {
            KeyError(format!("`{text}`: expected KEY=VALUE, e.g. integrator.method=variable"))
        })?;
        let path = KeyPath::parse(key.trim())?;
        Ok(Self { path, value: doc::parse_value(value.trim()), text: text.to_string() })
    }
}

/// The law the scenario names, every law's checked parameters, and the sampling period.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlConfig {
    pub mode: ControlMode,
    pub law_values: LawValues,
    pub period_ns: i64,
}

/// One pair of opposed jets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JetPair {
    pub thrust_n: f64,
    pub arm_m: f64,
}

impl JetPair {
    /// F·l_arm: the torque while one jet of the pair is on (N·m).
    pub fn authority_n_m(&self) -> f64 {
        self.thrust_n * self.arm_m
    }
}

/// `[attitude]`: which attitude equations fly, and the rigid body's transverse-jet gate
/// (docs/model.md section 13).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeConfig {
    pub model: crate::model::AttitudeModel,
    /// Half-width of the window in which the transverse jets may fire (rigid body only).
    pub transverse_gate_rad: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thrusters {
    pub mode: ThrusterMode,
    pub min_on_ns: i64,
    pub isp_s: f64,
    pub roll: JetPair,
    pub transverse: JetPair,
}

impl Thrusters {
    pub fn pair(&self, channel: crate::control::Channel) -> &JetPair {
        match channel {
            crate::control::Channel::Roll => &self.roll,
            crate::control::Channel::Transverse => &self.transverse,
        }
    }

    pub fn thrust_n(&self, jet: JetId) -> f64 {
        self.pair(jet.channel()).thrust_n
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorConfig {
    pub method: Method,
    pub step_ns: i64,
    pub tolerance: Tolerance,
    pub min_step_ns: i64,
    pub max_step_ns: i64,
}

impl IntegratorConfig {
    /// A fresh stepper; the variable step starts from `step_s`.
    pub fn stepper(&self) -> Stepper {
        match self.method {
            Method::Fixed => Stepper::Fixed(FixedEuler::new(self.step_ns)),
            Method::Variable => Stepper::Variable(VariableEuler {
                proposed_ns: self.step_ns,
                tolerance: self.tolerance,
                min_step_ns: self.min_step_ns,
                max_step_ns: self.max_step_ns,
            }),
            Method::Rk4 => Stepper::Rk4(Rk4::new(self.step_ns)),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndConfig {
    /// 0 means no parachute: the run ends at the ground.
    pub parachute_altitude_m: f64,
    pub max_time_ns: i64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criteria {
    pub alpha_max_rad: f64,
    pub omega_x_max_rad_s: f64,
    pub settle_alpha_rad: f64,
    pub settle_omega_x_rad_s: f64,
    pub deploy_mach_max: Option<f64>,
    pub deploy_dynamic_pressure_max_pa: Option<f64>,
}

/// What a scheduled event does.
#[derive(Clone, Debug, PartialEq)]
pub enum EventAction {
    FailOff(JetId),
    StuckOn(JetId),
    Restore(JetId),
    ControlOff,
    ControlOn,
    Set { key: KeyPath, value: toml::Value },
}

/// An event of the scenario at its time.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub at_ns: i64,
    pub action: EventAction,
    /// Its index in the file's `[[events]]`, for messages ([`Event::DRAWN`] for a campaign
    /// case's drawn jet failure).
    pub file_index: usize,
}

/// A checked scenario: every value in range, times in nanosecond ticks.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub model: Model,
    pub k_alpha_bound: f64,
    pub entry: State,
    pub control: ControlConfig,
    pub thrusters: Thrusters,
    pub attitude: AttitudeConfig,
    pub integrator: IntegratorConfig,
    pub end: EndConfig,
    pub criteria: Criteria,
    /// Shared: a `set` during a run keeps the same events.
    pub events: Arc<Vec<Event>>,
    pub sample_every_ns: i64,
    /// The `[dispersions]` table, for campaigns.
    pub dispersions: Option<toml::Table>,
    pub source: Arc<Source>,
    /// The document after overrides: what `set` edits and what a written-out scenario holds.
    pub doc: toml::Table,
    /// The `[[events]]` array of the document, kept apart from `doc`.
    pub events_doc: Option<Arc<toml::Value>>,
    pub overrides: Vec<Override>,
    /// The campaign run this scenario is (`descent sim/run --seed S --run-index K`), if any.
    pub case: Option<dispersion::CampaignCase>,
    table: Option<Arc<AtmosphereTable>>,
}

/// The value of `path` in the scenario, defaults included (a key left out of the file
/// reads as its default).
pub fn raw_value(scenario: &Scenario, path: &KeyPath) -> Option<toml::Value> {
    if let Some(value) = doc::get(&scenario.doc, path) {
        return Some(value.clone());
    }
    let raw: raw::RawScenario = toml::Value::Table(scenario.doc.clone()).try_into().ok()?;
    let full = toml::Value::try_from(&raw).ok()?;
    doc::get(full.as_table()?, path).cloned()
}

/// The dotted paths of `table`'s leaves (arrays count as leaves), under `prefix`.
fn collect_leaves(prefix: &str, table: &toml::Table, keys: &mut Vec<String>) {
    for (name, value) in table {
        let path = if prefix.is_empty() { name.clone() } else { format!("{prefix}.{name}") };
        match value {
            toml::Value::Table(inner) => collect_leaves(&path, inner, keys),
            _ => keys.push(path),
        }
    }
}

/// Sections whose keys cannot change once a run has started.
const FROZEN_SECTIONS: [&str; 6] = ["scenario", "atmosphere", "entry", "events", "dispersions", "attitude"];

impl Scenario {
    /// Builds a scenario from its text, applying `overrides`; `read_table` returns the text
    /// of an atmosphere table named relative to the scenario.
    pub fn from_source(
        source: Source,
        overrides: &[Override],
        read_table: &dyn Fn(&str) -> Result<String, TableReadError>,
    ) -> Result<Self, ScenarioError> {
        validate::build(Arc::new(source), overrides.to_vec(), validate::TableSource::Read(read_table), true)
    }

    /// The same scenario with one more value set, as a `set` event or the operator does
    /// during a run. Entry state, atmosphere, events and metadata are frozen.
    pub fn with_set(&self, key: &KeyPath, value: toml::Value) -> Result<Self, ScenarioError> {
        if let Some(section) = key.section().filter(|s| FROZEN_SECTIONS.contains(s)) {
            return Err(ScenarioError::Invalid {
                origin: self.source.label(),
                problems: vec![Problem {
                    key: key.to_string(),
                    location: Location::Unknown,
                    message: format!("`{section}.*` cannot be changed during a run"),
                }],
            });
        }
        validate::rebuild(self, Override { path: key.clone(), text: format!("{key}={value}"), value })
    }

    /// The whole document as the scenario stands (its events included).
    pub fn document(&self) -> toml::Table {
        let mut doc = self.doc.clone();
        if let Some(events) = &self.events_doc {
            doc.insert("events".into(), (**events).clone());
        }
        doc
    }

    /// The same scenario with more values set (a campaign's dispersed values). Unlike
    /// [`Scenario::with_set`] any section may change; the atmosphere table is not re-read.
    pub fn with_overrides(&self, extra: &[Override]) -> Result<Self, ScenarioError> {
        let mut overrides = self.overrides.clone();
        overrides.extend_from_slice(extra);
        validate::build(
            self.source.clone(),
            overrides,
            validate::TableSource::Loaded(self.table.clone()),
            false,
        )
    }

    /// The scenario document with its overrides applied, as TOML text.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(&self.document())
    }

    /// Every key a `set` may change during a run (defaults included), sorted: what the
    /// console's `:` prompt completes.
    pub fn settable_keys(&self) -> Vec<String> {
        let mut keys = Vec::new();
        collect_leaves("", &self.doc, &mut keys);
        let raw: Option<raw::RawScenario> = toml::Value::Table(self.doc.clone()).try_into().ok();
        if let Some(toml::Value::Table(full)) = raw.and_then(|r| toml::Value::try_from(&r).ok()) {
            collect_leaves("", &full, &mut keys);
        }
        keys.retain(|k| !FROZEN_SECTIONS.contains(&k.split('.').next().unwrap_or_default()));
        keys.extend(laws::parameter_keys().into_iter().map(String::from));
        keys.sort();
        keys.dedup();
        keys
    }

    /// The altitude the run ends at: the parachute's, or the ground.
    pub fn end_altitude_m(&self) -> f64 {
        self.end.parachute_altitude_m
    }
}
