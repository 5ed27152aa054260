//! The shipped scenarios built in Rust, so the engine's own tests fly them without reading a
//! file: the paper's case (docs/model.md section 11) and its variants, with the shipped
//! Mars-GRAM table. The scenario crate has a test that loads each shipped file and finds
//! exactly these values, so the two cannot drift apart.

use std::sync::{Arc, OnceLock};

use crate::config::{Config, Criteria, EndConfig, Event, EventAction};
use crate::control::external::FaultPolicy;
use crate::control::law::Fallback;
use crate::control::{
    ControlConfig, ControlMode, JetId, JetPair, LawKind, LawValues, ThrusterMode, Thrusters,
};
use crate::integrate::{IntegratorConfig, Method, Tolerance, ticks};
use crate::model::atmosphere::{AtmosphereTable, TableRow};
use crate::model::{Aero, Atmosphere, Model, Planet, State, Vehicle};
use crate::motion::{AttitudeConfig, AttitudeModelKind};

/// The shipped Mars-GRAM 2010 nominal column, as the scenarios name it.
const MARS_GRAM_CSV: &str = include_str!("../../../scenarios/atmospheres/mars_gram_2010_nominal.csv");

/// The shipped table, read once. The file is plain numbers (`altitude_m,density_kg_m3,
/// temperature_k` after `#` comments and a header), which is all this reader handles: the
/// scenario crate reads tables users write.
pub fn mars_gram_table() -> Arc<AtmosphereTable> {
    static TABLE: OnceLock<Arc<AtmosphereTable>> = OnceLock::new();
    TABLE.get_or_init(|| Arc::new(read_shipped_table())).clone()
}

fn read_shipped_table() -> AtmosphereTable {
    let rows: Vec<TableRow> = MARS_GRAM_CSV
        .lines()
        .enumerate()
        .filter(|(_, line)| !line.starts_with('#') && !line.starts_with("altitude_m"))
        .filter_map(|(index, line)| {
            let mut fields = line.split(',').map(|f| f.trim().parse::<f64>());
            match (fields.next(), fields.next(), fields.next()) {
                (Some(Ok(altitude_m)), Some(Ok(density_kg_m3)), Some(Ok(temperature_k))) => Some(TableRow {
                    line: Some(index as u64 + 1),
                    altitude_m,
                    density_kg_m3,
                    temperature_k: Some(temperature_k),
                }),
                _ => None,
            }
        })
        .collect();
    // The shipped file is embedded at compile time and read by the scenario crate's reader
    // in its tests too: failing here is a broken build, not a user's mistake.
    AtmosphereTable::from_rows(&rows).unwrap_or_else(|e| panic!("the shipped Mars-GRAM table: {e}"))
}

/// The names of the shipped scenarios the engine has here, in the order the scenario crate
/// lists them (`bakry2022-dispersed` is `bakry2022` with dispersions, which the engine does
/// not draw).
pub const NAMES: [&str; 4] = ["bakry2022", "bakry2022-blunt", "bakry2022-jet-failure", "bakry2022-averaging"];

/// A shipped scenario by name.
pub fn named(name: &str) -> Option<Config> {
    match name {
        "bakry2022" => Some(bakry2022()),
        "bakry2022-blunt" => Some(blunt()),
        "bakry2022-jet-failure" => Some(jet_failure()),
        "bakry2022-averaging" => Some(averaging()),
        _ => None,
    }
}

/// The paper's case (scenarios/bakry2022.toml).
pub fn bakry2022() -> Config {
    let planet = Planet { radius_m: 3390000.0, surface_gravity_m_s2: 3.86 };
    let vehicle = Vehicle {
        mass_kg: 576.0,
        base_radius_m: 1.25,
        length_m: 2.0,
        inertia_axial_kg_m2: 270.0,
        inertia_transverse_kg_m2: 221.4,
    };
    let aero = Aero {
        cx1: 0.4,
        cy1: 0.6,
        mz1: -0.0005,
        mz10: -0.0005,
        my0_shape: 0.0,
        mz0_shape: 0.0,
        dy: 0.05,
        dz: 0.05,
    };
    let criteria = Criteria {
        alpha_max_rad: 0.1,
        omega_x_max_rad_s: 0.1,
        settle_alpha_rad: 0.01,
        settle_omega_x_rad_s: 0.01,
        deploy_mach_max: None,
        deploy_dynamic_pressure_max_pa: None,
        alpha_measure: crate::config::AlphaMeasure::Instant,
    };
    let bellman = [
        ("control.a_alpha", 4.0),
        ("control.b_alpha", 0.0001),
        ("control.a_omega", 5.0),
        ("control.b_omega", 0.0001),
    ];
    Config {
        name: "bakry2022".into(),
        model: Model::new(planet, vehicle, aero, Atmosphere::Table(mars_gram_table()), 0.0004),
        k_alpha_bound: 0.3,
        entry: State {
            velocity_m_s: 3500.0,
            flight_path_rad: -0.17,
            altitude_m: 100000.0,
            roll_rate_rad_s: 0.24,
            alpha_rad: 0.32,
            phase_rad: 0.6283185307179586,
        },
        control: ControlConfig {
            channels: crate::control::Channels::Both,
            mode: ControlMode::BELLMAN,
            law_values: law_values(&bellman, &criteria),
            period_ns: ticks(0.25),
            law_fault: FaultPolicy::Abort,
        },
        thrusters: Thrusters {
            mode: ThrusterMode::Pulse,
            min_on_ns: ticks(0.01),
            isp_s: 220.0,
            roll: JetPair { thrust_n: 10.0, arm_m: 1.25 },
            transverse: JetPair { thrust_n: 2.0, arm_m: 1.0 },
        },
        attitude: AttitudeConfig {
            model: AttitudeModelKind::Paper,
            transverse_gate_rad: 0.5,
            entry_modes: crate::motion::EntryModes::Precession,
            body: crate::motion::BodyInputs::default(),
        },
        integrator: IntegratorConfig {
            method: Method::Fixed,
            step_ns: ticks(0.001),
            tolerance: Tolerance { rtol: 1e-6, atol: 1e-9 },
            min_step_ns: ticks(1e-6),
            max_step_ns: ticks(0.1),
        },
        end: EndConfig { parachute_altitude_m: 10000.0, max_time_ns: ticks(1000.0) },
        criteria,
        events: Arc::new(Vec::new()),
        malfunctions: Arc::new(Vec::new()),
        sample_every_ns: ticks(0.1),
        rehearsal: crate::config::Rehearsal::default(),
        procedures: Arc::new(Vec::new()),
    }
}

/// A blunt 70° sphere-cone with a strong restoring moment and 6 mm offsets, deploying at
/// 7 km inside the parachute envelope (scenarios/bakry2022-blunt.toml).
pub fn blunt() -> Config {
    let base = bakry2022();
    let aero = Aero { cx1: 1.6, mz1: -0.1, mz10: -0.1, dy: 0.005, dz: 0.005, ..base.model.aero };
    Config {
        name: "bakry2022-blunt".into(),
        model: Model::new(
            base.model.planet,
            base.model.vehicle,
            aero,
            base.model.atmosphere.clone(),
            base.model.epsilon,
        ),
        thrusters: Thrusters { transverse: JetPair { thrust_n: 20.0, arm_m: 1.0 }, ..base.thrusters },
        end: EndConfig { parachute_altitude_m: 7000.0, ..base.end },
        criteria: Criteria {
            deploy_mach_max: Some(2.2),
            deploy_dynamic_pressure_max_pa: Some(850.0),
            ..base.criteria
        },
        ..base
    }
}

/// The blunt capsule rolling fast, where the averaging assumptions hold throughout, on RK4
/// (scenarios/bakry2022-averaging.toml).
pub fn averaging() -> Config {
    let base = blunt();
    let criteria = Criteria { omega_x_max_rad_s: 3.0, ..base.criteria };
    let bellman = [
        ("control.a_alpha", 4.0),
        ("control.b_alpha", 0.0001),
        ("control.a_omega", 0.0001),
        ("control.b_omega", 0.0001),
    ];
    Config {
        name: "bakry2022-averaging".into(),
        entry: State { roll_rate_rad_s: 2.0, ..base.entry },
        control: ControlConfig { law_values: law_values(&bellman, &criteria), ..base.control },
        integrator: IntegratorConfig { method: Method::Rk4, ..base.integrator },
        criteria,
        ..base
    }
}

/// The paper's case with roll- failing off at 40 s and transverse+ stuck on from 100 s to
/// 102 s (scenarios/bakry2022-jet-failure.toml).
pub fn jet_failure() -> Config {
    let event = |file_index, time_s, action| Event { at_ns: ticks(time_s), action, file_index };
    Config {
        name: "bakry2022-jet-failure".into(),
        events: Arc::new(vec![
            event(0, 40.0, EventAction::FailOff(JetId::RollMinus)),
            event(1, 100.0, EventAction::StuckOn(JetId::TransversePlus)),
            event(2, 102.0, EventAction::Restore(JetId::TransversePlus)),
        ]),
        ..bakry2022()
    }
}

/// Every registered law's parameters: those `given`, the rest from their fallbacks (a
/// scaled fallback reads an earlier parameter or the criteria's settle thresholds), as a
/// scenario file that gives only `given` has them.
fn law_values(given: &[(&'static str, f64)], criteria: &Criteria) -> LawValues {
    let mut values = LawValues::default();
    for parameter in LawKind::ALL.iter().flat_map(|kind| kind.parameters()) {
        let value = match given.iter().find(|(key, _)| *key == parameter.key) {
            Some(&(_, value)) => value,
            None => match parameter.fallback {
                Fallback::Required => f64::NAN,
                Fallback::Value(value) => value,
                Fallback::Scaled { key, factor } => {
                    let base = match key {
                        "criteria.settle_alpha_rad" => criteria.settle_alpha_rad,
                        "criteria.settle_omega_x_rad_s" => criteria.settle_omega_x_rad_s,
                        other => values.get(other),
                    };
                    base * factor
                }
            },
        };
        values.insert(parameter.key, value);
    }
    values
}
