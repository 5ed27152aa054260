//! The external law as the simulation flies it: at each control-period start the sensors'
//! view goes to the law's port and the flight waits for its answer (lockstep); the answer is
//! kept on the flight's tape (the journal's `[[law]]` entries), and a fault acts as the
//! scenario's `control.external.fault` says (abort, hold the last demand, or fall back to
//! the Bellman law).

use super::{Level, Observer, Sim, SimError, Status};
use crate::config::Reconfigurable;
use crate::control::external::{FaultPolicy, LawFault, LawPort, LawRequest, TapeEntry};
use crate::control::{ControlMode, JetId};
use crate::motion::AttitudeModel;

impl<M: AttitudeModel, S: Reconfigurable> Sim<M, S> {
    /// Connects the external law the flight asks while `control.law = "external"` is in
    /// command (before the flight starts, or it would miss its first period).
    pub fn connect_law(&mut self, port: Box<dyn LawPort + Send>) {
        self.law.port = Some(port);
    }

    /// Every answer (or fault) of the external law so far, in order.
    pub fn law_tape(&self) -> &[TapeEntry] {
        &self.law.tape
    }

    /// Asks the external law for this period's demand into `commanded`; false when the
    /// flight ended here (the law failed under `abort`, or an interrupt came while waiting).
    pub(super) fn ask_external_law<O: Observer + ?Sized>(&mut self, observer: &mut O) -> bool {
        if self.law.holding {
            self.commanded = self.law.last_demand;
            return true;
        }
        self.law.seq += 1;
        let request = LawRequest {
            seq: self.law.seq,
            t_ns: self.t_ns,
            // The flight software reads the sensors, not the truth.
            state: self.sensed(),
            env: self.env,
            mach: self.physics.model.mach(&self.x),
            jets: JetId::ALL.map(|jet| self.physics.jets.fault(jet)),
        };
        let answer = match self.law.port.as_mut() {
            Some(port) => port.step(&request),
            None => Err(LawFault::Failed("no external law is connected".to_string())),
        };
        match answer {
            Ok(reply) => {
                self.law.last_demand = self.physics.torque_of_demand(Some(reply.demand), &self.env);
                self.commanded = self.law.last_demand;
                observer.law(self.t_ns, &reply);
                self.law.tape.push(TapeEntry { seq: request.seq, t_ns: request.t_ns, answer: Ok(reply) });
                true
            }
            Err(LawFault::Interrupted) => {
                self.law.seq -= 1;
                self.interrupt(observer);
                false
            }
            Err(LawFault::Failed(reason)) => {
                self.law.tape.push(TapeEntry {
                    seq: request.seq,
                    t_ns: request.t_ns,
                    answer: Err(reason.clone()),
                });
                self.on_law_fault(reason, observer)
            }
        }
    }

    /// What a fault of the law does, as `control.external.fault` says.
    fn on_law_fault<O: Observer + ?Sized>(&mut self, reason: String, observer: &mut O) -> bool {
        let policy = self.scenario.config().control.law_fault;
        match policy {
            FaultPolicy::Abort => {
                let error = SimError::LawFault { time_s: self.time_s(), reason };
                self.finish(Status::Failed(error), observer);
                false
            }
            FaultPolicy::Hold => {
                self.law.holding = true;
                self.law.port = None;
                let text = format!(
                    "caution: the external law failed ({reason}): its last demand holds for the rest of the flight"
                );
                self.log(observer, Level::Warning, text);
                self.commanded = self.law.last_demand;
                true
            }
            FaultPolicy::Fallback => {
                self.law.port = None;
                let text = format!("the external law failed ({reason}): the built-in bellman law takes over");
                self.log(observer, Level::Warning, text);
                let law_values = self.scenario.config().control.law_values.clone();
                self.physics.set_mode(ControlMode::BELLMAN, &law_values);
                self.refresh_decay_rates();
                let seen = self.sensed();
                self.physics.sample_law(&seen, &self.env);
                self.commanded = self.physics.demand(&seen, &self.env);
                true
            }
        }
    }
}
