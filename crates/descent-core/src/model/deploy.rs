//! Where the ballistic trajectory from a state reaches the parachute altitude, and the Mach
//! number and dynamic pressure it gets there with: the prediction caution and warning read.
//! The centre of mass of docs/model.md section 2 (V, γ, H; the attitude does not enter it),
//! by RK4 with a coarse step: the trajectory is smooth and the envelope is wide.

use super::{Model, State};

/// The parachute envelope that real decelerators need (docs/model.md section 10).
pub const DEPLOY_MACH_RANGE: (f64, f64) = (1.1, 2.2);
pub const DEPLOY_DYNAMIC_PRESSURE_RANGE_PA: (f64, f64) = (250.0, 850.0);

/// The predictor's step (s): 2 s keeps a prediction to about 60 right-hand sides on the
/// paper's 150 s descent; halving it moves the predicted Mach by under 1e-4.
pub const PREDICTION_STEP_S: f64 = 2.0;
/// The longest descent a prediction follows (s) before it gives up.
pub const PREDICTION_HORIZON_S: f64 = 5000.0;

/// The predicted deploy: how long until it, and the Mach number and dynamic pressure there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deploy {
    pub time_to_go_s: f64,
    pub mach: f64,
    pub dynamic_pressure_pa: f64,
}

/// The ballistic trajectory from `x` to `end_altitude_m`, if it gets there within the
/// horizon (a trajectory that skips out or climbs does not).
pub fn predict(model: &Model, x: &State, end_altitude_m: f64) -> Option<Deploy> {
    if x.altitude_m <= end_altitude_m {
        let env = model.environment(x);
        return Some(Deploy {
            time_to_go_s: 0.0,
            mach: model.mach(x),
            dynamic_pressure_pa: env.dynamic_pressure_pa,
        });
    }
    let h = PREDICTION_STEP_S;
    let mut now = *x;
    let mut t = 0.0;
    while t < PREDICTION_HORIZON_S {
        let next = rk4(model, &now, h);
        if !next.altitude_m.is_finite() || !next.velocity_m_s.is_finite() || next.velocity_m_s <= 0.0 {
            return None;
        }
        if next.altitude_m <= end_altitude_m {
            // Linear in H across the last step: the step is short against the descent.
            let share = (now.altitude_m - end_altitude_m) / (now.altitude_m - next.altitude_m);
            let at = lerp(&now, &next, share);
            let env = model.environment(&at);
            return Some(Deploy {
                time_to_go_s: t + share * h,
                mach: model.mach(&at),
                dynamic_pressure_pa: env.dynamic_pressure_pa,
            });
        }
        now = next;
        t += h;
    }
    None
}

fn trajectory_rates(model: &Model, x: &State) -> State {
    let env = model.environment(x);
    let (velocity_m_s, flight_path_rad, altitude_m) = super::trajectory::rates(x, &env);
    State { velocity_m_s, flight_path_rad, altitude_m, ..State::default() }
}

fn add(x: &State, rate: &State, h: f64) -> State {
    State {
        velocity_m_s: x.velocity_m_s + h * rate.velocity_m_s,
        flight_path_rad: x.flight_path_rad + h * rate.flight_path_rad,
        altitude_m: x.altitude_m + h * rate.altitude_m,
        ..*x
    }
}

fn rk4(model: &Model, x: &State, h: f64) -> State {
    let k1 = trajectory_rates(model, x);
    let k2 = trajectory_rates(model, &add(x, &k1, h / 2.0));
    let k3 = trajectory_rates(model, &add(x, &k2, h / 2.0));
    let k4 = trajectory_rates(model, &add(x, &k3, h));
    let slope = State {
        velocity_m_s: (k1.velocity_m_s + 2.0 * (k2.velocity_m_s + k3.velocity_m_s) + k4.velocity_m_s) / 6.0,
        flight_path_rad: (k1.flight_path_rad
            + 2.0 * (k2.flight_path_rad + k3.flight_path_rad)
            + k4.flight_path_rad)
            / 6.0,
        altitude_m: (k1.altitude_m + 2.0 * (k2.altitude_m + k3.altitude_m) + k4.altitude_m) / 6.0,
        ..State::default()
    };
    add(x, &slope, h)
}

fn lerp(a: &State, b: &State, share: f64) -> State {
    let mix = |p: f64, q: f64| p + share * (q - p);
    State {
        velocity_m_s: mix(a.velocity_m_s, b.velocity_m_s),
        flight_path_rad: mix(a.flight_path_rad, b.flight_path_rad),
        altitude_m: mix(a.altitude_m, b.altitude_m),
        ..*a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{MemoryRecorder, Sim};

    /// The paper's case flown by the simulation (Euler at 1 ms) against the prediction made
    /// at entry: the same deploy to a fraction of a percent.
    #[test]
    fn the_prediction_at_entry_matches_the_flown_deploy() {
        let config = crate::reference::bakry2022();
        let predicted = predict(&config.model, &config.entry, config.end.parachute_altitude_m).unwrap();
        let mut sim = Sim::<crate::motion::Paper, _>::new(config.clone());
        sim.run(&mut MemoryRecorder::default());
        let flown = sim.summary();
        let relative = |p: f64, f: f64| ((p - f) / f).abs();
        assert!(
            relative(predicted.time_to_go_s, flown.end_time_s) < 2e-3,
            "{predicted:?} vs {}",
            flown.end_time_s
        );
        assert!(relative(predicted.mach, flown.mach_end) < 2e-3, "{predicted:?} vs {}", flown.mach_end);
        let q = flown.dynamic_pressure_end_pa;
        assert!(relative(predicted.dynamic_pressure_pa, q) < 5e-3, "{predicted:?} vs {q}");
    }

    #[test]
    fn a_state_at_or_below_the_altitude_is_deployed_now_and_a_climb_never_gets_there() {
        let config = crate::reference::bakry2022();
        let low = State { altitude_m: 9000.0, ..config.entry };
        assert_eq!(predict(&config.model, &low, 10_000.0).unwrap().time_to_go_s, 0.0);
        // Far above orbital speed, climbing: it leaves.
        let escaping = State { velocity_m_s: 9000.0, flight_path_rad: 0.5, ..config.entry };
        assert!(predict(&config.model, &escaping, 10_000.0).is_none());
    }

    #[test]
    fn a_denser_atmosphere_deploys_slower() {
        let config = crate::reference::bakry2022();
        let nominal = predict(&config.model, &config.entry, 10_000.0).unwrap();
        let mut dense = config.model.clone();
        dense.set_density_scale(1.3);
        let shifted = predict(&dense, &config.entry, 10_000.0).unwrap();
        assert!(shifted.mach < nominal.mach, "{shifted:?} {nominal:?}");
    }
}
