//! The checked values a flight is built from ([`Config`]: every value in range, times in
//! nanosecond ticks), the key paths and values of a `set`, and what the engine asks of the
//! scenario behind a flight ([`Reconfigurable`]). Reading and checking files is not done
//! here: the scenario crate turns a file into these values.

use std::fmt;
use std::sync::Arc;

use crate::control::{ControlConfig, JetId, Thrusters};
use crate::integrate::IntegratorConfig;
use crate::model::{Model, State};
use crate::motion::AttitudeConfig;

/// A key path that does not parse, or does not fit the document.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct KeyError(pub String);

/// One step of a key path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    Key(String),
    Index(usize),
}

/// A dotted key path into the document.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct KeyPath(pub Vec<Segment>);

impl KeyPath {
    /// Parses `a.b.c`, `events[1].time_s` or `events.1.time_s`.
    pub fn parse(text: &str) -> Result<Self, KeyError> {
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (name, indices) = match part.find('[') {
                Some(open) => (&part[..open], &part[open..]),
                None => (part, ""),
            };
            if name.is_empty() && indices.is_empty() {
                return Err(KeyError(format!("`{text}` is not a key path (empty part)")));
            }
            if !name.is_empty() {
                match name.parse::<usize>() {
                    Ok(index) if !segments.is_empty() => segments.push(Segment::Index(index)),
                    _ => segments.push(Segment::Key(name.to_string())),
                }
            }
            let mut rest = indices;
            while let Some(stripped) = rest.strip_prefix('[') {
                let close = stripped.find(']').ok_or_else(|| KeyError(format!("`{text}`: unclosed `[`")))?;
                let index = stripped[..close]
                    .parse::<usize>()
                    .map_err(|_| KeyError(format!("`{text}`: bad index")))?;
                segments.push(Segment::Index(index));
                rest = &stripped[close + 1..];
            }
            if !rest.is_empty() {
                return Err(KeyError(format!("`{text}` is not a key path")));
            }
        }
        Ok(Self(segments))
    }

    /// The first key (the section).
    pub fn section(&self) -> Option<&str> {
        match self.0.first() {
            Some(Segment::Key(key)) => Some(key),
            _ => None,
        }
    }

    pub fn child(&self, key: &str) -> Self {
        let mut segments = self.0.clone();
        segments.push(Segment::Key(key.to_string()));
        Self(segments)
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, segment) in self.0.iter().enumerate() {
            match segment {
                Segment::Key(key) if i == 0 => write!(f, "{key}")?,
                Segment::Key(key) => write!(f, ".{key}")?,
                Segment::Index(index) => write!(f, "[{index}]")?,
            }
        }
        Ok(())
    }
}

/// The value a `set` gives a key, in the scenario file's own syntax (`8.0`, `"rk4"`, `[1, 2]`).
/// The engine carries it to the scenario behind the flight, which reads and checks it; the
/// engine itself never interprets it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SetValue(String);

impl SetValue {
    pub fn new(text: impl Into<String>) -> Self {
        Self(text.into())
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for SetValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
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
    /// What the deploy criterion on α reads.
    pub alpha_measure: AlphaMeasure,
}

/// What the deploy criterion on α reads (`criteria.alpha_measure`): α at the deploy instant,
/// one sample of a signal that beats between the coning modes, or the slowly varying
/// amplitude it beats under.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AlphaMeasure {
    #[default]
    Instant,
    Envelope,
}

/// What a scheduled event does.
#[derive(Clone, Debug, PartialEq)]
pub enum EventAction {
    FailOff(JetId),
    StuckOn(JetId),
    Restore(JetId),
    ControlOff,
    ControlOn,
    Set { key: KeyPath, value: SetValue },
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

impl Event {
    /// The `file_index` of a jet failure a campaign drew (not in the file).
    pub const DRAWN: usize = usize::MAX;
}

impl EventAction {
    /// A jet's health changing: what a drill keeps from the operator.
    pub fn is_jet_fault(&self) -> bool {
        matches!(self, EventAction::FailOff(_) | EventAction::StuckOn(_) | EventAction::Restore(_))
    }

    /// What the event does, e.g. `roll- fails off`, `set control.a_alpha = 8.0`.
    pub fn describe(&self) -> String {
        match self {
            EventAction::FailOff(j) => format!("{j} fails off"),
            EventAction::StuckOn(j) => format!("{j} sticks on"),
            EventAction::Restore(j) => format!("{j} restored"),
            EventAction::ControlOff => "control off".to_string(),
            EventAction::ControlOn => "control on".to_string(),
            EventAction::Set { key, value } => format!("set {key} = {value}"),
        }
    }
}

/// A checked scenario as the engine flies it: every value in range, times in nanosecond
/// ticks.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub name: String,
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
    /// The malfunctions this flight flies, armed from its start (the library's others are
    /// the scenario crate's); shared like the events.
    pub malfunctions: Arc<Vec<crate::malfunction::Malfunction>>,
    pub sample_every_ns: i64,
    pub rehearsal: Rehearsal,
    /// The procedures alarms and malfunctions call; shared like the events.
    pub procedures: Arc<Vec<crate::procedure::Procedure>>,
}

/// What a rehearsal asks of the operator beside flying.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rehearsal {
    /// The flight asks for the deploy go/no-go call at the end of the first step at or
    /// below this altitude; at or below the parachute's altitude it never asks.
    pub go_no_go_altitude_m: f64,
    /// Wall time the console waits for the call before the flight flies on without one
    /// (the engine keeps no wall clock: this is the console's).
    pub go_no_go_timeout_s: f64,
}

impl Default for Rehearsal {
    fn default() -> Self {
        Self { go_no_go_altitude_m: 15_000.0, go_no_go_timeout_s: 30.0 }
    }
}

impl Config {
    /// The altitude the run ends at: the parachute's, or the ground.
    pub fn end_altitude_m(&self) -> f64 {
        self.end.parachute_altitude_m
    }
}

/// The scenario behind a flight, as the engine sees it: its checked values, and the same
/// scenario with one more value set (a `set` event or an operator's `set` during the flight),
/// checked by the scenario's own rules.
pub trait Reconfigurable: Clone {
    type SetError: fmt::Display;

    fn config(&self) -> &Config;

    fn with_set(&self, key: &KeyPath, value: &SetValue) -> Result<Self, Self::SetError>;
}

/// Why a flight of bare checked values refuses a `set`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`set {0}`: this flight was built from checked values alone, with no scenario document to change")]
pub struct NoDocument(pub String);

/// Bare checked values fly, but cannot be changed by a `set` (that needs the scenario's rules).
impl Reconfigurable for Config {
    type SetError = NoDocument;

    fn config(&self) -> &Config {
        self
    }

    fn with_set(&self, key: &KeyPath, _value: &SetValue) -> Result<Self, NoDocument> {
        Err(NoDocument(key.to_string()))
    }
}
