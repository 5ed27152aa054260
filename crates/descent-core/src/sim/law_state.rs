//! What a flight keeps of its external law between periods: the port, the last period
//! asked, the tape of answers and the demand a `hold` keeps (the asking is in `external`).

use crate::control::Torque;
use crate::control::external::{LawPort, TapeEntry};

/// The external law's side of a flight.
#[derive(Default)]
pub(super) struct ExternalLaw {
    pub(super) port: Option<Box<dyn LawPort + Send>>,
    /// The number of the last period asked.
    pub(super) seq: u64,
    pub(super) tape: Vec<TapeEntry>,
    /// The law's last demand, before the model's gate.
    pub(super) last_demand: Torque,
    /// After a fault under `hold`: the last demand stands for the rest of the flight.
    pub(super) holding: bool,
}
