//! The scenario as a TOML document: key paths (`vehicle.mass_kg`, `events[1].time_s`),
//! `--set` overrides applied to it, and where a key stands in the file (line:column).

use descent_core::config::{KeyError, KeyPath, Segment};

/// The key path of a place serde reported (a field it could not read).
pub fn key_path_of(path: &serde_path_to_error::Path) -> KeyPath {
    use serde_path_to_error::Segment as S;
    KeyPath(
        path.iter()
            .filter_map(|segment| match segment {
                S::Seq { index } => Some(Segment::Index(*index)),
                S::Map { key } => Some(Segment::Key(key.clone())),
                S::Enum { variant } => Some(Segment::Key(variant.clone())),
                S::Unknown => None,
            })
            .collect(),
    )
}

/// Reads a `--set` value: TOML syntax (`0.5`, `true`, `"text"`, `[1, 2]`), and a bare word
/// (`variable`) as a string.
pub fn parse_value(text: &str) -> toml::Value {
    let wrapped = format!("value = {text}");
    match toml::from_str::<toml::Table>(&wrapped) {
        Ok(mut table) => table.remove("value").unwrap_or_else(|| toml::Value::String(text.to_string())),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

/// Sets `path` in `doc` to `value`, creating missing tables on the way.
pub fn set(doc: &mut toml::Table, path: &KeyPath, value: toml::Value) -> Result<(), KeyError> {
    let Some((last, parents)) = path.0.split_last() else { return Err(KeyError("empty key".to_string())) };
    let mut current = Current::Table(doc);
    for (depth, segment) in parents.iter().enumerate() {
        let next = path.0.get(depth + 1);
        current = current.descend(segment, next, path)?;
    }
    current.assign(last, value, path)
}

enum Current<'a> {
    Table(&'a mut toml::Table),
    Array(&'a mut Vec<toml::Value>),
}

impl<'a> Current<'a> {
    fn descend(
        self,
        segment: &Segment,
        next: Option<&Segment>,
        path: &KeyPath,
    ) -> Result<Current<'a>, KeyError> {
        let empty_container = || match next {
            Some(Segment::Index(_)) => toml::Value::Array(Vec::new()),
            _ => toml::Value::Table(toml::Table::new()),
        };
        let value = match (self, segment) {
            (Current::Table(table), Segment::Key(key)) => {
                table.entry(key.clone()).or_insert_with(empty_container)
            }
            (Current::Array(array), Segment::Index(index)) => {
                let len = array.len();
                array.get_mut(*index).ok_or_else(|| {
                    KeyError(format!("{path}: index {index} is out of range ({len} entries)"))
                })?
            }
            _ => return Err(KeyError(format!("{path}: does not match the document's structure"))),
        };
        match value {
            toml::Value::Table(table) => Ok(Current::Table(table)),
            toml::Value::Array(array) => Ok(Current::Array(array)),
            _ => Err(KeyError(format!("{path}: a part of this path is a value, not a table"))),
        }
    }

    fn assign(self, segment: &Segment, value: toml::Value, path: &KeyPath) -> Result<(), KeyError> {
        match (self, segment) {
            (Current::Table(table), Segment::Key(key)) => {
                table.insert(key.clone(), value);
                Ok(())
            }
            (Current::Array(array), Segment::Index(index)) => {
                let len = array.len();
                let slot = array.get_mut(*index).ok_or_else(|| {
                    KeyError(format!("{path}: index {index} is out of range ({len} entries)"))
                })?;
                *slot = value;
                Ok(())
            }
            _ => Err(KeyError(format!("{path}: does not match the document's structure"))),
        }
    }
}

/// Reads the value at `path`, if present.
pub fn get<'a>(doc: &'a toml::Table, path: &KeyPath) -> Option<&'a toml::Value> {
    let mut segments = path.0.iter();
    let Some(Segment::Key(first)) = segments.next() else { return None };
    let mut value = doc.get(first)?;
    for segment in segments {
        value = match (value, segment) {
            (toml::Value::Table(table), Segment::Key(key)) => table.get(key)?,
            (toml::Value::Array(array), Segment::Index(index)) => array.get(*index)?,
            _ => return None,
        };
    }
    Some(value)
}

/// 1-based line and column of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Where `path` is written in `text` (its key, or the nearest enclosing one that is).
pub fn locate(text: &str, path: &KeyPath) -> Option<(usize, usize)> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let mut table: Option<&DeTable> = Some(root.get_ref());
    let mut array: Option<&toml::de::DeArray> = None;
    let mut best: Option<usize> = None;
    for segment in &path.0 {
        let value = match (segment, table, array) {
            (Segment::Key(key), Some(t), _) => {
                let Some((key_span, value)) = t.get_key_value(key.as_str()) else { break };
                best = Some(key_span.span().start);
                value
            }
            (Segment::Index(index), _, Some(a)) => {
                let Some(value) = a.get(*index) else { break };
                best = Some(value.span().start);
                value
            }
            _ => break,
        };
        table = None;
        array = None;
        match value.get_ref() {
            DeValue::Table(t) => table = Some(t),
            DeValue::Array(a) => array = Some(a),
            _ => {}
        }
    }
    best.map(|offset| line_column(text, offset))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_parse_and_print() {
        let path = KeyPath::parse("events[1].time_s").unwrap();
        assert_eq!(path.to_string(), "events[1].time_s");
        assert_eq!(KeyPath::parse("events.1.time_s").unwrap(), path);
        assert!(KeyPath::parse("a..b").is_err());
    }

    #[test]
    fn values_parse_as_toml_or_words() {
        assert_eq!(parse_value("0.5"), toml::Value::Float(0.5));
        assert_eq!(parse_value("3"), toml::Value::Integer(3));
        assert_eq!(parse_value("variable"), toml::Value::String("variable".into()));
        assert_eq!(parse_value("\"x y\""), toml::Value::String("x y".into()));
    }

    #[test]
    fn set_creates_sections_and_get_reads_back() {
        let mut doc: toml::Table = toml::from_str("[a]\nb = 1\n[[events]]\nt = 1\n").unwrap();
        set(&mut doc, &KeyPath::parse("a.b").unwrap(), toml::Value::Integer(2)).unwrap();
        set(&mut doc, &KeyPath::parse("output.every").unwrap(), toml::Value::Float(0.5)).unwrap();
        set(&mut doc, &KeyPath::parse("events[0].t").unwrap(), toml::Value::Integer(7)).unwrap();
        assert_eq!(get(&doc, &KeyPath::parse("a.b").unwrap()), Some(&toml::Value::Integer(2)));
        assert_eq!(get(&doc, &KeyPath::parse("output.every").unwrap()), Some(&toml::Value::Float(0.5)));
        assert_eq!(get(&doc, &KeyPath::parse("events[0].t").unwrap()), Some(&toml::Value::Integer(7)));
        assert!(set(&mut doc, &KeyPath::parse("events[3].t").unwrap(), toml::Value::Integer(7)).is_err());
        assert!(set(&mut doc, &KeyPath::parse("a.b.c").unwrap(), toml::Value::Integer(7)).is_err());
    }

    #[test]
    fn keys_are_located_by_line_and_column() {
        let text = "[vehicle]\nmass_kg = 5\n\n[[events]]\ntime_s = 1\n[[events]]\n  time_s = 2\n";
        assert_eq!(locate(text, &KeyPath::parse("vehicle.mass_kg").unwrap()), Some((2, 1)));
        assert_eq!(locate(text, &KeyPath::parse("events[1].time_s").unwrap()), Some((7, 3)));
        assert_eq!(locate(text, &KeyPath::parse("vehicle.nothing").unwrap()), Some((1, 2)));
        assert_eq!(locate(text, &KeyPath::parse("nothing").unwrap()), None);
    }
}
