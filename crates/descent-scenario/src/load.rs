//! Reading a scenario named on the command line: a file, or a built-in scenario.

use std::io::Read;
use std::path::{Path, PathBuf};

use super::error::TableReadError;
use super::{Origin, Override, Scenario, ScenarioError, Source, builtin};

/// The largest input file read (scenario, atmosphere table, journal).
pub const INPUT_LIMIT_BYTES: u64 = 64 * 1024 * 1024;

/// Reads an input file: a regular file only (a device, FIFO or folder, or a link to one,
/// would block or never end), at most [`INPUT_LIMIT_BYTES`], as UTF-8.
pub fn read_input(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind};
    let metadata = std::fs::metadata(path)?;
    if !metadata.is_file() {
        let what = if metadata.is_dir() { "a folder" } else { "not a regular file (a device or a FIFO)" };
        return Err(Error::new(ErrorKind::InvalidInput, format!("{what}: inputs must be regular files")));
    }
    let mut text = String::new();
    std::fs::File::open(path)?.take(INPUT_LIMIT_BYTES + 1).read_to_string(&mut text)?;
    if text.len() as u64 > INPUT_LIMIT_BYTES {
        let limit_mib = INPUT_LIMIT_BYTES / (1024 * 1024);
        return Err(Error::new(
            ErrorKind::InvalidData,
            format!("larger than {limit_mib} MiB, the limit for an input"),
        ));
    }
    Ok(text)
}

/// A SCENARIO argument is a file when it names an existing file or ends in `.toml`, else
/// the name of a built-in scenario.
pub fn resolve_argument(argument: &str) -> Result<Source, ScenarioError> {
    let path = Path::new(argument);
    if path.exists() || argument.ends_with(".toml") {
        let text =
            read_input(path).map_err(|error| ScenarioError::Read { origin: argument.to_string(), error })?;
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
    let read_table = move |relative: &str| -> Result<String, TableReadError> {
        match &origin {
            Origin::File(path) => {
                let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
                let full: PathBuf = folder.join(relative);
                read_input(&full).map_err(|e| TableReadError(format!("{} ({e})", full.display())))
            }
            Origin::Builtin(_) => builtin::table(relative)
                .map(str::to_string)
                .ok_or_else(|| TableReadError(format!("no embedded table `{relative}`"))),
        }
    };
    Scenario::from_source(source, overrides, &read_table)
}
