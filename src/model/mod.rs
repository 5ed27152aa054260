//! The physics of MODEL.md sections 1–5: state, atmosphere, trajectory, asymmetry and the
//! attitude equations, as pure functions of state and parameters (no clock, no I/O).

pub mod atmosphere;
pub mod attitude;
pub mod state;
pub mod trajectory;

pub use atmosphere::{Atmosphere, AtmosphereTable, TableError};
pub use attitude::{Aero, AsymmetryAmplitudes, ControlRates};
pub use state::State;
pub use trajectory::{Planet, Vehicle};

/// Standard gravity used to turn specific impulse into propellant flow and deceleration
/// into Earth g (m/s²).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

/// Everything the right-hand side of the equations of motion needs, checked and derived
/// once per scenario.
#[derive(Clone, Debug)]
pub struct Model {
    pub planet: Planet,
    pub vehicle: Vehicle,
    pub aero: Aero,
    pub atmosphere: Atmosphere,
    /// The small parameter ε that scales asymmetry and control (MODEL.md section 5).
    pub epsilon: f64,
    /// m̄_A, θ1, m̄_xA, θ2 of MODEL.md section 4: constants of a scenario.
    pub amplitudes: AsymmetryAmplitudes,
}

/// Quantities that depend on the state only, computed once per right-hand-side call and
/// reused by the statistics and the control law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Environment {
    pub density_kg_m3: f64,
    pub dynamic_pressure_pa: f64,
    pub gravity_m_s2: f64,
    /// Aerodynamic deceleration q·S·C_x1/m (m/s²).
    pub drag_accel_m_s2: f64,
    /// Precession frequency ω at ω_x = 0 (rad/s), MODEL.md section 4.
    pub precession_rad_s: f64,
    /// k_α(t) = 0.5·m̄_A·ω.
    pub k_alpha: f64,
    /// k_ω(t) = m̄_xA·ω².
    pub k_omega: f64,
}

impl Model {
    /// Builds the model and derives the asymmetry amplitudes from the coefficients.
    pub fn new(planet: Planet, vehicle: Vehicle, aero: Aero, atmosphere: Atmosphere, epsilon: f64) -> Self {
        let amplitudes = aero.amplitudes();
        Self { planet, vehicle, aero, atmosphere, epsilon, amplitudes }
    }

    /// The state-only quantities at `x` (one atmosphere lookup, one square root).
    #[inline]
    pub fn environment(&self, x: &State) -> Environment {
        let density_kg_m3 = self.atmosphere.density_kg_m3(x.altitude_m);
        let dynamic_pressure_pa = 0.5 * density_kg_m3 * x.velocity_m_s * x.velocity_m_s;
        let gravity_m_s2 = self.planet.gravity_m_s2(x.altitude_m);
        let drag_accel_m_s2 =
            dynamic_pressure_pa * self.vehicle.reference_area_m2() * self.aero.cx1 / self.vehicle.mass_kg;
        let precession_rad_s = self.aero.precession_frequency_rad_s(dynamic_pressure_pa, &self.vehicle);
        Environment {
            density_kg_m3,
            dynamic_pressure_pa,
            gravity_m_s2,
            drag_accel_m_s2,
            precession_rad_s,
            k_alpha: self.amplitudes.k_alpha(precession_rad_s),
            k_omega: self.amplitudes.k_omega(precession_rad_s),
        }
    }

    /// dx/dt at `x` with the control's contribution `control` (MODEL.md sections 2 and 5).
    #[inline]
    pub fn rates(&self, x: &State, env: &Environment, control: ControlRates) -> State {
        let (dv, dgamma, dh) = trajectory::rates(x, env, &self.planet);
        let attitude = attitude::rates(x, env, self.epsilon, &self.amplitudes, &self.vehicle, control);
        State {
            velocity_m_s: dv,
            flight_path_rad: dgamma,
            altitude_m: dh,
            roll_rate_rad_s: attitude.roll_rate_rad_s,
            alpha_rad: attitude.alpha_rad,
            phase_rad: attitude.phase_rad,
        }
    }

    /// Rate of the fast phase θ, (1 − Ī_x)·ω_x (rad/s): the averaging needs it large.
    #[inline]
    pub fn phase_rate_rad_s(&self, x: &State) -> f64 {
        (1.0 - self.vehicle.inertia_ratio()) * x.roll_rate_rad_s
    }

    /// Mach number at `x`: speed of sound sqrt(1.29·191.8·T) (MODEL.md section 10).
    pub fn mach(&self, x: &State) -> f64 {
        let temperature_k = self.atmosphere.temperature_k(x.altitude_m);
        x.velocity_m_s / (1.29 * 191.8 * temperature_k).sqrt()
    }
}
