//! `Sim`: the state, the integer nanosecond clock and the command journal; the only place
//! that sequences a step. Every driver (headless, TUI, campaign, replay) calls
//! [`Sim::advance_to`] and [`Sim::apply`], so they all produce the same samples.

mod command;
pub mod journal;
mod observer;
mod physics;
pub mod stats;
mod summary;

pub use command::{Command, CommandError};
pub use observer::{Firing, JetEdge, Level, LogEntry, Observer, Sample};
pub use physics::Physics;
pub use summary::{Criterion, EndReason, Summary};

use crate::control::pulse::JetAvailability;
use crate::control::{
    Channel, ControlMode, JetBank, JetFault, JetId, Polarity, PulseChannel, ThrusterMode, Torque,
};
use crate::integrate::{OdeState, Stepper, locate_crossing, seconds};
use crate::model::{Environment, STANDARD_GRAVITY_M_S2, State};
use crate::scenario::{EventAction, Scenario};
use stats::{Stats, Threshold};

/// How close to the end altitude the final state must land (MODEL.md section 8).
pub const CROSSING_TOLERANCE_M: f64 = 1e-3;

/// Why a run failed while running.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Step(#[from] crate::integrate::StepError),
    #[error("the state became non-finite at t = {time_s} s (divergence): {state:?}")]
    NonFinite { time_s: f64, state: State },
    #[error(
        "altitude {altitude_m} m at t = {time_s} s left the atmosphere model's range [{low_m}, {high_m}] m"
    )]
    OutsideAtmosphere { time_s: f64, altitude_m: f64, low_m: f64, high_m: f64 },
}

/// Where a run stands.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Running,
    Ended(EndReason),
    Failed(SimError),
}

/// One operator command in the journal, with the tick it took effect at.
#[derive(Clone, Debug, PartialEq)]
pub struct JournalEntry {
    pub t_ns: i64,
    pub command: Command,
}

/// Step, rejection and right-hand-side counters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    pub steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
}

/// The averaged closed loop of MODEL.md section 9 over the steps actually taken:
/// x_avg ← x_avg·(1 − ε·K·h), K = 0 while the law is not in command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Averaged {
    pub alpha_rad: f64,
    pub omega_x_rad_s: f64,
}

/// A descent in progress.
pub struct Sim {
    scenario: Scenario,
    physics: Physics,
    stepper: Stepper,
    t_ns: i64,
    x: State,
    /// Environment and rates at `x` with the control now in force: f(x) for the next step.
    env: Environment,
    rates: State,
    jets: JetBank,
    pulse: [PulseChannel; 2],
    /// The law's last demand (pulse mode: sampled at the period start).
    commanded: Torque,
    /// The torque acting at `x`.
    applied: Torque,
    /// Altitudes the atmosphere model covers.
    atmosphere_range_m: (f64, f64),
    /// ε·max(K) of the law in command (0 when it is not), kept in step with `physics`.
    decay_rate_limit_rad_s: f64,
    /// ε·K_α, ε·K_ω of the law in command (0 when it is not): the averaged loop's decay.
    averaged_decay_per_s: [f64; 2],
    /// The jets' on/off state last reported as edges.
    reported_on: [bool; 4],
    next_period_ns: i64,
    next_event: usize,
    next_boundary_ns: i64,
    next_sample_ns: i64,
    last_sample_ns: Option<i64>,
    last_step_ns: i64,
    averaged: Averaged,
    stats: Stats,
    counters: Counters,
    status: Status,
    started: bool,
    journal: Vec<JournalEntry>,
}

impl Sim {
    /// A run at the entry state; nothing happens until the first `advance_to` or `apply`.
    pub fn new(scenario: Scenario) -> Self {
        let physics = Physics::new(&scenario, scenario.control.mode);
        let decay_rate_limit_rad_s = Self::compute_decay_rate_limit(&physics);
        let averaged_decay_per_s = Self::compute_averaged_decay(&physics);
        let x = scenario.entry;
        let env = physics.model.environment(&x);
        let stats = Stats {
            alpha: Threshold::new(scenario.criteria.settle_alpha_rad),
            omega_x: Threshold::new(scenario.criteria.settle_omega_x_rad_s),
            ..Stats::default()
        };
        Self {
            stepper: scenario.integrator.stepper(),
            physics,
            t_ns: 0,
            x,
            env,
            rates: State::default(),
            jets: JetBank::default(),
            pulse: [PulseChannel::default(); 2],
            commanded: Torque::default(),
            applied: Torque::default(),
            atmosphere_range_m: scenario.model.atmosphere.valid_range_m(),
            decay_rate_limit_rad_s,
            averaged_decay_per_s,
            reported_on: [false; 4],
            next_period_ns: 0,
            next_event: 0,
            next_boundary_ns: 0,
            next_sample_ns: 0,
            last_sample_ns: None,
            last_step_ns: 0,
            averaged: Averaged { alpha_rad: x.alpha_rad, omega_x_rad_s: x.roll_rate_rad_s },
            stats,
            counters: Counters::default(),
            status: Status::Running,
            started: false,
            journal: Vec::new(),
            scenario,
        }
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    pub fn t_ns(&self) -> i64 {
        self.t_ns
    }
    pub fn time_s(&self) -> f64 {
        seconds(self.t_ns)
    }
    pub fn state(&self) -> &State {
        &self.x
    }
    pub fn environment(&self) -> &Environment {
        &self.env
    }
    pub fn status(&self) -> &Status {
        &self.status
    }
    pub fn is_running(&self) -> bool {
        self.status == Status::Running
    }
    pub fn jets(&self) -> &JetBank {
        &self.jets
    }
    pub fn pulse_channels(&self) -> &[PulseChannel; 2] {
        &self.pulse
    }
    pub fn control_mode(&self) -> ControlMode {
        self.physics.mode
    }
    pub fn stepper(&self) -> &Stepper {
        &self.stepper
    }
    pub fn averaged(&self) -> Averaged {
        self.averaged
    }
    pub fn counters(&self) -> Counters {
        self.counters
    }
    pub fn stats(&self) -> &Stats {
        &self.stats
    }
    pub fn journal(&self) -> &[JournalEntry] {
        &self.journal
    }
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// Advances by whole steps until the clock reaches `target_ns` (the last step may end
    /// past it: frame times never shape the steps) or the run ends.
    pub fn advance_to<O: Observer + ?Sized>(&mut self, target_ns: i64, observer: &mut O) -> &Status {
        self.ensure_started(observer);
        while self.status == Status::Running && self.t_ns < target_ns {
            self.step(observer);
        }
        &self.status
    }

    /// Runs to the end.
    pub fn run<O: Observer + ?Sized>(&mut self, observer: &mut O) -> &Status {
        self.advance_to(i64::MAX, observer)
    }

    /// Applies `command` at the current step boundary and journals it.
    pub fn apply<O: Observer + ?Sized>(
        &mut self,
        command: Command,
        observer: &mut O,
    ) -> Result<(), CommandError> {
        self.ensure_started(observer);
        if self.status != Status::Running {
            return Err(CommandError::Ended);
        }
        self.execute(&command, observer)?;
        self.log(observer, Level::Info, format!("operator: {}", command.describe()));
        self.journal.push(JournalEntry { t_ns: self.t_ns, command });
        self.settle_instant(observer);
        Ok(())
    }

    /// Ends the run where it stands (Ctrl-C, the operator's quit).
    pub fn interrupt<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.ensure_started(observer);
        if self.status == Status::Running {
            self.finish(Status::Ended(EndReason::Interrupted), observer);
        }
    }

    /// The summary of MODEL.md section 10, for the run so far.
    pub fn summary(&self) -> Summary {
        Summary::of(self)
    }

    // ----- sequencing -----

    fn ensure_started<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        if self.started {
            return;
        }
        self.started = true;
        self.log(observer, Level::Info, format!("scenario `{}` loaded", self.scenario.name));
        self.process_instant(observer);
        self.settle_instant(observer);
        self.update_stats(observer);
        self.emit_sample(observer);
    }

    /// One step: bounded by the next event, located exactly on the end altitude.
    fn step<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        let limit_ns = self.next_boundary_ns - self.t_ns;
        let physics = &self.physics;
        let dynamics = |x: &State| physics.rates(x);
        let step = match self.stepper.step(&dynamics, self.t_ns, &self.x, &self.rates, limit_ns) {
            Ok(step) => step,
            Err(e) => {
                self.counters.rejected_steps += 1;
                self.finish(Status::Failed(e.into()), observer);
                return;
            }
        };
        let mut duration_ns = step.duration_ns;
        let mut duration_s = step.duration_s;
        let mut next = step.state;
        self.counters.steps += 1;
        self.counters.rejected_steps += step.rejected;
        self.counters.rhs_evaluations += step.rhs_evaluations;

        let end_altitude_m = self.scenario.end.parachute_altitude_m;
        let crossed = next.altitude_m <= end_altitude_m;
        if crossed {
            let stepper = &self.stepper;
            let (x0, f0) = (self.x, self.rates);
            let crossing = locate_crossing(
                duration_ns,
                x0.altitude_m - end_altitude_m,
                next,
                next.altitude_m - end_altitude_m,
                |x: &State| x.altitude_m - end_altitude_m,
                |tau_ns| stepper.advance_exact(&dynamics, &x0, &f0, tau_ns),
                CROSSING_TOLERANCE_M,
            );
            duration_ns = crossing.duration_ns;
            duration_s = seconds(duration_ns);
            next = crossing.state;
            self.counters.rhs_evaluations += crossing.rhs_evaluations;
        }

        self.account_step(duration_ns, duration_s);
        self.t_ns += duration_ns;
        self.x = next;
        self.last_step_ns = duration_ns;
        if !next.is_finite() {
            self.finish(Status::Failed(SimError::NonFinite { time_s: self.time_s(), state: next }), observer);
            return;
        }
        self.refresh_rates();
        self.update_stats(observer);
        let (low_m, high_m) = self.atmosphere_range_m;
        if !crossed && !(low_m..=high_m).contains(&next.altitude_m) {
            let error = SimError::OutsideAtmosphere {
                time_s: self.time_s(),
                altitude_m: next.altitude_m,
                low_m,
                high_m,
            };
            self.finish(Status::Failed(error), observer);
            return;
        }
        if crossed {
            let reason = if end_altitude_m > 0.0 { EndReason::Parachute } else { EndReason::Ground };
            self.finish(Status::Ended(reason), observer);
            return;
        }
        if self.t_ns >= self.scenario.end.max_time_ns {
            self.finish(Status::Ended(EndReason::TimeLimit), observer);
            return;
        }
        if self.t_ns == self.next_boundary_ns {
            self.process_instant(observer);
            self.settle_instant(observer);
        } else if self.physics.thrusters.mode == ThrusterMode::Ideal {
            self.emit_edges(observer);
        }
        if self.t_ns >= self.next_sample_ns {
            self.emit_sample(observer);
        }
    }

    /// Jet tallies and the averaged prediction over a step from `x`.
    #[inline]
    fn account_step(&mut self, duration_ns: i64, duration_s: f64) {
        match self.physics.thrusters.mode {
            ThrusterMode::Pulse => {
                let thrusters = self.physics.thrusters;
                self.jets.accumulate(duration_ns, |jet| thrusters.thrust_n(jet));
            }
            ThrusterMode::Ideal => self.account_ideal_step(duration_ns, duration_s),
        }
        let [alpha_decay, omega_decay] = self.averaged_decay_per_s;
        self.averaged.alpha_rad *= 1.0 - alpha_decay * duration_s;
        self.averaged.omega_x_rad_s *= 1.0 - omega_decay * duration_s;
    }

    /// Ideal mode: the continuous law's torque at the step start, as jet on-time and
    /// equivalent thrust impulse (|M|/l_arm · h).
    #[inline]
    fn account_ideal_step(&mut self, duration_ns: i64, duration_s: f64) {
        let [roll_inverse_arm, transverse_inverse_arm] = self.physics.inverse_arms_per_m;
        let channels = [
            (self.applied.roll_n_m, roll_inverse_arm, JetId::RollPlus, JetId::RollMinus),
            (
                self.applied.transverse_n_m,
                transverse_inverse_arm,
                JetId::TransversePlus,
                JetId::TransverseMinus,
            ),
        ];
        for (torque_n_m, inverse_arm_per_m, plus, minus) in channels {
            if torque_n_m == 0.0 {
                continue;
            }
            let jet = self.jets.get_mut(if torque_n_m > 0.0 { plus } else { minus });
            jet.on_ns += duration_ns;
            jet.impulse_n_s += torque_n_m.abs() * inverse_arm_per_m * duration_s;
        }
    }

    /// f(x), the environment and the control at the current state with the control now in
    /// force (one right-hand-side evaluation, reused as f(x0) by the next step).
    #[inline(always)]
    fn refresh_rates(&mut self) {
        self.env = self.physics.model.environment(&self.x);
        let control = self.physics.control_at(&self.x, &self.env);
        self.rates = self.physics.model.rates(&self.x, &self.env, control.rates);
        self.applied = control.applied;
        self.counters.rhs_evaluations += 1;
        if self.physics.thrusters.mode == ThrusterMode::Ideal {
            self.commanded = control.commanded;
        }
    }

    /// Everything due at the current tick, in the order of MODEL.md section 7: pulses that
    /// end, scheduled events, then the law is sampled, then jets start.
    fn process_instant<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.jets.expire_pulses(self.t_ns);
        while let Some(event) = self.scenario.events.get(self.next_event).filter(|e| e.at_ns <= self.t_ns) {
            let action = event.action.clone();
            self.next_event += 1;
            self.apply_event(&action, observer);
        }
        if self.physics.thrusters.mode == ThrusterMode::Pulse && self.t_ns >= self.next_period_ns {
            if self.physics.mode == ControlMode::Bellman {
                self.sample_law_and_fire(observer);
            }
            let period_ns = self.scenario.control.period_ns;
            self.next_period_ns = crate::integrate::next_grid_point(self.t_ns, period_ns);
        }
    }

    /// After an instant's changes: jet edges, the torque now acting, f(x), next boundary.
    fn settle_instant<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.physics.jet_torque = self.physics.torque_of(&self.jets);
        self.refresh_rates();
        self.emit_edges(observer);
        self.next_boundary_ns = self.compute_next_boundary();
    }

    /// Reports the jets whose on/off state changed since the last report.
    fn emit_edges<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        let now = self.on_mask();
        if now == self.reported_on {
            return;
        }
        for jet in JetId::ALL {
            let i = jet.index();
            if now[i] != self.reported_on[i] {
                observer.jet_edge(&JetEdge { t_ns: self.t_ns, jet, on: now[i] });
            }
        }
        self.reported_on = now;
    }

    fn compute_next_boundary(&self) -> i64 {
        let mut next = self.scenario.end.max_time_ns;
        if self.physics.thrusters.mode == ThrusterMode::Pulse {
            next = next.min(self.next_period_ns);
        }
        if let Some(edge) = self.jets.next_edge_ns() {
            next = next.min(edge);
        }
        if let Some(event) = self.scenario.events.get(self.next_event) {
            next = next.min(event.at_ns);
        }
        next.max(self.t_ns + 1)
    }

    /// Pulse mode, at a period start: the law's demand, modulated per channel.
    fn sample_law_and_fire<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.commanded = self.physics.demand(&self.x, &self.env);
        let thrusters = self.physics.thrusters;
        for channel in Channel::ALL {
            let jets = &self.jets;
            let availability = |polarity: Polarity| match jets.get(channel.jet(polarity)).fault {
                JetFault::Nominal => JetAvailability::Available,
                JetFault::FailedOff => JetAvailability::Failed,
                JetFault::StuckOn => JetAvailability::AlreadyOn,
            };
            let plan = self.pulse[channel.index()].plan(
                self.commanded.get(channel),
                self.scenario.control.period_ns,
                thrusters.pair(channel).authority_n_m(),
                thrusters.min_on_ns,
                availability,
            );
            if let Some(plan) = plan {
                let jet = channel.jet(plan.polarity);
                if self.jets.start_pulse(jet, self.t_ns, plan.on_ns) {
                    let thrust_n = thrusters.thrust_n(jet);
                    observer.firing(&Firing {
                        t_ns: self.t_ns,
                        jet,
                        duration_ns: Some(plan.on_ns),
                        thrust_n,
                    });
                }
            }
        }
    }

    fn apply_event<O: Observer + ?Sized>(&mut self, action: &EventAction, observer: &mut O) {
        let command = match action {
            EventAction::FailOff(jet) => Command::SetJetFault { jet: *jet, fault: JetFault::FailedOff },
            EventAction::StuckOn(jet) => Command::SetJetFault { jet: *jet, fault: JetFault::StuckOn },
            EventAction::Restore(jet) => Command::SetJetFault { jet: *jet, fault: JetFault::Nominal },
            EventAction::ControlOff => Command::SetControl(ControlMode::Off),
            EventAction::ControlOn => Command::SetControl(ControlMode::Bellman),
            EventAction::Set { key, value } => Command::Set { key: key.clone(), value: value.clone() },
        };
        let level = match action {
            EventAction::FailOff(_) | EventAction::StuckOn(_) => Level::Warning,
            _ => Level::Info,
        };
        match self.execute(&command, observer) {
            Ok(()) => self.log(observer, level, format!("event: {}", command.describe())),
            Err(e) => {
                self.log(observer, Level::Error, format!("event `{}` refused: {e}", command.describe()))
            }
        }
    }

    /// Carries out a command (shared by scheduled events and the operator).
    fn execute<O: Observer + ?Sized>(
        &mut self,
        command: &Command,
        observer: &mut O,
    ) -> Result<(), CommandError> {
        match command {
            Command::SetJetFault { jet, fault } => {
                let was_on = self.jets.get(*jet).is_on();
                self.jets.set_fault(*jet, *fault);
                self.physics.faults[jet.index()] = *fault;
                if *fault == JetFault::StuckOn && !was_on {
                    let thrust_n = self.physics.thrusters.thrust_n(*jet);
                    observer.firing(&Firing { t_ns: self.t_ns, jet: *jet, duration_ns: None, thrust_n });
                }
            }
            Command::SetControl(mode) => {
                if *mode != self.physics.mode {
                    self.pulse.iter_mut().for_each(PulseChannel::reset_remainder);
                    if *mode != ControlMode::Bellman {
                        self.commanded = Torque::default();
                    }
                    self.physics.mode = *mode;
                    self.refresh_decay_rates();
                }
            }
            Command::Set { key, value } => {
                let updated = self
                    .scenario
                    .with_set(key, value.clone())
                    .map_err(|e| CommandError::Invalid(e.to_string()))?;
                self.adopt(updated);
            }
            Command::Fire { jet, duration_ns } => {
                if self.physics.mode != ControlMode::Manual
                    || self.physics.thrusters.mode != ThrusterMode::Pulse
                {
                    return Err(CommandError::NotManual);
                }
                if *duration_ns < 1 {
                    return Err(CommandError::EmptyPulse);
                }
                if self.jets.start_pulse(*jet, self.t_ns, *duration_ns) {
                    let thrust_n = self.physics.thrusters.thrust_n(*jet);
                    observer.firing(&Firing {
                        t_ns: self.t_ns,
                        jet: *jet,
                        duration_ns: Some(*duration_ns),
                        thrust_n,
                    });
                } else {
                    self.log(
                        observer,
                        Level::Warning,
                        format!("jet {jet} is {} and did not fire", self.jets.get(*jet).fault.name()),
                    );
                }
            }
            Command::Mark { .. } => {}
        }
        Ok(())
    }

    /// Takes over a changed scenario mid-run, keeping state, jets and tallies.
    fn adopt(&mut self, updated: Scenario) {
        let mode = self.physics.mode;
        let faults = self.physics.faults;
        self.physics = Physics::new(&updated, mode);
        self.physics.faults = faults;
        self.refresh_decay_rates();
        if updated.integrator != self.scenario.integrator {
            let proposed_ns = match &self.stepper {
                Stepper::Variable(v) => Some(v.proposed_ns),
                _ => None,
            };
            self.stepper = updated.integrator.stepper();
            if let (Stepper::Variable(v), Some(p)) = (&mut self.stepper, proposed_ns) {
                v.proposed_ns = p.clamp(v.min_step_ns, v.max_step_ns);
            }
        }
        if updated.control.period_ns != self.scenario.control.period_ns {
            self.next_period_ns = crate::integrate::next_grid_point(self.t_ns, updated.control.period_ns);
        }
        self.stats.alpha.threshold = updated.criteria.settle_alpha_rad;
        self.stats.omega_x.threshold = updated.criteria.settle_omega_x_rad_s;
        let _ = std::mem::replace(&mut self.scenario, updated);
    }

    fn on_mask(&self) -> [bool; 4] {
        match self.physics.thrusters.mode {
            ThrusterMode::Pulse => self.jets.on_mask(),
            ThrusterMode::Ideal => {
                // The jets the continuous law is using, in JetId order.
                let Torque { roll_n_m: roll, transverse_n_m: transverse } = self.applied;
                [roll > 0.0, roll < 0.0, transverse > 0.0, transverse < 0.0]
            }
        }
    }

    /// Peaks, thresholds and the averaging assumptions at the current state.
    /// Peaks, thresholds and the averaging assumptions at the current state. Inlined into
    /// the step: a call here would spill the whole floating-point state around it; the
    /// rare first violations are reported out of line.
    #[inline(always)]
    fn update_stats<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        let t = self.t_ns;
        let env = self.env;
        let s = &mut self.stats;
        s.dynamic_pressure_pa.update(t, env.dynamic_pressure_pa);
        s.deceleration_g.update(t, env.drag_accel_m_s2 * (1.0 / STANDARD_GRAVITY_M_S2));
        s.k_alpha.update(t, env.k_alpha);
        s.k_omega.update(t, env.k_omega);
        s.alpha.update(t, self.x.alpha_rad);
        s.omega_x.update(t, self.x.roll_rate_rad_s);
        if s.k_alpha_bound_exceeded_ns.is_none() && env.k_alpha > self.scenario.k_alpha_bound {
            self.report_k_alpha_bound(observer);
        }
        if self.stats.phase_rate_too_slow_ns.is_none() && self.phase_rate_too_slow() {
            self.report_slow_phase(observer);
        }
        if self.stats.model_branch_left_ns.is_none()
            && (self.x.roll_rate_rad_s <= 0.0 || self.x.alpha_rad < 0.0)
        {
            self.report_branch_left(observer);
        }
    }

    #[cold]
    #[inline(never)]
    fn report_k_alpha_bound<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.stats.k_alpha_bound_exceeded_ns = Some(self.t_ns);
        let text = format!(
            "averaging assumption violated: k_alpha = {:.3} exceeds its bound {}",
            self.env.k_alpha, self.scenario.k_alpha_bound
        );
        self.log(observer, Level::Warning, text);
    }

    #[cold]
    #[inline(never)]
    fn report_slow_phase<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.stats.phase_rate_too_slow_ns = Some(self.t_ns);
        let text = format!(
            "averaging assumption violated: phase rate {:.4} rad/s is below eps*K = {:.4} rad/s",
            self.physics.model.phase_rate_rad_s(&self.x).abs(),
            self.decay_rate_limit_rad_s
        );
        self.log(observer, Level::Warning, text);
    }

    #[cold]
    #[inline(never)]
    fn report_branch_left<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.stats.model_branch_left_ns = Some(self.t_ns);
        let text = format!(
            "model branch left: omega_x = {:.4} rad/s, alpha = {:.4} rad (equations (1) are for omega_x > 0, alpha >= 0)",
            self.x.roll_rate_rad_s, self.x.alpha_rad
        );
        self.log(observer, Level::Warning, text);
    }

    fn compute_averaged_decay(physics: &Physics) -> [f64; 2] {
        let (k_alpha, k_omega) = physics.active_gains();
        [physics.model.epsilon * k_alpha, physics.model.epsilon * k_omega]
    }

    /// Re-derives the cached decay rates after the law or its parameters changed.
    fn refresh_decay_rates(&mut self) {
        self.decay_rate_limit_rad_s = Self::compute_decay_rate_limit(&self.physics);
        self.averaged_decay_per_s = Self::compute_averaged_decay(&self.physics);
    }

    /// ε·max(K_α, K_ω) while the law is in command: the controlled decay rate the phase
    /// must outrun for averaging to hold.
    fn compute_decay_rate_limit(physics: &Physics) -> f64 {
        let (k_alpha, k_omega) = physics.active_gains();
        physics.model.epsilon * k_alpha.max(k_omega)
    }

    #[inline]
    fn phase_rate_too_slow(&self) -> bool {
        let limit = self.decay_rate_limit_rad_s;
        limit > 0.0 && self.physics.model.phase_rate_rad_s(&self.x).abs() < limit
    }

    /// Whether either averaging assumption fails at the current state.
    pub fn averaging_violated(&self) -> bool {
        self.env.k_alpha > self.scenario.k_alpha_bound || self.phase_rate_too_slow()
    }

    fn current_sample(&self) -> Sample {
        let applied = self.applied;
        Sample {
            step: self.counters.steps,
            t_ns: self.t_ns,
            state: self.x,
            env: self.env,
            phase_rate_rad_s: self.physics.model.phase_rate_rad_s(&self.x),
            alpha_avg_rad: self.averaged.alpha_rad,
            omega_x_avg_rad_s: self.averaged.omega_x_rad_s,
            jets_on: self.on_mask(),
            commanded: self.commanded,
            applied,
            propellant_kg: self.propellant_kg(),
            last_step_s: seconds(self.last_step_ns),
            averaging_violated: self.averaging_violated(),
            mach: self.physics.model.mach(&self.x),
            k_alpha_bound: self.scenario.k_alpha_bound,
            decay_limit_rad_s: self.decay_rate_limit_rad_s,
        }
    }

    /// The sample at the current tick (for drivers that draw the present state).
    pub fn sample_now(&self) -> Sample {
        self.current_sample()
    }

    fn emit_sample<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        if self.last_sample_ns == Some(self.t_ns) {
            return;
        }
        observer.sample(&self.current_sample());
        self.last_sample_ns = Some(self.t_ns);
        let every = self.scenario.sample_every_ns;
        self.next_sample_ns =
            if every == 0 { self.t_ns + 1 } else { crate::integrate::next_grid_point(self.t_ns, every) };
    }

    /// Propellant used by one jet (kg): its impulse over Isp·g_E.
    pub fn propellant_kg_of(&self, jet: JetId) -> f64 {
        self.jets.get(jet).impulse_n_s / (self.physics.thrusters.isp_s * STANDARD_GRAVITY_M_S2)
    }

    pub fn propellant_kg(&self) -> f64 {
        JetId::ALL.iter().map(|&jet| self.propellant_kg_of(jet)).sum()
    }

    fn finish<O: Observer + ?Sized>(&mut self, status: Status, observer: &mut O) {
        self.status = status.clone();
        match &status {
            Status::Ended(reason) => {
                let text = format!(
                    "{} at t = {:.3} s, H = {:.1} m",
                    reason.describe(),
                    self.time_s(),
                    self.x.altitude_m
                );
                self.log(observer, Level::Info, text);
            }
            Status::Failed(error) => self.log(observer, Level::Error, format!("run failed: {error}")),
            Status::Running => {}
        }
        let summary = self.summary();
        let verdict = if summary.criteria_met { "criteria met" } else { "criteria not met" };
        let details: Vec<String> = summary.criteria.iter().map(Criterion::describe).collect();
        let level = if summary.criteria_met { Level::Info } else { Level::Warning };
        self.log(observer, level, format!("{verdict}: {}", details.join(", ")));
        self.emit_sample(observer);
    }

    fn log<O: Observer + ?Sized>(&mut self, observer: &mut O, level: Level, text: String) {
        observer.log(&LogEntry { t_ns: self.t_ns, level, text });
    }
}

#[cfg(test)]
mod tests;
