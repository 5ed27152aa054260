//! The control law as a trait, and the approximately optimal Bellman law (20):
//! u_ω = −sqrt(a_ω/b_ω)·ω_x, u_α = −sqrt(a_α/b_α)·α (MODEL.md section 6, erratum 1).

use crate::model::State;

/// The law's signals u_ω and u_α (the ε is applied by the mapping to torque).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Signals {
    pub u_omega: f64,
    pub u_alpha: f64,
}

/// A feedback law for the two channels.
pub trait ControlLaw {
    fn signals(&self, x: &State) -> Signals;
}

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

impl BellmanLaw {
    pub fn from_weights(w: &Weights) -> Self {
        Self { k_alpha: (w.a_alpha / w.b_alpha).sqrt(), k_omega: (w.a_omega / w.b_omega).sqrt() }
    }
}

impl ControlLaw for BellmanLaw {
    #[inline]
    fn signals(&self, x: &State) -> Signals {
        Signals { u_omega: -self.k_omega * x.roll_rate_rad_s, u_alpha: -self.k_alpha * x.alpha_rad }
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
