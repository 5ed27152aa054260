//! The four jets (`roll+`, `roll-`, `transverse+`, `transverse-`): their faults, the pulse
//! in progress, and what each has fired (pulses, on-time, impulse).

use std::fmt;

/// The two control channels; each has a pair of opposed jets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    Roll,
    Transverse,
}

impl Channel {
    pub const ALL: [Channel; 2] = [Channel::Roll, Channel::Transverse];

    pub fn name(self) -> &'static str {
        match self {
            Channel::Roll => "roll",
            Channel::Transverse => "transverse",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn jet(self, polarity: Polarity) -> JetId {
        match (self, polarity) {
            (Channel::Roll, Polarity::Plus) => JetId::RollPlus,
            (Channel::Roll, Polarity::Minus) => JetId::RollMinus,
            (Channel::Transverse, Polarity::Plus) => JetId::TransversePlus,
            (Channel::Transverse, Polarity::Minus) => JetId::TransverseMinus,
        }
    }
}

/// Which jet of a pair: `+` gives positive M_x1 or M_y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Polarity {
    Plus,
    Minus,
}

impl Polarity {
    pub fn sign(self) -> f64 {
        match self {
            Polarity::Plus => 1.0,
            Polarity::Minus => -1.0,
        }
    }
}

/// One of the four jets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum JetId {
    RollPlus,
    RollMinus,
    TransversePlus,
    TransverseMinus,
}

impl JetId {
    pub const ALL: [JetId; 4] =
        [JetId::RollPlus, JetId::RollMinus, JetId::TransversePlus, JetId::TransverseMinus];

    pub fn name(self) -> &'static str {
        match self {
            JetId::RollPlus => "roll+",
            JetId::RollMinus => "roll-",
            JetId::TransversePlus => "transverse+",
            JetId::TransverseMinus => "transverse-",
        }
    }

    pub fn from_name(name: &str) -> Option<JetId> {
        JetId::ALL.into_iter().find(|jet| jet.name() == name)
    }

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn channel(self) -> Channel {
        match self {
            JetId::RollPlus | JetId::RollMinus => Channel::Roll,
            JetId::TransversePlus | JetId::TransverseMinus => Channel::Transverse,
        }
    }

    pub fn polarity(self) -> Polarity {
        match self {
            JetId::RollPlus | JetId::TransversePlus => Polarity::Plus,
            JetId::RollMinus | JetId::TransverseMinus => Polarity::Minus,
        }
    }
}

impl fmt::Display for JetId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// The health of a jet (spelled `nominal`, `failed_off`, `stuck_on` in journals).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JetFault {
    #[default]
    Nominal,
    /// Never fires; its demand is discarded.
    FailedOff,
    /// Fires continuously, whatever is commanded.
    StuckOn,
}

impl JetFault {
    pub fn name(self) -> &'static str {
        match self {
            JetFault::Nominal => "nominal",
            JetFault::FailedOff => "failed off",
            JetFault::StuckOn => "stuck on",
        }
    }
}

/// One jet's state and tallies.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jet {
    pub fault: JetFault,
    /// End tick of the commanded pulse in progress.
    pub pulse_end_ns: Option<i64>,
    /// Firings: one per control period (or manual command) that fired it, one when it sticks.
    pub pulses: u64,
    /// Times it got stuck on (each also counts as a pulse).
    pub stuck_events: u64,
    pub on_ns: i64,
    pub impulse_n_s: f64,
}

impl Jet {
    /// Whether the jet is firing now (commanded pulses end at their end tick).
    #[inline]
    pub fn is_on(&self) -> bool {
        match self.fault {
            JetFault::FailedOff => false,
            JetFault::StuckOn => true,
            JetFault::Nominal => self.pulse_end_ns.is_some(),
        }
    }
}

/// The four jets, indexed by [`JetId::index`]: the one place their faults are kept.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JetBank {
    jets: [Jet; 4],
    /// One bit per jet that is not nominal (the common case, none, costs one test).
    faulty: u8,
    /// The share of each jet's thrust lost to a degradation (0: full thrust), by index.
    thrust_loss: [f64; 4],
}

impl JetBank {
    pub fn get(&self, id: JetId) -> &Jet {
        &self.jets[id.index()]
    }

    pub fn get_mut(&mut self, id: JetId) -> &mut Jet {
        &mut self.jets[id.index()]
    }

    /// Which jets are firing: one bit per jet, by index.
    #[inline]
    pub fn on_mask(&self) -> u8 {
        (0..4).fold(0, |mask, i| mask | u8::from(self.jets[i].is_on()) << i)
    }

    /// Whether every jet is nominal.
    #[inline(always)]
    pub fn all_nominal(&self) -> bool {
        self.faulty == 0
    }

    /// The fault of a jet.
    #[inline]
    pub fn fault(&self, id: JetId) -> JetFault {
        self.jets[id.index()].fault
    }

    /// Ends the commanded pulses whose end tick has come.
    pub fn expire_pulses(&mut self, t_ns: i64) {
        for jet in &mut self.jets {
            if jet.pulse_end_ns.is_some_and(|end| end <= t_ns) {
                jet.pulse_end_ns = None;
            }
        }
    }

    /// The earliest commanded pulse end after `t_ns`: a step must land on it.
    #[inline]
    pub fn next_edge_ns(&self) -> Option<i64> {
        self.jets.iter().filter_map(|jet| jet.pulse_end_ns).min()
    }

    /// Starts a commanded pulse of `on_ns` at `t_ns`. Returns false (and fires nothing)
    /// when the jet is failed or already stuck on.
    pub fn start_pulse(&mut self, id: JetId, t_ns: i64, on_ns: i64) -> bool {
        let jet = self.get_mut(id);
        if jet.fault != JetFault::Nominal || on_ns <= 0 {
            return false;
        }
        // Saturating: a journal may ask for a pulse as long as the clock goes (i64::MAX ns).
        let end = t_ns.saturating_add(on_ns);
        // A manual pulse on top of one in progress extends it.
        jet.pulse_end_ns = Some(jet.pulse_end_ns.map_or(end, |current| current.max(end)));
        jet.pulses += 1;
        true
    }

    /// Sets a jet's fault; a failure cuts a pulse in progress.
    pub fn set_fault(&mut self, id: JetId, fault: JetFault) {
        let jet = self.get_mut(id);
        if fault == JetFault::StuckOn && jet.fault != JetFault::StuckOn {
            // Sticking on is a firing of its own (of no planned duration).
            jet.stuck_events += 1;
            jet.pulses += 1;
        }
        if fault == JetFault::FailedOff {
            jet.pulse_end_ns = None;
        }
        jet.fault = fault;
        let bit = 1 << id.index();
        self.faulty = if fault == JetFault::Nominal { self.faulty & !bit } else { self.faulty | bit };
    }

    /// Adds a step of `duration_ns` to the on-time and impulse of the jets firing, with
    /// `thrust_n(id)` their rated thrust (a degraded jet gives its share of it).
    #[inline]
    pub fn accumulate(&mut self, duration_ns: i64, thrust_n: impl Fn(JetId) -> f64) {
        for id in JetId::ALL {
            let factor = self.thrust_factor(id);
            let jet = &mut self.jets[id.index()];
            if jet.is_on() {
                jet.on_ns += duration_ns;
                jet.impulse_n_s += thrust_n(id) * factor * crate::integrate::seconds(duration_ns);
            }
        }
    }

    /// The share of its rated thrust a jet gives (1 unless degraded).
    #[inline]
    pub fn thrust_factor(&self, id: JetId) -> f64 {
        1.0 - self.thrust_loss[id.index()]
    }

    /// Degrades a jet: from now on it gives `factor` of what it gave (degradations compound).
    pub fn degrade(&mut self, id: JetId, factor: f64) {
        let remaining = self.thrust_factor(id) * factor;
        self.thrust_loss[id.index()] = 1.0 - remaining;
    }

    pub fn total_pulses(&self) -> u64 {
        self.jets.iter().map(|jet| jet.pulses).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for id in JetId::ALL {
            assert_eq!(JetId::from_name(id.name()), Some(id));
            assert_eq!(id.channel().jet(id.polarity()), id);
        }
        assert_eq!(JetId::from_name("roll"), None);
    }

    #[test]
    fn failed_jets_never_fire_and_stuck_jets_always_do() {
        let mut bank = JetBank::default();
        assert!(bank.start_pulse(JetId::RollPlus, 0, 10));
        bank.set_fault(JetId::RollPlus, JetFault::FailedOff);
        assert!(!bank.get(JetId::RollPlus).is_on(), "a failure cuts the pulse in progress");
        assert!(!bank.start_pulse(JetId::RollPlus, 20, 10));
        bank.set_fault(JetId::RollMinus, JetFault::StuckOn);
        assert!(bank.get(JetId::RollMinus).is_on());
        bank.expire_pulses(1_000_000);
        assert!(bank.get(JetId::RollMinus).is_on(), "stuck means on whatever the schedule");
        assert_eq!(bank.get(JetId::RollMinus).pulses, 1);
        bank.set_fault(JetId::RollMinus, JetFault::Nominal);
        assert!(!bank.get(JetId::RollMinus).is_on());
    }

    #[test]
    fn a_degraded_jet_gives_its_share_of_thrust_and_degradations_compound() {
        let mut bank = JetBank::default();
        assert_eq!(bank.thrust_factor(JetId::RollPlus), 1.0);
        bank.degrade(JetId::RollPlus, 0.5);
        bank.degrade(JetId::RollPlus, 0.5);
        assert!((bank.thrust_factor(JetId::RollPlus) - 0.25).abs() < 1e-15);
        assert_eq!(bank.thrust_factor(JetId::RollMinus), 1.0, "only that jet");
        assert!(bank.all_nominal(), "a weak jet still fires: not a fault of the fault bits");
        bank.start_pulse(JetId::RollPlus, 0, 1_000_000_000);
        bank.start_pulse(JetId::RollMinus, 0, 1_000_000_000);
        bank.accumulate(1_000_000_000, |_| 2.0);
        assert!((bank.get(JetId::RollPlus).impulse_n_s - 0.5).abs() < 1e-15);
        assert!((bank.get(JetId::RollMinus).impulse_n_s - 2.0).abs() < 1e-15);
    }

    #[test]
    fn pulses_end_on_their_tick_and_tally_exactly() {
        let mut bank = JetBank::default();
        bank.start_pulse(JetId::TransverseMinus, 100, 50);
        assert_eq!(bank.next_edge_ns(), Some(150));
        bank.accumulate(50, |_| 2.0);
        bank.expire_pulses(150);
        assert!(!bank.get(JetId::TransverseMinus).is_on());
        assert_eq!(bank.get(JetId::TransverseMinus).on_ns, 50);
        assert!((bank.get(JetId::TransverseMinus).impulse_n_s - 1e-7).abs() < 1e-20);
    }
}
