//! The phase-plane deadband (Schmitt-trigger) law, a classical baseline beside the paper's:
//! per channel, fire at full authority when the state leaves an outer band, stop when it
//! re-enters an inner band, with optional rate feedback (docs/model.md section 12).

use super::Torque;
use super::law::{ControlLaw, Demand, Fallback, Gains, LawSpec, LawValues, Parameter, Plant, Rule};
use crate::model::{ControlRates, Environment, State};

/// One channel's trigger: its bands, its rate-feedback time and whether it is firing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trigger {
    pub outer: f64,
    pub inner: f64,
    /// τ in σ = x + τ·ẋ (s).
    pub rate_gain_s: f64,
    /// −1 or +1 while firing (the sign of σ when it left the outer band), 0 while idle.
    pub firing: f64,
}

impl Trigger {
    fn switching_value(&self, value: f64, rate: f64) -> f64 {
        value + self.rate_gain_s * rate
    }

    /// The trigger's next state for switching value `sigma`.
    fn next(&self, sigma: f64) -> f64 {
        if self.firing == 0.0 {
            if sigma.abs() > self.outer { sigma.signum() } else { 0.0 }
        } else if sigma.abs() < self.inner || sigma.signum() != self.firing {
            0.0
        } else {
            self.firing
        }
    }
}

/// The two triggers: transverse (on α) and roll (on ω_x).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeadbandLaw {
    pub alpha: Trigger,
    pub omega_x: Trigger,
}

impl DeadbandLaw {
    /// dα/dt and dω_x/dt at `x` without control: the rates the feedback looks ahead with
    /// (not computed when neither channel has rate feedback).
    fn uncontrolled_rates(&self, x: &State, env: &Environment, plant: &Plant<'_>) -> (f64, f64) {
        if self.alpha.rate_gain_s == 0.0 && self.omega_x.rate_gain_s == 0.0 {
            return (0.0, 0.0);
        }
        let rates = plant.model.rates(x, env, ControlRates::default());
        (rates.alpha_rad, rates.roll_rate_rad_s)
    }
}

impl ControlLaw for DeadbandLaw {
    /// Full authority on a firing channel: against ω_x on the roll pair; on the transverse
    /// pair the sign that lowers α (M_y1 > 0 for α > 0, as the Bellman mapping gives).
    fn demand(&self, _x: &State, _env: &Environment, plant: &Plant<'_>) -> Demand {
        let [roll_authority, transverse_authority] = plant.authority_n_m;
        Demand::Torque(Torque {
            roll_n_m: -self.omega_x.firing * roll_authority,
            transverse_n_m: self.alpha.firing * transverse_authority,
        })
    }

    fn sample(&mut self, x: &State, env: &Environment, plant: &Plant<'_>) {
        let (alpha_rate, omega_rate) = self.uncontrolled_rates(x, env, plant);
        let sigma_alpha = self.alpha.switching_value(x.alpha_rad, alpha_rate);
        let sigma_omega = self.omega_x.switching_value(x.roll_rate_rad_s, omega_rate);
        self.alpha.firing = self.alpha.next(sigma_alpha);
        self.omega_x.firing = self.omega_x.next(sigma_omega);
    }

    fn has_memory(&self) -> bool {
        true
    }

    fn gains(&self) -> Option<Gains> {
        None
    }

    fn inherit(&mut self, previous: &Self) {
        self.alpha.firing = previous.alpha.firing;
        self.omega_x.firing = previous.omega_x.firing;
    }
}

const fn parameter(key: &'static str, about: &'static str, rule: Rule, fallback: Fallback) -> Parameter {
    Parameter { key, about, rule, fallback }
}

impl LawSpec for DeadbandLaw {
    const NAME: &'static str = "deadband";
    const PARAMETERS: &'static [Parameter] = &[
        parameter(
            "control.deadband.alpha_outer_rad",
            "alpha that starts transverse firing",
            Rule::Positive,
            Fallback::Scaled { key: "criteria.settle_alpha_rad", factor: 1.0 },
        ),
        parameter(
            "control.deadband.alpha_inner_rad",
            "alpha that stops transverse firing",
            Rule::NonNegativeAtMost("control.deadband.alpha_outer_rad"),
            Fallback::Scaled { key: "control.deadband.alpha_outer_rad", factor: 0.5 },
        ),
        parameter(
            "control.deadband.omega_x_outer_rad_s",
            "omega_x that starts roll firing",
            Rule::Positive,
            Fallback::Scaled { key: "criteria.settle_omega_x_rad_s", factor: 1.0 },
        ),
        parameter(
            "control.deadband.omega_x_inner_rad_s",
            "omega_x that stops roll firing",
            Rule::NonNegativeAtMost("control.deadband.omega_x_outer_rad_s"),
            Fallback::Scaled { key: "control.deadband.omega_x_outer_rad_s", factor: 0.5 },
        ),
        parameter(
            "control.deadband.alpha_rate_gain_s",
            "rate feedback time of the alpha channel",
            Rule::NonNegative,
            Fallback::Value(0.0),
        ),
        parameter(
            "control.deadband.omega_x_rate_gain_s",
            "rate feedback time of the roll channel",
            Rule::NonNegative,
            Fallback::Value(0.0),
        ),
    ];

    fn from_values(values: &LawValues) -> Self {
        let trigger = |outer: &str, inner: &str, gain: &str| Trigger {
            outer: values.get(outer),
            inner: values.get(inner),
            rate_gain_s: values.get(gain),
            firing: 0.0,
        };
        Self {
            alpha: trigger(
                "control.deadband.alpha_outer_rad",
                "control.deadband.alpha_inner_rad",
                "control.deadband.alpha_rate_gain_s",
            ),
            omega_x: trigger(
                "control.deadband.omega_x_outer_rad_s",
                "control.deadband.omega_x_inner_rad_s",
                "control.deadband.omega_x_rate_gain_s",
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trigger() -> Trigger {
        Trigger { outer: 0.01, inner: 0.005, rate_gain_s: 0.0, firing: 0.0 }
    }

    #[test]
    fn the_trigger_fires_outside_the_outer_band_and_stops_inside_the_inner_one() {
        let mut t = trigger();
        let mut states = Vec::new();
        for sigma in [0.008, 0.011, 0.009, 0.006, 0.004, 0.008, -0.02, -0.004] {
            t.firing = t.next(sigma);
            states.push(t.firing);
        }
        assert_eq!(states, [0.0, 1.0, 1.0, 1.0, 0.0, 0.0, -1.0, 0.0]);
    }

    #[test]
    fn rate_feedback_fires_early_on_a_growing_state() {
        let t = Trigger { rate_gain_s: 2.0, ..trigger() };
        assert_eq!(t.next(t.switching_value(0.008, 0.0)), 0.0);
        assert_eq!(t.next(t.switching_value(0.008, 0.002)), 1.0);
    }
}
