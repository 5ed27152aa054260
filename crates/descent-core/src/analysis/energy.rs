//! How much a fixed-step method inflates (or drains) a body's coning energy over a flight:
//! the estimate behind the energy warning of `check` and `sim` on models with a body.
//!
//! A step of a method with stability function R multiplies an undamped oscillation's energy
//! by |R(i·h·ω)|² (explicit Euler: 1 + h²ω²), so a flight multiplies it by about
//! exp(Σ ln|R(i·h·ω(t))|²) = exp(∫ ln|R(i·h·ω)|²/h dt). The averaged loop of the paper model
//! has no oscillation to inflate; a rigid body's α oscillates at the coning modes'
//! frequencies, which follow the dynamic pressure along the trajectory.

use crate::config::Config;
use crate::integrate::{Method, StepControl, seconds};
use crate::model::rigid_body::mode_frequencies;
use crate::model::{State, trajectory};

/// The largest factor a flight may multiply the coning energy by before `check` and `sim`
/// warn.
pub const ENERGY_FACTOR_LIMIT: f64 = 1.01;

/// The trajectory's own step while the estimate flies it (the dynamic pressure changes over
/// seconds; the flight's step may be far smaller).
const TRAJECTORY_STEP_S: f64 = 0.01;

/// The longest trajectory the estimate flies (a scenario may allow 1e9 s).
const MAX_TRAJECTORY_STEPS: usize = 2_000_000;

/// The estimate for one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyGrowth {
    pub method: Method,
    pub step_s: f64,
    /// What the flight multiplies the faster coning mode's energy by (the warning reads it:
    /// whatever nutation the flight has grows so).
    pub factor: f64,
    /// The same for the slower (precession) mode, which carries α on the default entry.
    pub slow_factor: f64,
    /// The largest step of the same method that keeps the factor within the limit.
    pub step_within_limit_s: f64,
    /// The other fixed-step methods that keep it within the limit at the same step.
    pub methods_within_limit: Vec<Method>,
}

impl EnergyGrowth {
    /// Whether the factor is above [`ENERGY_FACTOR_LIMIT`].
    pub fn exceeds_limit(&self) -> bool {
        self.factor > ENERGY_FACTOR_LIMIT
    }

    /// The warning `check` and `sim` print, naming the step and the methods that bring the
    /// factor under the limit.
    pub fn warning(&self) -> String {
        let mut remedies = vec![format!("integrator.step_s <= {:.2e}", self.step_within_limit_s)];
        remedies.extend(
            self.methods_within_limit.iter().map(|m| format!("integrator.method = \"{}\"", m.name())),
        );
        format!(
            "{} at h = {} s multiplies the coning energy of the body by about {} over this flight \
             (more than {ENERGY_FACTOR_LIMIT}: its α oscillation grows from the numerics alone); \
             {} keeps it within {ENERGY_FACTOR_LIMIT}",
            self.method.label(),
            self.step_s,
            factor_text(self.factor),
            remedies.join(" or ")
        )
    }
}

/// The warning for `config`, when its step inflates a body's coning energy past the limit:
/// what `sim` and the console give before the flight (`check` prints the factors beside it).
pub fn coning_energy_warning(config: &Config) -> Option<String> {
    coning_energy_growth(config).filter(EnergyGrowth::exceeds_limit).map(|growth| growth.warning())
}

/// A factor as a person reads it: 1.0292, 16.1577, or 1.418e68 when it is huge.
pub fn factor_text(factor: f64) -> String {
    if factor < 1e4 { format!("{factor:.4}") } else { format!("{factor:.3e}") }
}

/// The estimate for `config`'s method and step, for a model with a body; `None` for the
/// paper model and for an error-controlled method.
pub fn coning_energy_growth(config: &Config) -> Option<EnergyGrowth> {
    if !config.attitude.model.has_body() || config.integrator.method.step_control() != StepControl::Grid {
        return None;
    }
    let method = config.integrator.method;
    let step_s = seconds(config.integrator.step_ns);
    let (frequencies, slow_frequencies) = coning_frequencies(config);
    let factor = flight_factor(method, step_s, &frequencies)?;
    let slow_factor = flight_factor(method, step_s, &slow_frequencies)?;
    let step_within_limit_s = largest_step_within_limit(method, step_s, &frequencies);
    let methods_within_limit = Method::ALL
        .iter()
        .copied()
        .filter(|&m| m != method && m.step_control() == StepControl::Grid)
        .filter(|&m| flight_factor(m, step_s, &frequencies).is_some_and(|f| f <= ENERGY_FACTOR_LIMIT))
        .collect();
    Some(EnergyGrowth { method, step_s, factor, slow_factor, step_within_limit_s, methods_within_limit })
}

/// The coning modes' frequencies, the faster |λ₊| = |ν| + √(ν² + ω²) and the slower
/// √(ν² + ω²) − |ν| (ν = ½·(I_x/I)·ω_x at the entry's roll rate, ω the aerodynamic
/// frequency), every [`TRAJECTORY_STEP_S`] along the trajectory from entry to the end altitude.
fn coning_frequencies(config: &Config) -> (Vec<f64>, Vec<f64>) {
    let model = &config.model;
    let ratio = model.vehicle.inertia_ratio();
    let end_s = seconds(config.end.max_time_ns);
    let mut x = State { ..config.entry };
    let mut frequencies = Vec::new();
    let mut slow_frequencies = Vec::new();
    while x.altitude_m > config.end_altitude_m()
        && x.velocity_m_s > 0.0
        && (frequencies.len() as f64) * TRAJECTORY_STEP_S < end_s
        && frequencies.len() < MAX_TRAJECTORY_STEPS
    {
        let env = model.environment(&x);
        let (plus, minus, _) = mode_frequencies(ratio, config.entry.roll_rate_rad_s, env.precession_rad_s);
        let (fast, slow) = if plus.abs() >= minus.abs() { (plus, minus) } else { (minus, plus) };
        frequencies.push(fast.abs());
        slow_frequencies.push(slow.abs());
        let (dv, dgamma, dh) = trajectory::rates(&x, &env);
        x.velocity_m_s += TRAJECTORY_STEP_S * dv;
        x.flight_path_rad += TRAJECTORY_STEP_S * dgamma;
        x.altitude_m += TRAJECTORY_STEP_S * dh;
        if !(x.velocity_m_s.is_finite() && x.altitude_m.is_finite()) {
            break;
        }
    }
    (frequencies, slow_frequencies)
}

/// exp(Σ ln gain(h·λ)·Δt/h) over the sampled frequencies.
fn flight_factor(method: Method, step_s: f64, frequencies: &[f64]) -> Option<f64> {
    let steps_per_sample = TRAJECTORY_STEP_S / step_s;
    let mut exponent = 0.0;
    for &lambda in frequencies {
        exponent += method.oscillation_energy_gain(step_s * lambda)?.ln() * steps_per_sample;
    }
    Some(exponent.exp())
}

/// Bisection on the step: the factor grows with h for every method here at the steps that
/// matter (h·ω well below 1).
fn largest_step_within_limit(method: Method, step_s: f64, frequencies: &[f64]) -> f64 {
    let within = |h: f64| flight_factor(method, h, frequencies).is_some_and(|f| f <= ENERGY_FACTOR_LIMIT);
    if within(step_s) {
        return step_s;
    }
    let (mut low, mut high) = (0.0, step_s);
    for _ in 0..60 {
        let middle = 0.5 * (low + high);
        if within(middle) { low = middle } else { high = middle }
    }
    low
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::AttitudeModelKind;

    fn rigid(name: &str, method: Method, step_s: f64) -> Config {
        let mut config = crate::reference::named(name).unwrap();
        config.attitude.model = AttitudeModelKind::RigidBody;
        config.integrator.method = method;
        config.integrator.step_ns = crate::integrate::ticks(step_s);
        config
    }

    #[test]
    fn euler_gains_energy_at_every_step_and_rk4_loses_it() {
        for x in [1e-3, 0.1, 0.5, 1.0] {
            assert_eq!(Method::Fixed.oscillation_energy_gain(x), Some(1.0 + x * x));
            let rk4 = Method::Rk4.oscillation_energy_gain(x).unwrap();
            let series = 1.0 - x.powi(6) / 72.0 + x.powi(8) / 576.0;
            assert!((rk4 - series).abs() < 1e-15, "{x}: {rk4} against {series}");
            assert!(rk4 <= 1.0, "{x}: {rk4}");
        }
        // Above √8 RK4 is unstable for an oscillation too.
        assert!(Method::Rk4.oscillation_energy_gain(3.0).unwrap() > 1.0);
        assert_eq!(Method::Variable.oscillation_energy_gain(0.1), None);
    }

    #[test]
    fn a_factor_at_the_limit_is_within_it() {
        let growth = |factor: f64| EnergyGrowth {
            method: Method::Fixed,
            step_s: 1e-3,
            factor,
            slow_factor: 1.0,
            step_within_limit_s: 1e-3,
            methods_within_limit: Vec::new(),
        };
        assert!(!growth(ENERGY_FACTOR_LIMIT).exceeds_limit());
        assert!(growth(ENERGY_FACTOR_LIMIT + 1e-12).exceeds_limit());
        assert_eq!(factor_text(3.20071), "3.2007");
        assert_eq!(factor_text(1.418e68), "1.418e68");
    }

    #[test]
    fn the_paper_model_and_an_error_controlled_step_are_not_judged() {
        let paper = crate::reference::named("bakry2022-blunt").unwrap();
        assert_eq!(coning_energy_growth(&paper), None);
        assert_eq!(coning_energy_growth(&rigid("bakry2022-blunt", Method::Variable, 1e-3)), None);
    }

    #[test]
    fn the_blunt_rigid_body_on_euler_at_1_ms_inflates_its_coning_and_rk4_does_not() {
        let growth = coning_energy_growth(&rigid("bakry2022-blunt", Method::Fixed, 1e-3)).unwrap();
        assert!(growth.exceeds_limit(), "{growth:?}");
        assert_eq!(growth.methods_within_limit, [Method::Rk4]);
        // The factor is exp(h·∫λ² dt) to first order: the remedy's step is h·ln(1.01)/ln(factor).
        let first_order = 1e-3 * ENERGY_FACTOR_LIMIT.ln() / growth.factor.ln();
        assert!((growth.step_within_limit_s / first_order - 1.0).abs() < 0.05, "{growth:?}");
        let at_remedy =
            coning_energy_growth(&rigid("bakry2022-blunt", Method::Fixed, growth.step_within_limit_s));
        assert!(!at_remedy.unwrap().exceeds_limit());
        // The slow mode turns more slowly, so its energy grows less.
        assert!(1.0 < growth.slow_factor && growth.slow_factor < growth.factor, "{growth:?}");
        let warning = growth.warning();
        assert!(
            warning.contains("energy") && warning.contains("rk4") && warning.contains("step_s"),
            "{warning}"
        );
        assert!(!coning_energy_growth(&rigid("bakry2022-blunt", Method::Rk4, 1e-3)).unwrap().exceeds_limit());
    }

    #[test]
    fn the_factor_grows_with_the_step_and_the_restoring_moment() {
        let factor = |name: &str, step_s: f64| {
            coning_energy_growth(&rigid(name, Method::Fixed, step_s)).unwrap().factor
        };
        let (small, large) = (factor("bakry2022-blunt", 1e-4), factor("bakry2022-blunt", 1e-3));
        // ln(factor) is proportional to h at small h·ω.
        assert!((large.ln() / small.ln() / 10.0 - 1.0).abs() < 0.01, "{small} {large}");
        // bakry2022's restoring moment is far weaker than the blunt capsule's.
        assert!(factor("bakry2022", 1e-3) < factor("bakry2022-blunt", 1e-3));
    }
}
