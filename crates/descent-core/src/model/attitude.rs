//! Aerodynamic coefficients, the asymmetry amplitudes and phases (docs/model.md section 4) and
//! the attitude equations (1) of the paper (docs/model.md section 5).

use super::{Environment, State, Vehicle};

/// Aerodynamic and centre-of-mass coefficients of a scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aero {
    pub cx1: f64,
    pub cy1: f64,
    /// m_z1 < 0.
    pub mz1: f64,
    /// Restoring-moment coefficient m_z10 < 0 that sets the precession frequency.
    pub mz10: f64,
    /// Shape-asymmetry moment coefficients m_y0, m_z0.
    pub my0_shape: f64,
    pub mz0_shape: f64,
    /// Dimensionless centre-of-mass offsets Δy, Δz.
    pub dy: f64,
    pub dz: f64,
}

/// m̄_A, θ1, m̄_xA, θ2: constants of a scenario because ω² cancels in the paper's printed
/// (linearised) formulas, which we follow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsymmetryAmplitudes {
    pub m_a: f64,
    pub theta1_rad: f64,
    pub m_xa: f64,
    pub theta2_rad: f64,
}

impl AsymmetryAmplitudes {
    /// k_α(t) = 0.5·m̄_A·ω(t).
    #[inline]
    pub fn k_alpha(&self, precession_rad_s: f64) -> f64 {
        0.5 * self.m_a * precession_rad_s
    }

    /// k_ω(t) = m̄_xA·ω(t)².
    #[inline]
    pub fn k_omega(&self, precession_rad_s: f64) -> f64 {
        self.m_xa * precession_rad_s * precession_rad_s
    }
}

impl Aero {
    /// The amplitudes and phases of docs/model.md section 4; a zero amplitude gets phase 0.
    pub fn amplitudes(&self) -> AsymmetryAmplitudes {
        let m1 = (-self.my0_shape + self.cx1 * self.dz) / self.mz1;
        let m2 = (-self.mz0_shape - self.cx1 * self.dy) / self.mz1;
        let mx1 = -self.cy1 * self.dy / self.mz1;
        let mx2 = -self.cy1 * self.dz / self.mz1;
        let m_a = m1.hypot(m2);
        let m_xa = mx1.hypot(mx2);
        // sin θ1 = m1/m̄_A, cos θ1 = −m2/m̄_A;  sin θ2 = −mx1/m̄_xA, cos θ2 = mx2/m̄_xA.
        let theta1_rad = if m_a == 0.0 { 0.0 } else { m1.atan2(-m2) };
        let theta2_rad = if m_xa == 0.0 { 0.0 } else { (-mx1).atan2(mx2) };
        AsymmetryAmplitudes { m_a, theta1_rad, m_xa, theta2_rad }
    }

    /// ω = sqrt(−m_z10·q·S·L/I), the precession frequency at ω_x = 0.
    #[inline]
    pub fn precession_frequency_rad_s(&self, dynamic_pressure_pa: f64, vehicle: &Vehicle) -> f64 {
        (-self.mz10 * dynamic_pressure_pa * vehicle.reference_area_m2() * vehicle.length_m
            / vehicle.inertia_transverse_kg_m2)
            .sqrt()
    }
}

/// The control's contribution to the attitude rates: ε·u_ω and ε·u_α.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlRates {
    /// ε·u_ω = M_x1/I_x (rad/s²).
    pub roll_rad_s2: f64,
    /// ε·u_α = −M_y1/(2·I·ω) (rad/s).
    pub alpha_rad_s: f64,
}

/// The constants of equations (1), folded once per scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeConstants {
    epsilon: f64,
    /// ε/Ī_x.
    epsilon_over_inertia_ratio: f64,
    /// 1 − Ī_x.
    phase_factor: f64,
    theta1_rad: f64,
    theta2_rad: f64,
}

impl AttitudeConstants {
    pub fn new(epsilon: f64, inertia_ratio: f64, amplitudes: AsymmetryAmplitudes) -> Self {
        Self {
            epsilon,
            epsilon_over_inertia_ratio: epsilon / inertia_ratio,
            phase_factor: 1.0 - inertia_ratio,
            theta1_rad: amplitudes.theta1_rad,
            theta2_rad: amplitudes.theta2_rad,
        }
    }
}

/// Rates of the attitude part of the state (the other fields of the result are zero):
///   dω_x/dt = −ε·k_ω/Ī_x·sin(θ + θ2) + ε·u_ω
///   dα/dt   = −ε·k_α·cos(θ + θ1)     + ε·u_α
///   dθ/dt   = (1 − Ī_x)·ω_x
#[inline(always)]
pub fn rates(x: &State, env: &Environment, c: &AttitudeConstants, control: ControlRates) -> State {
    let roll = -c.epsilon_over_inertia_ratio * env.k_omega * (x.phase_rad + c.theta2_rad).sin()
        + control.roll_rad_s2;
    let alpha = -c.epsilon * env.k_alpha * (x.phase_rad + c.theta1_rad).cos() + control.alpha_rad_s;
    let phase = c.phase_factor * x.roll_rate_rad_s;
    State { roll_rate_rad_s: roll, alpha_rad: alpha, phase_rad: phase, ..State::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_aero() -> Aero {
        Aero {
            cx1: 0.4,
            cy1: 0.6,
            mz1: -0.0005,
            mz10: -0.0005,
            my0_shape: 0.0,
            mz0_shape: 0.0,
            dy: 0.05,
            dz: 0.05,
        }
    }

    #[test]
    fn paper_amplitudes_and_phases() {
        let a = paper_aero().amplitudes();
        // m1 = 0.02/−0.0005 = −40, m2 = −0.02/−0.0005 = 40.
        assert!((a.m_a - 40.0 * 2f64.sqrt()).abs() < 1e-9);
        assert!((a.theta1_rad.sin() - (-40.0 / a.m_a)).abs() < 1e-12);
        assert!((a.theta1_rad.cos() - (-40.0 / a.m_a)).abs() < 1e-12);
        // mx1 = mx2 = 60.
        assert!((a.m_xa - 60.0 * 2f64.sqrt()).abs() < 1e-9);
        assert!((a.theta2_rad.sin() - (-60.0 / a.m_xa)).abs() < 1e-12);
        assert!((a.theta2_rad.cos() - (60.0 / a.m_xa)).abs() < 1e-12);
    }

    #[test]
    fn symmetric_body_has_zero_amplitudes_and_phases() {
        let aero = Aero { dy: 0.0, dz: 0.0, ..paper_aero() };
        let a = aero.amplitudes();
        assert_eq!((a.m_a, a.theta1_rad, a.m_xa, a.theta2_rad), (0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn entry_precession_frequency_is_about_3_mrad_s() {
        let vehicle = Vehicle {
            mass_kg: 576.0,
            base_radius_m: 1.25,
            length_m: 2.0,
            inertia_axial_kg_m2: 270.0,
            inertia_transverse_kg_m2: 221.4,
        };
        let q = 0.5 * 6.3e-8 * 3500.0 * 3500.0;
        let omega = paper_aero().precession_frequency_rad_s(q, &vehicle);
        assert!((omega - 0.0029).abs() < 0.0002, "{omega}");
    }
}
