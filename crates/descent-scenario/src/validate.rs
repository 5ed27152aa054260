//! Raw → checked: deserialises the document, range-checks every value and collects every
//! problem with its key path, then locates each in the file or the override it came from.

use std::sync::Arc;

use super::checker::Checker;
use super::doc;
use super::error::{NotAllowed, TableReadError, cap_echo};
use super::raw::{AtmosphereModel, EntryAttitudeMode, EventKind, RawScenario, RawVehicle};
use super::{ExternalLawKeys, Location, Override, Problem, Scenario, ScenarioError, Source};
use descent_core::config::{Config, Criteria, EndConfig, Event, EventAction};
use descent_core::config::{KeyPath, Segment};
use descent_core::control::{ControlConfig, JetPair, Thrusters};
use descent_core::control::{JetId, ThrusterMode};
use descent_core::integrate::{IntegratorConfig, StepControl, Tolerance, ticks};
use descent_core::model::atmosphere::GLENN_CEILING_M;
use descent_core::model::{Aero, Atmosphere, AtmosphereTable, Model, Planet, State, Vehicle};
use descent_core::motion::EntryModes;
use descent_core::motion::{AttitudeConfig, BodyInputs};

/// Building and changing a scenario: every way goes through the same checks.
impl Scenario {
    /// Builds a scenario from its text, applying `overrides`; `read_table` returns the text
    /// of an atmosphere table named relative to the scenario.
    pub fn from_source(
        source: Source,
        overrides: &[Override],
        read_table: &dyn Fn(&str) -> Result<String, TableReadError>,
    ) -> Result<Self, ScenarioError> {
        build(Arc::new(source), overrides.to_vec(), TableSource::Read(read_table), true)
    }

    /// The same scenario with one more value set, as a `set` event or the operator does
    /// during a run. Entry state, atmosphere, events and metadata are frozen.
    pub fn with_value(&self, key: &KeyPath, value: toml::Value) -> Result<Self, ScenarioError> {
        let frozen =
            key.section().filter(|s| super::scenario::FROZEN_SECTIONS.contains(s)).map(str::to_string);
        let frozen = frozen.or_else(|| {
            let text = key.to_string();
            let table = super::scenario::FROZEN_CONTROL_TABLE;
            (text == table || text.starts_with(&format!("{table}."))).then(|| table.to_string())
        });
        if let Some(section) = frozen {
            return Err(ScenarioError::Invalid {
                origin: self.source.label(),
                problems: vec![Problem {
                    key: key.to_string(),
                    location: Location::Unknown,
                    message: format!("`{section}.*` cannot be changed during a run"),
                }],
            });
        }
        rebuild(self, Override { path: key.clone(), text: format!("{key}={value}"), value })
    }

    /// The same scenario with more values set (a campaign's dispersed values). Unlike
    /// [`Scenario::with_value`] any section may change; the atmosphere table is not re-read.
    pub fn with_overrides(&self, extra: &[Override]) -> Result<Self, ScenarioError> {
        let mut overrides = self.overrides.clone();
        overrides.extend_from_slice(extra);
        let mut scenario =
            build(self.source.clone(), overrides, TableSource::Loaded(self.table.clone()), false)?;
        scenario.keep_malfunctions_of(self);
        Ok(scenario)
    }
}

/// How the atmosphere table is obtained.
pub(super) enum TableSource<'a> {
    /// Read and parse it (first load).
    Read(&'a dyn Fn(&str) -> Result<String, TableReadError>),
    /// Already loaded (a `set` during a run cannot change the atmosphere).
    Loaded(Option<Arc<AtmosphereTable>>),
}

pub(super) fn build(
    source: Arc<Source>,
    overrides: Vec<Override>,
    tables: TableSource<'_>,
    check_events: bool,
) -> Result<Scenario, ScenarioError> {
    let (opened, limit) = (crate::load::tables_at_most(&source.text), crate::load::SCENARIO_TABLE_LIMIT);
    if opened > limit {
        return Err(ScenarioError::TooManyTables { origin: source.label(), tables: opened, limit });
    }
    let doc: toml::Table = toml::from_str(&source.text).map_err(|e| {
        let (line, column) = doc::line_column(&source.text, e.span().map_or(0, |s| s.start));
        ScenarioError::Syntax {
            origin: source.label(),
            line,
            column,
            message: e.message().trim().to_string(),
        }
    })?;
    build_from(source, overrides.clone(), overrides, doc, tables, check_events)
}

/// A scenario `set` during a run: the base's document (its events left out: they are
/// frozen during a run and were checked at load) with one more value, checked again. Its
/// cost does not grow with the number of events or of earlier sets.
pub(super) fn rebuild(base: &Scenario, set: Override) -> Result<Scenario, ScenarioError> {
    let doc = base.doc.clone();
    let mut scenario = build_from(
        base.source.clone(),
        base.overrides.clone(),
        vec![set],
        doc,
        TableSource::Loaded(base.table.clone()),
        false,
    )?;
    scenario.config.events = base.config.events.clone();
    scenario.events_doc = base.events_doc.clone();
    scenario.case = base.case;
    scenario.keep_malfunctions_of(base);
    Ok(scenario)
}

impl Scenario {
    /// A scenario rebuilt from `base` (a `set`, a campaign's draw) offers and arms the same
    /// malfunctions: the library was read and checked once, at load.
    fn keep_malfunctions_of(&mut self, base: &Scenario) {
        self.malfunctions = base.malfunctions.clone();
        self.config.malfunctions = base.config.malfunctions.clone();
        self.config.procedures = base.config.procedures.clone();
    }
}

/// Applies `apply` to `doc` and checks the result; `overrides` is what the scenario keeps
/// as its own overrides (problems are located at the last one that touches the key).
fn build_from(
    source: Arc<Source>,
    overrides: Vec<Override>,
    apply: Vec<Override>,
    mut doc: toml::Table,
    tables: TableSource<'_>,
    check_events: bool,
) -> Result<Scenario, ScenarioError> {
    let origin = source.label();
    let locating: Vec<&Override> = overrides.iter().chain(&apply).collect();
    let locate = |key: &KeyPath| -> Location {
        let key_text = key.to_string();
        if let Some(o) = locating.iter().rev().find(|o| {
            let set = o.path.to_string();
            key_text == set
                || key_text.starts_with(&format!("{set}."))
                || set.starts_with(&format!("{key_text}."))
        }) {
            return Location::Override(o.text.clone());
        }
        match doc::locate(&source.text, key) {
            Some((line, column)) => Location::File { line, column },
            None => Location::Unknown,
        }
    };
    let invalid = |problems: Vec<(KeyPath, String)>| ScenarioError::Invalid {
        origin: origin.clone(),
        problems: problems
            .into_iter()
            .map(|(key, message)| {
                let (key, message) = name_missing_section(key, message);
                Problem {
                    location: locate(&key),
                    key: cap_echo(&key.to_string()),
                    message: cap_echo(&message),
                }
            })
            .collect(),
    };

    for o in &apply {
        doc::set(&mut doc, &o.path, o.value.clone())
            .map_err(|e| invalid(vec![(o.path.clone(), e.to_string())]))?;
    }
    // The laws' keys are checked by the laws' own rules (`laws`), not by serde.
    let mut fixed = doc.clone();
    super::laws::strip(&mut fixed);
    let raw: RawScenario = serde_path_to_error::deserialize(toml::Value::Table(fixed)).map_err(|e| {
        let key = doc::key_path_of(e.path());
        invalid(vec![(key, e.inner().message().trim().replace("expected f64", "expected a number"))])
    })?;

    let mut checker = Checker::default();
    let reader = match &tables {
        TableSource::Read(read) => Some(*read),
        TableSource::Loaded(_) => None,
    };
    let table = match (&raw.atmosphere.model, tables) {
        (AtmosphereModel::Table, TableSource::Read(read)) => load_table(&raw, read, &mut checker),
        (AtmosphereModel::Table, TableSource::Loaded(table)) => table,
        _ => None,
    };
    let mut scenario = check(&raw, table, &mut checker, source.clone(), overrides.clone(), doc.clone());
    if let (Some(scenario), Some(read)) = (scenario.as_mut(), reader) {
        let library = load_malfunctions(&raw, read, &source, &mut checker)?;
        scenario.config.procedures = Arc::new(library.procedures.clone());
        scenario.malfunctions = Arc::new(library);
    }
    if check_events && let Some(scenario) = &scenario {
        check_set_events(scenario, &mut checker);
    }
    match scenario {
        Some(scenario) if checker.problems.is_empty() => {
            // Dispersions are part of the scenario: a spread that cannot be drawn is a load
            // error wherever the scenario is loaded, not a campaign's surprise. (Only at the
            // first load: a campaign run's drawn values or a set during a run leave them as
            // they were checked, and checking them again per run would cost a campaign time.)
            if check_events && scenario.dispersions.is_some() {
                let accepts = |key: &KeyPath, value: f64| accepts(&scenario, key, value);
                super::dispersion::Dispersions::parse_within(&scenario, Some(&accepts))?;
            }
            Ok(scenario)
        }
        _ => Err(invalid(checker.problems)),
    }
}

/// The scenario's own `[[malfunction]]` entries and those of the file its `malfunctions` key
/// names (read relative to it), checked together; the file's problems are located in it.
fn load_malfunctions(
    raw: &RawScenario,
    read: &dyn Fn(&str) -> Result<String, TableReadError>,
    source: &Source,
    checker: &mut Checker,
) -> Result<super::library::Library, ScenarioError> {
    use super::library::{Written, check, located};
    let origin_of = |name: &str| match &source.origin {
        super::Origin::File(path) => {
            path.parent().unwrap_or(std::path::Path::new("")).join(name).display().to_string()
        }
        super::Origin::Builtin(_) => format!("built-in:{name}"),
    };
    // A built-in scenario offers the shipped library unless it names its own.
    let builtin = matches!(source.origin, super::Origin::Builtin(_)).then_some(super::builtin::MALFUNCTIONS);
    let file = match raw.malfunctions.as_deref().or(builtin) {
        Some(name) => match read_library_file(name, read, &origin_of(name)) {
            Ok(read) => Some((origin_of(name), read)),
            Err(LibraryFileError::Unreadable(message)) => {
                checker.problem(&key("malfunctions"), message);
                None
            }
            Err(LibraryFileError::Invalid(error)) => return Err(error),
        },
        None => None,
    };
    let mut lists =
        vec![Written { entries: &raw.malfunction, procedures: &raw.procedure, origin: source.label() }];
    if let Some((origin, (_, entries, procedures))) = &file {
        lists.push(Written { entries, procedures, origin: origin.clone() });
    }
    let mut checkers = vec![std::mem::take(checker), Checker::default()];
    let library = check(&lists, &mut checkers);
    let file_problems = checkers.pop().map(|c| c.problems).unwrap_or_default();
    *checker = checkers.pop().unwrap_or_default();
    match file {
        Some((origin, (text, _, _))) if !file_problems.is_empty() => {
            Err(located(&origin, &text, file_problems))
        }
        _ => Ok(library),
    }
}

/// Why a library file could not be taken: unreadable (a problem of the scenario's
/// `malfunctions` key), or unparsable (located in the file itself).
enum LibraryFileError {
    Unreadable(String),
    Invalid(ScenarioError),
}

/// Reads the library file a scenario names (its text, from the scenario's folder or the
/// embedded files) and parses it; its problems are located in it.
fn read_library_file(
    name: &str,
    read: &dyn Fn(&str) -> Result<String, TableReadError>,
    origin: &str,
) -> Result<(String, Vec<super::library::RawMalfunction>, Vec<super::library::RawProcedure>), LibraryFileError>
{
    let text =
        read(name).map_err(|e| LibraryFileError::Unreadable(format!("cannot read `{name}`: {}", e.0)))?;
    let (opened, limit) = (crate::load::tables_at_most(&text), crate::load::SCENARIO_TABLE_LIMIT);
    if opened > limit {
        let error = ScenarioError::TooManyTables { origin: origin.to_string(), tables: opened, limit };
        return Err(LibraryFileError::Invalid(error));
    }
    let value: toml::Table = toml::from_str(&text).map_err(|e| {
        let (line, column) = doc::line_column(&text, e.span().map_or(0, |s| s.start));
        let message = e.message().trim().to_string();
        LibraryFileError::Invalid(ScenarioError::Syntax { origin: origin.to_string(), line, column, message })
    })?;
    let raw: super::library::RawLibraryFile = serde_path_to_error::deserialize(toml::Value::Table(value))
        .map_err(|e| {
            let key = doc::key_path_of(e.path());
            let message = e.inner().message().trim().replace("expected f64", "expected a number");
            LibraryFileError::Invalid(super::library::located(origin, &text, vec![(key, message)]))
        })?;
    Ok((text, raw.malfunction, raw.procedure))
}

/// Whether `scenario` accepts `value` at `key` (why not, if it does not): a dispersion's
/// draws are checked with it.
fn accepts(scenario: &Scenario, key: &KeyPath, value: f64) -> Result<(), String> {
    let set =
        Override { path: key.clone(), value: toml::Value::Float(value), text: format!("{key}={value}") };
    match rebuild(scenario, set) {
        Ok(_) => Ok(()),
        Err(ScenarioError::Invalid { problems, .. }) => {
            Err(problems.first().map_or_else(String::new, |p| p.message.clone()))
        }
        Err(e) => Err(e.to_string()),
    }
}

fn load_table(
    raw: &RawScenario,
    read: &dyn Fn(&str) -> Result<String, TableReadError>,
    checker: &mut Checker,
) -> Option<Arc<AtmosphereTable>> {
    let key = KeyPath::parse("atmosphere.table").ok()?;
    let Some(name) = &raw.atmosphere.table else {
        checker.problem(&key, "the `table` model needs a CSV path (relative to the scenario's folder)");
        return None;
    };
    let text = match read(name) {
        Ok(text) => text,
        Err(message) => {
            checker.problem(&key, format!("cannot read `{name}`: {message}"));
            return None;
        }
    };
    match super::table::read_table(&text) {
        Ok(table) => Some(Arc::new(table)),
        Err(e) => {
            checker.problem(&key, format!("`{name}`: {e}"));
            None
        }
    }
}

/// A body's principal moments obey the triangle inequality (I_x ≤ I_y + I_z, since
/// I_y + I_z − I_x = 2∫x² dm ≥ 0): with I_y = I_z = I, no body has I_x > 2·I, and a model
/// flying one would be flying nothing real. Each moment's own sign is checked beside it.
fn check_inertia_triangle(v: &RawVehicle, c: &mut Checker) {
    let (axial, transverse) = (v.inertia_axial_kg_m2, v.inertia_transverse_kg_m2);
    if axial > 0.0 && transverse > 0.0 && transverse.is_finite() {
        c.require(
            "vehicle",
            "inertia_axial_kg_m2",
            axial,
            axial <= 2.0 * transverse,
            &format!(
                "at most 2 × vehicle.inertia_transverse_kg_m2 = {} (no rigid body has I_x > I_y + I_z)",
                2.0 * transverse
            ),
        );
    }
}

fn key(text: &str) -> KeyPath {
    KeyPath::parse(text).unwrap_or_default()
}

/// Range-checks everything; returns the scenario when the raw values could be assembled
/// (problems may still have been found).
fn check(
    raw: &RawScenario,
    table: Option<Arc<AtmosphereTable>>,
    c: &mut Checker,
    source: Arc<Source>,
    overrides: Vec<Override>,
    doc: toml::Table,
) -> Option<Scenario> {
    let planet = Planet {
        radius_m: c.positive("planet", "radius_m", raw.planet.radius_m),
        surface_gravity_m_s2: c.positive("planet", "surface_gravity_m_s2", raw.planet.surface_gravity_m_s2),
    };
    let v = &raw.vehicle;
    let vehicle = Vehicle {
        mass_kg: c.positive("vehicle", "mass_kg", v.mass_kg),
        base_radius_m: c.positive("vehicle", "base_radius_m", v.base_radius_m),
        length_m: c.positive("vehicle", "length_m", v.length_m),
        inertia_axial_kg_m2: c.positive("vehicle", "inertia_axial_kg_m2", v.inertia_axial_kg_m2),
        inertia_transverse_kg_m2: c.positive(
            "vehicle",
            "inertia_transverse_kg_m2",
            v.inertia_transverse_kg_m2,
        ),
    };
    check_inertia_triangle(v, c);
    let a = &raw.aero;
    let s = &raw.asymmetry;
    let aero = Aero {
        cx1: c.non_negative("aero", "cx1", a.cx1),
        cy1: c.finite("aero", "cy1", a.cy1),
        mz1: c.negative("aero", "mz1", a.mz1),
        mz10: c.negative("aero", "mz10", a.mz10),
        my0_shape: c.finite("aero", "my0_shape", a.my0_shape),
        mz0_shape: c.finite("aero", "mz0_shape", a.mz0_shape),
        dy: c.finite("asymmetry", "dy", s.dy),
        dz: c.finite("asymmetry", "dz", s.dz),
    };
    let epsilon = c.positive("asymmetry", "epsilon", s.epsilon);
    let k_alpha_bound = c.positive("asymmetry", "k_alpha_bound", s.k_alpha_bound);

    let e = &raw.entry;
    let entry = State {
        velocity_m_s: c.within(
            "entry",
            "velocity_m_s",
            e.velocity_m_s,
            (1e-3, MAX_ENTRY_SPEED_M_S),
            "no Mars entry is faster; the escape speed is 5 km/s",
        ),
        flight_path_rad: c.require(
            "entry",
            "flight_path_angle_rad",
            e.flight_path_angle_rad,
            e.flight_path_angle_rad.abs() < std::f64::consts::FRAC_PI_2,
            "within (−π/2, π/2)",
        ),
        altitude_m: c.finite("entry", "altitude_m", e.altitude_m),
        roll_rate_rad_s: c.finite("entry", "roll_rate_rad_s", e.roll_rate_rad_s),
        alpha_rad: c.require(
            "entry",
            "alpha_rad",
            e.alpha_rad,
            (0.0..=std::f64::consts::PI).contains(&e.alpha_rad),
            "within [0, π] (a spatial angle of attack)",
        ),
        phase_rad: c.finite("entry", "phase_rad", e.phase_rad),
    };

    let end = EndConfig {
        parachute_altitude_m: c.non_negative("end", "parachute_altitude_m", raw.end.parachute_altitude_m),
        max_time_ns: c.duration_ns("end", "max_time_s", raw.end.max_time_s),
    };
    if entry.altitude_m.is_finite() && entry.altitude_m <= end.parachute_altitude_m {
        c.problem(
            &key("entry.altitude_m"),
            format!(
                "{}: must be above end.parachute_altitude_m = {}",
                entry.altitude_m, end.parachute_altitude_m
            ),
        );
    }

    let atmosphere = check_atmosphere(raw, table.clone(), entry.altitude_m, end.parachute_altitude_m, c)?;

    let external = check_external(raw, c);
    let control = ControlConfig {
        mode: raw.control.law,
        law_values: super::laws::check(&doc, c),
        period_ns: c.duration_ns("control", "period_s", raw.control.period_s),
        law_fault: raw.control.external.as_ref().map(|e| e.fault).unwrap_or_default(),
        channels: raw.control.channels,
    };
    if control.mode == descent_core::control::ControlMode::Manual {
        let laws: Vec<&str> = descent_core::control::LawKind::ALL.iter().map(|k| k.name()).collect();
        c.problem(
            &key("control.law"),
            format!("must be one of {}, off, external (manual control is for the console)", laws.join(", ")),
        );
    }
    if control.mode == descent_core::control::ControlMode::External
        && raw.thrusters.mode == ThrusterMode::Ideal
    {
        c.problem(
            &key("control.law"),
            "an external law needs thrusters.mode = \"pulse\": ideal jets would ask it at every right-hand-side evaluation",
        );
    }

    let t = &raw.thrusters;
    let pair = |c: &mut Checker, name: &str, p: &super::raw::RawJetPair| JetPair {
        thrust_n: c.positive(&format!("thrusters.{name}"), "thrust_n", p.thrust_n),
        arm_m: c.positive(&format!("thrusters.{name}"), "arm_m", p.arm_m),
    };
    let thrusters = Thrusters {
        mode: t.mode,
        min_on_ns: {
            c.non_negative("thrusters", "min_on_s", t.min_on_s);
            ticks(t.min_on_s.max(0.0))
        },
        isp_s: c.positive("thrusters", "isp_s", t.isp_s),
        roll: pair(c, "roll", &t.roll),
        transverse: pair(c, "transverse", &t.transverse),
    };
    if t.mode == ThrusterMode::Pulse && t.min_on_s.is_finite() && t.min_on_s > raw.control.period_s {
        c.problem(
            &key("thrusters.min_on_s"),
            format!("{}: must not exceed control.period_s = {}", t.min_on_s, raw.control.period_s),
        );
    }

    let attitude = check_attitude(raw, &doc, c);
    let integrator = check_integrator(raw, c);
    let cr = &raw.criteria;
    let criteria = Criteria {
        alpha_max_rad: c.non_negative("criteria", "alpha_max_rad", cr.alpha_max_rad),
        omega_x_max_rad_s: c.non_negative("criteria", "omega_x_max_rad_s", cr.omega_x_max_rad_s),
        settle_alpha_rad: c.non_negative("criteria", "settle_alpha_rad", cr.settle_alpha_rad),
        settle_omega_x_rad_s: c.non_negative("criteria", "settle_omega_x_rad_s", cr.settle_omega_x_rad_s),
        deploy_mach_max: cr.deploy_mach_max.map(|v| c.positive("criteria", "deploy_mach_max", v)),
        deploy_dynamic_pressure_max_pa: cr
            .deploy_dynamic_pressure_max_pa
            .map(|v| c.positive("criteria", "deploy_dynamic_pressure_max_pa", v)),
        alpha_measure: cr.alpha_measure,
    };
    let sample_every_ns = {
        c.non_negative("output", "sample_every_s", raw.output.sample_every_s);
        ticks(raw.output.sample_every_s.max(0.0))
    };
    let events = check_events(raw, end.max_time_ns, c);
    let rehearsal = check_rehearsal(&raw.rehearsal, c);

    let config = Config {
        name: raw.scenario.name.clone(),
        model: Model::new(planet, vehicle, aero, atmosphere, epsilon),
        k_alpha_bound,
        entry,
        control,
        thrusters,
        attitude,
        integrator,
        end,
        criteria,
        events: Arc::new(events),
        malfunctions: Arc::new(Vec::new()),
        sample_every_ns,
        rehearsal,
        procedures: Arc::new(Vec::new()),
    };
    Some(Scenario {
        config,
        external,
        description: raw.scenario.description.clone(),
        dispersions: raw.dispersions.clone(),
        source,
        events_doc: doc.get("events").cloned().map(Arc::new),
        doc: without_events(doc),
        overrides,
        case: None,
        table,
        malfunctions: Arc::default(),
    })
}

/// `[control.external]`: at most one way to reach the law, and timeouts in (0, 1e6] s.
fn check_external(raw: &RawScenario, c: &mut Checker) -> ExternalLawKeys {
    let Some(e) = &raw.control.external else { return ExternalLawKeys::default() };
    if e.exec.is_some() && e.connect.is_some() {
        c.problem(&key("control.external.connect"), "give `exec` or `connect`, not both");
    }
    if e.exec.as_deref().is_some_and(|s| s.trim().is_empty()) {
        c.problem(&key("control.external.exec"), "the command is empty");
    }
    let timeout = |c: &mut Checker, name: &str, value: f64| {
        c.require("control.external", name, value, value > 0.0 && value <= 1e6, "within (0, 1e6] s")
    };
    ExternalLawKeys {
        exec: e.exec.clone(),
        connect: e.connect.clone(),
        timeout_s: timeout(c, "timeout_s", e.timeout_s),
        start_timeout_s: timeout(c, "start_timeout_s", e.start_timeout_s),
    }
}

/// The fastest entry a scenario may give (m/s).
const MAX_ENTRY_SPEED_M_S: f64 = 30_000.0;
/// The tightest relative tolerance of the variable step: below it rounding alone makes
/// every step fail and the step would grind at its minimum.
const MIN_RTOL: f64 = 1e-12;

/// A section missing from the file is reported at its own name, not at the empty path of
/// the whole document.
fn name_missing_section(key: KeyPath, message: String) -> (KeyPath, String) {
    if !key.0.is_empty() {
        return (key, message);
    }
    match message.strip_prefix("missing field `").and_then(|rest| rest.strip_suffix('`')) {
        Some(section) => (KeyPath(vec![Segment::Key(section.into())]), "this section is missing".into()),
        None => (KeyPath(vec![Segment::Key("(document)".into())]), message),
    }
}

/// The document without its `[[events]]` (kept apart so a `set` during a run does not copy
/// every event).
fn without_events(mut doc: toml::Table) -> toml::Table {
    doc.remove("events");
    // The malfunctions are read once, at load; a drill's view of the document must not
    // show them.
    doc.remove("malfunction");
    doc
}

/// `[attitude]`: the gate is a half-width in (0, π/2] (at π/2 the jets fire whatever the
/// direction), docs/model.md section 13.
fn check_attitude(raw: &RawScenario, doc: &toml::Table, c: &mut Checker) -> AttitudeConfig {
    let a = &raw.attitude;
    let transverse_gate_rad = c.require(
        "attitude",
        "transverse_gate_rad",
        a.transverse_gate_rad,
        a.transverse_gate_rad > 0.0 && a.transverse_gate_rad <= std::f64::consts::FRAC_PI_2,
        "within (0, π/2]",
    );
    AttitudeConfig {
        model: a.model,
        transverse_gate_rad,
        entry_modes: check_entry_modes(raw, doc, c),
        body: check_body_inputs(raw, c),
    }
}

/// The fastest planet rotation accepted (rad/s): Mars turns at 7.09e-5.
const MAX_PLANET_ROTATION_RAD_S: f64 = 1e-3;
/// The largest |C_mq + C_mα̇| accepted: measured capsules lie within a few tenths.
const MAX_PITCH_DAMPING: f64 = 10.0;

/// The inputs beyond the paper's (docs/model.md section 14): a damping coefficient of either
/// sign within ±10, a centre of mass inside the base radius, finite shape moments, a planet
/// turning slower than 1e-3 rad/s.
fn check_body_inputs(raw: &RawScenario, c: &mut Checker) -> BodyInputs {
    let a = &raw.aero;
    let c_mq = c.require("aero", "c_mq", a.c_mq, a.c_mq.abs() <= MAX_PITCH_DAMPING, "within [-10, 10]");
    let radius_m = raw.vehicle.base_radius_m;
    let cm_offset_m = raw.vehicle.cm_offset_m.map(|[y, z]| {
        let inside = y.is_finite() && z.is_finite() && y.hypot(z) < radius_m;
        if !inside {
            c.problem(
                &key("vehicle.cm_offset_m"),
                format!("[{y}, {z}]: the centre of mass must lie inside the base radius {radius_m} m"),
            );
        }
        [y, z]
    });
    let shape_moment = a.shape_moment.map(|[y, z]| {
        if !(y.is_finite() && z.is_finite()) {
            c.problem(&key("aero.shape_moment"), format!("[{y}, {z}]: must be finite"));
        }
        [y, z]
    });
    let rotation = raw.planet.rotation_rad_s;
    let planet_rotation_rad_s = c.require(
        "planet",
        "rotation_rad_s",
        rotation,
        rotation.abs() <= MAX_PLANET_ROTATION_RAD_S,
        "within [-1e-3, 1e-3] rad/s (Mars turns at 7.09e-5)",
    );
    BodyInputs { c_mq, cm_offset_m, shape_moment, planet_rotation_rad_s }
}

/// `entry.attitude_mode` with its keys: `nutation_fraction` (in [0, 1]) and `mode_phase_rad`
/// are read by `mixed` only, and may not split α into two modes that cancel at entry. Both
/// have defaults (so that a dispersion has a nominal value to spread around); the document
/// tells whether the file gave them.
fn check_entry_modes(raw: &RawScenario, doc: &toml::Table, c: &mut Checker) -> EntryModes {
    let e = &raw.entry;
    if e.attitude_mode != EntryAttitudeMode::Mixed {
        for name in ["entry.nutation_fraction", "entry.mode_phase_rad"] {
            if doc::get(doc, &key(name)).is_some() {
                c.problem(&key(name), "is read only with entry.attitude_mode = \"mixed\"");
            }
        }
    }
    match e.attitude_mode {
        EntryAttitudeMode::Precession => EntryModes::Precession,
        EntryAttitudeMode::Nutation => EntryModes::Split { nutation_fraction: 1.0, mode_phase_rad: 0.0 },
        EntryAttitudeMode::Mixed => {
            let fraction = e.nutation_fraction;
            let nutation_fraction = c.require(
                "entry",
                "nutation_fraction",
                fraction,
                (0.0..=1.0).contains(&fraction),
                "within [0, 1]",
            );
            let mode_phase_rad = c.finite("entry", "mode_phase_rad", e.mode_phase_rad);
            // |f·e^{iδ} + 1 − f| = 0: the modes would cancel, and no tilt could be split so.
            let (sin, cos) = mode_phase_rad.sin_cos();
            let sum = (nutation_fraction * cos + 1.0 - nutation_fraction).hypot(nutation_fraction * sin);
            if nutation_fraction.is_finite() && mode_phase_rad.is_finite() && sum < 1e-6 {
                c.problem(
                    &key("entry.mode_phase_rad"),
                    "two modes of equal amplitude in opposite phase cancel: no α at entry is split so",
                );
            }
            EntryModes::Split { nutation_fraction, mode_phase_rad }
        }
    }
}

fn check_atmosphere(
    raw: &RawScenario,
    table: Option<Arc<AtmosphereTable>>,
    entry_altitude_m: f64,
    end_altitude_m: f64,
    c: &mut Checker,
) -> Option<Atmosphere> {
    let at = &raw.atmosphere;
    let unused = |c: &mut Checker, name: &str, present: bool, model: &str| {
        if present {
            c.problem(&key(&format!("atmosphere.{name}")), format!("is not used by the `{model}` model"));
        }
    };
    match at.model {
        AtmosphereModel::Table => {
            unused(c, "surface_density_kg_m3", at.surface_density_kg_m3.is_some(), "table");
            unused(c, "scale_height_m", at.scale_height_m.is_some(), "table");
            unused(c, "temperature_k", at.temperature_k.is_some(), "table");
            let table = table?;
            let (low, high) = table.range_m();
            if entry_altitude_m > high || end_altitude_m < low {
                c.problem(
                    &key("atmosphere.table"),
                    format!(
                        "the table covers {low} m to {high} m but the flight goes from {entry_altitude_m} m down to {end_altitude_m} m"
                    ),
                );
            }
            Some(Atmosphere::Table(table))
        }
        AtmosphereModel::Exponential => {
            unused(c, "table", at.table.is_some(), "exponential");
            let mut required = |name: &str, value: Option<f64>| match value {
                Some(v) => c.positive("atmosphere", name, v),
                None => {
                    c.problem(
                        &key(&format!("atmosphere.{name}")),
                        "is required by the `exponential` model (> 0)",
                    );
                    1.0
                }
            };
            Some(Atmosphere::Exponential {
                surface_density_kg_m3: required("surface_density_kg_m3", at.surface_density_kg_m3),
                scale_height_m: required("scale_height_m", at.scale_height_m),
                temperature_k: match at.temperature_k {
                    Some(v) => c.positive("atmosphere", "temperature_k", v),
                    None => descent_core::model::atmosphere::DEFAULT_TEMPERATURE_K,
                },
            })
        }
        AtmosphereModel::Glenn => {
            unused(c, "table", at.table.is_some(), "glenn");
            unused(c, "surface_density_kg_m3", at.surface_density_kg_m3.is_some(), "glenn");
            unused(c, "scale_height_m", at.scale_height_m.is_some(), "glenn");
            unused(c, "temperature_k", at.temperature_k.is_some(), "glenn");
            if entry_altitude_m > GLENN_CEILING_M {
                c.problem(
                    &key("entry.altitude_m"),
                    format!(
                        "{entry_altitude_m}: the `glenn` atmosphere is valid only up to {GLENN_CEILING_M} m (its temperature reaches 0 K at 112.5 km)"
                    ),
                );
            }
            Some(Atmosphere::Glenn)
        }
    }
}

fn check_integrator(raw: &RawScenario, c: &mut Checker) -> IntegratorConfig {
    let i = &raw.integrator;
    let config = IntegratorConfig {
        method: i.method,
        step_ns: c.duration_ns("integrator", "step_s", i.step_s),
        tolerance: Tolerance {
            rtol: c.within(
                "integrator",
                "rtol",
                i.rtol,
                (MIN_RTOL, 1.0),
                "a tighter tolerance is below what f64 arithmetic can meet",
            ),
            atol: c.positive("integrator", "atol", i.atol),
        },
        min_step_ns: c.duration_ns("integrator", "min_step_s", i.min_step_s),
        max_step_ns: c.duration_ns("integrator", "max_step_s", i.max_step_s),
    };
    if i.min_step_s > i.max_step_s {
        c.problem(
            &key("integrator.min_step_s"),
            format!("{}: must not exceed integrator.max_step_s = {}", i.min_step_s, i.max_step_s),
        );
    }
    if i.method.step_control() == StepControl::ErrorEstimate
        && !(i.min_step_s..=i.max_step_s).contains(&i.step_s)
    {
        c.problem(
            &key("integrator.step_s"),
            format!(
                "{}: the variable step starts within [min_step_s, max_step_s] = [{}, {}]",
                i.step_s, i.min_step_s, i.max_step_s
            ),
        );
    }
    config
}

fn check_events(raw: &RawScenario, max_time_ns: i64, c: &mut Checker) -> Vec<Event> {
    let mut events = Vec::new();
    for (index, event) in raw.events.iter().enumerate() {
        let field = |name: &str| key(&format!("events[{index}].{name}"));
        let time_ok = event.time_s.is_finite() && event.time_s >= 0.0 && ticks(event.time_s) <= max_time_ns;
        if !time_ok {
            c.problem(&field("time_s"), format!("{}: must be within [0, end.max_time_s]", event.time_s));
            continue;
        }
        let jet = || -> Result<JetId, NotAllowed> {
            let name = event.jet.as_deref().ok_or_else(|| NotAllowed("this action needs `jet`".into()))?;
            JetId::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = JetId::ALL.iter().map(|j| j.name()).collect();
                NotAllowed(format!("unknown jet `{name}` (jets: {})", names.join(", ")))
            })
        };
        let needs_jet = matches!(event.action, EventKind::FailOff | EventKind::StuckOn | EventKind::Restore);
        if !needs_jet && event.jet.is_some() {
            c.problem(&field("jet"), "is only used by fail_off, stuck_on and restore");
        }
        if event.action != EventKind::Set && (event.key.is_some() || event.value.is_some()) {
            c.problem(&field("key"), "`key` and `value` are only used by the `set` action");
        }
        let action = match event.action {
            EventKind::FailOff | EventKind::StuckOn | EventKind::Restore => match jet() {
                Ok(jet) => match event.action {
                    EventKind::FailOff => EventAction::FailOff(jet),
                    EventKind::StuckOn => EventAction::StuckOn(jet),
                    _ => EventAction::Restore(jet),
                },
                Err(message) => {
                    c.problem(&field("jet"), message.0);
                    continue;
                }
            },
            EventKind::ControlOff => EventAction::ControlOff,
            EventKind::ControlOn => EventAction::ControlOn,
            EventKind::Set => {
                let (Some(key_text), Some(value)) = (&event.key, &event.value) else {
                    c.problem(&field("key"), "the `set` action needs `key` and `value`");
                    continue;
                };
                match KeyPath::parse(key_text) {
                    Ok(path) => EventAction::Set { key: path, value: super::set_value(value) },
                    Err(message) => {
                        c.problem(&field("key"), message.to_string());
                        continue;
                    }
                }
            }
        };
        events.push(Event { at_ns: ticks(event.time_s), action, file_index: index });
    }
    // Same-time events keep their file order.
    events.sort_by_key(|e| e.at_ns);
    events
}

/// A `set` event must name a key that may change during a run and give it a valid value:
/// applied in time order, each must leave a valid scenario.
fn check_set_events(scenario: &Scenario, c: &mut Checker) {
    let mut current = scenario.clone();
    for event in scenario.config.events.iter() {
        let EventAction::Set { key: path, value } = &event.action else { continue };
        let index = event.file_index;
        match current.with_value(path, doc::parse_value(value.as_str())) {
            Ok(next) => current = next,
            Err(e) => {
                let what =
                    e.problems().iter().map(|p| format!("{}: {}", p.key, p.message)).collect::<Vec<_>>();
                c.problem(
                    &key(&format!("events[{index}].value")),
                    format!("setting `{path}` fails: {}", what.join("; ")),
                );
            }
        }
    }
}

/// The longest the console waits for the go/no-go call (an hour of wall time).
const MAX_GO_NO_GO_TIMEOUT_S: f64 = 3600.0;

fn check_rehearsal(raw: &super::raw::RawRehearsal, c: &mut Checker) -> descent_core::config::Rehearsal {
    let altitude_m = c.non_negative("rehearsal", "go_no_go_altitude_m", raw.go_no_go_altitude_m);
    let timeout_s = raw.go_no_go_timeout_s;
    c.require(
        "rehearsal",
        "go_no_go_timeout_s",
        timeout_s,
        timeout_s > 0.0 && timeout_s <= MAX_GO_NO_GO_TIMEOUT_S,
        "within (0, 3600] s of wall time",
    );
    descent_core::config::Rehearsal { go_no_go_altitude_m: altitude_m, go_no_go_timeout_s: timeout_s }
}

#[cfg(test)]
mod tests {
    use crate::{Override, ScenarioError};

    fn load_with(sets: &[&str]) -> Result<crate::Scenario, ScenarioError> {
        let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        crate::load("bakry2022", &overrides)
    }

    fn refusal(sets: &[&str]) -> (String, String) {
        let error = load_with(sets).expect_err("a non-physical body must be refused");
        let problem = error.problems().first().expect("refused with a problem").clone();
        (problem.key, problem.message)
    }

    #[test]
    fn an_axial_moment_above_twice_the_transverse_breaks_the_triangle_inequality() {
        let (key, message) = refusal(&["vehicle.inertia_axial_kg_m2=443"]);
        assert_eq!(key, "vehicle.inertia_axial_kg_m2");
        assert!(message.contains("at most 2 × vehicle.inertia_transverse_kg_m2 = 442.8"), "{message}");
        // The rule reads the transverse moment actually given, not the file's.
        let (key, _) = refusal(&["vehicle.inertia_transverse_kg_m2=100"]);
        assert_eq!(key, "vehicle.inertia_axial_kg_m2");
    }

    #[test]
    fn a_flat_disc_is_the_limit_and_is_accepted() {
        // A thin disc has I_x = 2·I exactly: the bound itself is a real body.
        assert!(load_with(&["vehicle.inertia_axial_kg_m2=442.8"]).is_ok());
        assert!(
            load_with(&["vehicle.inertia_axial_kg_m2=1", "vehicle.inertia_transverse_kg_m2=1000"]).is_ok()
        );
    }

    #[test]
    fn moments_that_are_not_positive_are_refused_each_under_its_own_key() {
        for (set, key) in [
            ("vehicle.inertia_axial_kg_m2=0", "vehicle.inertia_axial_kg_m2"),
            ("vehicle.inertia_axial_kg_m2=-270", "vehicle.inertia_axial_kg_m2"),
            ("vehicle.inertia_transverse_kg_m2=0", "vehicle.inertia_transverse_kg_m2"),
            ("vehicle.inertia_transverse_kg_m2=-1", "vehicle.inertia_transverse_kg_m2"),
        ] {
            let error = load_with(&[set]).expect_err(set);
            let keys: Vec<&str> = error.problems().iter().map(|p| p.key.as_str()).collect();
            assert_eq!(keys, [key], "{set}: {error}");
        }
    }

    #[test]
    fn the_entry_modes_are_read_with_their_keys_and_checked() {
        use descent_core::motion::EntryModes;
        let modes = |sets: &[&str]| load_with(sets).map(|s| s.config.attitude.entry_modes);
        assert_eq!(modes(&[]).unwrap(), EntryModes::Precession);
        assert_eq!(
            modes(&["entry.attitude_mode=\"nutation\""]).unwrap(),
            EntryModes::Split { nutation_fraction: 1.0, mode_phase_rad: 0.0 }
        );
        assert_eq!(
            modes(&[
                "entry.attitude_mode=\"mixed\"",
                "entry.nutation_fraction=0.3",
                "entry.mode_phase_rad=1.5"
            ])
            .unwrap(),
            EntryModes::Split { nutation_fraction: 0.3, mode_phase_rad: 1.5 }
        );
        assert_eq!(
            modes(&["entry.attitude_mode=\"mixed\""]).unwrap(),
            EntryModes::Split { nutation_fraction: 0.5, mode_phase_rad: 0.0 }
        );
        for (sets, key, words) in [
            (
                &["entry.nutation_fraction=0.3"][..],
                "entry.nutation_fraction",
                "only with entry.attitude_mode",
            ),
            (
                &["entry.attitude_mode=\"nutation\"", "entry.mode_phase_rad=1"][..],
                "entry.mode_phase_rad",
                "only with",
            ),
            (
                &["entry.attitude_mode=\"mixed\"", "entry.nutation_fraction=1.5"][..],
                "entry.nutation_fraction",
                "within [0, 1]",
            ),
            (
                &[
                    "entry.attitude_mode=\"mixed\"",
                    "entry.nutation_fraction=0.5",
                    "entry.mode_phase_rad=3.141592653589793",
                ][..],
                "entry.mode_phase_rad",
                "cancel",
            ),
        ] {
            let (got_key, message) = refusal(sets);
            assert_eq!(got_key, key, "{sets:?}");
            assert!(message.contains(words), "{sets:?}: {message}");
        }
        let error = load_with(&["entry.attitude_mode=\"spiral\""]).expect_err("an unknown mode");
        assert!(error.to_string().contains("precession"), "{error}");
    }

    #[test]
    fn the_body_inputs_are_read_and_checked_each_under_its_own_key() {
        use descent_core::motion::BodyInputs;
        let body = |sets: &[&str]| load_with(sets).map(|s| s.config.attitude.body);
        assert_eq!(body(&[]).unwrap(), BodyInputs::default());
        assert_eq!(
            body(&[
                "aero.c_mq=-0.2",
                "vehicle.cm_offset_m=[0.006, -0.003]",
                "aero.shape_moment=[1e-5, 0]",
                "planet.rotation_rad_s=7.088e-5",
            ])
            .unwrap(),
            BodyInputs {
                c_mq: -0.2,
                cm_offset_m: Some([0.006, -0.003]),
                shape_moment: Some([1e-5, 0.0]),
                planet_rotation_rad_s: 7.088e-5,
            }
        );
        // Either sign of damping: capsules are dynamically unstable at low supersonic speed.
        assert_eq!(body(&["aero.c_mq=0.3"]).unwrap().c_mq, 0.3);
        for (set, key, words) in [
            ("aero.c_mq=10.5", "aero.c_mq", "within [-10, 10]"),
            ("aero.c_mq=nan", "aero.c_mq", "not a finite number"),
            ("vehicle.cm_offset_m=[1.0, 1.0]", "vehicle.cm_offset_m", "inside the base radius"),
            ("vehicle.cm_offset_m=[inf, 0]", "vehicle.cm_offset_m", "inside the base radius"),
            ("aero.shape_moment=[0, nan]", "aero.shape_moment", "finite"),
            ("planet.rotation_rad_s=0.0011", "planet.rotation_rad_s", "7.09e-5"),
            ("planet.rotation_rad_s=-0.0011", "planet.rotation_rad_s", "within"),
        ] {
            let (got_key, message) = refusal(&[set]);
            assert_eq!(got_key, key, "{set}");
            assert!(message.contains(words), "{set}: {message}");
        }
        assert!(load_with(&["vehicle.cm_offset_m=[0.1]"]).is_err());
    }
}
