//! A control law outside the engine (the team's flight software): what it is told at each
//! control-period start ([`LawRequest`]), what it answers ([`LawReply`]), the port through
//! which the simulation asks ([`LawPort`]; the drivers implement it over a pipe or a socket,
//! the replayer from a journal's tape), and what a fault of the law does ([`FaultPolicy`]).
//! The engine does no I/O: it only calls the port, in lockstep with simulated time.

use super::{Demand, JetFault};
use crate::model::{Environment, State};

/// What the law is told at a control-period start: what the sensors report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawRequest {
    /// 1, 2, … in the order of the flight's control periods.
    pub seq: u64,
    pub t_ns: i64,
    /// α, ω_x and θ as the built-in law sees them (with V, γ, H).
    pub state: State,
    pub env: Environment,
    pub mach: f64,
    /// The jets' health, in `JetId` order.
    pub jets: [JetFault; 4],
}

/// The law's answer: its demand, and named values it wants logged with the flight.
#[derive(Clone, Debug, PartialEq)]
pub struct LawReply {
    pub demand: Demand,
    pub log: Vec<(String, f64)>,
}

/// Why the law gave no answer.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LawFault {
    /// A signal asked the flight to stop while the simulation waited for the law.
    #[error("interrupted while waiting for the external law")]
    Interrupted,
    /// The law exited, closed its output, answered malformed, late or non-finite, or said
    /// it failed: the reason says which.
    #[error("{0}")]
    Failed(String),
}

/// Where the simulation asks the law (in lockstep: it does not go on until it answers).
pub trait LawPort {
    fn step(&mut self, request: &LawRequest) -> Result<LawReply, LawFault>;
}

/// What a fault of the external law does to the flight (`--law-fault`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultPolicy {
    /// The run ends there, as `law_fault` (exit 3).
    #[default]
    Abort,
    /// The last demand is kept for the rest of the flight.
    Hold,
    /// The built-in Bellman law takes over.
    Fallback,
}

impl FaultPolicy {
    pub const ALL: [FaultPolicy; 3] = [FaultPolicy::Abort, FaultPolicy::Hold, FaultPolicy::Fallback];

    pub fn name(self) -> &'static str {
        match self {
            FaultPolicy::Abort => "abort",
            FaultPolicy::Hold => "hold",
            FaultPolicy::Fallback => "fallback",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// How a jet's health is spelled to the law.
pub fn jet_status(fault: JetFault) -> &'static str {
    match fault {
        JetFault::Nominal => "ok",
        JetFault::FailedOff => "failed_off",
        JetFault::StuckOn => "stuck_on",
    }
}

/// One period of an external law as the flight kept it: the question's sequence number and
/// tick, and the answer or the fault.
#[derive(Clone, Debug, PartialEq)]
pub struct TapeEntry {
    pub seq: u64,
    pub t_ns: i64,
    pub answer: Result<LawReply, String>,
}

/// A port that answers from a tape (a journal's): the flight it came from again, with no law
/// process. A question the tape does not have at that sequence number and tick is a fault.
#[derive(Clone, Debug)]
pub struct TapePort {
    entries: std::collections::VecDeque<TapeEntry>,
}

impl TapePort {
    pub fn new(entries: Vec<TapeEntry>) -> Self {
        Self { entries: entries.into() }
    }
}

impl LawPort for TapePort {
    fn step(&mut self, request: &LawRequest) -> Result<LawReply, LawFault> {
        let Some(entry) = self.entries.pop_front() else {
            return Err(LawFault::Failed(format!(
                "the journal's law tape ends before period {} (t = {} ns)",
                request.seq, request.t_ns
            )));
        };
        if (entry.seq, entry.t_ns) != (request.seq, request.t_ns) {
            return Err(LawFault::Failed(format!(
                "the journal's law tape has period {} at t = {} ns where the flight asks period {} at t = {} ns",
                entry.seq, entry.t_ns, request.seq, request.t_ns
            )));
        }
        entry.answer.map_err(LawFault::Failed)
    }
}
