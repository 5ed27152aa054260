//! Torque about the two control channels' axes.

use super::jets::Channel;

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
