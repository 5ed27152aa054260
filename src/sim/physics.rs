//! The right-hand side as the simulation evaluates it: the model plus the control's
//! contribution, from the jets (pulse mode) or the law itself (ideal mode).

use crate::control::{
    BellmanLaw, Channel, ControlLaw, ControlMode, JetBank, JetFault, JetId, Polarity, ThrusterMode, Torque,
    rates_for, torque_for,
};
use crate::model::{ControlRates, Environment, Model, State};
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
    /// 1/l_arm per channel (roll, transverse): ideal-mode torque to equivalent thrust.
    pub inverse_arms_per_m: [f64; 2],
}

/// The control at one state: what the law asks, what acts, and its effect on the rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlAt {
    pub commanded: Torque,
    pub applied: Torque,
    pub rates: ControlRates,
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
            inverse_arms_per_m: [
                1.0 / scenario.thrusters.roll.arm_m,
                1.0 / scenario.thrusters.transverse.arm_m,
            ],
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
        self.model.rates(x, env, self.control_at(x, env).rates)
    }

    /// The control acting at `x`: in pulse mode the jets now firing, in ideal mode the law
    /// itself (through the jets' faults).
    #[inline(always)]
    pub fn control_at(&self, x: &State, env: &Environment) -> ControlAt {
        match self.thrusters.mode {
            ThrusterMode::Pulse => ControlAt {
                commanded: Torque::default(),
                applied: self.jet_torque,
                rates: rates_for(self.jet_torque, env, &self.model.vehicle),
            },
            ThrusterMode::Ideal => {
                let commanded = self.demand(x, env);
                if self.faults == [JetFault::Nominal; 4] && self.mode == ControlMode::Bellman {
                    // The paper's idealisation: ε·u applied as it is (the same as mapping the
                    // demanded torque back through `rates_for`, without the round trip).
                    let u = self.law.signals(x);
                    let epsilon = self.model.epsilon;
                    let rates =
                        ControlRates { roll_rad_s2: epsilon * u.u_omega, alpha_rad_s: epsilon * u.u_alpha };
                    ControlAt { commanded, applied: commanded, rates }
                } else {
                    let applied = self.ideal_torque(&commanded);
                    ControlAt { commanded, applied, rates: rates_for(applied, env, &self.model.vehicle) }
                }
            }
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
