//! Explicit Euler: fixed step on the global grid t = n·h (the paper's eq. (21)), and the
//! variable step with a step-doubling error estimate (docs/model.md section 8).

use super::{
    Dynamics, Integrator, IntegratorConfig, OdeState, Step, StepControl, StepError, Tolerance,
    next_grid_point, seconds,
};

/// x + h·f0 over `duration_ns`.
#[inline]
pub(crate) fn euler<S: OdeState>(x: &S, f0: &S, duration_ns: i64) -> S {
    x.add_scaled(f0, seconds(duration_ns))
}

/// The next point of the grid n·step after `t_ns`, remembered so the common case (the
/// previous step ended on the grid) costs an addition, not a division.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct GridCursor {
    step_ns: i64,
    step_s: f64,
    next_ns: i64,
}

impl GridCursor {
    pub(crate) fn new(step_ns: i64) -> Self {
        Self { step_ns, step_s: seconds(step_ns), next_ns: step_ns }
    }

    /// The end of the grid interval holding `t_ns`.
    #[inline(always)]
    pub(crate) fn next_after(&mut self, t_ns: i64) -> i64 {
        if t_ns == self.next_ns {
            self.next_ns += self.step_ns;
        } else if !(self.next_ns - self.step_ns..self.next_ns).contains(&t_ns) {
            self.next_ns = next_grid_point(t_ns, self.step_ns);
        }
        self.next_ns
    }

    pub(crate) fn step_ns(&self) -> i64 {
        self.step_ns
    }

    /// Seconds of a duration, exact and free for a whole grid step.
    #[inline(always)]
    pub(crate) fn seconds_of(&self, duration_ns: i64) -> f64 {
        if duration_ns == self.step_ns { self.step_s } else { seconds(duration_ns) }
    }
}

/// One step of h and two of h/2 from `x` (f0 = f(x) reused): (full, doubled, extra calls).
#[inline]
pub(crate) fn doubled<S: OdeState, D: Dynamics<S>>(
    dynamics: &D,
    x: &S,
    f0: &S,
    duration_ns: i64,
) -> (S, S, u64) {
    let first_half_ns = duration_ns / 2;
    let second_half_ns = duration_ns - first_half_ns;
    let full = euler(x, f0, duration_ns);
    let half = euler(x, f0, first_half_ns);
    let f_half = dynamics.rates(&half);
    let doubled = euler(&half, &f_half, second_half_ns);
    (full, doubled, 1)
}

/// Fixed-step Euler. A step cut short by an event ends there; the next one finishes at the
/// next grid point.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedEuler {
    grid: GridCursor,
}

impl FixedEuler {
    pub fn new(step_ns: i64) -> Self {
        Self { grid: GridCursor::new(step_ns) }
    }

    pub fn step_ns(&self) -> i64 {
        self.grid.step_ns()
    }
}

impl Integrator for FixedEuler {
    const NAME: &'static str = "fixed";
    const LABEL: &'static str = "fixed Euler";
    const STEP_CONTROL: StepControl = StepControl::Grid;

    /// R(z) = 1 + z: |1 + i·h·ω|² = 1 + (h·ω)², a gain at every step, however small.
    fn oscillation_energy_gain(h_omega: f64) -> Option<f64> {
        Some(1.0 + h_omega * h_omega)
    }

    fn new(config: &IntegratorConfig) -> Self {
        FixedEuler::new(config.step_ns)
    }

    #[inline(always)]
    fn step<S: OdeState, D: Dynamics<S>>(
        &mut self,
        _dynamics: &D,
        t_ns: i64,
        x: &S,
        f0: &S,
        limit_ns: i64,
    ) -> Result<Step<S>, StepError> {
        let duration_ns = (self.grid.next_after(t_ns) - t_ns).min(limit_ns);
        let duration_s = self.grid.seconds_of(duration_ns);
        Ok(Step {
            state: x.add_scaled(f0, duration_s),
            duration_ns,
            duration_s,
            rhs_evaluations: 0,
            rejected: 0,
            error_ratio: None,
        })
    }

    fn advance_exact<S: OdeState, D: Dynamics<S>>(
        &self,
        _dynamics: &D,
        x: &S,
        f0: &S,
        duration_ns: i64,
    ) -> (S, u64) {
        (euler(x, f0, duration_ns), 0)
    }

    fn current_step_ns(&self) -> i64 {
        self.grid.step_ns()
    }
}

/// Variable-step Euler: accept when the step-doubling estimate is ≤ 1, propagate the two
/// half steps, next h = h·clamp(0.9/sqrt(err), 0.2, 5) within [h_min, h_max].
#[derive(Clone, Debug, PartialEq)]
pub struct VariableEuler {
    /// The step the controller wants next (kept across steps cut short by events).
    pub proposed_ns: i64,
    pub tolerance: Tolerance,
    pub min_step_ns: i64,
    pub max_step_ns: i64,
}

fn step_factor(error_ratio: f64) -> f64 {
    if error_ratio == 0.0 { 5.0 } else { (0.9 / error_ratio.sqrt()).clamp(0.2, 5.0) }
}

impl Integrator for VariableEuler {
    const NAME: &'static str = "variable";
    const LABEL: &'static str = "variable Euler";
    const STEP_CONTROL: StepControl = StepControl::ErrorEstimate;

    fn new(config: &IntegratorConfig) -> Self {
        VariableEuler {
            proposed_ns: config.step_ns,
            tolerance: config.tolerance,
            min_step_ns: config.min_step_ns,
            max_step_ns: config.max_step_ns,
        }
    }

    fn advance_exact<S: OdeState, D: Dynamics<S>>(
        &self,
        dynamics: &D,
        x: &S,
        f0: &S,
        duration_ns: i64,
    ) -> (S, u64) {
        let (_, doubled, evals) = doubled(dynamics, x, f0, duration_ns);
        (doubled, evals)
    }

    fn current_step_ns(&self) -> i64 {
        self.proposed_ns
    }

    fn resume_from(&mut self, proposed_ns: i64) {
        self.proposed_ns = proposed_ns.clamp(self.min_step_ns, self.max_step_ns);
    }

    fn step<S: OdeState, D: Dynamics<S>>(
        &mut self,
        dynamics: &D,
        t_ns: i64,
        x: &S,
        f0: &S,
        limit_ns: i64,
    ) -> Result<Step<S>, StepError> {
        let mut duration_ns = self.proposed_ns.min(limit_ns);
        let mut rhs_evaluations = 0;
        let mut rejected = 0;
        loop {
            let cut_by_event = duration_ns < self.proposed_ns;
            let (full, doubled, evals) = doubled(dynamics, x, f0, duration_ns);
            rhs_evaluations += evals;
            let error_ratio = self.tolerance.error_ratio(&full, &doubled, x);
            let factor = step_factor(error_ratio);
            if error_ratio <= 1.0 {
                if !cut_by_event {
                    let next = (duration_ns as f64 * factor) as i64;
                    self.proposed_ns = next.clamp(self.min_step_ns, self.max_step_ns);
                }
                return Ok(Step {
                    state: doubled,
                    duration_ns,
                    duration_s: seconds(duration_ns),
                    rhs_evaluations,
                    rejected,
                    error_ratio: Some(error_ratio),
                });
            }
            rejected += 1;
            let wanted_ns = (duration_ns as f64 * factor) as i64;
            if wanted_ns < self.min_step_ns || wanted_ns < 1 {
                return Err(StepError::Underflow {
                    time_s: seconds(t_ns),
                    wanted_s: seconds(wanted_ns),
                    min_s: seconds(self.min_step_ns),
                });
            }
            self.proposed_ns = wanted_ns;
            duration_ns = wanted_ns;
        }
    }
}
