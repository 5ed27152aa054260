//! The state-only quantities of one right-hand-side evaluation.

/// Quantities that depend on the state only, computed once per right-hand-side call and
/// reused by the statistics and the control law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Environment {
    pub density_kg_m3: f64,
    pub dynamic_pressure_pa: f64,
    pub gravity_m_s2: f64,
    /// 1/(R0 + H), shared by gravity and the flight-path rate (1/m).
    pub inverse_distance_per_m: f64,
    /// Aerodynamic deceleration q·S·C_x1/m (m/s²).
    pub drag_accel_m_s2: f64,
    /// Precession frequency ω at ω_x = 0 (rad/s), docs/model.md section 4.
    pub precession_rad_s: f64,
    /// k_α(t) = 0.5·m̄_A·ω.
    pub k_alpha: f64,
    /// k_ω(t) = m̄_xA·ω².
    pub k_omega: f64,
}
