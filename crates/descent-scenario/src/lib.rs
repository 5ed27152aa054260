//! `descent-scenario`: the files of `descent`. A scenario's TOML (raw serde structs) becomes a
//! checked [`Scenario`]: the engine's [`Config`] with every value range-checked, plus the
//! document it came from, so `--set` overrides and `set` commands during a flight are checked
//! by the same rules. Also: atmosphere tables, dispersions, the built-in scenarios embedded in
//! the binary, and flight journals.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod builtin;
mod checker;
pub mod dispersion;
pub mod doc;
mod error;
mod events;
pub mod laws;
pub mod journal;
mod load;
pub mod raw;
pub mod table;
mod validate;

use std::path::PathBuf;
use std::sync::Arc;

pub use descent_core::config::{KeyError, KeyPath, Segment};
pub use doc::key_path_of;
pub use error::{Location, NotAllowed, Problem, ScenarioError, TableReadError};
pub use events::{Briefing, HIDDEN_DRAWN_FAULTS, HIDDEN_FAULT};
pub use load::{INPUT_LIMIT_BYTES, from_source, load, read_input, resolve_argument};

use descent_core::config::{Config, Reconfigurable, SetValue};
use descent_core::model::AtmosphereTable;

impl Scenario {
    /// The files this scenario was read from (the scenario file and its atmosphere table),
    /// so outputs can refuse to overwrite them. Built-in scenarios have none.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let Origin::File(path) = &self.source.origin else { return Vec::new() };
        let mut files = vec![path.clone()];
        if let Some(table) = self.doc.get("atmosphere").and_then(|a| a.get("table")).and_then(|t| t.as_str())
        {
            files.push(path.parent().unwrap_or(std::path::Path::new("")).join(table));
        }
        files
    }
}

/// Where a scenario's text came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    File(PathBuf),
    Builtin(&'static str),
}

/// A scenario's text and origin, as loaded.
#[derive(Clone, Debug)]
pub struct Source {
    pub origin: Origin,
    pub text: String,
}

impl Source {
    /// How errors name it: the path, or `built-in:NAME`.
    pub fn label(&self) -> String {
        match &self.origin {
            Origin::File(path) => path.display().to_string(),
            Origin::Builtin(name) => format!("built-in:{name}"),
        }
    }
}

/// A `--set KEY=VALUE` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    pub path: KeyPath,
    pub value: toml::Value,
    /// As typed, for messages and journals.
    pub text: String,
}

impl Override {
    /// Parses `KEY=VALUE`.
    pub fn parse(text: &str) -> Result<Self, KeyError> {
        if text.chars().any(char::is_control) {
            let shown: String = text.chars().flat_map(char::escape_debug).take(80).collect();
            return Err(KeyError(format!(
                "`{shown}`: a --set may not hold a newline or other control character"
            )));
        }
        let (key, value) = text.split_once('=').ok_or_else(|| {
            KeyError(format!("`{text}`: expected KEY=VALUE, e.g. integrator.method=variable"))
        })?;
        let path = KeyPath::parse(key.trim())?;
        Ok(Self { path, value: doc::parse_value(value.trim()), text: text.to_string() })
    }
}

/// A checked scenario: the engine's values, and the document they came from.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Every value in range, times in nanosecond ticks: what the engine flies.
    pub config: Config,
    pub description: String,
    /// The `[dispersions]` table, for campaigns.
    pub dispersions: Option<toml::Table>,
    pub source: Arc<Source>,
    /// The document after overrides: what `set` edits and what a written-out scenario holds.
    pub doc: toml::Table,
    /// The `[[events]]` array of the document, kept apart from `doc`.
    pub events_doc: Option<Arc<toml::Value>>,
    pub overrides: Vec<Override>,
    /// The campaign run this scenario is (`descent sim/run --seed S --run-index K`), if any.
    pub case: Option<dispersion::CampaignCase>,
    table: Option<Arc<AtmosphereTable>>,
}

/// The value of `path` in the scenario, defaults included (a key left out of the file
/// reads as its default).
pub fn raw_value(scenario: &Scenario, path: &KeyPath) -> Option<toml::Value> {
    if let Some(value) = doc::get(&scenario.doc, path) {
        return Some(value.clone());
    }
    let raw: raw::RawScenario = toml::Value::Table(scenario.doc.clone()).try_into().ok()?;
    let full = toml::Value::try_from(&raw).ok()?;
    doc::get(full.as_table()?, path).cloned()
}

/// The dotted paths of `table`'s leaves (arrays count as leaves), under `prefix`.
fn collect_leaves(prefix: &str, table: &toml::Table, keys: &mut Vec<String>) {
    for (name, value) in table {
        let path = if prefix.is_empty() { name.clone() } else { format!("{prefix}.{name}") };
        match value {
            toml::Value::Table(inner) => collect_leaves(&path, inner, keys),
            _ => keys.push(path),
        }
    }
}

/// Sections whose keys cannot change once a run has started.
const FROZEN_SECTIONS: [&str; 6] = ["scenario", "atmosphere", "entry", "events", "dispersions", "attitude"];

impl Scenario {
    /// Builds a scenario from its text, applying `overrides`; `read_table` returns the text
    /// of an atmosphere table named relative to the scenario.
    pub fn from_source(
        source: Source,
        overrides: &[Override],
        read_table: &dyn Fn(&str) -> Result<String, TableReadError>,
    ) -> Result<Self, ScenarioError> {
        validate::build(Arc::new(source), overrides.to_vec(), validate::TableSource::Read(read_table), true)
    }

    /// The same scenario with one more value set, as a `set` event or the operator does
    /// during a run. Entry state, atmosphere, events and metadata are frozen.
    pub fn with_value(&self, key: &KeyPath, value: toml::Value) -> Result<Self, ScenarioError> {
        if let Some(section) = key.section().filter(|s| FROZEN_SECTIONS.contains(s)) {
            return Err(ScenarioError::Invalid {
                origin: self.source.label(),
                problems: vec![Problem {
                    key: key.to_string(),
                    location: Location::Unknown,
                    message: format!("`{section}.*` cannot be changed during a run"),
                }],
            });
        }
        validate::rebuild(self, Override { path: key.clone(), text: format!("{key}={value}"), value })
    }

    /// The whole document as the scenario stands (its events included).
    pub fn document(&self) -> toml::Table {
        let mut doc = self.doc.clone();
        if let Some(events) = &self.events_doc {
            doc.insert("events".into(), (**events).clone());
        }
        doc
    }

    /// The same scenario with more values set (a campaign's dispersed values). Unlike
    /// [`Scenario::with_value`] any section may change; the atmosphere table is not re-read.
    pub fn with_overrides(&self, extra: &[Override]) -> Result<Self, ScenarioError> {
        let mut overrides = self.overrides.clone();
        overrides.extend_from_slice(extra);
        validate::build(
            self.source.clone(),
            overrides,
            validate::TableSource::Loaded(self.table.clone()),
            false,
        )
    }

    /// The scenario document with its overrides applied, as TOML text.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(&self.document())
    }

    /// Every key a `set` may change during a run (defaults included), sorted: what the
    /// console's `:` prompt completes.
    pub fn settable_keys(&self) -> Vec<String> {
        let mut keys = Vec::new();
        collect_leaves("", &self.doc, &mut keys);
        let raw: Option<raw::RawScenario> = toml::Value::Table(self.doc.clone()).try_into().ok();
        if let Some(toml::Value::Table(full)) = raw.and_then(|r| toml::Value::try_from(&r).ok()) {
            collect_leaves("", &full, &mut keys);
        }
        keys.retain(|k| !FROZEN_SECTIONS.contains(&k.split('.').next().unwrap_or_default()));
        keys.extend(laws::parameter_keys().into_iter().map(String::from));
        keys.sort();
        keys.dedup();
        keys
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.config.name
    }
}

/// A `set` during a flight reads its value as the file would and checks the result by the
/// file's rules.
impl Reconfigurable for Scenario {
    type SetError = ScenarioError;

    fn config(&self) -> &Config {
        &self.config
    }

    fn with_set(&self, key: &KeyPath, value: &SetValue) -> Result<Self, ScenarioError> {
        self.with_value(key, doc::parse_value(value.as_str()))
    }
}

/// The engine's form of a value a file or an operator gives: its TOML text, which reads back
/// to the same value.
pub fn set_value(value: &toml::Value) -> SetValue {
    SetValue::new(value.to_string())
}
