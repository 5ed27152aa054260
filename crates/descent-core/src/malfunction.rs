//! Malfunctions as the engine flies them: what starts one (a time, a condition on the true
//! state, or another malfunction and a delay), what it does to the hardware (a jet off,
//! stuck on or weak, a sensor reading biased, the air denser or thinner), and whether the
//! operator can undo it. Checked values: the scenario crate parses and locates them.

use crate::control::JetId;
use crate::model::{Environment, State};

/// One malfunction of a flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Malfunction {
    /// Its name in the scenario's library (never shown to the trainee).
    pub id: String,
    pub trigger: Trigger,
    pub actions: Vec<FaultAction>,
    /// False: the operator's restore of its jets is refused (hardware failure).
    pub recoverable: bool,
    /// The response the debrief expects of the operator.
    pub expect: Expectation,
}

/// The response the debrief expects once a malfunction has cued the operator.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Expectation {
    /// Acknowledge the alarm within this many seconds of the cue.
    pub ack_within_s: Option<f64>,
    /// Give this command within its time of the cue.
    pub command: Option<ExpectedCommand>,
}

/// A command the operator is expected to give, as typed at the console's `:` prompt
/// (`KEY=VALUE`); `control.law=NAME` is met by the control key as well.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpectedCommand {
    pub key: String,
    pub value: String,
    pub within_s: f64,
}

impl ExpectedCommand {
    /// `control.law=off`.
    pub fn text(&self) -> String {
        format!("{}={}", self.key, self.value)
    }
}

/// What starts a malfunction.
#[derive(Clone, Debug, PartialEq)]
pub enum Trigger {
    /// At a sim time (ns): if armed later, at once.
    At { at_ns: i64 },
    /// At the end of the first step where the condition holds on the true state.
    When(Condition),
    /// `delay_ns` after the malfunction at `index` of the same flight started.
    After { index: usize, delay_ns: i64 },
}

/// A condition on a quantity of the true state, e.g. `alpha_rad > 0.2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition {
    pub quantity: Quantity,
    pub comparison: Comparison,
    pub threshold: f64,
}

/// The quantities a condition may read, by the names the scenario files use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    TimeS,
    AltitudeM,
    VelocityMS,
    AlphaRad,
    OmegaXRadS,
    DynamicPressurePa,
    Mach,
}

impl Quantity {
    pub const ALL: [Quantity; 7] = [
        Quantity::TimeS,
        Quantity::AltitudeM,
        Quantity::VelocityMS,
        Quantity::AlphaRad,
        Quantity::OmegaXRadS,
        Quantity::DynamicPressurePa,
        Quantity::Mach,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Quantity::TimeS => "time_s",
            Quantity::AltitudeM => "altitude_m",
            Quantity::VelocityMS => "velocity_m_s",
            Quantity::AlphaRad => "alpha_rad",
            Quantity::OmegaXRadS => "omega_x_rad_s",
            Quantity::DynamicPressurePa => "dynamic_pressure_pa",
            Quantity::Mach => "mach",
        }
    }

    pub fn from_name(name: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.name() == name)
    }
}

/// How a condition compares its quantity with the threshold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Comparison {
    Below,
    AtMost,
    Above,
    AtLeast,
}

impl Comparison {
    pub const ALL: [Comparison; 4] =
        [Comparison::AtMost, Comparison::AtLeast, Comparison::Below, Comparison::Above];

    pub fn symbol(self) -> &'static str {
        match self {
            Comparison::Below => "<",
            Comparison::AtMost => "<=",
            Comparison::Above => ">",
            Comparison::AtLeast => ">=",
        }
    }

    pub fn from_symbol(symbol: &str) -> Option<Comparison> {
        Comparison::ALL.into_iter().find(|c| c.symbol() == symbol)
    }

    fn holds(self, value: f64, threshold: f64) -> bool {
        match self {
            Comparison::Below => value < threshold,
            Comparison::AtMost => value <= threshold,
            Comparison::Above => value > threshold,
            Comparison::AtLeast => value >= threshold,
        }
    }
}

/// The true state a condition reads at a step end.
#[derive(Clone, Copy, Debug)]
pub struct Truth<'a> {
    pub time_s: f64,
    pub state: &'a State,
    pub env: &'a Environment,
    pub mach: f64,
}

impl Condition {
    pub fn holds(&self, truth: &Truth<'_>) -> bool {
        let value = match self.quantity {
            Quantity::TimeS => truth.time_s,
            Quantity::AltitudeM => truth.state.altitude_m,
            Quantity::VelocityMS => truth.state.velocity_m_s,
            Quantity::AlphaRad => truth.state.alpha_rad,
            Quantity::OmegaXRadS => truth.state.roll_rate_rad_s,
            Quantity::DynamicPressurePa => truth.env.dynamic_pressure_pa,
            Quantity::Mach => truth.mach,
        };
        self.comparison.holds(value, self.threshold)
    }

    /// `alpha_rad > 0.2`, as written in a scenario.
    pub fn describe(&self) -> String {
        format!("{} {} {}", self.quantity.name(), self.comparison.symbol(), self.threshold)
    }
}

/// A reading the sensors give with a bias the truth does not have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sensor {
    AlphaRad,
    OmegaXRadS,
}

impl Sensor {
    pub fn name(self) -> &'static str {
        match self {
            Sensor::AlphaRad => "alpha_rad",
            Sensor::OmegaXRadS => "omega_x_rad_s",
        }
    }

    pub fn from_name(name: &str) -> Option<Sensor> {
        [Sensor::AlphaRad, Sensor::OmegaXRadS].into_iter().find(|s| s.name() == name)
    }
}

/// What a malfunction does to the hardware.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultAction {
    FailOff(JetId),
    StuckOn(JetId),
    /// The jet's thrust times `factor` (in (0, 1)).
    Degrade {
        jet: JetId,
        factor: f64,
    },
    /// The law and the console read the sensor plus `offset`.
    Bias {
        sensor: Sensor,
        offset: f64,
    },
    /// The air's density times `factor` from now on.
    DensityScale {
        factor: f64,
    },
}

impl FaultAction {
    /// What the action does, for the instructor and the debrief (never the trainee).
    pub fn describe(&self) -> String {
        match self {
            FaultAction::FailOff(jet) => format!("{jet} fails off"),
            FaultAction::StuckOn(jet) => format!("{jet} sticks on"),
            FaultAction::Degrade { jet, factor } => format!("{jet} thrust x{factor}"),
            FaultAction::Bias { sensor, offset } => format!("{} reads {offset:+} off", sensor.name()),
            FaultAction::DensityScale { factor } => format!("density x{factor}"),
        }
    }
}

/// What the sensors add to the truth: the state the law and the console read.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorBias {
    pub alpha_rad: f64,
    pub omega_x_rad_s: f64,
}

impl SensorBias {
    pub fn is_zero(&self) -> bool {
        self.alpha_rad == 0.0 && self.omega_x_rad_s == 0.0
    }

    /// `x` as the sensors read it; `x` itself, untouched, without a bias (adding 0.0 would
    /// turn a −0.0 into +0.0).
    #[inline]
    pub fn applied_to(&self, x: &State) -> State {
        if self.is_zero() { *x } else { self.seen(x) }
    }

    /// `x` as the sensors read it.
    #[inline]
    pub fn seen(&self, x: &State) -> State {
        State {
            alpha_rad: x.alpha_rad + self.alpha_rad,
            roll_rate_rad_s: x.roll_rate_rad_s + self.omega_x_rad_s,
            ..*x
        }
    }

    pub fn add(&mut self, sensor: Sensor, offset: f64) {
        match sensor {
            Sensor::AlphaRad => self.alpha_rad += offset,
            Sensor::OmegaXRadS => self.omega_x_rad_s += offset,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_quantity_reads_its_own_value() {
        let state = State {
            velocity_m_s: 3000.0,
            flight_path_rad: -0.1,
            altitude_m: 40_000.0,
            roll_rate_rad_s: 0.3,
            alpha_rad: 0.2,
            phase_rad: 1.0,
        };
        let env = Environment { dynamic_pressure_pa: 700.0, ..Environment::default() };
        let truth = Truth { time_s: 12.5, state: &state, env: &env, mach: 20.0 };
        let expected = [
            (Quantity::TimeS, 12.5),
            (Quantity::AltitudeM, 40_000.0),
            (Quantity::VelocityMS, 3000.0),
            (Quantity::AlphaRad, 0.2),
            (Quantity::OmegaXRadS, 0.3),
            (Quantity::DynamicPressurePa, 700.0),
            (Quantity::Mach, 20.0),
        ];
        for (quantity, value) in expected {
            let at = |comparison, threshold| Condition { quantity, comparison, threshold }.holds(&truth);
            assert!(at(Comparison::AtLeast, value) && at(Comparison::AtMost, value), "{quantity:?}");
            assert!(!at(Comparison::Above, value) && !at(Comparison::Below, value), "{quantity:?}");
            assert!(at(Comparison::Below, value + 1.0) && at(Comparison::Above, value - 1.0), "{quantity:?}");
            assert!(!at(Comparison::AtLeast, value + 1.0) && !at(Comparison::AtMost, value - 1.0));
        }
    }

    #[test]
    fn names_and_symbols_round_trip() {
        for q in Quantity::ALL {
            assert_eq!(Quantity::from_name(q.name()), Some(q));
        }
        for c in Comparison::ALL {
            assert_eq!(Comparison::from_symbol(c.symbol()), Some(c));
        }
        for s in [Sensor::AlphaRad, Sensor::OmegaXRadS] {
            assert_eq!(Sensor::from_name(s.name()), Some(s));
        }
        assert_eq!(Quantity::from_name("alpha"), None);
        assert_eq!(Comparison::from_symbol("=="), None);
    }

    #[test]
    fn conditions_and_actions_read_as_the_scenario_files_write_them() {
        let condition =
            Condition { quantity: Quantity::AltitudeM, comparison: Comparison::Below, threshold: 20000.0 };
        assert_eq!(condition.describe(), "altitude_m < 20000");
        let described: Vec<String> = [
            FaultAction::FailOff(JetId::RollMinus),
            FaultAction::StuckOn(JetId::TransversePlus),
            FaultAction::Degrade { jet: JetId::RollPlus, factor: 0.4 },
            FaultAction::Bias { sensor: Sensor::OmegaXRadS, offset: -0.02 },
            FaultAction::DensityScale { factor: 1.3 },
        ]
        .iter()
        .map(FaultAction::describe)
        .collect();
        assert_eq!(
            described,
            [
                "roll- fails off",
                "transverse+ sticks on",
                "roll+ thrust x0.4",
                "omega_x_rad_s reads -0.02 off",
                "density x1.3"
            ]
        );
    }

    #[test]
    fn a_bias_moves_only_what_the_sensors_read() {
        let x = State { alpha_rad: 0.1, roll_rate_rad_s: 0.2, altitude_m: 5.0, ..State::default() };
        let mut bias = SensorBias::default();
        assert!(bias.is_zero());
        assert_eq!(bias.seen(&x), x);
        bias.add(Sensor::AlphaRad, 0.05);
        bias.add(Sensor::OmegaXRadS, -0.01);
        bias.add(Sensor::AlphaRad, 0.05);
        let seen = bias.seen(&x);
        assert!(!bias.is_zero());
        assert!((seen.alpha_rad - 0.2).abs() < 1e-15);
        assert!((seen.roll_rate_rad_s - 0.19).abs() < 1e-15);
        assert_eq!(seen.altitude_m, 5.0);
    }
}
