//! Pulse-width modulation of one channel per control period, with a minimum on-time and
//! a remainder that carries sub-minimum demand into the next period (docs/model.md section 7).

use super::Polarity;
use crate::integrate::{seconds, ticks};

/// What a channel fires this period.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PulsePlan {
    pub polarity: Polarity,
    pub on_ns: i64,
}

/// The modulator of one channel and its impulse ledger (N·m·s):
/// commanded = fired + dropped + remainder at every period boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PulseChannel {
    /// Demand not yet fired, carried to the next period.
    pub remainder_n_m_s: f64,
    /// Σ M_cmd·T_c over all periods.
    pub commanded_n_m_s: f64,
    /// Σ ±(F·l)·on-time of the firings planned.
    pub fired_n_m_s: f64,
    /// Demand thrown away: beyond a full period (saturation), or for a failed jet.
    pub dropped_n_m_s: f64,
}

/// The state of the jet a plan would fire.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JetAvailability {
    Available,
    /// Failed off: the demand is discarded.
    Failed,
    /// Stuck on: already firing, so the demand is more than met.
    AlreadyOn,
}

impl PulseChannel {
    /// Plans one period. `authority_n_m` is F·l_arm of the channel's jets;
    /// `availability(polarity)` says whether the jet of that sign can fire.
    pub fn plan(
        &mut self,
        demand_n_m: f64,
        period_ns: i64,
        authority_n_m: f64,
        min_on_ns: i64,
        availability: impl Fn(Polarity) -> JetAvailability,
    ) -> Option<PulsePlan> {
        let period_s = seconds(period_ns);
        let commanded = demand_n_m * period_s;
        self.commanded_n_m_s += commanded;
        let impulse = commanded + self.remainder_n_m_s;
        let polarity = if impulse >= 0.0 { Polarity::Plus } else { Polarity::Minus };
        let wanted_s = impulse.abs() / authority_n_m;
        let wanted_ns = ticks(wanted_s);
        match availability(polarity) {
            JetAvailability::Failed | JetAvailability::AlreadyOn => {
                self.drop_all(impulse);
                return None;
            }
            JetAvailability::Available => {}
        }
        if wanted_ns < min_on_ns.max(1) {
            self.remainder_n_m_s = impulse;
            return None;
        }
        let on_ns = wanted_ns.min(period_ns);
        let fired = polarity.sign() * authority_n_m * seconds(on_ns);
        self.fired_n_m_s += fired;
        if wanted_ns > period_ns {
            // Saturation: what a full period cannot deliver is dropped, not carried.
            self.dropped_n_m_s += impulse - fired;
            self.remainder_n_m_s = 0.0;
        } else {
            // Only the nanosecond rounding of the on-time is left over.
            self.remainder_n_m_s = impulse - fired;
        }
        Some(PulsePlan { polarity, on_ns })
    }

    fn drop_all(&mut self, impulse: f64) {
        self.dropped_n_m_s += impulse;
        self.remainder_n_m_s = 0.0;
    }

    /// Forgets the carried demand (when the law is switched off or on).
    pub fn reset_remainder(&mut self) {
        self.dropped_n_m_s += self.remainder_n_m_s;
        self.remainder_n_m_s = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const PERIOD: i64 = 250_000_000;
    const MIN_ON: i64 = 10_000_000;

    fn available(_: Polarity) -> JetAvailability {
        JetAvailability::Available
    }

    #[test]
    fn small_demand_is_carried_until_it_reaches_the_minimum_on_time() {
        let mut channel = PulseChannel::default();
        // 0.034 N·m on a 2 N·m channel: 4.25 ms per period, below the 10 ms minimum.
        assert_eq!(channel.plan(0.034, PERIOD, 2.0, MIN_ON, available), None);
        assert_eq!(channel.plan(0.034, PERIOD, 2.0, MIN_ON, available), None);
        let plan = channel.plan(0.034, PERIOD, 2.0, MIN_ON, available).unwrap();
        assert_eq!(plan, PulsePlan { polarity: Polarity::Plus, on_ns: 12_750_000 });
        assert!(channel.remainder_n_m_s.abs() < 1e-12);
    }

    #[test]
    fn saturation_fires_a_full_period_and_drops_the_excess() {
        let mut channel = PulseChannel::default();
        let plan = channel.plan(-30.0, PERIOD, 12.5, MIN_ON, available).unwrap();
        assert_eq!(plan, PulsePlan { polarity: Polarity::Minus, on_ns: PERIOD });
        assert_eq!(channel.remainder_n_m_s, 0.0);
        assert!((channel.dropped_n_m_s - (-30.0 * 0.25 + 12.5 * 0.25)).abs() < 1e-12);
    }

    #[test]
    fn a_failed_jet_discards_its_demand_and_a_stuck_one_is_not_fired_again() {
        let mut channel = PulseChannel::default();
        assert_eq!(channel.plan(5.0, PERIOD, 12.5, MIN_ON, |_| JetAvailability::Failed), None);
        assert_eq!(channel.remainder_n_m_s, 0.0);
        assert_eq!(channel.plan(5.0, PERIOD, 12.5, MIN_ON, |_| JetAvailability::AlreadyOn), None);
        assert!((channel.dropped_n_m_s - 2.5).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn the_ledger_conserves_commanded_impulse(demands in proptest::collection::vec(-40.0_f64..40.0, 1..400)) {
            let mut channel = PulseChannel::default();
            for demand in demands {
                channel.plan(demand, PERIOD, 12.5, MIN_ON, available);
                let balance = channel.fired_n_m_s + channel.dropped_n_m_s + channel.remainder_n_m_s;
                prop_assert!((channel.commanded_n_m_s - balance).abs() <= 1e-9 * (1.0 + channel.commanded_n_m_s.abs()));
                prop_assert!(channel.remainder_n_m_s.abs() <= 12.5 * seconds(MIN_ON) + 1e-9);
            }
        }
    }
}
