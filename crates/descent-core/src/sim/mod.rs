//! `Sim`: the state, the integer nanosecond clock and the command journal; the only place
//! that sequences a step. Every driver (headless, TUI, campaign, replay) calls
//! [`Sim::advance_to`] and [`Sim::apply`], so they all produce the same samples.

mod alarms;
mod any;
mod command;
mod end;
mod external;
pub mod go_no_go;
mod law_state;
mod malfunctions;
mod memory;
mod observer;
pub mod replay;
pub mod score;
pub mod stats;
mod summary;
mod summary_text;

pub use alarms::{Alarm, AlarmChange, AlarmClass, AlarmKind, Alarms};
pub use any::AnySim;
pub use command::{Command, CommandError};
pub use end::{EndReason, RunEnd};
pub use go_no_go::{Call, GoNoGo};
pub use memory::MemoryRecorder;
pub use observer::{Firing, JetEdge, Level, LogEntry, MalfunctionStart, Observer, Sample};
pub use replay::{Expected, ReplayError, Replayer};
pub use score::Score;
pub use summary::{Criterion, Summary};
pub use summary_text::NO_GAINS;

use crate::config::{EventAction, Reconfigurable};
use crate::control::pulse::JetAvailability;
use crate::control::{
    Channel, ControlMode, JetBank, JetFault, JetId, Polarity, PulseChannel, ThrusterMode, Torque,
};
use crate::integrate::{Dynamics, OdeState, Stepper, locate_crossing, seconds};
use crate::malfunction::{FaultAction, SensorBias, Truth};
use crate::model::{Environment, STANDARD_GRAVITY_M_S2, State};
use crate::motion::{AttitudeModel, Physics, rates_at};
use stats::{Stats, Threshold};

/// How often the deploy predictions are reviewed (sim time).
pub const PREDICTION_EVERY_NS: i64 = 1_000_000_000;

/// How close to the end altitude the final state must land (docs/model.md section 8).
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
    /// The step crossed the end altitude too fast for the crossing to be located (a state
    /// far outside what the model describes).
    #[error("the end altitude could not be located: the step ended at H = {altitude_m} m (t = {time_s} s)")]
    Crossing { time_s: f64, altitude_m: f64 },
    /// An output the flight writes to failed (a full disk): the flight stops there.
    #[error("an output failed at t = {time_s} s: {message}")]
    Output { time_s: f64, message: String },
    /// The external law failed and `--law-fault abort` ends the flight there.
    #[error("the external law failed at t = {time_s} s: {reason}")]
    LawFault { time_s: f64, reason: String },
    /// A journal being replayed could not go on (a command its flight refuses).
    #[error("the journal does not replay at t = {time_s} s: {message}")]
    Replay { time_s: f64, message: String },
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

/// The averaged closed loop of docs/model.md section 9 over the steps actually taken:
/// x_avg ← x_avg·(1 − ε·K·h), K = 0 while the law is not in command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Averaged {
    pub alpha_rad: f64,
    pub omega_x_rad_s: f64,
}

/// A descent in progress: the motion of model `M` (compiled once per model), of the scenario
/// `S` (its checked values and how a `set` changes them).
pub struct Sim<M: AttitudeModel, S: Reconfigurable> {
    scenario: S,
    physics: Physics,
    stepper: Stepper,
    t_ns: i64,
    /// The model's constants.
    motion: M,
    /// The model's whole state.
    xm: M::State,
    /// What the law and the summary see of it (V, γ, H, ω_x, α, θ).
    x: State,
    /// Environment and rates at `xm` with the control now in force: f(x) for the next step.
    env: Environment,
    rates: M::State,
    pulse: [PulseChannel; 2],
    /// The law's last demand (pulse mode: sampled at the period start).
    commanded: Torque,
    /// The torque acting at `x`.
    applied: Torque,
    /// Altitudes the atmosphere model covers.
    atmosphere_range_m: (f64, f64),
    /// ε·max(K) of the law in command (0 when none is, None for a law without gains),
    /// kept in step with `physics`.
    decay_rate_limit_rad_s: Option<f64>,
    /// ε·K_α, ε·K_ω of the law in command (0 when none is): the averaged loop's decay;
    /// None once a law without gains has commanded.
    averaged_decay_per_s: Option<[f64; 2]>,
    /// The jets' on/off state last reported as edges.
    reported_on: u8,
    next_period_ns: i64,
    next_event: usize,
    next_boundary_ns: i64,
    next_sample_ns: i64,
    last_sample_ns: Option<i64>,
    last_step_ns: i64,
    /// The averaged prediction; None once a law without linear gains has commanded.
    averaged: Option<Averaged>,
    stats: Stats,
    counters: Counters,
    status: Status,
    started: bool,
    journal: Vec<JournalEntry>,
    /// The external law, when one flies (see `sim::external`).
    law: law_state::ExternalLaw,
    /// Which of the flight's malfunctions have started.
    malfunctions: malfunctions::Progress,
    /// What the sensors add to the truth (malfunctions' biases).
    sensor_bias: SensorBias,
    /// One bit per jet a malfunction broke for good: the operator cannot restore it.
    locked_jets: u8,
    /// Caution and warning.
    alarms: Alarms,
    /// When the deploy predictions are next reviewed.
    next_prediction_ns: i64,
    /// The deploy go/no-go call.
    go_no_go: GoNoGo,
    /// Each procedure's progress, in the config's order.
    procedures: Vec<crate::procedure::Progress>,
    /// `advance_to` stops at the step that asks for the call (a console waiting for it).
    stops_at_call: bool,
}

impl<M: AttitudeModel, S: Reconfigurable> Sim<M, S> {
    /// A run at the entry state; nothing happens until the first `advance_to` or `apply`.
    pub fn new(scenario: S) -> Self {
        let config = scenario.config();
        let physics = Physics::new(&config.model, &config.thrusters, &config.control, config.control.mode);
        let decay_rate_limit_rad_s = Self::compute_decay_rate_limit(&physics);
        let averaged_decay_per_s = Self::compute_averaged_decay(&physics);
        let motion = M::new(&config.model, &config.attitude);
        let xm = motion.entry_state(&physics.model, &config.entry);
        let x = motion.view(&xm, &config.entry);
        let env = motion.environment(&physics.model, &xm);
        let stats = Stats {
            alpha: Threshold::new(config.criteria.settle_alpha_rad),
            omega_x: Threshold::new(config.criteria.settle_omega_x_rad_s),
            ..Stats::default()
        };
        Self {
            stepper: config.integrator.stepper(),
            physics,
            t_ns: 0,
            motion,
            xm,
            x,
            env,
            rates: M::State::default(),
            pulse: [PulseChannel::default(); 2],
            commanded: Torque::default(),
            applied: Torque::default(),
            atmosphere_range_m: config.model.atmosphere.valid_range_m(),
            decay_rate_limit_rad_s,
            averaged_decay_per_s,
            reported_on: 0,
            next_period_ns: 0,
            next_event: 0,
            next_boundary_ns: 0,
            next_sample_ns: 0,
            last_sample_ns: None,
            last_step_ns: 0,
            averaged: averaged_decay_per_s
                .map(|_| Averaged { alpha_rad: x.alpha_rad, omega_x_rad_s: x.roll_rate_rad_s }),
            stats,
            counters: Counters::default(),
            status: Status::Running,
            started: false,
            journal: Vec::new(),
            law: law_state::ExternalLaw::default(),
            malfunctions: malfunctions::Progress::new(&config.malfunctions),
            sensor_bias: SensorBias::default(),
            locked_jets: 0,
            alarms: Alarms::default(),
            next_prediction_ns: 0,
            go_no_go: GoNoGo::default(),
            procedures: config.procedures.iter().map(crate::procedure::Progress::new).collect(),
            stops_at_call: false,
            scenario,
        }
    }

    /// The scenario as it stands (after any `set`).
    pub fn scenario(&self) -> &S {
        &self.scenario
    }

    /// Its checked values.
    pub fn config(&self) -> &crate::config::Config {
        self.scenario.config()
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
    /// The attitude model's own state (the whole vector it integrates).
    pub fn model_state(&self) -> &M::State {
        &self.xm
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
        &self.physics.jets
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
    pub fn averaged(&self) -> Option<Averaged> {
        self.averaged
    }
    pub fn counters(&self) -> Counters {
        self.counters
    }
    /// The slowly varying amplitude of α now (see [`AttitudeModel::alpha_envelope_rad`]).
    pub fn alpha_envelope_rad(&self) -> f64 {
        self.motion.alpha_envelope_rad(&self.xm, &self.env, &self.x)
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
    pub fn alarms(&self) -> &Alarms {
        &self.alarms
    }

    /// Each procedure's progress, in the order of `config().procedures`.
    pub fn procedures(&self) -> &[crate::procedure::Progress] {
        &self.procedures
    }

    /// The deploy go/no-go call: when it was asked for, and the answer.
    pub fn go_no_go(&self) -> &GoNoGo {
        &self.go_no_go
    }

    /// Whether `advance_to` stops early at the step that asks for the go/no-go call, for a
    /// driver that waits for the operator's answer there.
    pub fn stop_at_call(&mut self, stop: bool) {
        self.stops_at_call = stop;
    }

    /// Advances by whole steps until the clock reaches `target_ns` (the last step may end
    /// past it: frame times never shape the steps) or the run ends; or, when told to stop
    /// there, until the step that asks for the go/no-go call.
    pub fn advance_to<O: Observer + ?Sized>(&mut self, target_ns: i64, observer: &mut O) -> &Status {
        self.ensure_started(observer);
        while self.status == Status::Running && self.t_ns < target_ns {
            self.step(observer);
            if self.stops_at_call && self.go_no_go.awaits_at(self.t_ns) {
                break;
            }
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
        if let Command::SetJetFault { jet, fault: JetFault::Nominal } = command
            && self.locked_jets & 1 << jet.index() != 0
        {
            return Err(CommandError::NotRecoverable);
        }
        self.execute(&command, observer)?;
        self.log(observer, Level::Info, format!("operator: {}", command.describe()));
        observer.command(self.t_ns, &command);
        self.journal.push(JournalEntry { t_ns: self.t_ns, command });
        self.settle_instant(observer);
        Ok(())
    }

    /// Ends the run where it stands because a signal (Ctrl-C, SIGTERM…) asked.
    pub fn interrupt<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.end_early(EndReason::Interrupted, observer);
    }

    /// Ends the run where it stands because the operator quit.
    pub fn quit<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.end_early(EndReason::Quit, observer);
    }

    fn end_early<O: Observer + ?Sized>(&mut self, reason: EndReason, observer: &mut O) {
        self.ensure_started(observer);
        if self.status == Status::Running {
            self.finish(Status::Ended(reason), observer);
        }
    }

    /// Ends the run as failed because an output it writes to failed (the driver's call:
    /// the simulation itself does no I/O).
    pub fn fail_output<O: Observer + ?Sized>(&mut self, message: String, observer: &mut O) {
        self.ensure_started(observer);
        if self.status == Status::Running {
            let error = SimError::Output { time_s: self.time_s(), message };
            self.finish(Status::Failed(error), observer);
        }
    }

    /// Ends the run as failed because the journal it replays cannot go on (the driver's
    /// call: the journal is the driver's).
    pub fn fail_replay<O: Observer + ?Sized>(&mut self, message: String, observer: &mut O) {
        self.ensure_started(observer);
        if self.status == Status::Running {
            let error = SimError::Replay { time_s: self.time_s(), message };
            self.finish(Status::Failed(error), observer);
        }
    }

    // ----- sequencing -----

    fn ensure_started<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        if self.started {
            return;
        }
        self.started = true;
        self.log(observer, Level::Info, format!("scenario `{}` loaded", self.scenario.config().name));
        self.process_instant(observer);
        self.settle_instant(observer);
        self.update_stats(observer);
        self.review_go_no_go();
        self.review_predictions(observer);
        self.emit_sample(observer);
    }

    /// One step of the model: bounded by the next event, located exactly on the end
    /// altitude; what the law sees follows from the model's state.
    fn step<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        let limit_ns = self.next_boundary_ns - self.t_ns;
        let end_altitude_m = self.scenario.config().end.parachute_altitude_m;
        let (physics, motion) = (&self.physics, &self.motion);
        let dynamics = |x: &M::State| rates_at(motion, physics, x);
        let gap = |x: &M::State| motion.altitude_m(x) - end_altitude_m;
        let step = step_to_end(
            &mut self.stepper,
            &mut self.counters,
            &dynamics,
            self.t_ns,
            &self.xm,
            &self.rates,
            limit_ns,
            gap,
        );
        match step {
            Ok(s) => {
                self.xm = s.state;
                let view = self.motion.view(&self.xm, &self.x);
                self.conclude_step(s.duration_ns, s.duration_s, view, s.crossed, observer);
            }
            Err(e) => self.finish(Status::Failed(e.into()), observer),
        }
    }

    /// The rest of a step once its end state `next` is known: tallies, f(x) there (by
    /// the model's refresh), statistics, the end of the run, and what is due at the new tick.
    #[inline(always)]
    fn conclude_step<O: Observer + ?Sized>(
        &mut self,
        duration_ns: i64,
        duration_s: f64,
        next: State,
        crossed: bool,
        observer: &mut O,
    ) {
        let end_altitude_m = self.scenario.config().end.parachute_altitude_m;
        self.account_step(duration_ns, duration_s);
        self.t_ns += duration_ns;
        self.x = next;
        self.last_step_ns = duration_ns;
        let located = (next.altitude_m - end_altitude_m).abs() <= CROSSING_TOLERANCE_M;
        if crossed && !located {
            let error = SimError::Crossing { time_s: self.time_s(), altitude_m: next.altitude_m };
            self.finish(Status::Failed(error), observer);
            return;
        }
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
        if self.t_ns >= self.scenario.config().end.max_time_ns {
            self.finish(Status::Ended(EndReason::TimeLimit), observer);
            return;
        }
        if self.t_ns == self.next_boundary_ns {
            self.process_instant(observer);
            self.settle_instant(observer);
        } else if self.physics.thrusters.mode == ThrusterMode::Ideal {
            self.emit_edges(observer);
        }
        if self.malfunctions.conditions_pending {
            self.start_conditional_malfunctions(observer);
        }
        self.review_go_no_go();
        if self.t_ns >= self.next_prediction_ns {
            self.review_predictions(observer);
        }
        if self.t_ns >= self.next_sample_ns {
            self.emit_sample(observer);
        }
    }

    /// Jet tallies and the averaged prediction over a step from `x`.
    #[inline(always)]
    fn account_step(&mut self, duration_ns: i64, duration_s: f64) {
        match self.physics.thrusters.mode {
            ThrusterMode::Pulse => {
                let thrusters = self.physics.thrusters;
                self.physics.jets.accumulate(duration_ns, |jet| thrusters.thrust_n(jet));
            }
            ThrusterMode::Ideal => self.account_ideal_step(duration_ns, duration_s),
        }
        if let (Some(averaged), Some([alpha_decay, omega_decay])) =
            (&mut self.averaged, self.averaged_decay_per_s)
        {
            averaged.alpha_rad *= 1.0 - alpha_decay * duration_s;
            averaged.omega_x_rad_s *= 1.0 - omega_decay * duration_s;
        }
    }

    /// Ideal mode: the continuous law's torque at the step start, as jet on-time and
    /// equivalent thrust impulse (|M|/l_arm · h).
    #[inline(always)]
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
            let jet = self.physics.jets.get_mut(if torque_n_m > 0.0 { plus } else { minus });
            jet.on_ns += duration_ns;
            jet.impulse_n_s += torque_n_m.abs() * inverse_arm_per_m * duration_s;
        }
    }

    /// f(x), the environment and the control at the current state with the control now in
    /// force (one right-hand-side evaluation, reused as f(x0) by the next step).
    #[inline(always)]
    fn refresh_rates(&mut self) {
        self.env = self.motion.environment(&self.physics.model, &self.xm);
        let ideal = self.physics.thrusters.mode == ThrusterMode::Ideal;
        if ideal && self.physics.law_has_memory() {
            // Ideal jets: a law's memory moves at accepted step ends (and instants) only.
            self.physics.sample_law(&self.x, &self.env);
        }
        let control = self.motion.control_at(&self.physics, &self.xm, &self.env);
        self.rates = self.motion.rates(&self.physics, &self.xm, &self.env, &control);
        self.applied = control.applied;
        self.counters.rhs_evaluations += 1;
        if ideal {
            self.commanded = control.commanded;
        }
    }

    /// Everything due at the current tick, in the order of docs/model.md section 7: pulses that
    /// end, scheduled events, the environment refreshed if an event applied, then the law is
    /// sampled, then jets start.
    fn process_instant<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.physics.jets.expire_pulses(self.t_ns);
        // Decided before the events: a `set` of `control.period_s` moves the next period start
        // past now, but the sample due now is still taken (with the new period).
        let period_due = self.t_ns >= self.next_period_ns;
        let mut applied = false;
        while let Some(event) =
            self.scenario.config().events.get(self.next_event).filter(|e| e.at_ns <= self.t_ns)
        {
            let action = event.action.clone();
            self.next_event += 1;
            self.apply_event(&action, observer);
            applied = true;
        }
        applied |= self.start_due_malfunctions(observer);
        if applied {
            // A `set` may have changed what the environment is made of (an inertia, an
            // aerodynamic coefficient): the law must not read the one from before it.
            self.env = self.environment_now();
        }
        let period_due = period_due || self.t_ns >= self.next_period_ns;
        if self.physics.thrusters.mode == ThrusterMode::Pulse && period_due {
            let period_ns = self.scenario.config().control.period_ns;
            self.next_period_ns = crate::integrate::next_grid_point(self.t_ns, period_ns);
            match self.physics.mode {
                ControlMode::Law(_) => {
                    let seen = self.sensed();
                    self.physics.sample_law(&seen, &self.env);
                    self.commanded = self.physics.demand(&seen, &self.env);
                    self.fire_commanded(observer);
                }
                ControlMode::External => {
                    if self.ask_external_law(observer) {
                        self.fire_commanded(observer);
                    }
                }
                ControlMode::Off | ControlMode::Manual => {}
            }
        }
    }

    /// The environment at the current state with the model now in force.
    fn environment_now(&self) -> Environment {
        self.motion.environment(&self.physics.model, &self.xm)
    }

    /// After an instant's changes: jet edges, the torque now acting, f(x), next boundary.
    fn settle_instant<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.physics.jet_torque = self.physics.torque_of_jets();
        self.refresh_rates();
        self.emit_edges(observer);
        self.next_boundary_ns = self.compute_next_boundary();
    }

    /// Reports the jets whose on/off state changed since the last report.
    #[inline(always)]
    fn emit_edges<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        let now = self.on_mask();
        if now != self.reported_on {
            self.report_edges(now, observer);
        }
    }

    #[cold]
    #[inline(never)]
    fn report_edges<O: Observer + ?Sized>(&mut self, now: u8, observer: &mut O) {
        for jet in JetId::ALL {
            let bit = 1 << jet.index();
            if now & bit != self.reported_on & bit {
                observer.jet_edge(&JetEdge { t_ns: self.t_ns, jet, on: now & bit != 0 });
            }
        }
        self.reported_on = now;
    }

    fn compute_next_boundary(&self) -> i64 {
        let mut next = self.scenario.config().end.max_time_ns;
        if self.physics.thrusters.mode == ThrusterMode::Pulse {
            next = next.min(self.next_period_ns);
        }
        if let Some(edge) = self.physics.jets.next_edge_ns() {
            next = next.min(edge);
        }
        if let Some(event) = self.scenario.config().events.get(self.next_event) {
            next = next.min(event.at_ns);
        }
        if let Some(due) = self.malfunctions.next_due_ns(&self.scenario.config().malfunctions) {
            next = next.min(due);
        }
        next.max(self.t_ns + 1)
    }

    /// Pulse mode, at a period start (the next one already set): the law's demand (in
    /// `commanded`) through the model's gate, modulated per channel over the period that
    /// starts now.
    fn fire_commanded<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        // T_c, except for the first period after a new `control.period_s` that starts off its
        // own grid: it ends at the grid's next point, and no pulse may outlast it.
        let period_ns = self.next_period_ns - self.t_ns;
        self.commanded.transverse_n_m =
            self.motion.gate_transverse(&self.xm, &self.env, self.commanded.transverse_n_m);
        let thrusters = self.physics.thrusters;
        for channel in Channel::ALL {
            let jets = &self.physics.jets;
            let availability = |polarity: Polarity| match jets.get(channel.jet(polarity)).fault {
                JetFault::Nominal => JetAvailability::Available,
                JetFault::FailedOff => JetAvailability::Failed,
                JetFault::StuckOn => JetAvailability::AlreadyOn,
            };
            let plan = self.pulse[channel.index()].plan(
                self.commanded.get(channel),
                period_ns,
                thrusters.pair(channel).authority_n_m(),
                thrusters.min_on_ns,
                availability,
            );
            if let Some(plan) = plan {
                let jet = channel.jet(plan.polarity);
                if self.physics.jets.start_pulse(jet, self.t_ns, plan.on_ns) {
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
            EventAction::ControlOn => Command::SetControl(self.scenario_law()),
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
                let was_on = self.physics.jets.get(*jet).is_on();
                self.physics.jets.set_fault(*jet, *fault);
                if *fault == JetFault::StuckOn && !was_on {
                    let thrust_n = self.physics.thrusters.thrust_n(*jet);
                    observer.firing(&Firing { t_ns: self.t_ns, jet: *jet, duration_ns: None, thrust_n });
                }
                self.review_jet_alarms(*jet, observer);
            }
            Command::GoNoGo(call) => {
                self.go_no_go.answer(self.t_ns, *call).map_err(CommandError::Invalid)?;
            }
            Command::CheckStep { procedure, step } => {
                let procedures = &self.scenario.config().procedures;
                crate::procedure::check_step(procedures, &mut self.procedures, procedure, *step, self.t_ns)
                    .map_err(CommandError::Invalid)?;
            }
            Command::Acknowledge => {
                for index in self.alarms.acknowledge_all(self.t_ns) {
                    observer.alarm(self.t_ns, &self.alarms.list()[index], AlarmChange::Acknowledged);
                }
            }
            Command::SetControl(mode) => {
                if *mode != self.physics.mode {
                    self.pulse.iter_mut().for_each(PulseChannel::reset_remainder);
                    if mode.law().is_none() {
                        self.commanded = Torque::default();
                    }
                    self.physics.set_mode(*mode, &self.scenario.config().control.law_values);
                    self.refresh_decay_rates();
                }
            }
            Command::Set { key, value } => {
                let updated =
                    self.scenario.with_set(key, value).map_err(|e| CommandError::Invalid(e.to_string()))?;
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
                if self.physics.jets.start_pulse(*jet, self.t_ns, *duration_ns) {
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
                        format!("jet {jet} is {} and did not fire", self.physics.jets.get(*jet).fault.name()),
                    );
                }
            }
            Command::Mark { .. } => {}
        }
        Ok(())
    }

    /// Takes over a changed scenario mid-run, keeping state, jets and tallies.
    fn adopt(&mut self, scenario: S) {
        let updated = scenario.config();
        // A new `control.law` takes command at this boundary; otherwise the mode stays.
        let mut mode = self.physics.mode;
        if updated.control.mode != self.scenario.config().control.mode {
            mode = updated.control.mode;
            if mode.law().is_none() {
                self.commanded = Torque::default();
            }
            self.pulse.iter_mut().for_each(PulseChannel::reset_remainder);
        }
        let fresh = Physics::new(&updated.model, &updated.thrusters, &updated.control, mode);
        let previous = std::mem::replace(&mut self.physics, fresh);
        self.physics.jets = previous.jets;
        self.physics.jet_torque = previous.jet_torque;
        self.physics.model.set_density_scale(previous.model.density_scale());
        self.physics.law.inherit(&previous.law);
        self.motion = M::new(&updated.model, &updated.attitude);
        self.refresh_decay_rates();
        if updated.integrator != self.scenario.config().integrator {
            self.stepper = self.stepper.succeeded_by(&updated.integrator);
        }
        if updated.control.period_ns != self.scenario.config().control.period_ns {
            self.next_period_ns = crate::integrate::next_grid_point(self.t_ns, updated.control.period_ns);
        }
        self.stats.alpha.threshold = updated.criteria.settle_alpha_rad;
        self.stats.omega_x.threshold = updated.criteria.settle_omega_x_rad_s;
        self.scenario = scenario;
    }

    /// The jets firing now, one bit per jet in [`JetId`] order.
    #[inline(always)]
    fn on_mask(&self) -> u8 {
        match self.physics.thrusters.mode {
            ThrusterMode::Pulse => self.physics.jets.on_mask(),
            ThrusterMode::Ideal => {
                // The jets the continuous law is using.
                let Torque { roll_n_m: roll, transverse_n_m: transverse } = self.applied;
                u8::from(roll > 0.0)
                    | u8::from(roll < 0.0) << 1
                    | u8::from(transverse > 0.0) << 2
                    | u8::from(transverse < 0.0) << 3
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
        s.alpha_recent.update(t, self.x.alpha_rad.abs());
        if s.k_alpha_bound_exceeded_ns.is_none() && env.k_alpha > self.scenario.config().k_alpha_bound {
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
        // Six digits: the first value past the bound is just past it (0.300011, not
        // 0.3000108434835058); the exact one is in the samples.
        let text = format!(
            "averaging assumption violated: k_alpha = {:.6} exceeds its bound {}",
            self.env.k_alpha,
            self.scenario.config().k_alpha_bound
        );
        self.log(observer, Level::Warning, text);
        self.raise_alarm(AlarmKind::KAlphaBound, "k_alpha above its bound".into(), observer);
    }

    #[cold]
    #[inline(never)]
    fn report_slow_phase<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.stats.phase_rate_too_slow_ns = Some(self.t_ns);
        let text = format!(
            "averaging assumption violated: phase rate {:.4} rad/s is below eps*K = {:.4} rad/s",
            self.physics.model.phase_rate_rad_s(&self.x).abs(),
            self.decay_rate_limit_rad_s.unwrap_or(0.0)
        );
        self.log(observer, Level::Warning, text);
        self.raise_alarm(AlarmKind::PhaseRateSlow, "phase rate below eps*K".into(), observer);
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
        self.raise_alarm(AlarmKind::BranchLeft, "model branch left".into(), observer);
    }

    fn compute_averaged_decay(physics: &Physics) -> Option<[f64; 2]> {
        let gains = physics.active_gains()?;
        Some([physics.model.epsilon * gains.k_alpha, physics.model.epsilon * gains.k_omega])
    }

    /// Re-derives the cached decay rates after the law or its parameters changed. A law
    /// without gains suspends the averaged prediction; when a law with gains is back in
    /// command, the prediction starts again from the state at that instant.
    fn refresh_decay_rates(&mut self) {
        self.decay_rate_limit_rad_s = Self::compute_decay_rate_limit(&self.physics);
        self.averaged_decay_per_s = Self::compute_averaged_decay(&self.physics);
        match (self.averaged_decay_per_s, &self.averaged) {
            (None, _) => self.averaged = None,
            (Some(_), None) => {
                self.averaged =
                    Some(Averaged { alpha_rad: self.x.alpha_rad, omega_x_rad_s: self.x.roll_rate_rad_s })
            }
            (Some(_), Some(_)) => {}
        }
    }

    /// ε·max(K_α, K_ω) while a law is in command: the controlled decay rate the phase
    /// must outrun for averaging to hold.
    fn compute_decay_rate_limit(physics: &Physics) -> Option<f64> {
        let gains = physics.active_gains()?;
        Some(physics.model.epsilon * gains.k_alpha.max(gains.k_omega))
    }

    /// The law the scenario names, which a `control_on` event restores (the paper's law
    /// when the scenario's own is `off`).
    fn scenario_law(&self) -> ControlMode {
        match self.scenario.config().control.mode {
            ControlMode::Law(kind) => ControlMode::Law(kind),
            ControlMode::Off | ControlMode::Manual => ControlMode::BELLMAN,
            ControlMode::External => ControlMode::External,
        }
    }

    #[inline]
    fn phase_rate_too_slow(&self) -> bool {
        let Some(limit) = self.decay_rate_limit_rad_s else { return false };
        limit > 0.0 && self.physics.model.phase_rate_rad_s(&self.x).abs() < limit
    }

    /// Whether either averaging assumption fails at the current state.
    pub fn averaging_violated(&self) -> bool {
        self.env.k_alpha > self.scenario.config().k_alpha_bound || self.phase_rate_too_slow()
    }

    fn current_sample(&self) -> Sample {
        let applied = self.applied;
        Sample {
            step: self.counters.steps,
            t_ns: self.t_ns,
            state: self.x,
            env: self.env,
            phase_rate_rad_s: self.physics.model.phase_rate_rad_s(&self.x),
            alpha_avg_rad: self.averaged.map(|a| a.alpha_rad),
            omega_x_avg_rad_s: self.averaged.map(|a| a.omega_x_rad_s),
            jets_on: {
                let mask = self.on_mask();
                std::array::from_fn(|i| mask & (1 << i) != 0)
            },
            commanded: self.commanded,
            applied,
            propellant_kg: self.propellant_kg(),
            last_step_s: seconds(self.last_step_ns),
            averaging_violated: self.averaging_violated(),
            mach: self.physics.model.mach(&self.x),
            k_alpha_bound: self.scenario.config().k_alpha_bound,
            decay_limit_rad_s: self.decay_rate_limit_rad_s,
            body: self.motion.body_attitude(&self.xm),
            sensor_bias: self.sensor_bias,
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
        let every = self.scenario.config().sample_every_ns;
        self.next_sample_ns =
            if every == 0 { self.t_ns + 1 } else { crate::integrate::next_grid_point(self.t_ns, every) };
    }

    /// Propellant used by one jet (kg): its impulse over Isp·g_E.
    pub fn propellant_kg_of(&self, jet: JetId) -> f64 {
        self.physics.jets.get(jet).impulse_n_s / (self.physics.thrusters.isp_s * STANDARD_GRAVITY_M_S2)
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
        let details: Vec<String> = summary.criteria.iter().map(|c| c.describe()).collect();
        let level = if summary.criteria_met { Level::Info } else { Level::Warning };
        self.log(observer, level, format!("{verdict}: {}", details.join(", ")));
        self.emit_sample(observer);
    }

    /// Asks for the go/no-go call at the first tick at or below the rehearsal's altitude.
    #[inline(always)]
    fn review_go_no_go(&mut self) {
        let ask_altitude_m = self.scenario.config().rehearsal.go_no_go_altitude_m;
        self.go_no_go.review(self.t_ns, self.x.altitude_m, ask_altitude_m);
    }

    fn raise_alarm<O: Observer + ?Sized>(&mut self, kind: AlarmKind, text: String, observer: &mut O) {
        if let Some(index) = self.alarms.raise(kind, text, self.t_ns) {
            observer.alarm(self.t_ns, &self.alarms.list()[index], AlarmChange::Raised);
            let topic = kind.topic();
            self.call_procedures(|caller| *caller == crate::procedure::Caller::Alarm(topic));
        }
    }

    /// Marks called the procedures `calls` picks (a driver shows them from `procedures()`).
    fn call_procedures(&mut self, calls: impl Fn(&crate::procedure::Caller) -> bool) {
        let procedures = &self.scenario.config().procedures;
        if !procedures.is_empty() {
            crate::procedure::call(procedures, &mut self.procedures, self.t_ns, calls);
        }
    }

    fn clear_alarm<O: Observer + ?Sized>(&mut self, kind: AlarmKind, observer: &mut O) {
        if let Some(index) = self.alarms.clear(kind, self.t_ns) {
            observer.alarm(self.t_ns, &self.alarms.list()[index], AlarmChange::Cleared);
        }
    }

    /// A jet's health as its alarms show it: stuck on a warning, failed off a caution.
    fn review_jet_alarms<O: Observer + ?Sized>(&mut self, jet: JetId, observer: &mut O) {
        let fault = self.physics.jets.fault(jet);
        let (stuck, failed) = (AlarmKind::JetStuckOn(jet), AlarmKind::JetFailedOff(jet));
        match fault {
            JetFault::StuckOn => {
                self.clear_alarm(failed, observer);
                self.raise_alarm(stuck, format!("JET {jet} STUCK ON"), observer);
            }
            JetFault::FailedOff => {
                self.clear_alarm(stuck, observer);
                self.raise_alarm(failed, format!("JET {jet} FAILED OFF"), observer);
            }
            JetFault::Nominal => {
                self.clear_alarm(stuck, observer);
                self.clear_alarm(failed, observer);
            }
        }
    }

    /// Every second of flight: the deploy the ballistic trajectory predicts, against the
    /// parachute envelope (caution) and, under a law with gains, the criteria there
    /// (warning): α and ω_x as the sensors read them, decaying as ε·K says, except on a
    /// channel with a jet not nominal, which is not trusted to decay at all.
    #[cold]
    #[inline(never)]
    fn review_predictions<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        self.next_prediction_ns = crate::integrate::next_grid_point(self.t_ns, PREDICTION_EVERY_NS);
        let config = self.scenario.config();
        let Some(deploy) =
            crate::model::deploy::predict(&self.physics.model, &self.x, config.end.parachute_altitude_m)
        else {
            return;
        };
        let criteria = &config.criteria;
        let (mach, q) = (deploy.mach, deploy.dynamic_pressure_pa);
        let ((mach_low, mach_high), (q_low, q_high)) =
            (crate::model::deploy::DEPLOY_MACH_RANGE, crate::model::deploy::DEPLOY_DYNAMIC_PRESSURE_RANGE_PA);
        let outside = !(mach_low..=mach_high).contains(&mach)
            || !(q_low..=q_high).contains(&q)
            || criteria.deploy_mach_max.is_some_and(|m| mach > m)
            || criteria.deploy_dynamic_pressure_max_pa.is_some_and(|m| q > m);
        if outside && config.end.parachute_altitude_m > 0.0 {
            let text = format!("CHUTE ENVELOPE: MACH {mach:.1}, Q {q:.0} PA AT DEPLOY");
            self.raise_alarm(AlarmKind::EnvelopePredicted, text, observer);
        } else {
            self.clear_alarm(AlarmKind::EnvelopePredicted, observer);
        }
        let Some([alpha_decay, omega_decay]) = self.averaged_decay_per_s else {
            // A law without gains makes no prediction of its own.
            self.clear_alarm(AlarmKind::CriteriaPredicted, observer);
            return;
        };
        let trusted = |channel: Channel| {
            [Polarity::Plus, Polarity::Minus]
                .iter()
                .all(|&p| self.physics.jets.fault(channel.jet(p)) == JetFault::Nominal)
        };
        let seen = self.sensed();
        let decay =
            |rate: f64, channel| if trusted(channel) { (-rate * deploy.time_to_go_s).exp() } else { 1.0 };
        let alpha = seen.alpha_rad.abs() * decay(alpha_decay, Channel::Transverse);
        let omega = seen.roll_rate_rad_s.abs() * decay(omega_decay, Channel::Roll);
        let criteria = &self.scenario.config().criteria;
        if alpha > criteria.alpha_max_rad || omega > criteria.omega_x_max_rad_s {
            let text = format!("DEPLOY CRITERIA MISS: ALPHA {alpha:.3}, OMEGA_X {omega:.3}");
            self.raise_alarm(AlarmKind::CriteriaPredicted, text, observer);
        } else {
            self.clear_alarm(AlarmKind::CriteriaPredicted, observer);
        }
    }

    /// The state as the sensors read it: what the law sees.
    #[inline]
    pub(crate) fn sensed(&self) -> State {
        self.sensor_bias.applied_to(&self.x)
    }

    /// The tick each of the flight's malfunctions started at (None: not yet).
    pub fn malfunction_started_ns(&self, index: usize) -> Option<i64> {
        self.malfunctions.started_ns(index)
    }

    /// Starts the malfunctions due now; whether any did.
    fn start_due_malfunctions<O: Observer + ?Sized>(&mut self, observer: &mut O) -> bool {
        let list = self.scenario.config().malfunctions.clone();
        if list.is_empty() {
            // Nothing armed (most flights): no truth to assemble at every control period.
            return false;
        }
        let mut started = false;
        loop {
            let mach = self.physics.model.mach(&self.x);
            let truth = Truth { time_s: self.time_s(), state: &self.x, env: &self.env, mach };
            let Some(index) = self.malfunctions.first_due(&list, self.t_ns, &truth) else { break };
            self.malfunctions.mark_started(&list, index, self.t_ns);
            self.start_malfunction(&list[index], observer);
            observer.malfunction(&MalfunctionStart { t_ns: self.t_ns, index, id: &list[index].id });
            let id = &list[index].id;
            self.call_procedures(
                |caller| matches!(caller, crate::procedure::Caller::Malfunction(m) if m == id),
            );
            started = true;
        }
        started
    }

    /// At a step end off the boundaries: a malfunction whose condition now holds starts
    /// here, and the instant settles again (its jets act from this tick).
    #[cold]
    #[inline(never)]
    fn start_conditional_malfunctions<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        if self.start_due_malfunctions(observer) {
            self.env = self.environment_now();
            self.settle_instant(observer);
        }
    }

    /// What a malfunction does to the hardware, and what the hardware reports of it (a jet's
    /// health and thrust; a biased sensor or a shifted atmosphere report nothing).
    fn start_malfunction<O: Observer + ?Sized>(
        &mut self,
        malfunction: &crate::malfunction::Malfunction,
        observer: &mut O,
    ) {
        for action in &malfunction.actions {
            match *action {
                FaultAction::FailOff(jet) | FaultAction::StuckOn(jet) => {
                    let fault = if matches!(action, FaultAction::FailOff(_)) {
                        JetFault::FailedOff
                    } else {
                        JetFault::StuckOn
                    };
                    let command = Command::SetJetFault { jet, fault };
                    // A jet fault is always carried out (execute refuses none).
                    let _ = self.execute(&command, observer);
                    if !malfunction.recoverable {
                        self.locked_jets |= 1 << jet.index();
                    }
                    self.log(observer, Level::Warning, format!("jet {jet} {}", fault.name()));
                }
                FaultAction::Degrade { jet, factor } => {
                    self.physics.jets.degrade(jet, factor);
                    let share = 100.0 * self.physics.jets.thrust_factor(jet);
                    self.log(
                        observer,
                        Level::Warning,
                        format!("jet {jet} thrust low: {share:.0} % of rated"),
                    );
                    let text = format!("JET {jet} THRUST LOW ({share:.0} %)");
                    self.raise_alarm(AlarmKind::JetDegraded(jet), text, observer);
                }
                FaultAction::Bias { sensor, offset } => {
                    self.sensor_bias.add(sensor, offset);
                    // The redundant sensor reads the truth: the pair disagrees.
                    let text = format!("{} SENSORS DISAGREE", sensor.name().to_uppercase());
                    self.raise_alarm(AlarmKind::SensorDisagree(sensor), text, observer);
                }
                FaultAction::DensityScale { factor } => {
                    let scale = self.physics.model.density_scale() * factor;
                    self.physics.model.set_density_scale(scale);
                }
            }
        }
    }

    fn log<O: Observer + ?Sized>(&mut self, observer: &mut O, level: Level, text: String) {
        observer.log(&LogEntry { t_ns: self.t_ns, level, text });
    }
}

#[cfg(test)]
mod rigid_tests;
/// A step's end: how long it was, where it ended, and whether it was cut back onto the end
/// altitude.
struct StepEnd<S> {
    duration_ns: i64,
    duration_s: f64,
    state: S,
    crossed: bool,
}

/// One step from `x0` (f(x0) = `f0`), cut back onto the end altitude (where `gap` is 0) to
/// within [`CROSSING_TOLERANCE_M`] when it crosses it, with its counts: the part of a step
/// both attitude models share.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_to_end<S: OdeState, D: Dynamics<S>>(
    stepper: &mut Stepper,
    counters: &mut Counters,
    dynamics: &D,
    t_ns: i64,
    x0: &S,
    f0: &S,
    limit_ns: i64,
    gap: impl Fn(&S) -> f64,
) -> Result<StepEnd<S>, crate::integrate::StepError> {
    let step =
        stepper.step(dynamics, t_ns, x0, f0, limit_ns).inspect_err(|_| counters.rejected_steps += 1)?;
    counters.steps += 1;
    counters.rejected_steps += step.rejected;
    counters.rhs_evaluations += step.rhs_evaluations;
    let mut end = StepEnd {
        duration_ns: step.duration_ns,
        duration_s: step.duration_s,
        state: step.state,
        crossed: false,
    };
    if gap(&end.state) <= 0.0 {
        let stepper = &*stepper;
        let crossing = locate_crossing(
            end.duration_ns,
            gap(x0),
            end.state,
            gap(&end.state),
            &gap,
            |tau_ns| stepper.advance_exact(dynamics, x0, f0, tau_ns),
            CROSSING_TOLERANCE_M,
        );
        counters.rhs_evaluations += crossing.rhs_evaluations;
        end = StepEnd {
            duration_ns: crossing.duration_ns,
            duration_s: seconds(crossing.duration_ns),
            state: crossing.state,
            crossed: true,
        };
    }
    Ok(end)
}

#[cfg(test)]
mod alarm_tests;
#[cfg(test)]
mod external_tests;
#[cfg(test)]
mod malfunction_tests;
#[cfg(test)]
mod score_tests;
#[cfg(test)]
mod tests;
