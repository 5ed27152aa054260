//! Locating where a step crosses a level (the parachute altitude) to a tolerance, by
//! bracketed regula falsi (Illinois) on the step length in whole nanoseconds.

/// The sub-step that ends on the crossing.
#[derive(Clone, Copy, Debug)]
pub struct Crossing<S> {
    pub duration_ns: i64,
    pub state: S,
    /// g(state): how far from the level the returned state is.
    pub residual: f64,
    pub rhs_evaluations: u64,
}

/// Finds τ in (0, `step_ns`] with |g(advance(τ))| ≤ `tolerance`, where g(x0) > 0 ≥
/// g(advance(step_ns)) (`g_start`, `end` and `g_end` describe the accepted full step).
/// `advance(τ)` returns the state after τ and the right-hand-side calls it made. If 1 ns
/// resolution cannot reach the tolerance, the closer end of the final bracket is returned.
pub fn locate_crossing<S: Copy>(
    step_ns: i64,
    g_start: f64,
    end: S,
    g_end: f64,
    g: impl Fn(&S) -> f64,
    mut advance: impl FnMut(i64) -> (S, u64),
    tolerance: f64,
) -> Crossing<S> {
    let mut rhs_evaluations = 0;
    let (mut lo_ns, mut g_lo) = (0_i64, g_start);
    let (mut hi_ns, mut g_hi) = (step_ns, g_end);
    let mut best = Crossing { duration_ns: hi_ns, state: end, residual: g_hi, rhs_evaluations: 0 };
    if g_hi.abs() <= tolerance {
        return best;
    }
    // Illinois: halve the weight of an end that is kept twice in a row.
    let mut kept_side = 0_i8;
    for _ in 0..200 {
        if hi_ns - lo_ns <= 1 {
            break;
        }
        let fraction = g_lo / (g_lo - g_hi);
        let guess = lo_ns as f64 + fraction * (hi_ns - lo_ns) as f64;
        let tau_ns = (guess.round() as i64).clamp(lo_ns + 1, hi_ns - 1);
        let (state, evals) = advance(tau_ns);
        rhs_evaluations += evals;
        let value = g(&state);
        if value.abs() < best.residual.abs() {
            best = Crossing { duration_ns: tau_ns, state, residual: value, rhs_evaluations: 0 };
        }
        if value.abs() <= tolerance {
            break;
        }
        if value > 0.0 {
            lo_ns = tau_ns;
            g_lo = value;
            if kept_side == 1 {
                g_hi *= 0.5;
            }
            kept_side = 1;
        } else {
            hi_ns = tau_ns;
            g_hi = value;
            if kept_side == -1 {
                g_lo *= 0.5;
            }
            kept_side = -1;
        }
    }
    best.rhs_evaluations = rhs_evaluations;
    best
}
