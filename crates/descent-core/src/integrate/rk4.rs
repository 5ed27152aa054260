//! Classical fourth-order Runge–Kutta on a fixed global grid: not one of the paper's
//! methods, but the high-accuracy reference that `descent compare` measures Euler against.

use super::euler::GridCursor;
use super::{Dynamics, Integrator, IntegratorConfig, OdeState, Step, StepControl, StepError, seconds};

/// One RK4 step of `duration_ns` from `x` with f(x) = `f0` (three more calls).
pub(crate) fn rk4<S: OdeState, D: Dynamics<S>>(dynamics: &D, x: &S, f0: &S, duration_ns: i64) -> S {
    let h = seconds(duration_ns);
    let k2 = dynamics.rates(&x.add_scaled(f0, 0.5 * h));
    let k3 = dynamics.rates(&x.add_scaled(&k2, 0.5 * h));
    let k4 = dynamics.rates(&x.add_scaled(&k3, h));
    x.add_scaled(f0, h / 6.0).add_scaled(&k2, h / 3.0).add_scaled(&k3, h / 3.0).add_scaled(&k4, h / 6.0)
}

#[derive(Clone, Debug, PartialEq)]
pub struct Rk4 {
    grid: GridCursor,
}

impl Rk4 {
    pub fn new(step_ns: i64) -> Self {
        Self { grid: GridCursor::new(step_ns) }
    }

    pub fn step_ns(&self) -> i64 {
        self.grid.step_ns()
    }
}

impl Integrator for Rk4 {
    const NAME: &'static str = "rk4";
    const LABEL: &'static str = "RK4";
    const STEP_CONTROL: StepControl = StepControl::Grid;

    /// R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 at z = i·x: |R|² = 1 − x⁶/72 + x⁸/576, a loss
    /// below x = √8 ≈ 2.83.
    fn oscillation_energy_gain(h_omega: f64) -> Option<f64> {
        let x2 = h_omega * h_omega;
        let real = 1.0 - x2 / 2.0 + x2 * x2 / 24.0;
        let imaginary = h_omega * (1.0 - x2 / 6.0);
        Some(real * real + imaginary * imaginary)
    }

    fn new(config: &IntegratorConfig) -> Self {
        Rk4::new(config.step_ns)
    }

    fn advance_exact<S: OdeState, D: Dynamics<S>>(
        &self,
        dynamics: &D,
        x: &S,
        f0: &S,
        duration_ns: i64,
    ) -> (S, u64) {
        (rk4(dynamics, x, f0, duration_ns), 3)
    }

    fn current_step_ns(&self) -> i64 {
        self.grid.step_ns()
    }

    fn step<S: OdeState, D: Dynamics<S>>(
        &mut self,
        dynamics: &D,
        t_ns: i64,
        x: &S,
        f0: &S,
        limit_ns: i64,
    ) -> Result<Step<S>, StepError> {
        let duration_ns = (self.grid.next_after(t_ns) - t_ns).min(limit_ns);
        Ok(Step {
            state: rk4(dynamics, x, f0, duration_ns),
            duration_ns,
            duration_s: seconds(duration_ns),
            rhs_evaluations: 3,
            rejected: 0,
            error_ratio: None,
        })
    }
}
