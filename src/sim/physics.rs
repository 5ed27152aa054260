//! The right-hand side as the simulation evaluates it: the model plus the control's
//! contribution, from the jets (pulse mode) or the law itself (ideal mode).

use crate::control::{
    BellmanLaw, Channel, ControlLaw, ControlMode, JetBank, JetFault, JetId, Polarity, ThrusterMode, Torque,
    rates_for, torque_for,
};
use crate::model::{Environment, Model, State};
use crate::scenario::{Scenario, Thrusters};

/// What the right-hand side needs beyond the state; changes only at step boundaries.
#[derive(Clone, Debug)]
pub struct Physics {
    pub model: Model,
    pub thrusters: Thrusters,
    pub law: BellmanLaw,
    pub mode: ControlMode,
    /// Pulse mode: the torque of the jets now firing.
    pub jet_torque: Torque,
    /// Ideal mode: health of each jet, so a failed jet removes that sign of control and a
    /// stuck one adds its full torque.
    pub faults: [JetFault; 4],
}

impl Physics {
    pub fn new(scenario: &Scenario, mode: ControlMode) -> Self {
        Self {
            model: scenario.model.clone(),
            thrusters: scenario.thrusters,
            law: BellmanLaw::from_weights(&scenario.control.weights),
            mode,
            jet_torque: Torque::default(),
            faults: [JetFault::Nominal; 4],
        }
    }

    /// dx/dt at `x`.
    #[inline]
    pub fn rates(&self, x: &State) -> State {
        let env = self.model.environment(x);
        self.rates_with(x, &env)
    }

    /// dx/dt at `x` with its environment already computed.
    #[inline]
    pub fn rates_with(&self, x: &State, env: &Environment) -> State {
        let torque = self.applied_torque(x, env);
        self.model.rates(x, env, rates_for(torque, env, &self.model.vehicle))
    }

    /// The torque acting at `x`.
    #[inline]
    pub fn applied_torque(&self, x: &State, env: &Environment) -> Torque {
        match self.thrusters.mode {
            ThrusterMode::Pulse => self.jet_torque,
            ThrusterMode::Ideal => self.ideal_torque(&self.demand(x, env)),
        }
    }

    /// The law's torque demand at `x` (zero unless the Bellman law is in command).
    #[inline]
    pub fn demand(&self, x: &State, env: &Environment) -> Torque {
        if self.mode != ControlMode::Bellman {
            return Torque::default();
        }
        torque_for(self.law.signals(x), self.model.epsilon, env, &self.model.vehicle)
    }

    /// Ideal mode: the demand applied unlimited, except through a failed jet; stuck jets
    /// add their full torque.
    #[inline]
    pub fn ideal_torque(&self, demand: &Torque) -> Torque {
        let mut torque = Torque::default();
        for channel in Channel::ALL {
            let wanted = demand.get(channel);
            let polarity = if wanted >= 0.0 { Polarity::Plus } else { Polarity::Minus };
            let mut value = match self.faults[channel.jet(polarity).index()] {
                JetFault::Nominal => wanted,
                JetFault::FailedOff | JetFault::StuckOn => 0.0,
            };
            for p in [Polarity::Plus, Polarity::Minus] {
                if self.faults[channel.jet(p).index()] == JetFault::StuckOn {
                    value += p.sign() * self.thrusters.pair(channel).authority_n_m();
                }
            }
            torque.set(channel, value);
        }
        torque
    }

    /// Pulse mode: the torque of the jets `bank` has firing.
    pub fn torque_of(&self, bank: &JetBank) -> Torque {
        let mut torque = Torque::default();
        for jet in JetId::ALL {
            if bank.get(jet).is_on() {
                let channel = jet.channel();
                let value = torque.get(channel)
                    + jet.polarity().sign() * self.thrusters.pair(channel).authority_n_m();
                torque.set(channel, value);
            }
        }
        torque
    }

    /// K_α, K_ω while the law is in command, else 0 (for the averaged prediction).
    pub fn active_gains(&self) -> (f64, f64) {
        if self.mode == ControlMode::Bellman { (self.law.k_alpha, self.law.k_omega) } else { (0.0, 0.0) }
    }
}
