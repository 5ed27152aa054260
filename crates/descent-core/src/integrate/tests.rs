use super::*;
use proptest::prelude::*;

/// dx/dt = −k·x, x(0) = 1: x(t) = exp(−k·t).
fn decay(k: f64) -> impl Fn(&[f64; 1]) -> [f64; 1] {
    move |x: &[f64; 1]| [-k * x[0]]
}

/// Integrates to `end_ns` with no events; returns the final state, the step count and
/// the largest accepted error estimate.
fn integrate_to(
    stepper: &mut Stepper,
    f: &impl Fn(&[f64; 1]) -> [f64; 1],
    end_ns: i64,
) -> ([f64; 1], u64, f64) {
    let (mut t, mut x, mut steps, mut worst) = (0, [1.0], 0, 0.0_f64);
    while t < end_ns {
        let f0 = f(&x);
        let step = stepper.step(f, t, &x, &f0, end_ns - t).unwrap();
        t += step.duration_ns;
        x = step.state;
        steps += 1;
        worst = worst.max(step.error_ratio.unwrap_or(0.0));
    }
    assert_eq!(t, end_ns, "stepping must land on the limit exactly");
    (x, steps, worst)
}

#[test]
fn fixed_euler_is_first_order() {
    let f = decay(1.0);
    let exact = (-1.0_f64).exp();
    let errors: Vec<f64> = [1_000_000, 500_000, 250_000]
        .iter()
        .map(|&h| {
            let (x, _, _) = integrate_to(&mut Stepper::Fixed(FixedEuler::new(h)), &f, TICKS_PER_SECOND);
            (x[0] - exact).abs()
        })
        .collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!((order - 1.0).abs() < 0.01, "observed order {order}");
    }
    // The leading error term of Euler on x' = −x at t = 1 is h·t·e^{−t}/2.
    assert!((errors[0] / (1e-3 * exact / 2.0) - 1.0).abs() < 0.01);
}

#[test]
fn rk4_is_fourth_order() {
    let f = decay(1.0);
    let exact = (-1.0_f64).exp();
    let e1 =
        (integrate_to(&mut Stepper::Rk4(Rk4::new(100_000_000)), &f, TICKS_PER_SECOND).0[0] - exact).abs();
    let e2 = (integrate_to(&mut Stepper::Rk4(Rk4::new(50_000_000)), &f, TICKS_PER_SECOND).0[0] - exact).abs();
    assert!(((e1 / e2).log2() - 4.0).abs() < 0.1, "{e1} {e2}");
}

fn variable(rtol: f64) -> Stepper {
    Stepper::Variable(VariableEuler {
        proposed_ns: 1_000_000,
        tolerance: Tolerance { rtol, atol: rtol * 1e-3 },
        min_step_ns: 1,
        max_step_ns: 100_000_000,
    })
}

#[test]
fn variable_step_keeps_every_accepted_estimate_within_tolerance_and_converges() {
    // A harmonic oscillator, so the step has to follow a changing solution.
    let f = |x: &[f64; 2]| [x[1], -x[0]];
    let mut previous_error = f64::INFINITY;
    for rtol in [1e-3, 1e-4, 1e-5, 1e-6] {
        let mut stepper = variable(rtol);
        let (mut t, mut x) = (0_i64, [1.0, 0.0]);
        let end = 5 * TICKS_PER_SECOND;
        while t < end {
            let f0 = f(&x);
            let step = stepper.step(&f, t, &x, &f0, end - t).unwrap();
            assert!(step.error_ratio.unwrap() <= 1.0);
            t += step.duration_ns;
            x = step.state;
        }
        let error = (x[0] - 5.0_f64.cos()).abs().max((x[1] + 5.0_f64.sin()).abs());
        assert!(error < previous_error, "rtol {rtol}: error {error} not below {previous_error}");
        previous_error = error;
    }
}

#[test]
fn variable_step_grows_then_keeps_its_proposal_across_a_cut() {
    let f = decay(1.0);
    let Stepper::Variable(mut euler) = variable(1e-4) else { unreachable!() };
    let x = [1.0];
    let f0 = f(&x);
    euler.step(&f, 0, &x, &f0, i64::MAX).unwrap();
    let proposal = euler.proposed_ns;
    let cut = euler.step(&f, 0, &x, &f0, 10).unwrap();
    assert_eq!(cut.duration_ns, 10);
    assert_eq!(euler.proposed_ns, proposal, "a step cut by an event keeps the proposal");
}

#[test]
fn variable_step_underflow_is_an_error() {
    let f = |x: &[f64; 1]| [1e12 * x[0] * x[0]];
    let mut stepper = Stepper::Variable(VariableEuler {
        proposed_ns: 1_000_000,
        tolerance: Tolerance { rtol: 1e-12, atol: 1e-15 },
        min_step_ns: 1_000,
        max_step_ns: 1_000_000,
    });
    let x = [1.0];
    let err = stepper.step(&f, 0, &x, &f(&x), i64::MAX).unwrap_err();
    assert!(matches!(err, StepError::Underflow { .. }));
}

#[test]
fn crossing_is_found_within_a_millimetre() {
    // Falling at 500 m/s from 10 m above the level, with a quadratic term so the search
    // has to iterate.
    let h0 = 10.0;
    let position = |t: f64| h0 - 500.0 * t - 3000.0 * t * t;
    let step_ns = 100_000_000;
    let end = position(0.1);
    let found = locate_crossing(step_ns, h0, end, end, |h: &f64| *h, |tau| (position(seconds(tau)), 1), 1e-3);
    assert!(found.residual.abs() <= 1e-3, "{found:?}");
    assert!(found.duration_ns > 0 && found.duration_ns < step_ns);
}

proptest! {
    #[test]
    fn steps_never_cross_an_event(
        step_us in 1_i64..5_000,
        events in proptest::collection::vec(1_i64..2_000_000_000, 1..20),
        variable_method in any::<bool>(),
    ) {
        let mut events = events;
        events.sort_unstable();
        events.dedup();
        let f = decay(0.3);
        let mut stepper = if variable_method { variable(1e-5) } else { Stepper::Fixed(FixedEuler::new(step_us * 1000)) };
        let (mut t, mut x) = (0_i64, [1.0]);
        for &event in &events {
            while t < event {
                let f0 = f(&x);
                let step = stepper.step(&f, t, &x, &f0, event - t).unwrap();
                prop_assert!(t + step.duration_ns <= event);
                t += step.duration_ns;
                x = step.state;
            }
            prop_assert_eq!(t, event);
        }
    }
}
