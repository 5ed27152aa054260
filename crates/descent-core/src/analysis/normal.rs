//! The standard normal distribution's CDF Φ and its inverse, for truncated normal spreads:
//! how much probability a truncation keeps, and draws from a truncation too narrow for
//! rejection sampling.

/// Φ(x), from the complementary error function (W. J. Cody's rational approximations via
/// the Numerical Recipes `erfc` with relative error below 1.2e-7 everywhere).
pub fn cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// Φ⁻¹(p) for p in (0, 1) (P. J. Acklam's rational approximation, relative error below
/// 1.2e-9, refined by one Newton step on `cdf`).
pub fn inverse_cdf(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    let p = p.clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON);
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // One Newton step: the density is exp(-x²/2)/sqrt(2π).
    let density = (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
    if density > 0.0 { x - (cdf(x) - p) / density } else { x }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cdf_matches_known_values() {
        for (x, phi) in [(0.0, 0.5), (1.0, 0.841_344_746), (-1.96, 0.024_997_895), (3.0, 0.998_650_102)] {
            assert!((cdf(x) - phi).abs() < 2e-7, "Φ({x}) = {} vs {phi}", cdf(x));
        }
        assert!(cdf(-40.0) >= 0.0 && cdf(40.0) <= 1.0);
    }

    #[test]
    fn the_inverse_undoes_the_cdf() {
        for p in [1e-9, 1e-6, 0.01, 0.3, 0.5, 0.77, 0.999, 1.0 - 1e-7] {
            let x = inverse_cdf(p);
            assert!((cdf(x) - p).abs() <= 1e-7 * p.max(1e-3), "p {p}: x {x}, Φ(x) {}", cdf(x));
        }
    }
}
