//! Reading a scenario named on the command line: a file, or a built-in scenario.

use std::path::{Path, PathBuf};

use super::{Origin, Override, Scenario, ScenarioError, Source, builtin};

/// A SCENARIO argument is a file when it names an existing file or ends in `.toml`, else
/// the name of a built-in scenario.
pub fn resolve_argument(argument: &str) -> Result<Source, ScenarioError> {
    let path = Path::new(argument);
    if path.is_file() || argument.ends_with(".toml") {
        let text = std::fs::read_to_string(path)
            .map_err(|error| ScenarioError::Read { origin: argument.to_string(), error })?;
        return Ok(Source { origin: Origin::File(path.to_path_buf()), text });
    }
    match builtin::scenario(argument) {
        Some(b) => Ok(Source { origin: Origin::Builtin(b.name), text: b.text.to_string() }),
        None => Err(ScenarioError::NotFound { name: argument.to_string(), available: builtin::names() }),
    }
}

/// Loads and checks a scenario with its overrides, reading its atmosphere table relative to
/// the file's folder (or from the embedded tables for a built-in scenario).
pub fn load(argument: &str, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
    let source = resolve_argument(argument)?;
    from_source(source, overrides)
}

/// Checks an already-read source (a journal carries its scenario's text).
pub fn from_source(source: Source, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
    let origin = source.origin.clone();
    let read_table = move |relative: &str| -> Result<String, String> {
        match &origin {
            Origin::File(path) => {
                let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
                let full: PathBuf = folder.join(relative);
                std::fs::read_to_string(&full).map_err(|e| format!("{} ({e})", full.display()))
            }
            Origin::Builtin(_) => builtin::table(relative)
                .map(str::to_string)
                .ok_or_else(|| format!("no embedded table `{relative}`")),
        }
    };
    Scenario::from_source(source, overrides, &read_table)
}
