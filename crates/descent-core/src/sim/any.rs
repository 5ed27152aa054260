//! [`AnySim`]: a flight of whichever attitude model its scenario names, chosen once when the
//! flight is built. Each model's [`Sim`] is its own compiled copy; a call here picks the copy
//! with one `match` and runs it, so a step never dispatches.

use super::{
    Averaged, Command, CommandError, Counters, JournalEntry, Observer, Sample, Sim, Status, Summary,
    stats::Stats,
};
use crate::config::{Config, Reconfigurable};
use crate::control::external::{LawPort, TapeEntry};
use crate::control::{ControlMode, JetBank, JetId, PulseChannel};
use crate::integrate::Stepper;
use crate::model::{Environment, State};
use crate::motion::{AttitudeModelKind, Physics};

macro_rules! any_sim {
    ($($variant:ident => $model:path),+ $(,)?) => {
        /// A flight of the attitude model its scenario names. Its variants differ in size by
        /// their models' state vectors; there is one per flight and the step loop runs inside
        /// the variant, so a box would only add an indirection.
        #[allow(clippy::large_enum_variant)]
        pub enum AnySim<S: Reconfigurable> {
            $($variant(Sim<$model, S>)),+
        }

        /// Runs `$body` with `$sim` bound to the flight whatever its model.
        macro_rules! on_model {
            ($any:expr, $sim:ident => $body:expr) => {
                match $any {
                    $(AnySim::$variant($sim) => $body),+
                }
            };
        }

        impl<S: Reconfigurable> AnySim<S> {
            /// A flight at the entry state of the model `scenario` names.
            pub fn new(scenario: S) -> Self {
                match scenario.config().attitude.model {
                    $(AttitudeModelKind::$variant => AnySim::$variant(Sim::new(scenario))),+
                }
            }
        }
    };
}
crate::with_attitude_models!(any_sim);

impl<S: Reconfigurable> AnySim<S> {
    /// Which model flies.
    pub fn model(&self) -> AttitudeModelKind {
        self.config().attitude.model
    }
    pub fn scenario(&self) -> &S {
        on_model!(self, sim => sim.scenario())
    }
    pub fn config(&self) -> &Config {
        on_model!(self, sim => sim.config())
    }
    pub fn t_ns(&self) -> i64 {
        on_model!(self, sim => sim.t_ns())
    }
    pub fn procedures(&self) -> &[crate::procedure::Progress] {
        on_model!(self, sim => sim.procedures())
    }
    pub fn go_no_go(&self) -> &super::GoNoGo {
        on_model!(self, sim => sim.go_no_go())
    }
    pub fn score(&self, law_alone: &Summary) -> super::Score {
        on_model!(self, sim => sim.score(law_alone))
    }
    pub fn stop_at_call(&mut self, stop: bool) {
        on_model!(self, sim => sim.stop_at_call(stop))
    }
    pub fn time_s(&self) -> f64 {
        on_model!(self, sim => sim.time_s())
    }
    pub fn state(&self) -> &State {
        on_model!(self, sim => sim.state())
    }
    pub fn environment(&self) -> &Environment {
        on_model!(self, sim => sim.environment())
    }
    pub fn status(&self) -> &Status {
        on_model!(self, sim => sim.status())
    }
    pub fn is_running(&self) -> bool {
        on_model!(self, sim => sim.is_running())
    }
    pub fn jets(&self) -> &JetBank {
        on_model!(self, sim => sim.jets())
    }
    pub fn pulse_channels(&self) -> &[PulseChannel; 2] {
        on_model!(self, sim => sim.pulse_channels())
    }
    pub fn control_mode(&self) -> ControlMode {
        on_model!(self, sim => sim.control_mode())
    }
    pub fn stepper(&self) -> &Stepper {
        on_model!(self, sim => sim.stepper())
    }
    pub fn averaged(&self) -> Option<Averaged> {
        on_model!(self, sim => sim.averaged())
    }
    pub fn counters(&self) -> Counters {
        on_model!(self, sim => sim.counters())
    }
    pub fn stats(&self) -> &Stats {
        on_model!(self, sim => sim.stats())
    }
    pub fn journal(&self) -> &[JournalEntry] {
        on_model!(self, sim => sim.journal())
    }
    pub fn alarms(&self) -> &super::Alarms {
        on_model!(self, sim => sim.alarms())
    }
    pub fn malfunction_started_ns(&self, index: usize) -> Option<i64> {
        on_model!(self, sim => sim.malfunction_started_ns(index))
    }
    pub fn physics(&self) -> &Physics {
        on_model!(self, sim => sim.physics())
    }
    pub fn summary(&self) -> Summary {
        on_model!(self, sim => sim.summary())
    }
    pub fn averaging_violated(&self) -> bool {
        on_model!(self, sim => sim.averaging_violated())
    }
    pub fn sample_now(&self) -> Sample {
        on_model!(self, sim => sim.sample_now())
    }
    pub fn propellant_kg_of(&self, jet: JetId) -> f64 {
        on_model!(self, sim => sim.propellant_kg_of(jet))
    }
    pub fn propellant_kg(&self) -> f64 {
        on_model!(self, sim => sim.propellant_kg())
    }

    /// See [`Sim::connect_law`].
    pub fn connect_law(&mut self, port: Box<dyn LawPort + Send>) {
        on_model!(self, sim => sim.connect_law(port))
    }
    pub fn law_tape(&self) -> &[TapeEntry] {
        on_model!(self, sim => sim.law_tape())
    }

    /// See [`Sim::advance_to`].
    pub fn advance_to<O: Observer + ?Sized>(&mut self, target_ns: i64, observer: &mut O) -> &Status {
        on_model!(self, sim => sim.advance_to(target_ns, observer))
    }
    /// Runs to the end.
    pub fn run<O: Observer + ?Sized>(&mut self, observer: &mut O) -> &Status {
        on_model!(self, sim => sim.run(observer))
    }
    /// See [`Sim::apply`].
    pub fn apply<O: Observer + ?Sized>(
        &mut self,
        command: Command,
        observer: &mut O,
    ) -> Result<(), CommandError> {
        on_model!(self, sim => sim.apply(command, observer))
    }
    pub fn interrupt<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        on_model!(self, sim => sim.interrupt(observer))
    }
    pub fn quit<O: Observer + ?Sized>(&mut self, observer: &mut O) {
        on_model!(self, sim => sim.quit(observer))
    }
    pub fn fail_output<O: Observer + ?Sized>(&mut self, message: String, observer: &mut O) {
        on_model!(self, sim => sim.fail_output(message, observer))
    }
    pub fn fail_replay<O: Observer + ?Sized>(&mut self, message: String, observer: &mut O) {
        on_model!(self, sim => sim.fail_replay(message, observer))
    }
}
