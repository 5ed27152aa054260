//! How a run ends: the reason it ended for ([`EndReason`]), and how its summary states it
//! ([`RunEnd`]: ended for a reason, failed, or still running).

use serde::Serialize;

/// Why a run ended (a failed run is `Failed` with an error instead).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndReason {
    Parachute,
    Ground,
    TimeLimit,
    /// The operator quit before the flight's natural end (the console's `q`).
    Quit,
    /// A signal (Ctrl-C, SIGTERM…) stopped the run.
    Interrupted,
}

impl EndReason {
    pub const ALL: [EndReason; 5] = [
        EndReason::Parachute,
        EndReason::Ground,
        EndReason::TimeLimit,
        EndReason::Quit,
        EndReason::Interrupted,
    ];

    /// The name the JSON and the CSVs use (`time_limit`).
    pub fn name(self) -> &'static str {
        match self {
            EndReason::Parachute => "parachute",
            EndReason::Ground => "ground",
            EndReason::TimeLimit => "time_limit",
            EndReason::Quit => "quit",
            EndReason::Interrupted => "interrupted",
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            EndReason::Parachute => "parachute deploy",
            EndReason::Ground => "ground reached",
            EndReason::TimeLimit => "time limit reached",
            EndReason::Quit => "the operator quit",
            EndReason::Interrupted => "interrupted",
        }
    }
}

/// How a run stands in its summary: ended for a reason, failed, or still running. Spelled
/// as one word in the JSON and the CSVs (`parachute`, `failed`, `running`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum RunEnd {
    Ended(EndReason),
    Failed,
    /// The external law failed and the flight was aborted there.
    LawFault,
    Running,
}

impl RunEnd {
    /// A run that reached the parachute altitude.
    pub const PARACHUTE: RunEnd = RunEnd::Ended(EndReason::Parachute);

    pub fn name(self) -> &'static str {
        match self {
            RunEnd::Ended(reason) => reason.name(),
            RunEnd::Failed => "failed",
            RunEnd::LawFault => "law_fault",
            RunEnd::Running => "running",
        }
    }

    /// Every way a run can stand.
    pub fn all() -> impl Iterator<Item = RunEnd> {
        EndReason::ALL.into_iter().map(RunEnd::Ended).chain([
            RunEnd::Failed,
            RunEnd::LawFault,
            RunEnd::Running,
        ])
    }

    /// The end named `name` (as [`RunEnd::name`] spells it).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::all().find(|end| end.name() == name)
    }
}

impl std::fmt::Display for RunEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl From<EndReason> for RunEnd {
    fn from(reason: EndReason) -> Self {
        RunEnd::Ended(reason)
    }
}

impl From<RunEnd> for String {
    fn from(end: RunEnd) -> String {
        end.name().to_string()
    }
}

/// A name that is no way for a run to end.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown end reason `{0}`")]
pub struct UnknownEnd(pub String);

impl TryFrom<String> for RunEnd {
    type Error = UnknownEnd;
    fn try_from(name: String) -> Result<Self, UnknownEnd> {
        RunEnd::from_name(&name).ok_or(UnknownEnd(name))
    }
}
