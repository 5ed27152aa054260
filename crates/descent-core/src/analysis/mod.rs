//! The averaged closed loop and its Z-transform solution (docs/model.md section 9): the Euler
//! map x(n+1) = Φ·x(n), Φ = diag(λ_α, λ_ω), λ = 1 − ε·h·K, and its closed form; and the
//! statistics of campaigns.

pub mod energy;
pub mod normal;
pub mod stats;

/// λ = 1 − ε·h·K: one Euler step of the averaged loop ⟨dx/dt⟩ = −ε·K·x.
pub fn lambda(epsilon: f64, gain: f64, step_s: f64) -> f64 {
    1.0 - epsilon * step_s * gain
}

/// The Z-transform solution x(n) = x0·λ^n of the recursion x(n+1) = λ·x(n).
pub fn closed_form(x0: f64, lambda: f64, n: u64) -> f64 {
    // powi takes i32; split large n so the closed form stays exact to rounding.
    let mut result = x0;
    let mut remaining = n;
    while remaining > 0 {
        let chunk = remaining.min(i32::MAX as u64);
        result *= lambda.powi(chunk as i32);
        remaining -= chunk;
    }
    result
}

/// The convergence indicator y(n) = [1 1]·x(n) = α0·λ_α^n + ω_x0·λ_ω^n (it adds rad to
/// rad/s: not a physical quantity).
pub fn indicator(alpha0: f64, lambda_alpha: f64, omega0: f64, lambda_omega: f64, n: u64) -> f64 {
    closed_form(alpha0, lambda_alpha, n) + closed_form(omega0, lambda_omega, n)
}

/// The largest step for which the recursion converges: |λ| < 1 ⇔ 0 < h < 2/(ε·K).
pub fn stability_limit_s(epsilon: f64, gain: f64) -> f64 {
    2.0 / (epsilon * gain)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn closed_form_equals_the_recursion(lambda in -0.999_f64..0.999, x0 in -10.0_f64..10.0, n in 0_u64..3000) {
            let mut x = x0;
            for _ in 0..n {
                x *= lambda;
            }
            let closed = closed_form(x0, lambda, n);
            prop_assert!((closed - x).abs() <= 1e-12 * (1.0 + x0.abs()), "{closed} vs {x}");
        }
    }

    #[test]
    fn the_stability_limit_is_where_the_recursion_stops_converging() {
        let (epsilon, gain) = (4e-4, 200.0);
        let limit = stability_limit_s(epsilon, gain);
        assert!((limit - 25.0).abs() < 1e-9);
        let after = |h: f64| closed_form(1.0, lambda(epsilon, gain, h), 2000).abs();
        assert!(after(0.99 * limit) < 1e-3, "just inside the limit it decays");
        assert!((after(limit) - 1.0).abs() < 1e-9, "on the limit |λ| = 1: it neither grows nor decays");
        assert!(after(1.01 * limit) > 1e3, "just outside it grows");
    }

    #[test]
    fn indicator_is_the_sum_of_the_channels() {
        assert!((indicator(0.32, 0.5, 0.24, 0.25, 2) - (0.32 * 0.25 + 0.24 * 0.0625)).abs() < 1e-15);
    }
}
