//! The paper's approximately optimal Bellman law (20): u_ω = −sqrt(a_ω/b_ω)·ω_x,
//! u_α = −sqrt(a_α/b_α)·α (docs/model.md section 6, erratum 1).

use super::law::{ControlLaw, Demand, Fallback, Gains, LawSpec, LawValues, Parameter, Plant, Rule, Signals};
use crate::model::{Environment, State};

/// The quadratic-cost weights a, b > 0 of the Bellman law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    pub a_alpha: f64,
    pub b_alpha: f64,
    pub a_omega: f64,
    pub b_omega: f64,
}

/// Linear feedback with gains K_α = sqrt(a_α/b_α), K_ω = sqrt(a_ω/b_ω).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BellmanLaw {
    pub k_alpha: f64,
    pub k_omega: f64,
}

const fn weight(key: &'static str, about: &'static str) -> Parameter {
    Parameter { key, about, rule: Rule::Positive, fallback: Fallback::Required }
}

impl BellmanLaw {
    pub fn from_weights(w: &Weights) -> Self {
        Self { k_alpha: (w.a_alpha / w.b_alpha).sqrt(), k_omega: (w.a_omega / w.b_omega).sqrt() }
    }

    /// The law's signals at `x`.
    #[inline]
    pub fn signals(&self, x: &State) -> Signals {
        Signals { u_omega: -self.k_omega * x.roll_rate_rad_s, u_alpha: -self.k_alpha * x.alpha_rad }
    }
}

impl ControlLaw for BellmanLaw {
    #[inline]
    fn demand(&self, x: &State, _env: &Environment, _plant: &Plant<'_>) -> Demand {
        Demand::Signals(self.signals(x))
    }

    fn gains(&self) -> Option<Gains> {
        Some(Gains { k_alpha: self.k_alpha, k_omega: self.k_omega })
    }
}

impl LawSpec for BellmanLaw {
    const NAME: &'static str = "bellman";
    const PARAMETERS: &'static [Parameter] = &[
        weight("control.a_alpha", "weight of alpha in the cost"),
        weight("control.b_alpha", "weight of the alpha signal u_alpha in the cost"),
        weight("control.a_omega", "weight of omega_x in the cost"),
        weight("control.b_omega", "weight of the roll signal u_omega in the cost"),
    ];

    fn from_values(values: &LawValues) -> Self {
        Self::from_weights(&Weights {
            a_alpha: values.get("control.a_alpha"),
            b_alpha: values.get("control.b_alpha"),
            a_omega: values.get("control.a_omega"),
            b_omega: values.get("control.b_omega"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_weights_give_gains_of_sqrt_a_over_b() {
        let law =
            BellmanLaw::from_weights(&Weights { a_alpha: 4.0, b_alpha: 1e-4, a_omega: 5.0, b_omega: 1e-4 });
        assert!((law.k_alpha - 200.0).abs() < 1e-9);
        assert!((law.k_omega - 5e4_f64.sqrt()).abs() < 1e-9);
        let u = law.signals(&State { alpha_rad: 0.1, roll_rate_rad_s: 0.2, ..State::default() });
        assert!(u.u_alpha < 0.0 && u.u_omega < 0.0, "the law opposes α and ω_x");
    }
}
