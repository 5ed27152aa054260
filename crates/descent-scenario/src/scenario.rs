//! The checked scenario: the engine's values with the document they came from (its text,
//! origin and overrides), what a `set` may change during a flight, and the keys it offers.

use std::path::PathBuf;
use std::sync::Arc;

use descent_core::config::{Config, KeyError, KeyPath, Reconfigurable, SetValue};
use descent_core::model::AtmosphereTable;

use super::ScenarioError;
use super::doc;

impl Scenario {
    /// A content hash (64-bit FNV-1a, 16 hex digits) of what this scenario flies: its text,
    /// its overrides and its atmosphere table. Shards of one campaign share it; a shard flown
    /// from an edited file under the same name does not.
    pub fn content_hash(&self) -> String {
        let mut hash = Fnv1a::default();
        hash.write(self.source.text.as_bytes());
        for o in &self.overrides {
            hash.write(b"\n--set ");
            hash.write(o.text.as_bytes());
        }
        if let Some(table) = &self.table {
            hash.write(format!("\n{table:?}").as_bytes());
        }
        format!("{:016x}", hash.0)
    }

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

/// 64-bit FNV-1a: small, stable across builds and platforms, and enough to tell scenarios
/// apart (not to resist forgery).
struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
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
    /// `[control.external]`: how to reach an external law, if the scenario says.
    pub external: ExternalLawKeys,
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
    pub case: Option<CampaignCase>,
    pub(crate) table: Option<Arc<AtmosphereTable>>,
    /// The malfunctions it offers (`config.malfunctions` holds those a flight arms).
    pub malfunctions: Arc<super::library::Library>,
}

/// `[control.external]` as checked: the command or the address of the law, and how long to
/// wait for it. The drivers reach the law; the engine only asks it.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalLawKeys {
    pub exec: Option<String>,
    pub connect: Option<String>,
    pub timeout_s: f64,
    pub start_timeout_s: f64,
}

impl Default for ExternalLawKeys {
    fn default() -> Self {
        Self { exec: None, connect: None, timeout_s: 2.0, start_timeout_s: 10.0 }
    }
}

/// The value of `path` in the scenario, defaults included (a key left out of the file
/// reads as its default).
pub fn raw_value(scenario: &Scenario, path: &KeyPath) -> Option<toml::Value> {
    if let Some(value) = doc::get(&scenario.doc, path) {
        return Some(value.clone());
    }
    // The laws' keys are not the raw scenario's (the laws read them): without them, the
    // document reads back with every default filled in.
    let mut fixed = scenario.doc.clone();
    super::laws::strip(&mut fixed);
    let raw: super::raw::RawScenario = toml::Value::Table(fixed).try_into().ok()?;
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

/// The table of `[control]` that cannot change once a run has started: the law a flight
/// started with is the one it talks to.
pub(crate) const FROZEN_CONTROL_TABLE: &str = "control.external";

/// Sections whose keys cannot change once a run has started.
pub(crate) const FROZEN_SECTIONS: [&str; 6] =
    ["scenario", "atmosphere", "entry", "events", "dispersions", "attitude"];

impl Scenario {
    /// The whole document as the scenario stands (its events included).
    pub fn document(&self) -> toml::Table {
        let mut doc = self.doc.clone();
        if let Some(events) = &self.events_doc {
            doc.insert("events".into(), (**events).clone());
        }
        doc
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
        let raw: Option<super::raw::RawScenario> = toml::Value::Table(self.doc.clone()).try_into().ok();
        if let Some(toml::Value::Table(full)) = raw.and_then(|r| toml::Value::try_from(&r).ok()) {
            collect_leaves("", &full, &mut keys);
        }
        keys.retain(|k| {
            !FROZEN_SECTIONS.contains(&k.split('.').next().unwrap_or_default())
                && !k.starts_with(FROZEN_CONTROL_TABLE)
        });
        keys.extend(super::laws::parameter_keys().into_iter().map(String::from));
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

/// Which run of which campaign a scenario is. Its drawn values and jet faults follow from
/// these and the base scenario only: they are not in the scenario's text, and its faults are
/// not among its overrides, so whatever must fly the case again draws it again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CampaignCase {
    /// The campaign's master seed.
    pub seed: u64,
    pub run_index: u64,
    /// How many of the scenario's overrides are the base's own (the draw's come after).
    pub base_overrides: usize,
}
