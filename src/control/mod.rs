//! Attitude control: the law's signals u (trait [`ControlLaw`], the Bellman law of
//! MODEL.md section 6), the mapping between u and jet torques, and the jets in pulse and
//! ideal mode with their faults (MODEL.md section 7).

pub mod jets;
pub mod law;
pub mod pulse;

pub use jets::{Channel, Jet, JetBank, JetFault, JetId, Polarity};
pub use law::{BellmanLaw, ControlLaw, Signals};
pub use pulse::{PulseChannel, PulsePlan};

use crate::model::{ControlRates, Environment, Vehicle};

/// Below this precession frequency the transverse channel has no authority: the mapping
/// ε·u_α = −M_y1/(2·I·ω) is singular (MODEL.md section 7).
pub const MIN_TRANSVERSE_AUTHORITY_RAD_S: f64 = 1e-9;

/// Torque about each channel's axis (N·m): M_x1 (roll) and M_y1 (transverse, in the plane
/// of α). Positive values are what the `+` jets give.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Torque {
    pub roll_n_m: f64,
    pub transverse_n_m: f64,
}

impl Torque {
    pub fn get(&self, channel: Channel) -> f64 {
        match channel {
            Channel::Roll => self.roll_n_m,
            Channel::Transverse => self.transverse_n_m,
        }
    }

    pub fn set(&mut self, channel: Channel, value: f64) {
        match channel {
            Channel::Roll => self.roll_n_m = value,
            Channel::Transverse => self.transverse_n_m = value,
        }
    }
}

/// The torques that realise the signals u: M_x = I_x·ε·u_ω, M_y = −2·I·ω·ε·u_α.
#[inline]
pub fn torque_for(signals: Signals, epsilon: f64, env: &Environment, vehicle: &Vehicle) -> Torque {
    Torque {
        roll_n_m: vehicle.inertia_axial_kg_m2 * epsilon * signals.u_omega,
        transverse_n_m: -2.0
            * vehicle.inertia_transverse_kg_m2
            * env.precession_rad_s
            * epsilon
            * signals.u_alpha,
    }
}

/// The attitude rates a torque produces: ε·u_ω = M_x1/I_x, ε·u_α = −M_y1/(2·I·ω); the
/// transverse channel has no effect while ω is below [`MIN_TRANSVERSE_AUTHORITY_RAD_S`].
#[inline]
pub fn rates_for(torque: Torque, env: &Environment, vehicle: &Vehicle) -> ControlRates {
    let alpha_rad_s = if env.precession_rad_s < MIN_TRANSVERSE_AUTHORITY_RAD_S {
        0.0
    } else {
        -torque.transverse_n_m / (2.0 * vehicle.inertia_transverse_kg_m2 * env.precession_rad_s)
    };
    ControlRates { roll_rad_s2: torque.roll_n_m / vehicle.inertia_axial_kg_m2, alpha_rad_s }
}

/// How the law's demand reaches the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ThrusterMode {
    /// Pulse-width modulation per control period with minimum on-time and remainder carry.
    Pulse,
    /// The law evaluated at every right-hand-side call and applied unlimited.
    Ideal,
}

impl ThrusterMode {
    pub fn name(self) -> &'static str {
        match self {
            ThrusterMode::Pulse => "pulse",
            ThrusterMode::Ideal => "ideal",
        }
    }
}

/// Who commands the jets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControlMode {
    /// The Bellman law (20).
    Bellman,
    /// No control: only stuck jets fire.
    Off,
    /// The operator fires pulses by hand.
    Manual,
}

impl ControlMode {
    pub fn name(self) -> &'static str {
        match self {
            ControlMode::Bellman => "bellman",
            ControlMode::Off => "off",
            ControlMode::Manual => "manual",
        }
    }
}
