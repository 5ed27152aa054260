//! The control laws' parameters in a scenario: every registered law's keys (its
//! [`Parameter`]s under `[control]`), read from the document, range-checked by the law's
//! own rules, and filled from their fallbacks when absent. The keys are taken out of the
//! document before serde reads the fixed sections, so a law needs no raw struct of its own.

use descent_core::control::law::{Fallback, Rule};
use descent_core::control::{LawKind, LawValues, Parameter};

use super::checker::Checker;
use super::doc;
use descent_core::config::{KeyPath, Segment};

fn every_parameter() -> impl Iterator<Item = &'static Parameter> {
    LawKind::ALL.iter().flat_map(|kind| kind.parameters())
}

fn path(key: &str) -> KeyPath {
    KeyPath::parse(key).unwrap_or_default()
}

/// `control.<table>` for a law's own table (keys of three segments), None for keys directly
/// under `[control]`.
fn law_table(parameter: &Parameter) -> Option<&'static str> {
    let mut segments = parameter.key.split('.');
    let (_, table, _) = (segments.next()?, segments.next()?, segments.next()?);
    Some(table)
}

/// Removes every law key (and every law's table) from `doc`, so serde sees the fixed
/// sections only.
pub(super) fn strip(doc: &mut toml::Table) {
    let Some(toml::Value::Table(control)) = doc.get_mut("control") else { return };
    for parameter in every_parameter() {
        match law_table(parameter) {
            Some(table) => control.remove(table),
            None => control.remove(parameter.short_name()),
        };
    }
}

/// Reads, checks and completes every law's parameters from `doc` (after overrides).
pub(super) fn check(doc: &toml::Table, c: &mut Checker) -> LawValues {
    let mut values = LawValues::default();
    for parameter in every_parameter() {
        if let Some(value) = read(doc, parameter, &values, c) {
            values.insert(parameter.key, value);
        }
    }
    for parameter in every_parameter() {
        if let (Rule::NonNegativeAtMost(bound), true) = (parameter.rule, values.contains(parameter.key)) {
            let (value, limit) = (values.get(parameter.key), values.get(bound));
            if value > limit {
                c.problem(&path(parameter.key), format!("{value}: must be at most {bound} = {limit}"));
            }
        }
    }
    check_unknown_keys(doc, c);
    values
}

/// One parameter's value: from the document, or its fallback.
fn read(doc: &toml::Table, parameter: &Parameter, done: &LawValues, c: &mut Checker) -> Option<f64> {
    let key = path(parameter.key);
    // Where a value the scenario does not give comes from, for the message if it breaks
    // the rule: a fallback obeys the same rule as an explicit value.
    let mut derived_from = None;
    let value = match doc::get(doc, &key) {
        Some(toml::Value::Float(v)) => *v,
        Some(toml::Value::Integer(v)) => *v as f64,
        Some(other) => {
            c.problem(&key, format!("invalid type: {}, expected a number", other.type_str()));
            return None;
        }
        None => match parameter.fallback {
            Fallback::Required => {
                c.problem(&key, "missing: this key is required");
                return None;
            }
            Fallback::Value(v) => v,
            Fallback::Scaled { key: source, factor } => {
                let base = if done.contains(source) { Some(done.get(source)) } else { number(doc, source) };
                derived_from =
                    Some(if factor == 1.0 { source.to_string() } else { format!("{factor} × {source}") });
                base? * factor
            }
        },
    };
    let (ok, rule) = match parameter.rule {
        Rule::Positive => (value > 0.0, "> 0"),
        Rule::NonNegative | Rule::NonNegativeAtMost(_) => (value >= 0.0, ">= 0"),
    };
    let shown = match &derived_from {
        Some(source) => format!("{value} (not given: taken from {source}; give `{}`)", parameter.key),
        None => value.to_string(),
    };
    if !value.is_finite() {
        c.problem(&key, format!("{shown} is not a finite number"));
        None
    } else if !ok {
        c.problem(&key, format!("{shown}: must be {rule}"));
        None
    } else {
        Some(value)
    }
}

/// A scenario key read as a number (for a fallback that scales it).
fn number(doc: &toml::Table, key: &str) -> Option<f64> {
    match doc::get(doc, &path(key))? {
        toml::Value::Float(v) => Some(*v),
        toml::Value::Integer(v) => Some(*v as f64),
        _ => None,
    }
}

/// A key inside a law's table that the law does not declare.
fn check_unknown_keys(doc: &toml::Table, c: &mut Checker) {
    let Some(toml::Value::Table(control)) = doc.get("control") else { return };
    let tables: Vec<&str> = every_parameter().filter_map(law_table).collect();
    for table in tables.iter().copied().collect::<std::collections::BTreeSet<_>>() {
        let known: Vec<&str> =
            every_parameter().filter(|p| law_table(p) == Some(table)).map(Parameter::short_name).collect();
        match control.get(table) {
            Some(toml::Value::Table(entries)) => {
                for name in entries.keys().filter(|name| !known.contains(&name.as_str())) {
                    let key = KeyPath(vec![
                        Segment::Key("control".into()),
                        Segment::Key(table.into()),
                        Segment::Key(name.clone()),
                    ]);
                    c.problem(&key, format!("unknown key, expected one of {}", known.join(", ")));
                }
            }
            Some(other) => c.problem(
                &path(&format!("control.{table}")),
                format!("invalid type: {}, expected a table", other.type_str()),
            ),
            None => {}
        }
    }
}

/// The law keys `--set`, `:` and sweeps can change, for completion and help.
pub fn parameter_keys() -> Vec<&'static str> {
    every_parameter().map(|p| p.key).collect()
}
