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

/// How a method chooses its steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepControl {
    /// On the global grid t = n·`step_s` (a step cut by an event ends on it; the next one
    /// finishes at the next grid point).
    Grid,
    /// From a local error estimate: starts at `step_s`, keeps the error within `rtol` and
    /// `atol`, and the step within [`min_step_s`, `max_step_s`].
    ErrorEstimate,
}

impl StepControl {
    /// The `[integrator]` keys a method of this kind reads (besides `method`).
    pub fn keys(self) -> &'static [&'static str] {
        match self {
            StepControl::Grid => &["step_s"],
            StepControl::ErrorEstimate => &["step_s", "rtol", "atol", "min_step_s", "max_step_s"],
        }
    }
}

/// The checked `[integrator]` keys.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorConfig {
    pub method: Method,
    pub step_ns: i64,
    pub tolerance: Tolerance,
    pub min_step_ns: i64,
    pub max_step_ns: i64,
}

impl IntegratorConfig {
    /// A fresh stepper; an error-controlled one starts from `step_s`.
    pub fn stepper(&self) -> Stepper {
        Stepper::new(self)
    }

    /// The method and its step (or tolerances), as summaries give it: `fixed Euler h = 0.001 s`,
    /// `variable Euler, rtol 1e-6, atol 1e-9, h in [0.000001, 0.1] s`.
    pub fn describe(&self) -> String {
        let label = self.method.label();
        match self.method.step_control() {
            StepControl::ErrorEstimate => format!(
                "{label}, rtol {:e}, atol {:e}, h in [{}, {}] s",
                self.tolerance.rtol,
                self.tolerance.atol,
                seconds(self.min_step_ns),
                seconds(self.max_step_ns)
            ),
            StepControl::Grid => format!("{label} h = {} s", seconds(self.step_ns)),
        }
    }
}

/// One explicit method: its names, how it steps, and its step.
pub trait Integrator: Clone + std::fmt::Debug + PartialEq {
    /// The value of `integrator.method` that selects it.
    const NAME: &'static str;
    /// How summaries, `check` and the console name it.
    const LABEL: &'static str;
    const STEP_CONTROL: StepControl;

    /// A fresh stepper from the checked keys.
    fn new(config: &IntegratorConfig) -> Self;

    /// One step from `x` at `t_ns` with f(x) = `f0`, never longer than `limit_ns` (the
    /// distance to the next event, ≥ 1).
    fn step<S: OdeState, D: Dynamics<S>>(
        &mut self,
        dynamics: &D,
        t_ns: i64,
        x: &S,
        f0: &S,
        limit_ns: i64,
    ) -> Result<Step<S>, StepError>;

    /// The method's formula over exactly `duration_ns`, without error control (to locate a
    /// crossing inside an accepted step): the state and the extra right-hand-side calls.
    fn advance_exact<S: OdeState, D: Dynamics<S>>(
        &self,
        dynamics: &D,
        x: &S,
        f0: &S,
        duration_ns: i64,
    ) -> (S, u64);

    /// The step the next call will try (before any limit).
    fn current_step_ns(&self) -> i64;

    /// Carries on from the step another stepper proposed (a `set` of an integrator key
    /// during a flight); only an error-controlled method has one to carry on from.
    fn resume_from(&mut self, _proposed_ns: i64) {}

    /// What one step multiplies the energy of an undamped oscillation by, at h·ω =
    /// `h_omega` (|R(i·h·ω)|², R the method's stability function); `None` for a method whose
    /// step an error estimate chooses, which has no one step to judge.
    fn oscillation_energy_gain(_h_omega: f64) -> Option<f64> {
        None
    }
}

/// Declares the methods: one line per method, `Variant => Type`. It generates [`Method`]
/// (the names `integrator.method` accepts) and [`Stepper`], the enum over the steppers the
/// step calls without dynamic dispatch.
macro_rules! integrators {
    ($($variant:ident => $integrator:ty),+ $(,)?) => {
        /// Which method integrates (the value of `integrator.method`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        #[serde(into = "String", try_from = "String")]
        pub enum Method {
            $($variant),+
        }

        impl Method {
            pub const ALL: &'static [Method] = &[$(Method::$variant),+];

            pub fn name(self) -> &'static str {
                match self {
                    $(Method::$variant => <$integrator as Integrator>::NAME),+
                }
            }

            pub fn label(self) -> &'static str {
                match self {
                    $(Method::$variant => <$integrator as Integrator>::LABEL),+
                }
            }

            pub fn step_control(self) -> StepControl {
                match self {
                    $(Method::$variant => <$integrator as Integrator>::STEP_CONTROL),+
                }
            }

            /// See [`Integrator::oscillation_energy_gain`].
            pub fn oscillation_energy_gain(self, h_omega: f64) -> Option<f64> {
                match self {
                    $(Method::$variant => <$integrator as Integrator>::oscillation_energy_gain(h_omega)),+
                }
            }
        }

        /// A configured integrator with its own step-size state.
        #[derive(Clone, Debug, PartialEq)]
        pub enum Stepper {
            $($variant($integrator)),+
        }

        impl Stepper {
            pub fn new(config: &IntegratorConfig) -> Self {
                match config.method {
                    $(Method::$variant => Stepper::$variant(<$integrator as Integrator>::new(config))),+
                }
            }

            /// See [`Integrator::step`].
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
                    $(Stepper::$variant(s) => s.step(dynamics, t_ns, x, f0, limit_ns)),+
                }
            }

            /// See [`Integrator::advance_exact`].
            pub fn advance_exact<S: OdeState, D: Dynamics<S>>(
                &self,
                dynamics: &D,
                x: &S,
                f0: &S,
                duration_ns: i64,
            ) -> (S, u64) {
                match self {
                    $(Stepper::$variant(s) => s.advance_exact(dynamics, x, f0, duration_ns)),+
                }
            }

            pub fn method(&self) -> Method {
                match self {
                    $(Stepper::$variant(_) => Method::$variant),+
                }
            }

            /// The step the next call will try (before any limit), in seconds.
            pub fn current_step_s(&self) -> f64 {
                match self {
                    $(Stepper::$variant(s) => seconds(s.current_step_ns())),+
                }
            }

            /// A stepper for changed keys that carries on from this one's step where it
            /// can (an error-controlled method keeps its proposed step, within its bounds).
            pub fn succeeded_by(&self, config: &IntegratorConfig) -> Stepper {
                let mut next = Stepper::new(config);
                if self.method().step_control() == StepControl::ErrorEstimate {
                    let proposed_ns = match self {
                        $(Stepper::$variant(s) => s.current_step_ns()),+
                    };
                    match &mut next {
                        $(Stepper::$variant(s) => s.resume_from(proposed_ns)),+
                    }
                }
                next
            }
        }
    };
}

// The methods `integrator.method` can name: adding one is its file beside this one and one
// line here.
integrators! {
    Fixed => FixedEuler,
    Variable => VariableEuler,
    Rk4 => Rk4,
}

/// The method `integrator.method` names when a scenario does not.
impl Default for Method {
    fn default() -> Self {
        Method::Fixed
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is no integration method.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown variant `{0}`, expected one of {list}", list = Method::ALL.iter().map(|m| format!("`{}`", m.name())).collect::<Vec<_>>().join(", "))]
pub struct UnknownMethod(pub String);

impl From<Method> for String {
    fn from(method: Method) -> String {
        method.name().to_string()
    }
}

impl TryFrom<String> for Method {
    type Error = UnknownMethod;
    fn try_from(name: String) -> Result<Self, UnknownMethod> {
        Method::ALL.iter().copied().find(|m| m.name() == name).ok_or(UnknownMethod(name))
    }
}

/// The end of the grid interval containing `t_ns` on the grid n·step (global grid).
#[inline]
pub(crate) fn next_grid_point(t_ns: i64, step_ns: i64) -> i64 {
    (t_ns.div_euclid(step_ns) + 1) * step_ns
}

#[cfg(test)]
mod tests;
