//! Running statistics of a flight for its summary (docs/model.md section 10): peaks, threshold
//! crossings ("convergence" and settle times) and when each averaging assumption failed.

/// First time below a threshold, and the start of the current stretch below it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Threshold {
    pub threshold: f64,
    pub first_below_ns: Option<i64>,
    pub below_since_ns: Option<i64>,
}

impl Threshold {
    pub fn new(threshold: f64) -> Self {
        Self { threshold, ..Self::default() }
    }

    #[inline]
    pub fn update(&mut self, t_ns: i64, value: f64) {
        if value.abs() < self.threshold {
            self.first_below_ns.get_or_insert(t_ns);
            self.below_since_ns.get_or_insert(t_ns);
        } else {
            self.below_since_ns = None;
        }
    }
}

/// A peak value and when it occurred.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Peak {
    pub value: f64,
    pub at_ns: i64,
}

impl Peak {
    #[inline]
    pub fn update(&mut self, t_ns: i64, value: f64) {
        if value > self.value {
            *self = Peak { value, at_ns: t_ns };
        }
    }
}

/// The largest value over a trailing window of the flight, exact over every update: a
/// monotone queue (each update pops what it outgrows, amortised O(1); it holds at most the
/// updates of one window).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrailingMax {
    window_ns: i64,
    /// (t, value) with values strictly falling from front to back.
    kept: std::collections::VecDeque<(i64, f64)>,
}

impl TrailingMax {
    pub fn new(window_ns: i64) -> Self {
        Self { window_ns, kept: std::collections::VecDeque::new() }
    }

    #[inline]
    pub fn update(&mut self, t_ns: i64, value: f64) {
        while self.kept.back().is_some_and(|&(_, kept)| kept <= value) {
            self.kept.pop_back();
        }
        self.kept.push_back((t_ns, value));
        while self.kept.front().is_some_and(|&(t, _)| t < t_ns - self.window_ns) {
            self.kept.pop_front();
        }
    }

    /// The largest value over [t − window, t], t the last update (NaN before any).
    pub fn max(&self) -> f64 {
        self.kept.front().map_or(f64::NAN, |&(_, value)| value)
    }
}

/// The window of `alpha_max_last_10s_rad`.
pub const RECENT_WINDOW_NS: i64 = 10_000_000_000;

#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    pub dynamic_pressure_pa: Peak,
    pub deceleration_g: Peak,
    pub k_alpha: Peak,
    pub k_omega: Peak,
    pub alpha: Threshold,
    pub omega_x: Threshold,
    pub k_alpha_bound_exceeded_ns: Option<i64>,
    pub phase_rate_too_slow_ns: Option<i64>,
    pub model_branch_left_ns: Option<i64>,
    /// |α| over the last [`RECENT_WINDOW_NS`] of the flight.
    pub alpha_recent: TrailingMax,
}

impl Default for Stats {
    fn default() -> Self {
        Self {
            dynamic_pressure_pa: Peak::default(),
            deceleration_g: Peak::default(),
            k_alpha: Peak::default(),
            k_omega: Peak::default(),
            alpha: Threshold::default(),
            omega_x: Threshold::default(),
            k_alpha_bound_exceeded_ns: None,
            phase_rate_too_slow_ns: None,
            model_branch_left_ns: None,
            alpha_recent: TrailingMax::new(RECENT_WINDOW_NS),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The queue's maximum is the brute-force maximum over [t − window, t] after every
        /// update, whatever the values and the (increasing) times.
        #[test]
        fn the_trailing_maximum_is_the_maximum_over_the_window(
            updates in proptest::collection::vec((1i64..40, -5.0f64..5.0), 1..200),
            window_ns in 0i64..120,
        ) {
            let mut trailing = TrailingMax::new(window_ns);
            let mut seen: Vec<(i64, f64)> = Vec::new();
            let mut t_ns = 0;
            for (gap_ns, value) in updates {
                t_ns += gap_ns;
                trailing.update(t_ns, value);
                seen.push((t_ns, value));
                let brute = seen
                    .iter()
                    .filter(|&&(t, _)| t >= t_ns - window_ns)
                    .map(|&(_, v)| v)
                    .fold(f64::NEG_INFINITY, f64::max);
                prop_assert_eq!(trailing.max(), brute);
                prop_assert!(trailing.kept.len() <= seen.len());
            }
        }
    }

    #[test]
    fn the_window_includes_its_start_and_forgets_what_is_older() {
        let mut trailing = TrailingMax::new(10);
        trailing.update(0, 3.0);
        trailing.update(10, 1.0);
        assert_eq!(trailing.max(), 3.0, "t − window itself is inside");
        trailing.update(11, 0.5);
        assert_eq!(trailing.max(), 1.0);
        assert!(TrailingMax::new(10).max().is_nan());
    }
}
