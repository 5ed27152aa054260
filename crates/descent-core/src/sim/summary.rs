//! What a run reports at its end (docs/model.md section 10), as one serialisable record.

use std::collections::BTreeMap;

use serde::Serialize;

use super::end::{EndReason, RunEnd};
use super::{Sim, Status};
use crate::config::{AlphaMeasure, Reconfigurable};
use crate::control::{ControlMode, JetId, ThrusterMode};
use crate::integrate::seconds;
use crate::motion::AttitudeModel;

/// One criterion at the end of the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Criterion {
    pub name: &'static str,
    pub value: f64,
    pub limit: f64,
    pub met: bool,
}

impl Criterion {
    /// A magnitude against its limit: the names say `|alpha|`, so the value is |x|.
    fn at_most(name: &'static str, value: f64, limit: f64) -> Self {
        let magnitude = value.abs();
        Self { name, value: magnitude, limit, met: magnitude <= limit }
    }

    pub fn describe(&self) -> String {
        let mark = if self.met { "ok" } else { "NOT MET" };
        format!("{} {:.4} <= {} {mark}", self.name, self.value, self.limit)
    }
}

pub use crate::model::deploy::{DEPLOY_DYNAMIC_PRESSURE_RANGE_PA, DEPLOY_MACH_RANGE};

/// The end-of-run report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub end_reason: RunEnd,
    pub error: Option<String>,
    pub end_time_s: f64,
    pub end_altitude_m: f64,
    pub end_velocity_m_s: f64,
    pub end_flight_path_angle_rad: f64,
    pub mach_end: f64,
    pub dynamic_pressure_end_pa: f64,
    pub alpha_end_rad: f64,
    pub omega_x_end_rad_s: f64,
    pub theta_end_rad: f64,
    /// The averaged prediction at the end; None under a law without linear gains.
    pub alpha_avg_end_rad: Option<f64>,
    pub omega_x_avg_end_rad_s: Option<f64>,
    pub alpha_first_below_s: Option<f64>,
    pub omega_x_first_below_s: Option<f64>,
    pub alpha_settle_s: Option<f64>,
    pub omega_x_settle_s: Option<f64>,
    pub peak_dynamic_pressure_pa: f64,
    pub peak_dynamic_pressure_at_s: f64,
    pub peak_deceleration_g: f64,
    pub peak_deceleration_at_s: f64,
    pub peak_k_alpha: f64,
    pub peak_k_omega: f64,
    pub k_alpha_bound: f64,
    pub k_alpha_bound_exceeded_at_s: Option<f64>,
    pub phase_rate_too_slow_at_s: Option<f64>,
    pub model_branch_left_at_s: Option<f64>,
    pub pulses: BTreeMap<String, u64>,
    /// Times each jet got stuck on (each also counted in `pulses`).
    pub stuck_on_events: BTreeMap<String, u64>,
    pub jet_on_time_s: BTreeMap<String, f64>,
    pub propellant_kg_per_jet: BTreeMap<String, f64>,
    pub propellant_kg: f64,
    /// Demand the pulse modulator threw away (saturation, failed jets), per channel (N·m·s).
    pub impulse_dropped_n_m_s: BTreeMap<String, f64>,
    pub steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
    pub integrator: String,
    pub thrusters: ThrusterMode,
    pub control: ControlMode,
    /// The body model that flew (`rigid_body`, `six_dof`: docs/model.md sections 13, 14);
    /// absent for the paper model, whose JSON is as it always was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attitude_model: Option<&'static str>,
    /// The one channel the law commanded (`control.channels`); absent when both did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub channels: Option<&'static str>,
    pub criteria_met: bool,
    pub criteria: Vec<Criterion>,
    pub warnings: Vec<String>,
    /// The slowly varying amplitude of α at the end (α itself on the paper model).
    pub alpha_envelope_end_rad: f64,
    /// |α|'s largest value over the last 10 s of the flight, every step and the end included.
    pub alpha_max_last_10s_rad: f64,
    /// Each armed malfunction's start (s), None if it never started; absent when none was
    /// armed.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub malfunctions_started_s: BTreeMap<String, Option<f64>>,
}

fn at_s(t: Option<i64>) -> Option<f64> {
    t.map(seconds)
}

impl<M: AttitudeModel, S: Reconfigurable> Sim<M, S> {
    /// The summary of docs/model.md section 10, for the run so far.
    pub fn summary(&self) -> Summary {
        Summary::of(self)
    }
}

impl Summary {
    fn of<M: AttitudeModel, S: Reconfigurable>(sim: &Sim<M, S>) -> Self {
        let scenario = sim.config();
        let x = sim.state();
        let env = sim.environment();
        let stats = sim.stats();
        let counters = sim.counters();
        let (end_reason, error) = match sim.status() {
            Status::Running => (RunEnd::Running, None),
            Status::Ended(reason) => (RunEnd::from(*reason), None),
            Status::Failed(e @ super::SimError::LawFault { .. }) => (RunEnd::LawFault, Some(e.to_string())),
            Status::Failed(e) => (RunEnd::Failed, Some(e.to_string())),
        };
        let mach_end = sim.physics().model.mach(x);
        let per_jet = |f: &dyn Fn(JetId) -> f64| -> BTreeMap<String, f64> {
            JetId::ALL.iter().map(|&jet| (jet.name().to_string(), f(jet))).collect()
        };
        let alpha_envelope_end_rad = sim.alpha_envelope_rad();
        let criteria = criteria_of(sim, mach_end, alpha_envelope_end_rad);
        let at_parachute = *sim.status() == Status::Ended(EndReason::Parachute);
        let criteria_met = at_parachute && criteria.iter().all(|c| c.met);
        let mut summary = Summary {
            scenario: scenario.name.clone(),
            end_reason,
            error,
            end_time_s: sim.time_s(),
            end_altitude_m: x.altitude_m,
            end_velocity_m_s: x.velocity_m_s,
            end_flight_path_angle_rad: x.flight_path_rad,
            mach_end,
            dynamic_pressure_end_pa: env.dynamic_pressure_pa,
            alpha_end_rad: x.alpha_rad,
            omega_x_end_rad_s: x.roll_rate_rad_s,
            theta_end_rad: x.phase_rad,
            alpha_avg_end_rad: sim.averaged().map(|a| a.alpha_rad),
            omega_x_avg_end_rad_s: sim.averaged().map(|a| a.omega_x_rad_s),
            alpha_first_below_s: at_s(stats.alpha.first_below_ns),
            omega_x_first_below_s: at_s(stats.omega_x.first_below_ns),
            alpha_settle_s: at_s(stats.alpha.below_since_ns),
            omega_x_settle_s: at_s(stats.omega_x.below_since_ns),
            peak_dynamic_pressure_pa: stats.dynamic_pressure_pa.value,
            peak_dynamic_pressure_at_s: seconds(stats.dynamic_pressure_pa.at_ns),
            peak_deceleration_g: stats.deceleration_g.value,
            peak_deceleration_at_s: seconds(stats.deceleration_g.at_ns),
            peak_k_alpha: stats.k_alpha.value,
            peak_k_omega: stats.k_omega.value,
            k_alpha_bound: scenario.k_alpha_bound,
            k_alpha_bound_exceeded_at_s: at_s(stats.k_alpha_bound_exceeded_ns),
            phase_rate_too_slow_at_s: at_s(stats.phase_rate_too_slow_ns),
            model_branch_left_at_s: at_s(stats.model_branch_left_ns),
            pulses: JetId::ALL
                .iter()
                .map(|&jet| (jet.name().to_string(), sim.jets().get(jet).pulses))
                .collect(),
            stuck_on_events: JetId::ALL
                .iter()
                .map(|&jet| (jet.name().to_string(), sim.jets().get(jet).stuck_events))
                .collect(),
            jet_on_time_s: per_jet(&|jet| seconds(sim.jets().get(jet).on_ns)),
            propellant_kg_per_jet: per_jet(&|jet| sim.propellant_kg_of(jet)),
            propellant_kg: sim.propellant_kg(),
            impulse_dropped_n_m_s: crate::control::Channel::ALL
                .iter()
                .map(|&c| (c.name().to_string(), sim.pulse_channels()[c.index()].dropped_n_m_s))
                .collect(),
            steps: counters.steps,
            rejected_steps: counters.rejected_steps,
            rhs_evaluations: counters.rhs_evaluations,
            integrator: sim.config().integrator.describe(),
            thrusters: sim.config().thrusters.mode,
            control: sim.control_mode(),
            attitude_model: match sim.config().attitude.model {
                crate::motion::AttitudeModelKind::Paper => None,
                model => Some(model.name()),
            },
            channels: match sim.config().control.channels {
                crate::control::Channels::Both => None,
                only => Some(only.name()),
            },
            criteria_met,
            criteria,
            warnings: Vec::new(),
            alpha_envelope_end_rad,
            alpha_max_last_10s_rad: stats.alpha_recent.max(),
            malfunctions_started_s: scenario
                .malfunctions
                .iter()
                .enumerate()
                .map(|(index, m)| (m.id.clone(), at_s(sim.malfunction_started_ns(index))))
                .collect(),
        };
        summary.warnings = warnings_of(&summary, at_parachute);
        summary
    }
}

fn criteria_of<M: AttitudeModel, S: Reconfigurable>(
    sim: &Sim<M, S>,
    mach_end: f64,
    alpha_envelope_rad: f64,
) -> Vec<Criterion> {
    let c = &sim.config().criteria;
    let x = sim.state();
    let alpha = match c.alpha_measure {
        AlphaMeasure::Instant => Criterion::at_most("|alpha| rad", x.alpha_rad, c.alpha_max_rad),
        AlphaMeasure::Envelope => {
            Criterion::at_most("alpha envelope rad", alpha_envelope_rad, c.alpha_max_rad)
        }
    };
    let mut list = vec![alpha, Criterion::at_most("|omega_x| rad/s", x.roll_rate_rad_s, c.omega_x_max_rad_s)];
    if let Some(limit) = c.deploy_mach_max {
        list.push(Criterion::at_most("Mach", mach_end, limit));
    }
    if let Some(limit) = c.deploy_dynamic_pressure_max_pa {
        list.push(Criterion::at_most("q Pa", sim.environment().dynamic_pressure_pa, limit));
    }
    list
}

fn warnings_of(s: &Summary, at_parachute: bool) -> Vec<String> {
    let mut warnings = Vec::new();
    if at_parachute {
        let (mach_low, mach_high) = DEPLOY_MACH_RANGE;
        let (q_low, q_high) = DEPLOY_DYNAMIC_PRESSURE_RANGE_PA;
        if !(mach_low..=mach_high).contains(&s.mach_end)
            || !(q_low..=q_high).contains(&s.dynamic_pressure_end_pa)
        {
            warnings.push(format!(
                "deploy far outside the parachute envelope: Mach {:.2} (needs about {mach_low}-{mach_high}), q {:.0} Pa (about {q_low}-{q_high})",
                s.mach_end, s.dynamic_pressure_end_pa
            ));
        }
    }
    match s.end_reason {
        RunEnd::Ended(EndReason::TimeLimit) => {
            warnings.push(format!("time limit reached at H = {:.0} m before the parachute", s.end_altitude_m))
        }
        RunEnd::Ended(EndReason::Ground) => warnings.push("the run reached the ground".to_string()),
        _ => {}
    }
    if let Some(t) = s.k_alpha_bound_exceeded_at_s {
        warnings.push(format!(
            "averaging assumption violated: k_alpha exceeded its bound {} at t = {t:.2} s (peak {:.2})",
            s.k_alpha_bound, s.peak_k_alpha
        ));
    }
    if let Some(t) = s.phase_rate_too_slow_at_s {
        warnings.push(format!("averaging assumption violated: phase rate below eps*K from t = {t:.2} s"));
    }
    if let Some(t) = s.model_branch_left_at_s {
        warnings.push(format!("model branch left (omega_x <= 0 or alpha < 0) at t = {t:.2} s"));
    }
    warnings
}
