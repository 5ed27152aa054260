//! What an operator (or a scenario event) can do to a running simulation.

use crate::config::{KeyPath, SetValue};
use crate::control::{ControlMode, JetFault, JetId};
use crate::sim::go_no_go::Call;

/// A command, applied at the step boundary where the simulation stands.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Fail a jet off, make it stuck on, or restore it.
    SetJetFault { jet: JetId, fault: JetFault },
    /// Bellman law, off, or manual.
    SetControl(ControlMode),
    /// Change a scenario value (weights, step, tolerance, thrust, …).
    Set { key: KeyPath, value: SetValue },
    /// Manual mode: fire one jet for a duration.
    Fire { jet: JetId, duration_ns: i64 },
    /// Drop a mark with a note into the log.
    Mark { note: String },
    /// Acknowledge every alarm raised so far (the master alarms go dark).
    Acknowledge,
    /// The answer to the deploy go/no-go call, once the flight has asked for it.
    GoNoGo(Call),
    /// Check off step `step` (from 1) of a procedure that has been called.
    CheckStep { procedure: String, step: usize },
}

impl Command {
    /// A one-line description for logs.
    pub fn describe(&self) -> String {
        match self {
            Command::SetJetFault { jet, fault: JetFault::Nominal } => format!("jet {jet} restored"),
            Command::SetJetFault { jet, fault } => format!("jet {jet} {}", fault.name()),
            Command::SetControl(mode) => format!("control {}", mode.name()),
            Command::Set { key, value } => format!("set {key} = {value}"),
            Command::Fire { jet, duration_ns } => {
                format!("manual pulse {jet} for {} ms", *duration_ns as f64 * 1e-6)
            }
            Command::Mark { note } => format!("mark: {note}"),
            Command::Acknowledge => "alarms acknowledged".to_string(),
            Command::GoNoGo(call) => format!("deploy call: {}", call.name()),
            Command::CheckStep { procedure, step } => format!("procedure {procedure}: step {step} done"),
        }
    }
}

/// Why a command was refused (nothing changed).
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    #[error("the run has ended")]
    Ended,
    #[error("manual pulses need control mode `manual` and pulse thrusters")]
    NotManual,
    #[error("a pulse must last at least 1 ns")]
    EmptyPulse,
    /// A restore of a jet whose malfunction cannot be undone.
    #[error("hardware failure: not recoverable")]
    NotRecoverable,
    #[error("{0}")]
    Invalid(String),
}
