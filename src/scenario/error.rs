//! Everything that can be wrong with a scenario, each problem with its file, line:column
//! (or the `--set` it came from) and key path.

use std::fmt;

/// Where a problem was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// 1-based line and column in the scenario file.
    File { line: usize, column: usize },
    /// A `--set KEY=VALUE` override, as typed.
    Override(String),
    /// Known only as a key path.
    Unknown,
}

/// One problem: the key, where it is, and what is allowed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    pub key: String,
    pub location: Location,
    pub message: String,
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("no scenario file or built-in scenario named `{name}` (built-in: {})", available.join(", "))]
    NotFound { name: String, available: Vec<String> },
    #[error("{origin}: cannot read: {error}")]
    Read { origin: String, error: std::io::Error },
    #[error("{origin}:{line}:{column}: TOML syntax error: {message}")]
    Syntax { origin: String, line: usize, column: usize, message: String },
    #[error("{}", format_problems(origin, problems))]
    Invalid { origin: String, problems: Vec<Problem> },
}

fn format_problems(origin: &str, problems: &[Problem]) -> String {
    let mut out = match problems.len() {
        1 => format!("{origin}: invalid scenario:"),
        n => format!("{origin}: invalid scenario ({n} problems):"),
    };
    for problem in problems {
        out.push_str("\n  ");
        out.push_str(&problem.to_string_in(origin));
    }
    out
}

impl Problem {
    fn to_string_in(&self, origin: &str) -> String {
        match &self.location {
            Location::File { line, column } => {
                format!("{origin}:{line}:{column}: {}: {}", self.key, self.message)
            }
            Location::Override(text) => format!("--set {text}: {}: {}", self.key, self.message),
            Location::Unknown => format!("{}: {}", self.key, self.message),
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_string_in("scenario"))
    }
}

impl ScenarioError {
    /// The problems of an invalid scenario (empty for the other kinds).
    pub fn problems(&self) -> &[Problem] {
        match self {
            ScenarioError::Invalid { problems, .. } => problems,
            _ => &[],
        }
    }
}
