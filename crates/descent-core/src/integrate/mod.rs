//! Explicit integrators behind one interface (docs/model.md section 8): fixed-step Euler on a
//! global grid, variable-step Euler with a step-doubling error estimate, and classical RK4
//! as a high-accuracy reference. Every step is bounded by a caller's limit so it lands
//! exactly on the next event; time is integer nanoseconds.

mod crossing;
mod euler;
mod rk4;

pub use crossing::{Crossing, locate_crossing};
pub use euler::{FixedEuler, VariableEuler};
pub use rk4::Rk4;

/// Ticks of the master clock per second.
pub const TICKS_PER_SECOND: i64 = 1_000_000_000;

/// Seconds of a tick count.
#[inline]
pub fn seconds(ticks: i64) -> f64 {
    // Division by 1e9 (not multiplication by 1e-9) is correctly rounded: 10^12 ns is 1000 s.
    ticks as f64 / 1e9
}

/// The nearest tick count of a duration in seconds (saturating for absurd values).
#[inline]
pub fn ticks(seconds: f64) -> i64 {
    (seconds * 1e9).round() as i64
}

/// A state an explicit method can advance: a vector of reals.
pub trait OdeState: Copy {
    /// self + dt·rate.
    fn add_scaled(&self, rate: &Self, dt_s: f64) -> Self;
    /// The components, in a fixed order, for error norms and finiteness checks.
    fn components(&self) -> impl Iterator<Item = f64>;

    fn is_finite(&self) -> bool {
        self.components().all(f64::is_finite)
    }
}

impl<const N: usize> OdeState for [f64; N] {
    fn add_scaled(&self, rate: &Self, dt_s: f64) -> Self {
        std::array::from_fn(|i| self[i] + dt_s * rate[i])
    }

    fn components(&self) -> impl Iterator<Item = f64> {
        self.iter().copied()
    }
}

/// Right-hand side dx/dt = f(x). Between two events the systems we integrate are
/// autonomous (jets are piecewise constant), so time is not an argument.
pub trait Dynamics<S> {
    fn rates(&self, x: &S) -> S;
}

impl<S, F: Fn(&S) -> S> Dynamics<S> for F {
    fn rates(&self, x: &S) -> S {
        self(x)
    }
}

/// Which method a stepper uses; the names are those of the scenario's `integrator.method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    Fixed,
    Variable,
    Rk4,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Fixed => "fixed",
            Method::Variable => "variable",
            Method::Rk4 => "rk4",
        }
    }
}

/// Mixed absolute/relative tolerance of the variable step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

impl Tolerance {
    /// max_i |a_i − b_i| / (atol + rtol·max(|old_i|, |b_i|)).
    pub fn error_ratio<S: OdeState>(&self, a: &S, b: &S, old: &S) -> f64 {
        a.components()
            .zip(b.components())
            .zip(old.components())
            .map(|((a, b), old)| (a - b).abs() / (self.atol + self.rtol * old.abs().max(b.abs())))
            .fold(0.0, f64::max)
    }
}

/// One accepted step.
#[derive(Clone, Copy, Debug)]
pub struct Step<S> {
    pub state: S,
    pub duration_ns: i64,
    /// The same duration in seconds, as the step used it.
    pub duration_s: f64,
    /// Right-hand-side calls made by this step beyond the f(x0) the caller supplied.
    pub rhs_evaluations: u64,
    pub rejected: u64,
    /// The accepted local error estimate (variable step only), ≤ 1.
    pub error_ratio: Option<f64>,
}

/// Why a step could not be taken.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error(
        "step size underflow at t = {time_s} s: the error control wants {wanted_s:e} s, below min_step_s = {min_s:e} s"
    )]
    Underflow { time_s: f64, wanted_s: f64, min_s: f64 },
}

/// A configured integrator with its own step-size state.
#[derive(Clone, Debug, PartialEq)]
pub enum Stepper {
    Fixed(FixedEuler),
    Variable(VariableEuler),
    Rk4(Rk4),
}

impl Stepper {
    /// Takes one step from `x` at `t_ns` with f(x) = `f0`, never longer than `limit_ns`
    /// (the distance to the next event, ≥ 1).
    #[inline(always)]
    pub fn step<S: OdeState, D: Dynamics<S>>(
        &mut self,
        dynamics: &D,
        t_ns: i64,
        x: &S,
        f0: &S,
        limit_ns: i64,
    ) -> Result<Step<S>, StepError> {
        debug_assert!(limit_ns >= 1);
        match self {
            Stepper::Fixed(s) => Ok(s.step(t_ns, x, f0, limit_ns)),
            Stepper::Variable(s) => s.step(dynamics, t_ns, x, f0, limit_ns),
            Stepper::Rk4(s) => Ok(s.step(dynamics, t_ns, x, f0, limit_ns)),
        }
    }

    /// The method's formula over exactly `duration_ns`, without error control: used to
    /// locate a crossing inside an accepted step. Returns the state and the extra
    /// right-hand-side calls.
    pub fn advance_exact<S: OdeState, D: Dynamics<S>>(
        &self,
        dynamics: &D,
        x: &S,
        f0: &S,
        duration_ns: i64,
    ) -> (S, u64) {
        match self {
            Stepper::Fixed(_) => (euler::euler(x, f0, duration_ns), 0),
            Stepper::Variable(_) => {
                let (_, doubled, evals) = euler::doubled(dynamics, x, f0, duration_ns);
                (doubled, evals)
            }
            Stepper::Rk4(_) => (rk4::rk4(dynamics, x, f0, duration_ns), 3),
        }
    }

    pub fn method(&self) -> Method {
        match self {
            Stepper::Fixed(_) => Method::Fixed,
            Stepper::Variable(_) => Method::Variable,
            Stepper::Rk4(_) => Method::Rk4,
        }
    }

    /// The step the next call will try (before any limit), in seconds.
    pub fn current_step_s(&self) -> f64 {
        match self {
            Stepper::Fixed(s) => seconds(s.step_ns()),
            Stepper::Variable(s) => seconds(s.proposed_ns),
            Stepper::Rk4(s) => seconds(s.step_ns()),
        }
    }
}

/// The end of the grid interval containing `t_ns` on the grid n·step (global grid).
#[inline]
pub(crate) fn next_grid_point(t_ns: i64, step_ns: i64) -> i64 {
    (t_ns.div_euclid(step_ns) + 1) * step_ns
}

#[cfg(test)]
mod tests;
