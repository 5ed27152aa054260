//! The physics of docs/model.md sections 1–5, 13 and 14: state, atmosphere, trajectory,
//! asymmetry, the paper's attitude equations, the rigid-body and the six-degree-of-freedom
//! models, as pure functions (no clock, no I/O).

pub mod atmosphere;
pub mod attitude;
pub mod deploy;
mod environment;
pub mod rigid_body;
pub mod six_dof;
pub mod state;
pub mod trajectory;

pub use atmosphere::{Atmosphere, AtmosphereTable, TableError};
pub use attitude::{Aero, AsymmetryAmplitudes, ControlRates};
pub use environment::Environment;
pub use rigid_body::{RigidDynamics, RigidState};
pub use state::State;
pub use trajectory::{Planet, Vehicle};

/// Standard gravity used to turn specific impulse into propellant flow and deceleration
/// into Earth g (m/s²).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

/// Everything the right-hand side of the equations of motion needs, checked and derived
/// once per scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub planet: Planet,
    pub vehicle: Vehicle,
    pub aero: Aero,
    pub atmosphere: Atmosphere,
    /// The small parameter ε that scales asymmetry and control (docs/model.md section 5).
    pub epsilon: f64,
    /// m̄_A, θ1, m̄_xA, θ2 of docs/model.md section 4: constants of a scenario.
    pub amplitudes: AsymmetryAmplitudes,
    /// Products of the constants above that every right-hand-side call needs.
    constants: Constants,
    /// The air's density relative to the atmosphere model's (1 but after a malfunction that
    /// shifts it).
    density_scale: f64,
}

/// Scenario constants folded once so a right-hand-side call does no redundant work.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Constants {
    /// S·C_x1/m: drag deceleration per pascal of dynamic pressure.
    drag_per_pa: f64,
    /// −m_z10·S·L/I: ω² per pascal of dynamic pressure.
    precession_sq_per_pa: f64,
    /// Ī_x = I_x/I.
    inertia_ratio: f64,
    attitude: attitude::AttitudeConstants,
}

impl Model {
    /// Builds the model and derives the asymmetry amplitudes from the coefficients.
    pub fn new(planet: Planet, vehicle: Vehicle, aero: Aero, atmosphere: Atmosphere, epsilon: f64) -> Self {
        let amplitudes = aero.amplitudes();
        let area_m2 = vehicle.reference_area_m2();
        let constants = Constants {
            drag_per_pa: area_m2 * aero.cx1 / vehicle.mass_kg,
            precession_sq_per_pa: -aero.mz10 * area_m2 * vehicle.length_m / vehicle.inertia_transverse_kg_m2,
            inertia_ratio: vehicle.inertia_ratio(),
            attitude: attitude::AttitudeConstants::new(epsilon, vehicle.inertia_ratio(), aero.amplitudes()),
        };
        Self { planet, vehicle, aero, atmosphere, epsilon, amplitudes, constants, density_scale: 1.0 }
    }

    /// The air's density from now on is the atmosphere model's times `factor`.
    pub fn set_density_scale(&mut self, factor: f64) {
        self.density_scale = factor;
    }

    pub fn density_scale(&self) -> f64 {
        self.density_scale
    }

    /// The state-only quantities at `x` (one atmosphere lookup, one square root).
    #[inline(always)]
    pub fn environment(&self, x: &State) -> Environment {
        let density_kg_m3 = self.atmosphere.density_kg_m3(x.altitude_m) * self.density_scale;
        let dynamic_pressure_pa = 0.5 * density_kg_m3 * x.velocity_m_s * x.velocity_m_s;
        // g(H) = g0·(R0/(R0+H))², with the one division shared with dγ/dt.
        let inverse_distance_per_m = 1.0 / (self.planet.radius_m + x.altitude_m);
        let ratio = self.planet.radius_m * inverse_distance_per_m;
        let gravity_m_s2 = self.planet.surface_gravity_m_s2 * ratio * ratio;
        let drag_accel_m_s2 = dynamic_pressure_pa * self.constants.drag_per_pa;
        // ω = sqrt(−m_z10·q·S·L/I), the same as `Aero::precession_frequency_rad_s`.
        let precession_rad_s = (self.constants.precession_sq_per_pa * dynamic_pressure_pa).sqrt();
        Environment {
            density_kg_m3,
            dynamic_pressure_pa,
            gravity_m_s2,
            inverse_distance_per_m,
            drag_accel_m_s2,
            precession_rad_s,
            k_alpha: self.amplitudes.k_alpha(precession_rad_s),
            k_omega: self.amplitudes.k_omega(precession_rad_s),
        }
    }

    /// dx/dt at `x` with the control's contribution `control` (docs/model.md sections 2 and 5).
    #[inline(always)]
    pub fn rates(&self, x: &State, env: &Environment, control: ControlRates) -> State {
        let (dv, dgamma, dh) = trajectory::rates(x, env);
        let attitude = attitude::rates(x, env, &self.constants.attitude, control);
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
        (1.0 - self.constants.inertia_ratio) * x.roll_rate_rad_s
    }

    /// Mach number at `x`: speed of sound sqrt(1.29·191.8·T) (docs/model.md section 10).
    pub fn mach(&self, x: &State) -> f64 {
        let temperature_k = self.atmosphere.temperature_k(x.altitude_m);
        x.velocity_m_s / (1.29 * 191.8 * temperature_k).sqrt()
    }
}
