//! Reading a scenario named on the command line: a file, or a built-in scenario.

use std::io::Read;
use std::path::{Path, PathBuf};

use super::error::TableReadError;
use super::{Origin, Override, Scenario, ScenarioError, Source, builtin};

/// The largest input file read (scenario, atmosphere table, journal).
pub const INPUT_LIMIT_BYTES: u64 = 64 * 1024 * 1024;

/// The most TOML tables a scenario may open (`[[events]]`, its sections, inline tables).
/// Parsed and checked, a `set` event costs about 3 KB and 0.2 ms (750 000 of them in a 57 MB
/// file took 2.25 GB and half a minute); at the limit a scenario takes about 40 MB and 2 s to
/// check. A real scenario opens a few dozen.
pub const SCENARIO_TABLE_LIMIT: usize = 10_000;

/// The most TOML tables a journal may open (`[[command]]`, `[[law]]`, `[[rewind]]`…): a
/// ten-minute flight with an external law at a 6 ms control period. A parsed command costs
/// about 2.3 KB, so a journal at the limit takes about 250 MB (a million commands took 2.3 GB).
pub const JOURNAL_TABLE_LIMIT: usize = 100_000;

/// An upper bound on the tables a TOML text opens, found without parsing it: every line
/// that starts with `[` (a table or array-of-tables header) and every `{` (an inline table;
/// one inside a string is counted too, which only makes the bound safer).
pub fn tables_at_most(text: &str) -> usize {
    let headers = text.lines().filter(|line| line.trim_start().starts_with('[')).count();
    headers + text.bytes().filter(|&b| b == b'{').count()
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn with_events(count: usize) -> Source {
        let base = builtin::scenario("bakry2022").unwrap();
        let events = "[[events]]\nt_s = 1.0\nset = { \"control.a_alpha\" = 4.0 }\n".repeat(count);
        Source { origin: Origin::Builtin(base.name), text: format!("{}\n{events}", base.text) }
    }

    #[test]
    fn a_scenario_with_more_tables_than_the_limit_is_refused_before_it_is_parsed() {
        let base = tables_at_most(builtin::scenario("bakry2022").unwrap().text);
        // Each event opens two tables: its header and its inline `set` table.
        let over = (SCENARIO_TABLE_LIMIT - base) / 2 + 1;
        let error = from_source(with_events(over), &[]).unwrap_err();
        assert!(matches!(error, ScenarioError::TooManyTables { limit: SCENARIO_TABLE_LIMIT, .. }), "{error}");
        assert!(error.to_string().contains("may open at most 10000"), "{error}");
    }

    #[test]
    fn tables_are_counted_by_headers_and_braces() {
        assert_eq!(tables_at_most("a = 1\n[x]\n  [[y]]\nz = { b = 2 }\ns = \"no\"\n"), 3);
        assert_eq!(tables_at_most(""), 0);
    }
}
