//! The right-hand side as the simulation evaluates it: the model plus the control's
//! contribution, from the jets (pulse mode) or the law itself (ideal mode).

use crate::control::{
    Channel, Channels, ControlConfig, ControlMode, Demand, Gains, JetBank, JetFault, JetId, Law, LawKind,
    LawValues, Plant, Polarity, ThrusterMode, Thrusters, Torque, rates_for, torque_for,
};
use crate::model::{ControlRates, Environment, Model, State};

/// What the right-hand side needs beyond the state; changes only at step boundaries.
#[derive(Clone, Debug)]
pub struct Physics {
    pub model: Model,
    pub thrusters: Thrusters,
    /// The law that commands the jets while `mode` is a law (the scenario's otherwise).
    pub law: Law,
    pub mode: ControlMode,
    /// Pulse mode: the torque of the jets now firing.
    pub jet_torque: Torque,
    /// The jets: their health (ideal mode: a failed jet removes that sign of control and a
    /// stuck one adds its full torque), pulses and tallies.
    pub jets: JetBank,
    /// 1/l_arm per channel (roll, transverse): ideal-mode torque to equivalent thrust.
    pub inverse_arms_per_m: [f64; 2],
    /// F·l_arm per channel (roll, transverse): one jet's torque.
    pub authority_n_m: [f64; 2],
    /// The channels whose demand reaches the jets.
    pub channels: Channels,
}

/// The control at one state: what the law asks, what acts, and its effect on the rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlAt {
    pub commanded: Torque,
    pub applied: Torque,
    pub rates: ControlRates,
}

impl Physics {
    /// The right-hand side's inputs with `mode` in command; the law is `mode`'s, or the one
    /// `control` names (the paper's when that is `off`).
    pub fn new(model: &Model, thrusters: &Thrusters, control: &ControlConfig, mode: ControlMode) -> Self {
        let kind = mode.law().or(control.mode.law()).unwrap_or(LawKind::Bellman);
        Self {
            model: model.clone(),
            thrusters: *thrusters,
            law: kind.build(&control.law_values),
            mode,
            jet_torque: Torque::default(),
            jets: JetBank::default(),
            inverse_arms_per_m: [1.0 / thrusters.roll.arm_m, 1.0 / thrusters.transverse.arm_m],
            authority_n_m: [thrusters.roll.authority_n_m(), thrusters.transverse.authority_n_m()],
            channels: control.channels,
        }
    }

    /// What a law may know of the vehicle.
    #[inline(always)]
    pub fn plant(&self) -> Plant<'_> {
        Plant { model: &self.model, authority_n_m: self.authority_n_m }
    }

    /// The law in command, if a law is.
    #[inline(always)]
    pub fn law_in_command(&self) -> Option<&Law> {
        match self.mode {
            ControlMode::Law(_) => Some(&self.law),
            ControlMode::Off | ControlMode::Manual | ControlMode::External => None,
        }
    }

    /// Puts `mode` in command; a newly chosen law starts with an empty memory.
    pub fn set_mode(&mut self, mode: ControlMode, law_values: &LawValues) {
        if let Some(kind) = mode.law()
            && kind != self.law.kind()
        {
            self.law = kind.build(law_values);
        }
        self.mode = mode;
    }

    /// Whether the law in command keeps a memory that must be sampled.
    #[inline(always)]
    pub fn law_has_memory(&self) -> bool {
        matches!(self.mode, ControlMode::Law(_)) && self.law.has_memory()
    }

    /// Lets the law in command update its memory at a sampling instant (out of line: the
    /// step's hot path only tests `law_has_memory`).
    #[inline(never)]
    pub fn sample_law(&mut self, x: &State, env: &Environment) {
        if self.law_has_memory() {
            let plant = Plant { model: &self.model, authority_n_m: self.authority_n_m };
            self.law.sample(x, env, &plant);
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
                let demand = self.law_in_command().map(|law| law.demand(x, env, &self.plant()));
                let commanded = self.torque_of_demand(demand, env);
                if let (Some(Demand::Signals(u)), true) = (demand, self.jets.all_nominal()) {
                    let u = self.channels.mask_signals(u);
                    // The paper's idealisation: ε·u applied as it is (the same as mapping the
                    // demanded torque back through `rates_for`, without the round trip).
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

    /// The law's torque demand at `x` (zero unless a law is in command).
    #[inline]
    pub fn demand(&self, x: &State, env: &Environment) -> Torque {
        let demand = self.law_in_command().map(|law| law.demand(x, env, &self.plant()));
        self.torque_of_demand(demand, env)
    }

    /// The torque a demand asks for (the paper's signals through ε, I and ω), on the
    /// channels `control.channels` passes.
    #[inline(always)]
    pub fn torque_of_demand(&self, demand: Option<Demand>, env: &Environment) -> Torque {
        let torque = match demand {
            None => Torque::default(),
            Some(Demand::Signals(u)) => torque_for(u, self.model.epsilon, env, &self.model.vehicle),
            Some(Demand::Torque(torque)) => torque,
        };
        if self.channels == Channels::Both { torque } else { self.channels.mask(torque) }
    }

    /// Ideal mode: the demand applied unlimited, except through a failed jet; stuck jets
    /// add their full torque.
    #[inline]
    pub fn ideal_torque(&self, demand: &Torque) -> Torque {
        let mut torque = Torque::default();
        for channel in Channel::ALL {
            let wanted = demand.get(channel);
            let polarity = if wanted >= 0.0 { Polarity::Plus } else { Polarity::Minus };
            let mut value = match self.jets.fault(channel.jet(polarity)) {
                JetFault::Nominal => wanted,
                JetFault::FailedOff | JetFault::StuckOn => 0.0,
            };
            for p in [Polarity::Plus, Polarity::Minus] {
                if self.jets.fault(channel.jet(p)) == JetFault::StuckOn {
                    value += p.sign() * self.thrusters.pair(channel).authority_n_m();
                }
            }
            torque.set(channel, value);
        }
        torque
    }

    /// Pulse mode: the torque of the jets now firing.
    pub fn torque_of_jets(&self) -> Torque {
        let bank = &self.jets;
        let mut torque = Torque::default();
        for jet in JetId::ALL {
            if bank.get(jet).is_on() {
                let channel = jet.channel();
                let authority_n_m = self.thrusters.pair(channel).authority_n_m() * bank.thrust_factor(jet);
                let value = torque.get(channel) + jet.polarity().sign() * authority_n_m;
                torque.set(channel, value);
            }
        }
        torque
    }

    /// K_α, K_ω of the law in command; zero while none is (nothing decays); None for a
    /// law without linear gains (the averaged prediction is then n/a).
    pub fn active_gains(&self) -> Option<Gains> {
        match (self.mode, self.law_in_command()) {
            // An external law's gains are unknown, if it has any.
            (ControlMode::External, _) => None,
            (_, Some(law)) => law.gains(),
            (_, None) => Some(Gains { k_alpha: 0.0, k_omega: 0.0 }),
        }
    }
}
