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

#[derive(Clone, Copy, Debug, Default, PartialEq)]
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
}
