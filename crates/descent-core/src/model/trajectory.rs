//! Planar ballistic entry of the centre of mass over a spherical, non-rotating Mars
//! (docs/model.md section 2), and the vehicle's mass properties.

use super::{Environment, State};

/// The planet: reference radius R0 and surface gravity g0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planet {
    pub radius_m: f64,
    pub surface_gravity_m_s2: f64,
}

impl Planet {
    /// g(H) = g0·(R0/(R0+H))².
    #[inline]
    pub fn gravity_m_s2(&self, altitude_m: f64) -> f64 {
        let ratio = self.radius_m / (self.radius_m + altitude_m);
        self.surface_gravity_m_s2 * ratio * ratio
    }
}

/// Mass, shape and inertia of the capsule (I_y = I_z = I).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vehicle {
    pub mass_kg: f64,
    pub base_radius_m: f64,
    pub length_m: f64,
    pub inertia_axial_kg_m2: f64,
    pub inertia_transverse_kg_m2: f64,
}

impl Vehicle {
    /// S = π·r².
    #[inline]
    pub fn reference_area_m2(&self) -> f64 {
        std::f64::consts::PI * self.base_radius_m * self.base_radius_m
    }

    /// Ī_x = I_x / I.
    #[inline]
    pub fn inertia_ratio(&self) -> f64 {
        self.inertia_axial_kg_m2 / self.inertia_transverse_kg_m2
    }
}

/// (dV/dt, dγ/dt, dH/dt). Lift is zero and attitude does not feed back (the paper's model
/// is uncoupled).
#[inline(always)]
pub fn rates(x: &State, env: &Environment) -> (f64, f64, f64) {
    let (sin_gamma, cos_gamma) = x.flight_path_rad.sin_cos();
    let dv = -env.drag_accel_m_s2 - env.gravity_m_s2 * sin_gamma;
    let dgamma =
        (x.velocity_m_s * env.inverse_distance_per_m - env.gravity_m_s2 / x.velocity_m_s) * cos_gamma;
    let dh = x.velocity_m_s * sin_gamma;
    (dv, dgamma, dh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_falls_with_the_inverse_square() {
        let mars = Planet { radius_m: 3_390_000.0, surface_gravity_m_s2: 3.86 };
        assert_eq!(mars.gravity_m_s2(0.0), 3.86);
        assert!((mars.gravity_m_s2(3_390_000.0) - 3.86 / 4.0).abs() < 1e-15);
    }

    #[test]
    fn vacuum_flight_is_a_ballistic_arc() {
        let planet = Planet { radius_m: 3_390_000.0, surface_gravity_m_s2: 3.86 };
        let x = State { velocity_m_s: 100.0, flight_path_rad: 0.0, altitude_m: 0.0, ..State::default() };
        let env = Environment {
            gravity_m_s2: 3.86,
            inverse_distance_per_m: 1.0 / planet.radius_m,
            ..Environment::default()
        };
        let (dv, dgamma, dh) = rates(&x, &env);
        assert_eq!(dv, 0.0);
        assert_eq!(dh, 0.0);
        assert!((dgamma - (100.0 / 3_390_000.0 - 0.0386)).abs() < 1e-15);
    }
}
