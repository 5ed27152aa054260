//! The checks of docs/model.md section 13 on the rigid-body equations alone: constant
//! dynamic pressure and a frozen trajectory (test-only, built here) isolate the attitude.

use super::*;
use crate::integrate::{Integrator, OdeState, Rk4};
use crate::model::{Aero, Atmosphere, Planet, Vehicle};

const STEP_NS: i64 = 1_000_000;

fn vehicle() -> Vehicle {
    Vehicle {
        mass_kg: 576.0,
        base_radius_m: 1.25,
        length_m: 2.0,
        inertia_axial_kg_m2: 270.0,
        inertia_transverse_kg_m2: 221.4,
    }
}

fn symmetric_aero() -> Aero {
    Aero { cx1: 0.4, cy1: 0.6, mz1: -0.0005, mz10: -0.0005, my0_shape: 0.0, mz0_shape: 0.0, dy: 0.0, dz: 0.0 }
}

fn model(aero: Aero, surface_density_kg_m3: f64) -> Model {
    let planet = Planet { radius_m: 3_390_000.0, surface_gravity_m_s2: 3.86 };
    let atmosphere =
        Atmosphere::Exponential { surface_density_kg_m3, scale_height_m: 11_100.0, temperature_k: 210.0 };
    Model::new(planet, vehicle(), aero, atmosphere, 0.0004)
}

/// The dynamic pressure at which ω = sqrt(−m_z10·q·S·L/I) equals `omega_rad_s`.
fn pressure_for(omega_rad_s: f64) -> f64 {
    let v = vehicle();
    omega_rad_s * omega_rad_s * v.inertia_transverse_kg_m2 / (0.0005 * v.reference_area_m2() * v.length_m)
}

fn entry(alpha_rad: f64, roll_rate_rad_s: f64) -> State {
    State {
        velocity_m_s: 3500.0,
        flight_path_rad: -0.17,
        altitude_m: 100_000.0,
        roll_rate_rad_s,
        alpha_rad,
        phase_rad: 0.2 * std::f64::consts::PI,
    }
}

/// RK4 at 1 ms of the attitude alone: fixed dynamic pressure, trajectory frozen.
fn fly_frozen(
    body: &RigidDynamics,
    q_pa: f64,
    x0: RigidState,
    steps: usize,
    mut each: impl FnMut(&RigidState),
) -> RigidState {
    let env = Environment { dynamic_pressure_pa: q_pa, ..Environment::default() };
    let dynamics = |x: &RigidState| RigidState {
        velocity_m_s: 0.0,
        flight_path_rad: 0.0,
        altitude_m: 0.0,
        downrange_rad: 0.0,
        ..body.rates(x, &env, Vector3::zeros())
    };
    let mut stepper = Rk4::new(STEP_NS);
    let mut x = x0;
    for i in 0..steps {
        let f0 = dynamics(&x);
        x = stepper.step(&dynamics, i as i64 * STEP_NS, &x, &f0, i64::MAX).unwrap().state;
        assert!(x.is_finite(), "non-finite at step {i}: {x:?}");
        each(&x);
    }
    x
}

/// The body axis's tilt from the velocity in the non-rolling velocity frame (y, z_v).
fn complex_angle(x: &RigidState) -> (f64, f64) {
    let (sin, cos) = (x.flight_path_rad - x.downrange_rad).sin_cos();
    let axis = x.rotation() * Vector3::x();
    (axis.y, axis.dot(&Vector3::new(-sin, 0.0, cos)))
}

/// The total turn of a planar vector sampled densely (unwrapped), in radians.
struct Turn {
    last: Option<f64>,
    total_rad: f64,
}

impl Turn {
    fn new() -> Self {
        Self { last: None, total_rad: 0.0 }
    }
    fn add(&mut self, (a, b): (f64, f64)) {
        let angle = b.atan2(a);
        if let Some(last) = self.last {
            let d = angle - last;
            self.total_rad +=
                (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        }
        self.last = Some(angle);
    }
}

/// A state with the axis tilted by ξ = α0 along y of the velocity frame and turning at
/// dξ/dt = i·λ·ξ (one coning mode at small angles), rolling at ω_x.
fn coning_start(alpha_rad: f64, roll_rate_rad_s: f64, lambda_rad_s: f64) -> RigidState {
    let mut x = RigidState::at_entry(&entry(alpha_rad, roll_rate_rad_s));
    let (sin, cos) = x.flight_path_rad.sin_cos();
    let v = Vector3::new(cos, 0.0, sin);
    let z_v = Vector3::new(-sin, 0.0, cos);
    let axis = (alpha_rad.cos() * v + alpha_rad.sin() * Vector3::y()).normalize();
    // The axis at α0 in the velocity frame's y direction; keep the roll of `at_entry` irrelevant.
    let rotation = UnitQuaternion::rotation_between(&Vector3::x(), &axis).unwrap_or_default();
    let c = rotation.quaternion().coords;
    x.attitude = [c.w, c.x, c.y, c.z];
    let axis_rate = lambda_rad_s * alpha_rad * z_v;
    let omega = roll_rate_rad_s * axis + axis.cross(&axis_rate);
    let body = rotation.inverse_transform_vector(&omega);
    x.body_rates_rad_s = [body.x, body.y, body.z];
    x
}

#[test]
fn torque_free_keeps_roll_rate_and_angular_momentum() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let v = vehicle();
    let mut x0 = RigidState::at_entry(&entry(0.3, 0.24));
    x0.body_rates_rad_s = [0.24, 0.05, -0.02];
    let h0 = x0.angular_momentum(v.inertia_axial_kg_m2, v.inertia_transverse_kg_m2);
    let mut turn = Turn::new();
    turn.add((x0.body_rates_rad_s[1], x0.body_rates_rad_s[2]));
    let mut worst_h: f64 = 0.0;
    let end = fly_frozen(&body, 0.0, x0, 100_000, |x| {
        turn.add((x.body_rates_rad_s[1], x.body_rates_rad_s[2]));
        let h = x.angular_momentum(v.inertia_axial_kg_m2, v.inertia_transverse_kg_m2);
        worst_h = worst_h.max((h - h0).norm() / h0.norm());
    });
    assert_eq!(end.body_rates_rad_s[0], 0.24, "the roll rate is constant");
    assert!(worst_h < 1e-9, "angular momentum drifted by {worst_h:e} (relative)");
    let expected = (v.inertia_ratio() - 1.0) * 0.24 * 100.0;
    let relative = (turn.total_rad - expected).abs() / expected.abs();
    assert!(
        relative < 1e-6,
        "transverse rates turned {} rad, expected {expected} ({relative:e})",
        turn.total_rad
    );
}

#[test]
fn pure_coning_keeps_alpha_and_turns_at_the_precession_frequency() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let (omega, alpha0) = (1.0, 0.1);
    let mut x0 = RigidState::at_entry(&entry(alpha0, 0.0));
    let wind = x0.rotation().inverse_transform_vector(&x0.velocity_direction());
    // ω·sin α0 in the incidence plane, perpendicular to the axis.
    let transverse = omega * (wind - alpha0.cos() * Vector3::x());
    x0.body_rates_rad_s = [0.0, transverse.y, transverse.z];
    let mut turn = Turn::new();
    turn.add(complex_angle(&x0));
    let mut alpha_range = (f64::MAX, f64::MIN);
    let seconds = 20.0;
    fly_frozen(&body, pressure_for(omega), x0, 20_000, |x| {
        turn.add(complex_angle(x));
        let a = RigidDynamics::view(x, 0.0).alpha_rad;
        alpha_range = (alpha_range.0.min(a), alpha_range.1.max(a));
    });
    let rate = turn.total_rad / seconds;
    assert!((rate.abs() - omega).abs() / omega < 0.01, "the incidence plane turns at {rate} rad/s");
    assert!((alpha_range.0 - alpha0).abs() / alpha0 < 0.01 && (alpha_range.1 - alpha0).abs() / alpha0 < 0.01);
}

#[test]
fn from_rest_the_pitch_oscillates_through_zero_at_twice_the_frequency() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let omega = 1.0;
    let x0 = RigidState::at_entry(&entry(0.1, 0.0));
    let mut alphas = Vec::new();
    fly_frozen(&body, pressure_for(omega), x0, 20_000, |x| {
        alphas.push(RigidDynamics::view(x, 0.0).alpha_rad)
    });
    // α = |α0·cos ωt| has its minima (α = 0) π/ω apart.
    let minima: Vec<usize> =
        (1..alphas.len() - 1).filter(|&i| alphas[i] < alphas[i - 1] && alphas[i] <= alphas[i + 1]).collect();
    assert!(minima.len() >= 5, "{minima:?}");
    let spacing_s = (minima[minima.len() - 1] - minima[0]) as f64 * 1e-3 / (minima.len() - 1) as f64;
    let frequency = std::f64::consts::TAU / spacing_s;
    assert!((frequency - 2.0 * omega).abs() / (2.0 * omega) < 0.01, "alpha oscillates at {frequency} rad/s");
    assert!(minima.iter().all(|&i| alphas[i] < 1e-3), "the pitch passes through alpha = 0");
    assert!(alphas.iter().all(|a| (0.0..=std::f64::consts::PI).contains(a)));
}

fn lambdas(roll_rate_rad_s: f64, omega_rad_s: f64) -> (f64, f64, f64) {
    let half = 0.5 * vehicle().inertia_ratio() * roll_rate_rad_s;
    let omega_alpha = half.hypot(omega_rad_s);
    (half + omega_alpha, half - omega_alpha, omega_alpha)
}

#[test]
fn spinning_capsule_cones_at_the_two_mode_frequencies() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let (omega_x, omega) = (1.0, 0.5);
    let (plus, minus, _) = lambdas(omega_x, omega);
    for lambda in [plus, minus] {
        let x0 = coning_start(0.02, omega_x, lambda);
        let mut turn = Turn::new();
        turn.add(complex_angle(&x0));
        let mut body_turn = Turn::new();
        let wind = |x: &RigidState| {
            let w = x.rotation().inverse_transform_vector(&x.velocity_direction());
            (w.y, w.z)
        };
        body_turn.add(wind(&x0));
        fly_frozen(&body, pressure_for(omega), x0, 60_000, |x| {
            turn.add(complex_angle(x));
            body_turn.add(wind(x));
        });
        let rate = turn.total_rad / 60.0;
        assert!((rate - lambda).abs() / lambda.abs() < 0.01, "mode at {rate} rad/s, expected {lambda}");
        // In the body the incidence plane turns at −(ω_x − λ) about x (φ is measured about −x).
        let body_rate = body_turn.total_rad / 60.0;
        let expected = lambda - omega_x;
        assert!((body_rate - expected).abs() / expected.abs() < 0.01, "{body_rate} vs {expected}");
    }
}

#[test]
fn alpha_beats_at_twice_omega_alpha_and_the_modes_keep_their_amplitudes() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let (omega_x, omega) = (1.0, 0.5);
    let (_, _, omega_alpha) = lambdas(omega_x, omega);
    // Tilted and not turning: both modes present.
    let x0 = coning_start(0.02, omega_x, 0.0);
    let start = body.modes(&x0, omega);
    assert!(start.nutation_amplitude() > 0.002 && start.precession_amplitude() > 0.01, "{start:?}");
    let mut alphas = Vec::new();
    let end = fly_frozen(&body, pressure_for(omega), x0, 60_000, |x| {
        alphas.push(RigidDynamics::view(x, 0.0).alpha_rad)
    });
    let maxima: Vec<usize> =
        (1..alphas.len() - 1).filter(|&i| alphas[i] > alphas[i - 1] && alphas[i] >= alphas[i + 1]).collect();
    let spacing_s = (maxima[maxima.len() - 1] - maxima[0]) as f64 * 1e-3 / (maxima.len() - 1) as f64;
    let beat = std::f64::consts::TAU / spacing_s;
    assert!((beat - 2.0 * omega_alpha).abs() / (2.0 * omega_alpha) < 0.01, "alpha beats at {beat} rad/s");
    let later = body.modes(&end, omega);
    for (a, b) in [
        (start.nutation_amplitude(), later.nutation_amplitude()),
        (start.precession_amplitude(), later.precession_amplitude()),
    ] {
        assert!((a - b).abs() / a < 0.01, "a mode's amplitude changed from {a} to {b}");
    }
}

#[test]
fn alpha_is_in_range_and_finite_everywhere() {
    for (i, w) in [(1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.3, -0.2, 0.9), (-0.7, 0.1, -0.1)]
        .into_iter()
        .enumerate()
    {
        let wind = Vector3::new(w.0, w.1, w.2).normalize();
        let seen = incidence(&wind);
        assert!(
            (0.0..=std::f64::consts::PI).contains(&seen.alpha_rad) && seen.roll_angle_rad.is_finite(),
            "{i}"
        );
        let body = RigidDynamics::new(&model(Aero { dy: 0.05, dz: 0.05, ..symmetric_aero() }, 0.0));
        assert!(body.aero_moment_n_m(&wind, 1000.0).iter().all(|m| m.is_finite()), "{i}");
    }
    assert_eq!(incidence(&Vector3::new(-1.0, 0.0, 0.0)).alpha_rad, std::f64::consts::PI);
    assert_eq!(incidence(&Vector3::new(1.0, 0.0, 0.0)).alpha_rad, 0.0);
}

#[test]
fn without_asymmetry_the_roll_rate_is_kept_exactly() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let x0 = coning_start(0.2, 0.24, 0.0);
    let end = fly_frozen(&body, pressure_for(0.5), x0, 20_000, |_| {});
    assert_eq!(end.body_rates_rad_s[0], x0.body_rates_rad_s[0]);
}

#[test]
fn in_near_vacuum_alpha_follows_the_turning_velocity() {
    let m = model(symmetric_aero(), 0.0);
    let body = RigidDynamics::new(&m);
    let start = entry(0.32, 0.24);
    let x0 = RigidState::at_entry(&start);
    let dynamics = |x: &RigidState| body.rates(x, &RigidDynamics::environment(&m, x), Vector3::zeros());
    let mut stepper = Rk4::new(STEP_NS);
    let mut x = x0;
    let beta0 = x0.flight_path_rad - x0.downrange_rad;
    // cos ψ = sin φ0 (docs/model.md section 13).
    let cos_psi = (start.phase_rad + std::f64::consts::FRAC_PI_2).sin();
    let mut worst: f64 = 0.0;
    for i in 0..200_000 {
        let f0 = dynamics(&x);
        x = stepper.step(&dynamics, i * STEP_NS, &x, &f0, i64::MAX).unwrap().state;
        let delta = x.flight_path_rad - x.downrange_rad - beta0;
        let expected = start.alpha_rad.cos() * delta.cos() + start.alpha_rad.sin() * delta.sin() * cos_psi;
        worst = worst.max((RigidDynamics::view(&x, 0.0).alpha_rad.cos() - expected).abs());
    }
    let delta = x.flight_path_rad - x.downrange_rad - beta0;
    assert!(delta.abs() > 0.05, "the velocity turned by only {delta} rad");
    assert!(worst < 1e-6, "cos alpha off by {worst:e}");
}

/// Pulses of the transverse jets (2 N·m, one per 0.25 s period, gated at the period start)
/// on a spinning capsule whose α is carried by the nutation mode: the envelope of α is
/// |P| + |N|, and the gated train must lower it; with the demanded direction reversed it
/// must raise it (so the rule's sign is what makes it work).
fn pulse_train_envelope(sign: f64) -> (f64, f64) {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let (omega_x, omega) = (1.0, 0.5);
    let (plus, _, _) = lambdas(omega_x, omega);
    let env = Environment { dynamic_pressure_pa: pressure_for(omega), ..Environment::default() };
    let mut x = coning_start(0.1, omega_x, plus);
    let envelope = |x: &RigidState| {
        let m = body.modes(x, omega);
        m.nutation_amplitude() + m.precession_amplitude()
    };
    let before = envelope(&x);
    let mut stepper = Rk4::new(STEP_NS);
    let mut t_ns = 0;
    for _ in 0..240 {
        let torque_n_m = body.gated_transverse_n_m(&x, omega, sign * 2.0, 0.5);
        let control = Vector3::new(0.0, torque_n_m, 0.0);
        let dynamics = |x: &RigidState| RigidState {
            velocity_m_s: 0.0,
            flight_path_rad: 0.0,
            altitude_m: 0.0,
            downrange_rad: 0.0,
            ..body.rates(x, &env, control)
        };
        for _ in 0..250 {
            let f0 = dynamics(&x);
            x = stepper.step(&dynamics, t_ns, &x, &f0, i64::MAX).unwrap().state;
            t_ns += STEP_NS;
        }
    }
    (before, envelope(&x))
}

#[test]
fn a_gated_pulse_train_lowers_alpha() {
    let (before, after) = pulse_train_envelope(1.0);
    assert!(after < 0.8 * before, "the envelope went from {before} to {after}");
    let (before, after) = pulse_train_envelope(-1.0);
    assert!(after > before, "reversed, the envelope went from {before} to {after}");
}

/// The body-fixed asymmetry moments, projected as the paper's averaging does, give its
/// equations (1): ε·k_α·cos(θ + θ1) from the moment along the tilt, and ε·k_ω/Ī_x·sin(θ + θ2)
/// times α from the roll moment (the α the paper's linearisation drops).
#[test]
fn the_asymmetry_moments_reproduce_the_paper_s_equations() {
    let aero = Aero { dy: 0.05, dz: -0.03, my0_shape: 0.0002, mz0_shape: -0.0001, ..symmetric_aero() };
    let m = model(aero, 0.0);
    let body = RigidDynamics::new(&m);
    let v = vehicle();
    let q_pa = 500.0;
    let omega = aero.precession_frequency_rad_s(q_pa, &v);
    let amplitudes = aero.amplitudes();
    let alpha: f64 = 1e-3;
    for k in 0..12 {
        let phi = k as f64 * 0.5;
        let tilt = Vector3::new(0.0, phi.cos(), -phi.sin());
        let wind = alpha.cos() * Vector3::x() - alpha.sin() * tilt;
        let seen = incidence(&wind);
        assert!((seen.alpha_rad - alpha).abs() < 1e-15);
        let theta = seen.roll_angle_rad - std::f64::consts::FRAC_PI_2;
        let total = body.aero_moment_n_m(&wind, q_pa);
        let restoring = RigidDynamics::new(&model(symmetric_aero(), 0.0)).aero_moment_n_m(&wind, q_pa);
        let asymmetry = total - restoring;
        let alpha_rate = -asymmetry.dot(&tilt) / (2.0 * v.inertia_transverse_kg_m2 * omega);
        let paper_alpha_rate = -m.epsilon * amplitudes.k_alpha(omega) * (theta + amplitudes.theta1_rad).cos();
        assert!(
            (alpha_rate - paper_alpha_rate).abs() < 1e-12,
            "phi {phi}: {alpha_rate} vs {paper_alpha_rate}"
        );
        let roll_rate = asymmetry.x / v.inertia_axial_kg_m2;
        let paper_roll_rate = -m.epsilon * amplitudes.k_omega(omega) / v.inertia_ratio()
            * (theta + amplitudes.theta2_rad).sin();
        assert!(
            (roll_rate - alpha * paper_roll_rate).abs() < 1e-12,
            "phi {phi}: {roll_rate} vs {paper_roll_rate}"
        );
    }
}

/// Each term of the right-hand side pinned on its own (docs/model.md section 13), so that a
/// wrong inertia, sign or coefficient in one of them cannot hide behind the others.
mod terms {
    use super::*;

    /// A body at rest along the velocity in vacuum: only what the test puts in acts.
    fn at_rest() -> RigidState {
        RigidState { body_rates_rad_s: [0.0; 3], ..RigidState::at_entry(&entry(0.0, 0.0)) }
    }

    fn rates_with(body: &RigidDynamics, x: &RigidState, q_pa: f64, torque: Vector3<f64>) -> RigidState {
        let env = Environment { dynamic_pressure_pa: q_pa, ..Environment::default() };
        body.rates(x, &env, torque)
    }

    #[test]
    fn a_roll_torque_spins_the_body_at_torque_over_the_axial_moment() {
        let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
        let v = vehicle();
        let spin_up = rates_with(&body, &at_rest(), 0.0, Vector3::new(12.5, 0.0, 0.0));
        assert_eq!(spin_up.body_rates_rad_s, [12.5 / v.inertia_axial_kg_m2, 0.0, 0.0]);
        let pitch_up = rates_with(&body, &at_rest(), 0.0, Vector3::new(0.0, 20.0, -2.0));
        assert_eq!(pitch_up.body_rates_rad_s, [0.0, 20.0 / v.inertia_transverse_kg_m2, -2.0 / 221.4]);
    }

    #[test]
    fn the_gyroscopic_terms_of_euler_s_equations_couple_the_transverse_rates_through_the_spin() {
        let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
        let (ix, it) = (270.0, 221.4);
        let x = RigidState { body_rates_rad_s: [0.3, 0.2, 0.1], ..at_rest() };
        let [p, q, r] = x.body_rates_rad_s;
        let rates = rates_with(&body, &x, 0.0, Vector3::zeros()).body_rates_rad_s;
        // I·ω̇_y = −(I_x − I)·p·r and I·ω̇_z = −(I − I_x)·p·q; the spin itself is free.
        assert_eq!(rates[0], 0.0);
        assert!((rates[1] - (-(ix - it) * p * r / it)).abs() < 1e-17, "{rates:?}");
        assert!((rates[2] - (-(it - ix) * p * q / it)).abs() < 1e-17, "{rates:?}");
    }

    #[test]
    fn on_a_circular_orbit_the_downrange_angle_grows_at_speed_over_radius() {
        // In vacuum at the circular speed √(g0·R0²/r) the trajectory stays level and
        // Θ(t) = V·t/r; a body that starts along the velocity without turning keeps its axis
        // fixed in inertial space, so the velocity leaves it and α(t) = Θ(t).
        let m = model(symmetric_aero(), 0.0);
        let body = RigidDynamics::new(&m);
        let radius_m = 3_390_000.0 + 100_000.0;
        let speed_m_s = (3.86 * 3_390_000.0_f64.powi(2) / radius_m).sqrt();
        let start = State { velocity_m_s: speed_m_s, flight_path_rad: 0.0, ..entry(0.0, 0.0) };
        let mut x = RigidState::at_entry(&start);
        let dynamics = |x: &RigidState| body.rates(x, &RigidDynamics::environment(&m, x), Vector3::zeros());
        let mut stepper = Rk4::new(STEP_NS);
        let steps = 100_000;
        for i in 0..steps {
            let f0 = dynamics(&x);
            x = stepper.step(&dynamics, i * STEP_NS, &x, &f0, i64::MAX).unwrap().state;
        }
        let expected_rad = speed_m_s * (steps as f64 * 1e-3) / radius_m;
        assert!(expected_rad > 0.09, "the test must turn the velocity: {expected_rad}");
        assert!((x.downrange_rad - expected_rad).abs() < 1e-9, "{} against {expected_rad}", x.downrange_rad);
        assert!(x.flight_path_rad.abs() < 1e-9 && (x.altitude_m - 100_000.0).abs() < 1e-3, "{x:?}");
        let alpha_rad = RigidDynamics::view(&x, 0.0).alpha_rad;
        assert!((alpha_rad - expected_rad).abs() < 1e-9, "alpha {alpha_rad} against {expected_rad}");
    }

    #[test]
    fn the_downrange_rate_is_the_horizontal_speed_over_the_distance_from_the_centre() {
        let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
        for gamma in [-0.6, -0.17, 0.0, 0.3] {
            let start = State { flight_path_rad: gamma, ..entry(0.1, 0.0) };
            let x = RigidState::at_entry(&start);
            let expected = 3500.0 * gamma.cos() / (3_390_000.0 + 100_000.0);
            let rate = rates_with(&body, &x, 0.0, Vector3::zeros()).downrange_rad;
            assert!((rate - expected).abs() < 1e-18, "γ {gamma}: {rate} against {expected}");
        }
    }

    /// The wind in body axes at α along body −y (φ = 0).
    fn wind_at(alpha_rad: f64) -> Vector3<f64> {
        Vector3::new(alpha_rad.cos(), -alpha_rad.sin(), 0.0)
    }

    #[test]
    fn the_restoring_moment_is_m_z10_s_and_grows_as_sin_alpha() {
        // m_z1 only normalises the paper's amplitudes: a body with m_z1 ≠ m_z10 is restored
        // by m_z10.
        let aero = Aero { mz1: -0.0005, mz10: -0.002, ..symmetric_aero() };
        let body = RigidDynamics::new(&model(aero, 0.0));
        let v = vehicle();
        let q_pa = 300.0;
        for alpha_rad in [1e-3, 0.3, 1.2, 2.5] {
            let moment = body.aero_moment_n_m(&wind_at(alpha_rad), q_pa);
            let expected = 0.002 * q_pa * v.reference_area_m2() * v.length_m * alpha_rad.sin();
            // The wind along −y: the axis turns towards it about −z.
            assert!(
                (moment.z + expected).abs() < 1e-12 * expected.abs().max(1.0),
                "α {alpha_rad}: {moment:?}"
            );
            assert_eq!((moment.x, moment.y), (0.0, 0.0), "α {alpha_rad}");
        }
        // And the pitch frequency at small α is that of m_z10 (section 4's ω).
        let omega = aero.precession_frequency_rad_s(q_pa, &v);
        let restoring_per_rad = -body.aero_moment_n_m(&wind_at(1e-6), q_pa).z / 1e-6;
        assert!((restoring_per_rad / v.inertia_transverse_kg_m2 / (omega * omega) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn the_normal_force_grows_as_alpha_itself_and_rolls_the_body_through_the_offsets() {
        // With an offset along body y only, the roll moment is ε·L·Δy·N_z and N = C_y1·α·q·S
        // along the wind's transverse part: at large α the force follows α, not sin α.
        let aero = Aero { dy: 0.05, ..symmetric_aero() };
        let m = model(aero, 0.0);
        let body = RigidDynamics::new(&m);
        let v = vehicle();
        let q_pa = 300.0;
        let offset_y_m = m.epsilon * v.length_m * 0.05;
        for alpha_rad in [0.3_f64, 1.2, 2.5] {
            let tilted = Vector3::new(alpha_rad.cos(), 0.0, alpha_rad.sin());
            let moment = body.aero_moment_n_m(&tilted, q_pa);
            let normal_z_n = 0.6 * alpha_rad * q_pa * v.reference_area_m2();
            let expected = offset_y_m * normal_z_n;
            assert!(
                (moment.x - expected).abs() < 1e-12 * expected,
                "α {alpha_rad}: {} against {expected}",
                moment.x
            );
            let with_sin = offset_y_m * 0.6 * alpha_rad.sin() * q_pa * v.reference_area_m2();
            assert!(
                (moment.x - with_sin).abs() > 1e-3 * expected,
                "α {alpha_rad}: indistinguishable from sin α"
            );
        }
    }
}

#[test]
fn alpha_beats_between_the_difference_and_the_sum_of_the_mode_amplitudes() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let (omega_x, omega) = (1.0, 0.5);
    let x0 = coning_start(0.02, omega_x, 0.0);
    let start = body.modes(&x0, omega);
    let (n, p) = (start.nutation_amplitude(), start.precession_amplitude());
    let (mut low, mut high) = (f64::INFINITY, 0.0_f64);
    fly_frozen(&body, pressure_for(omega), x0, 60_000, |x| {
        let alpha = RigidDynamics::view(x, 0.0).alpha_rad;
        (low, high) = (low.min(alpha), high.max(alpha));
    });
    // Small angles: α ≈ |ξ|, and ξ = P + N with the two turning at different rates.
    assert!((high - (n + p)).abs() < 0.005 * (n + p), "α up to {high}, |P| + |N| = {}", n + p);
    assert!(
        (low - (p - n).abs()).abs() < 0.005 * (n + p),
        "α down to {low}, ||P| − |N|| = {}",
        (p - n).abs()
    );
}

/// The relative phase of P against N, in (−π, π].
fn mode_phase(m: &Modes) -> f64 {
    let (p, n) = (m.nutation, m.precession);
    // arg(P/N) = arg(P·conj(N)).
    (p.1 * n.0 - p.0 * n.1).atan2(p.0 * n.0 + p.1 * n.1)
}

#[test]
fn an_entry_split_between_the_modes_has_the_fraction_and_phase_it_was_given() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let omega = 0.3;
    let at_rest = RigidState::at_entry(&entry(0.2, 0.24));
    for (fraction, phase) in [(0.25, 0.0), (0.5, 1.0), (0.8, -2.5), (1.0, 0.0)] {
        let x = body.in_modes(&at_rest, omega, fraction, phase);
        let modes = body.modes(&x, omega);
        let (p, n) = (modes.nutation_amplitude(), modes.precession_amplitude());
        assert!((p / (p + n) - fraction).abs() < 1e-12, "{fraction}: |P| {p}, |N| {n}");
        if fraction < 1.0 {
            assert!((mode_phase(&modes) - phase).abs() < 1e-12, "{phase}: {}", mode_phase(&modes));
        }
        // α, its phase and the roll rate are the entry's: only the transverse rates changed.
        let (seen, rest) = (RigidDynamics::view(&x, 0.0), RigidDynamics::view(&at_rest, 0.0));
        assert_eq!(
            (seen.alpha_rad, seen.phase_rad, x.attitude),
            (rest.alpha_rad, rest.phase_rad, at_rest.attitude)
        );
        assert!((x.body_rates_rad_s[0] - 0.24).abs() < 1e-15, "{:?}", x.body_rates_rad_s);
    }
}

#[test]
fn a_body_entering_in_pure_nutation_cones_at_constant_alpha_at_the_fast_frequency() {
    let body = RigidDynamics::new(&model(symmetric_aero(), 0.0));
    let (omega_x, omega) = (1.0, 0.5);
    let (plus, _, _) = lambdas(omega_x, omega);
    let x0 = body.in_modes(&coning_start(0.01, omega_x, 0.0), omega, 1.0, 0.0);
    let mut turn = Turn::new();
    turn.add(complex_angle(&x0));
    let (mut low, mut high) = (f64::INFINITY, 0.0_f64);
    fly_frozen(&body, pressure_for(omega), x0, 30_000, |x| {
        turn.add(complex_angle(x));
        let alpha = RigidDynamics::view(x, 0.0).alpha_rad;
        (low, high) = (low.min(alpha), high.max(alpha));
    });
    assert!(high - low < 1e-3 * high, "α swung between {low} and {high}");
    let rate = turn.total_rad / 30.0;
    assert!((rate - plus).abs() < 0.01 * plus, "coning at {rate} rad/s, λ₊ = {plus}");
}
