//! The checker that range-checked scenario values report to: it collects every problem
//! under its key path, for the loader to locate in the file or the override it came from.

use descent_core::config::{KeyPath, Segment};
use descent_core::integrate::ticks;

/// The longest duration a scenario may give (the integer nanosecond clock holds 9.2e9 s).
pub(super) const MAX_DURATION_S: f64 = 1e9;

/// Collects problems, each under its key path.
#[derive(Default)]
pub(super) struct Checker {
    pub(super) problems: Vec<(KeyPath, String)>,
}

impl Checker {
    pub(super) fn problem(&mut self, key: &KeyPath, message: impl Into<String>) {
        self.problems.push((key.clone(), message.into()));
    }

    pub(super) fn require(&mut self, section: &str, name: &str, value: f64, ok: bool, rule: &str) -> f64 {
        // A section may be nested (`thrusters.roll`): its key path has one segment per part.
        let mut segments: Vec<Segment> = section.split('.').map(|s| Segment::Key(s.into())).collect();
        segments.push(Segment::Key(name.into()));
        let key = KeyPath(segments);
        if !value.is_finite() {
            self.problem(&key, format!("{value} is not a finite number"));
        } else if !ok {
            self.problem(&key, format!("{}: must be {rule}", readable(value)));
        }
        value
    }

    pub(super) fn positive(&mut self, section: &str, name: &str, value: f64) -> f64 {
        self.require(section, name, value, value > 0.0, "> 0")
    }

    pub(super) fn non_negative(&mut self, section: &str, name: &str, value: f64) -> f64 {
        self.require(section, name, value, value >= 0.0, ">= 0")
    }

    pub(super) fn negative(&mut self, section: &str, name: &str, value: f64) -> f64 {
        self.require(section, name, value, value < 0.0, "< 0")
    }

    pub(super) fn finite(&mut self, section: &str, name: &str, value: f64) -> f64 {
        self.require(section, name, value, true, "finite")
    }

    /// A positive duration, at least one nanosecond tick.
    pub(super) fn duration_ns(&mut self, section: &str, name: &str, value: f64) -> i64 {
        self.require(section, name, value, value >= 1e-9, ">= 1e-9 s (one clock tick)");
        self.require(
            section,
            name,
            value,
            value <= MAX_DURATION_S,
            "at most 1e9 s (the clock counts nanoseconds)",
        );
        ticks(value.clamp(0.0, MAX_DURATION_S))
    }

    /// A value in [low, high] (both finite).
    pub(super) fn within(
        &mut self,
        section: &str,
        name: &str,
        value: f64,
        (low, high): (f64, f64),
        why: &str,
    ) -> f64 {
        let rule = format!("within [{low:e}, {high:e}] ({why})");
        self.require(section, name, value, (low..=high).contains(&value), &rule)
    }
}

/// A number as a person reads it: plain, or in exponent form when very large or small.
fn readable(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude != 0.0 && !(1e-4..1e6).contains(&magnitude) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}
