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
    #[error("{origin}:{line}:{column}: TOML syntax error: {}", cap_echo(message))]
    Syntax { origin: String, line: usize, column: usize, message: String },
    #[error("{}", format_problems(origin, problems))]
    Invalid { origin: String, problems: Vec<Problem> },
    #[error(
        "{origin}: opens {tables} TOML tables ([[events]], sections, inline tables); a scenario may \
         open at most {limit}"
    )]
    TooManyTables { origin: String, tables: usize, limit: usize },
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

/// An atmosphere table that cannot be read (the path and the reason).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct TableReadError(pub String);

/// A value that is not allowed, and why (reported as a problem at its key).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct NotAllowed(pub String);

/// The longest echo of the file's contents in a message: a hostile file (a 10 MB line, a
/// password file) must not be printed back.
const ECHO_CHARS: usize = 80;

/// `message` with every run of text between backticks (what serde echoes of the file) cut
/// to [`ECHO_CHARS`] and control characters escaped; the whole message is cut to four
/// times that.
pub fn cap_echo(message: &str) -> String {
    let mut out = String::new();
    for (i, part) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        let quoted = i % 2 == 1;
        let limit = if quoted { ECHO_CHARS } else { 4 * ECHO_CHARS };
        let escaped: String = part.chars().flat_map(char::escape_debug).collect();
        let text = if part.chars().any(char::is_control) { escaped } else { part.to_string() };
        if text.chars().count() > limit {
            out.extend(text.chars().take(limit));
            out.push('…');
        } else {
            out.push_str(&text);
        }
    }
    out
}
