//! How a command ended, and the exit code each ending maps to (defined here only).

use descent_core::sim::{EndReason, Status, Summary};

/// The exit-code table, for `--help`.
pub const EXIT_CODES: &str = "\
Exit codes:
  0    run completed and criteria met
  1    run completed, criteria not met (including ending at the ground or the time limit,
       and an operator's quit of the console before deploy)
  2    something was wrong before the run started (usage, scenario, an unwritable output path)
  3    the run failed while running (divergence, I/O, a fault of an external law under abort)
  130  interrupted (Ctrl-C / SIGINT / SIGTERM / SIGHUP / SIGQUIT)";

/// How a command ended, for the exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Nothing to judge (listing, checking, comparing).
    Done,
    /// A run ended; criteria met or not.
    Criteria {
        met: bool,
    },
    Interrupted,
}

impl Outcome {
    pub fn exit_code(self) -> u8 {
        match self {
            Outcome::Done | Outcome::Criteria { met: true } => 0,
            Outcome::Criteria { met: false } => 1,
            Outcome::Interrupted => 130,
        }
    }

    /// The outcome of a finished simulation, or the failure it ended in.
    pub fn of_run(status: &Status, summary: &Summary) -> Result<Self, Failure> {
        match status {
            Status::Ended(EndReason::Interrupted) => Ok(Outcome::Interrupted),
            Status::Ended(_) => Ok(Outcome::Criteria { met: summary.criteria_met }),
            Status::Failed(e) => Err(Failure::running(anyhow::anyhow!("run failed: {e}"))),
            Status::Running => Err(Failure::running(anyhow::anyhow!("the run did not finish"))),
        }
    }
}

/// An error and the exit code it maps to.
#[derive(Debug)]
pub struct Failure {
    pub error: anyhow::Error,
    pub exit_code: u8,
}

impl Failure {
    /// Something wrong before the run started (exit 2).
    pub fn setup(error: impl Into<anyhow::Error>) -> Self {
        Self { error: error.into(), exit_code: 2 }
    }

    /// The run failed while running (exit 3).
    pub fn running(error: impl Into<anyhow::Error>) -> Self {
        Self { error: error.into(), exit_code: 3 }
    }
}
