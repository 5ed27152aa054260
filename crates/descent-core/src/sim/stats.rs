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
/// monotone queue (each update drops the kept values it outgrows, amortised O(1); it holds at
/// most the updates of one window, all of them only while the value falls). Kept in a `Vec`
/// read from `head`, compacted now and then: cheaper per step than a `VecDeque`'s ring.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrailingMax {
    window_ns: i64,
    /// (t, value) from `head` on, values strictly falling towards the back.
    kept: Vec<(i64, f64)>,
    head: usize,
}

impl TrailingMax {
    pub fn new(window_ns: i64) -> Self {
        Self { window_ns, kept: Vec::new(), head: 0 }
    }

    #[inline]
    pub fn update(&mut self, t_ns: i64, value: f64) {
        while self.kept.len() > self.head && self.kept[self.kept.len() - 1].1 <= value {
            self.kept.pop();
        }
        self.kept.push((t_ns, value));
        while self.kept[self.head].0 < t_ns - self.window_ns {
            self.head += 1;
        }
        if self.head >= 4096 && self.head * 2 >= self.kept.len() {
            self.compact();
        }
    }

    /// Drops what fell out of the window (rarely: every few thousand updates at most).
    #[cold]
    fn compact(&mut self) {
        self.kept.drain(..self.head);
        self.head = 0;
    }

    /// The largest value over [t − window, t], t the last update (NaN before any).
    pub fn max(&self) -> f64 {
        self.kept.get(self.head).map_or(f64::NAN, |&(_, value)| value)
    }

    /// How many values it keeps now.
    pub fn kept(&self) -> usize {
        self.kept.len() - self.head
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
                prop_assert!(trailing.kept() <= seen.len());
            }
        }
    }

    /// Long enough to compact many times: a falling stretch (every value kept), then a
    /// beating one, checked against the brute force all along.
    #[test]
    fn compacting_the_queue_keeps_the_maximum_exact() {
        let mut trailing = TrailingMax::new(5_000);
        let values: Vec<(i64, f64)> = (0..40_000_i64)
            .map(|i| {
                let t = i as f64;
                let value = if i < 15_000 { 1.0 - t * 1e-5 } else { (t * 0.003).sin() * (t * 0.0007).cos() };
                (i, value)
            })
            .collect();
        for (k, &(t_ns, value)) in values.iter().enumerate() {
            trailing.update(t_ns, value);
            if k % 997 == 0 || k == values.len() - 1 {
                let brute = values[..=k]
                    .iter()
                    .filter(|&&(t, _)| t >= t_ns - 5_000)
                    .map(|&(_, v)| v)
                    .fold(f64::MIN, f64::max);
                assert_eq!(trailing.max(), brute, "after {k} updates");
                assert!(trailing.kept() <= 5_001);
            }
        }
        assert!(trailing.kept.len() < 20_000, "compacted: {} stored", trailing.kept.len());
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
