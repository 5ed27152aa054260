//! Control laws as plug-ins: the [`ControlLaw`] trait, the parameters a law declares
//! ([`Parameter`], read from the scenario's `[control]` keys), and the registry macro that
//! turns the list of laws into the statically dispatched [`Law`](super::Law) enum.

use std::collections::BTreeMap;

use super::torque::Torque;
use crate::model::{Environment, Model, State};

/// The paper's signals u_ω and u_α (the ε is applied by the mapping to torque).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Signals {
    pub u_omega: f64,
    pub u_alpha: f64,
}

/// What a law asks for: the paper's signals u (mapped to torque through ε, I and ω), or a
/// torque directly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Demand {
    Signals(Signals),
    Torque(Torque),
}

/// The linear gains K_α, K_ω of a law of the form u = −K·x: what the averaged prediction
/// of the closed loop and the phase-rate check need (docs/model.md sections 4 and 9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    pub k_alpha: f64,
    pub k_omega: f64,
}

/// What a law may know of the vehicle beyond the state.
#[derive(Clone, Copy, Debug)]
pub struct Plant<'a> {
    pub model: &'a Model,
    /// Torque of one jet of each pair (roll, transverse), N·m.
    pub authority_n_m: [f64; 2],
}

/// A feedback law for the two channels.
pub trait ControlLaw {
    /// The demand at `x`. Pure: called at every right-hand-side evaluation in ideal mode.
    fn demand(&self, x: &State, env: &Environment, plant: &Plant<'_>) -> Demand;

    /// Updates the law's memory at a sampling instant: a control-period start (pulse jets)
    /// or an accepted step end (ideal jets), never inside a step.
    fn sample(&mut self, _x: &State, _env: &Environment, _plant: &Plant<'_>) {}

    /// Whether `sample` does anything (a memoryless law costs the step nothing).
    fn has_memory(&self) -> bool {
        false
    }

    /// The linear gains, for a law that has them.
    fn gains(&self) -> Option<Gains>;

    /// Takes over the memory of the same law before one of its parameters changed.
    fn inherit(&mut self, _previous: &Self)
    where
        Self: Sized,
    {
    }
}

/// How a law is named and configured.
pub trait LawSpec: ControlLaw + Sized {
    /// The value of `control.law` that selects it.
    const NAME: &'static str;
    /// Its tunable parameters, in the order the console cycles through them.
    const PARAMETERS: &'static [Parameter];
    /// The law from its checked parameter values.
    fn from_values(values: &LawValues) -> Self;
}

/// The range a parameter must lie in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// Finite and > 0.
    Positive,
    /// Finite and >= 0.
    NonNegative,
    /// Finite, >= 0 and at most the value of another key.
    NonNegativeAtMost(&'static str),
}

/// Where a parameter's value comes from when the scenario does not give it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fallback {
    /// The scenario must give it.
    Required,
    /// A fixed value.
    Value(f64),
    /// Another key's value (of the scenario, or an earlier parameter) times a factor.
    Scaled { key: &'static str, factor: f64 },
}

/// One tunable value of a law: a scenario key under `[control]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    /// The full key path, e.g. `control.deadband.alpha_outer_rad`.
    pub key: &'static str,
    pub about: &'static str,
    pub rule: Rule,
    pub fallback: Fallback,
}

impl Parameter {
    /// The last segment of the key (`alpha_outer_rad`).
    pub fn short_name(&self) -> &'static str {
        self.key.rsplit('.').next().unwrap_or(self.key)
    }
}

/// The checked values of every registered law's parameters, by key path.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LawValues(BTreeMap<&'static str, f64>);

impl LawValues {
    pub fn insert(&mut self, key: &'static str, value: f64) {
        self.0.insert(key, value);
    }

    /// The value of `key` (NaN for a key no law declares: a programming error that shows
    /// up in the first test that flies the law).
    pub fn get(&self, key: &str) -> f64 {
        self.0.get(key).copied().unwrap_or(f64::NAN)
    }

    pub fn contains(&self, key: &str) -> bool {
        self.0.contains_key(key)
    }
}

/// Declares the laws: one line per law, `Variant => module::Type`. It declares each
/// module (a file beside this one) and generates [`LawKind`](super::LawKind), the names
/// `control.law` accepts, and [`Law`](super::Law), the enum over the law structs through
/// which the hot path calls the law in command without dynamic dispatch.
macro_rules! laws {
    ($($variant:ident => $module:ident :: $law:ident),+ $(,)?) => {
        $(pub mod $module;)+

        /// Which law (the value of `control.law`, besides `off`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum LawKind {
            $($variant),+
        }

        impl LawKind {
            pub const ALL: &'static [LawKind] = &[$(LawKind::$variant),+];

            pub fn name(self) -> &'static str {
                match self {
                    $(LawKind::$variant => <$module::$law as law::LawSpec>::NAME),+
                }
            }

            pub fn from_name(name: &str) -> Option<Self> {
                Self::ALL.iter().copied().find(|kind| kind.name() == name)
            }

            pub fn parameters(self) -> &'static [law::Parameter] {
                match self {
                    $(LawKind::$variant => <$module::$law as law::LawSpec>::PARAMETERS),+
                }
            }

            pub fn build(self, values: &law::LawValues) -> Law {
                match self {
                    $(LawKind::$variant =>
                        Law::$variant(<$module::$law as law::LawSpec>::from_values(values))),+
                }
            }
        }

        /// A law, ready to command the jets.
        #[derive(Clone, Debug, PartialEq)]
        pub enum Law {
            $($variant($module::$law)),+
        }

        impl Law {
            pub fn kind(&self) -> LawKind {
                match self {
                    $(Law::$variant(_) => LawKind::$variant),+
                }
            }

            #[inline(always)]
            pub fn demand(&self, x: &State, env: &Environment, plant: &law::Plant<'_>) -> law::Demand {
                match self {
                    $(Law::$variant(l) => law::ControlLaw::demand(l, x, env, plant)),+
                }
            }

            #[inline]
            pub fn sample(&mut self, x: &State, env: &Environment, plant: &law::Plant<'_>) {
                match self {
                    $(Law::$variant(l) => law::ControlLaw::sample(l, x, env, plant)),+
                }
            }

            #[inline(always)]
            pub fn has_memory(&self) -> bool {
                match self {
                    $(Law::$variant(l) => law::ControlLaw::has_memory(l)),+
                }
            }

            pub fn gains(&self) -> Option<law::Gains> {
                match self {
                    $(Law::$variant(l) => law::ControlLaw::gains(l)),+
                }
            }

            /// Keeps `previous`'s memory when it is the same law (a parameter changed).
            pub fn inherit(&mut self, previous: &Law) {
                match (self, previous) {
                    $((Law::$variant(new), Law::$variant(old)) => law::ControlLaw::inherit(new, old),)+
                    #[allow(unreachable_patterns)]
                    _ => {}
                }
            }
        }
    };
}
pub(crate) use laws;
