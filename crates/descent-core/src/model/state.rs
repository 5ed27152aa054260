//! The integrated state vector of docs/model.md section 1.

/// Position and attitude state. Propellant is not integrated: it follows exactly from the
/// jets' on-times (see `control::jets`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// V: speed of the centre of mass relative to Mars.
    pub velocity_m_s: f64,
    /// γ: flight-path angle, negative when descending.
    pub flight_path_rad: f64,
    /// H: altitude above the reference radius.
    pub altitude_m: f64,
    /// ω_x: roll rate about the symmetry axis.
    pub roll_rate_rad_s: f64,
    /// α: spatial angle of attack.
    pub alpha_rad: f64,
    /// θ = φ − π/2: the fast phase.
    pub phase_rad: f64,
}

impl State {
    pub const DIM: usize = 6;

    pub fn to_array(&self) -> [f64; 6] {
        [
            self.velocity_m_s,
            self.flight_path_rad,
            self.altitude_m,
            self.roll_rate_rad_s,
            self.alpha_rad,
            self.phase_rad,
        ]
    }

    pub fn from_array(a: [f64; 6]) -> Self {
        Self {
            velocity_m_s: a[0],
            flight_path_rad: a[1],
            altitude_m: a[2],
            roll_rate_rad_s: a[3],
            alpha_rad: a[4],
            phase_rad: a[5],
        }
    }
}

impl crate::integrate::OdeState for State {
    #[inline]
    fn add_scaled(&self, rate: &Self, dt_s: f64) -> Self {
        Self {
            velocity_m_s: self.velocity_m_s + dt_s * rate.velocity_m_s,
            flight_path_rad: self.flight_path_rad + dt_s * rate.flight_path_rad,
            altitude_m: self.altitude_m + dt_s * rate.altitude_m,
            roll_rate_rad_s: self.roll_rate_rad_s + dt_s * rate.roll_rate_rad_s,
            alpha_rad: self.alpha_rad + dt_s * rate.alpha_rad,
            phase_rad: self.phase_rad + dt_s * rate.phase_rad,
        }
    }

    fn components(&self) -> impl Iterator<Item = f64> {
        self.to_array().into_iter()
    }

    #[inline]
    fn is_finite(&self) -> bool {
        self.velocity_m_s.is_finite()
            && self.flight_path_rad.is_finite()
            && self.altitude_m.is_finite()
            && self.roll_rate_rad_s.is_finite()
            && self.alpha_rad.is_finite()
            && self.phase_rad.is_finite()
    }
}
