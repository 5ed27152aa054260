//! A malfunction library as checked: the `[[malfunction]]` entries of a scenario file and of
//! the file its `malfunctions` key names, each with its trigger, actions, title and the
//! response the debrief expects; problems keyed and located like every key.

use serde::{Deserialize, Serialize};

use super::checker::{Checker, MAX_DURATION_S};
use super::doc;
use super::error::cap_echo;
use super::{Location, Problem, ScenarioError};
use descent_core::config::KeyPath;
use descent_core::control::JetId;
use descent_core::integrate::ticks;
use descent_core::malfunction::{
    Comparison, Condition, Expectation, ExpectedCommand, FaultAction, Malfunction, Quantity, Sensor, Trigger,
};
use descent_core::procedure::{Caller, Procedure};
use descent_core::sim::AlarmKind;

/// The largest sensor bias a malfunction may give (rad or rad/s): beyond it no sensor reads.
pub const MAX_BIAS: f64 = 1.0;
/// The largest factor a density shift may give.
pub const MAX_DENSITY_FACTOR: f64 = 10.0;

/// `[[malfunction]]` as written.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawMalfunction {
    pub id: String,
    #[serde(default)]
    pub title: String,
    pub at_s: Option<f64>,
    pub when: Option<String>,
    pub after: Option<String>,
    pub delay_s: Option<f64>,
    #[serde(default)]
    pub actions: Vec<RawAction>,
    #[serde(default = "recoverable_by_default")]
    pub recoverable: bool,
    pub expect: Option<RawExpect>,
}

fn recoverable_by_default() -> bool {
    true
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionKind {
    FailOff,
    StuckOn,
    Degrade,
    Bias,
    Density,
}

/// One action of a malfunction as written, e.g. `{ action = "degrade", jet = "roll+", factor = 0.5 }`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawAction {
    pub action: ActionKind,
    pub jet: Option<String>,
    pub factor: Option<f64>,
    pub sensor: Option<String>,
    pub offset: Option<f64>,
}

/// The response the debrief expects, as written.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawExpect {
    pub ack_within_s: Option<f64>,
    pub command: Option<String>,
    pub within_s: Option<f64>,
}

/// `[[procedure]]` as written: what calls it (an alarm's topic or a malfunction's id) and
/// its numbered steps.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawProcedure {
    pub id: String,
    #[serde(default)]
    pub title: String,
    pub alarm: Option<String>,
    pub malfunction: Option<String>,
    #[serde(default)]
    pub steps: Vec<String>,
}

/// The most steps a procedure may have, and the longest a step may be.
pub const MAX_STEPS: usize = 20;
pub const MAX_STEP_CHARS: usize = 200;

/// A library file: its `[[malfunction]]` and `[[procedure]]` entries.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLibraryFile {
    #[serde(default)]
    pub(super) malfunction: Vec<RawMalfunction>,
    #[serde(default)]
    pub(super) procedure: Vec<RawProcedure>,
}

/// One checked malfunction of the library.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// What the engine flies; an `after` trigger's index is the library's.
    pub malfunction: Malfunction,
    pub title: String,
    /// `built-in:…` or the file it was written in (the scenario's or the library file's).
    pub origin: String,
}

impl Entry {
    pub fn id(&self) -> &str {
        &self.malfunction.id
    }

    /// `at t = 40 s`, `when alpha_rad > 0.2`, `5 s after roll-off`, for `check` and the
    /// instructor.
    pub fn trigger_text(&self, library: &Library) -> String {
        match &self.malfunction.trigger {
            Trigger::At { at_ns } => format!("at t = {} s", descent_core::integrate::seconds(*at_ns)),
            Trigger::When(condition) => format!("when {}", condition.describe()),
            Trigger::After { index, delay_ns } => format!(
                "{} s after {}",
                descent_core::integrate::seconds(*delay_ns),
                library.entries.get(*index).map_or("?", Entry::id)
            ),
        }
    }
}

/// Every malfunction a scenario offers, in the order written (the scenario's own first).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Library {
    pub entries: Vec<Entry>,
    /// Every procedure, armed or not: alarms and malfunctions call them in every flight.
    pub procedures: Vec<Procedure>,
}

impl Library {
    pub fn find(&self, id: &str) -> Option<usize> {
        self.entries.iter().position(|e| e.id() == id)
    }

    pub fn ids(&self) -> Vec<&str> {
        self.entries.iter().map(Entry::id).collect()
    }
}

/// Problems found in a file other than the scenario's, located in its text.
pub(super) fn located(origin: &str, text: &str, problems: Vec<(KeyPath, String)>) -> ScenarioError {
    ScenarioError::Invalid {
        origin: origin.to_string(),
        problems: problems
            .into_iter()
            .map(|(key, message)| Problem {
                location: doc::locate(text, &key)
                    .map_or(Location::Unknown, |(line, column)| Location::File { line, column }),
                key: cap_echo(&key.to_string()),
                message: cap_echo(&message),
            })
            .collect(),
    }
}

/// One list of raw entries (the scenario's, or a library file's) with where they came from.
pub(super) struct Written<'a> {
    pub entries: &'a [RawMalfunction],
    pub procedures: &'a [RawProcedure],
    pub origin: String,
}

/// Checks every entry; the ids of all the lists together are unique, and an `after` names
/// one of them. Problems are
/// reported per list, in `checkers` (one per list, in the same order).
pub(super) fn check(lists: &[Written<'_>], checkers: &mut [Checker]) -> Library {
    let all_ids: Vec<&str> = lists.iter().flat_map(|l| l.entries.iter().map(|m| m.id.as_str())).collect();
    let mut entries = Vec::new();
    let mut position = 0;
    for (list, c) in lists.iter().zip(checkers.iter_mut()) {
        for (index, raw) in list.entries.iter().enumerate() {
            let field = |name: &str| key(&format!("malfunction[{index}].{name}"));
            if all_ids[..position].contains(&raw.id.as_str()) {
                c.problem(&field("id"), format!("`{}` is already the id of another malfunction", raw.id));
            }
            check_id(&raw.id, &field("id"), c);
            position += 1;
            let trigger = check_trigger(raw, &all_ids, &field, c);
            let actions = check_actions(raw, index, c);
            let expect = check_expect(raw.expect.as_ref(), &field, c);
            if let Some(trigger) = trigger {
                entries.push(Entry {
                    malfunction: Malfunction {
                        id: raw.id.clone(),
                        trigger,
                        actions,
                        recoverable: raw.recoverable,
                        expect,
                    },
                    title: if raw.title.is_empty() { raw.id.clone() } else { raw.title.clone() },
                    origin: list.origin.clone(),
                });
            }
        }
    }
    let mut library = Library { entries, procedures: Vec::new() };
    check_after_cycles(&library, lists, checkers);
    library.procedures = check_procedures(lists, &all_ids, checkers);
    library
}

/// The procedures of every list: unique ids, one caller (a known alarm topic, or a
/// malfunction of the library), 1 to 20 steps of text.
fn check_procedures(
    lists: &[Written<'_>],
    malfunction_ids: &[&str],
    checkers: &mut [Checker],
) -> Vec<Procedure> {
    let mut seen: Vec<&str> = Vec::new();
    let mut procedures = Vec::new();
    for (list, c) in lists.iter().zip(checkers.iter_mut()) {
        for (index, raw) in list.procedures.iter().enumerate() {
            let field = |name: &str| key(&format!("procedure[{index}].{name}"));
            if seen.contains(&raw.id.as_str()) {
                c.problem(&field("id"), format!("`{}` is already the id of another procedure", raw.id));
            }
            seen.push(&raw.id);
            check_id(&raw.id, &field("id"), c);
            let caller = match (&raw.alarm, &raw.malfunction) {
                (Some(topic), None) => match AlarmKind::TOPICS.iter().find(|t| **t == topic.as_str()) {
                    Some(known) => Some(Caller::Alarm(known)),
                    None => {
                        let topics = AlarmKind::TOPICS.join(", ");
                        c.problem(
                            &field("alarm"),
                            format!("unknown alarm `{}`: one of {topics}", cap_echo(topic)),
                        );
                        None
                    }
                },
                (None, Some(id)) if malfunction_ids.contains(&id.as_str()) => {
                    Some(Caller::Malfunction(id.clone()))
                }
                (None, Some(id)) => {
                    c.problem(
                        &field("malfunction"),
                        format!("no malfunction `{}` in the library", cap_echo(id)),
                    );
                    None
                }
                _ => {
                    c.problem(&field("id"), "give exactly one caller: `alarm` or `malfunction`");
                    None
                }
            };
            if raw.steps.is_empty() || raw.steps.len() > MAX_STEPS {
                c.problem(
                    &field("steps"),
                    format!("give 1 to {MAX_STEPS} steps ({} given)", raw.steps.len()),
                );
            }
            for (number, step) in raw.steps.iter().enumerate() {
                if step.trim().is_empty() || step.chars().count() > MAX_STEP_CHARS {
                    c.problem(
                        &field(&format!("steps[{number}]")),
                        format!("a step is 1 to {MAX_STEP_CHARS} characters of text"),
                    );
                }
            }
            if let Some(caller) = caller {
                let title = if raw.title.is_empty() { raw.id.clone() } else { raw.title.clone() };
                procedures.push(Procedure { id: raw.id.clone(), title, caller, steps: raw.steps.clone() });
            }
        }
    }
    procedures
}

fn key(text: &str) -> KeyPath {
    KeyPath::parse(text).unwrap_or_default()
}

fn check_id(id: &str, at: &KeyPath, c: &mut Checker) {
    let fine = |ch: char| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_' || ch == '+';
    if id.is_empty() || id.len() > 64 || !id.chars().all(fine) {
        c.problem(at, "an id is 1 to 64 letters, digits, `-`, `_` or `+` (it is typed after --malfunction)");
    }
}

fn check_trigger(
    raw: &RawMalfunction,
    ids: &[&str],
    field: &dyn Fn(&str) -> KeyPath,
    c: &mut Checker,
) -> Option<Trigger> {
    let given = [raw.at_s.is_some(), raw.when.is_some(), raw.after.is_some()];
    if given.iter().filter(|g| **g).count() != 1 {
        c.problem(&field("id"), "give exactly one trigger: `at_s`, `when` or `after`");
        return None;
    }
    if raw.delay_s.is_some() && raw.after.is_none() {
        c.problem(&field("delay_s"), "is only used with `after`");
    }
    if let Some(at_s) = raw.at_s {
        if !(at_s.is_finite() && (0.0..=MAX_DURATION_S).contains(&at_s)) {
            c.problem(&field("at_s"), format!("{at_s}: must be within [0, 1e9] s"));
            return None;
        }
        return Some(Trigger::At { at_ns: ticks(at_s) });
    }
    if let Some(text) = &raw.when {
        return match parse_condition(text) {
            Ok(condition) => Some(Trigger::When(condition)),
            Err(message) => {
                c.problem(&field("when"), message);
                None
            }
        };
    }
    let first = raw.after.as_deref().unwrap_or_default();
    let delay_s = raw.delay_s.unwrap_or(0.0);
    if !(delay_s.is_finite() && (0.0..=MAX_DURATION_S).contains(&delay_s)) {
        c.problem(&field("delay_s"), format!("{delay_s}: must be within [0, 1e9] s"));
        return None;
    }
    if first == raw.id {
        c.problem(&field("after"), "a malfunction cannot start after itself");
        return None;
    }
    match ids.iter().position(|id| *id == first) {
        Some(index) => Some(Trigger::After { index, delay_ns: ticks(delay_s) }),
        None => {
            c.problem(&field("after"), format!("no malfunction `{first}` (ids: {})", ids.join(", ")));
            None
        }
    }
}

/// `QUANTITY OP NUMBER`, e.g. `alpha_rad > 0.2`.
pub fn parse_condition(text: &str) -> Result<Condition, String> {
    let quantities: Vec<&str> = Quantity::ALL.iter().map(|q| q.name()).collect();
    let shape = || {
        format!(
            "`{}`: write QUANTITY OP NUMBER, e.g. `alpha_rad > 0.2` (quantities: {}; OP: <, <=, >, >=)",
            cap_echo(text),
            quantities.join(", ")
        )
    };
    let parts: Vec<&str> = text.split_whitespace().collect();
    let [name, symbol, number] = parts[..] else { return Err(shape()) };
    let quantity = Quantity::from_name(name).ok_or_else(|| {
        format!("unknown quantity `{}` (quantities: {})", cap_echo(name), quantities.join(", "))
    })?;
    let comparison = Comparison::from_symbol(symbol)
        .ok_or_else(|| format!("unknown comparison `{}` (use <, <=, > or >=)", cap_echo(symbol)))?;
    let threshold: f64 = number.parse().map_err(|_| shape())?;
    if !threshold.is_finite() {
        return Err(format!("{threshold}: the threshold must be a finite number"));
    }
    Ok(Condition { quantity, comparison, threshold })
}

fn check_actions(raw: &RawMalfunction, index: usize, c: &mut Checker) -> Vec<FaultAction> {
    if raw.actions.is_empty() {
        c.problem(&key(&format!("malfunction[{index}].actions")), "give at least one action");
    }
    let mut actions = Vec::new();
    for (number, action) in raw.actions.iter().enumerate() {
        let field = |name: &str| key(&format!("malfunction[{index}].actions[{number}].{name}"));
        if let Some(checked) = check_action(action, &field, c) {
            actions.push(checked);
        }
    }
    actions
}

fn check_action(a: &RawAction, field: &dyn Fn(&str) -> KeyPath, c: &mut Checker) -> Option<FaultAction> {
    use ActionKind as K;
    let needs = |name: &str, given: bool, wanted: bool, c: &mut Checker| {
        if given && !wanted {
            c.problem(&field(name), format!("is not used by the `{}` action", kind_name(a.action)));
        }
    };
    needs("jet", a.jet.is_some(), matches!(a.action, K::FailOff | K::StuckOn | K::Degrade), c);
    needs("factor", a.factor.is_some(), matches!(a.action, K::Degrade | K::Density), c);
    needs("sensor", a.sensor.is_some(), a.action == K::Bias, c);
    needs("offset", a.offset.is_some(), a.action == K::Bias, c);
    let jet = |c: &mut Checker| -> Option<JetId> {
        let Some(name) = a.jet.as_deref() else {
            c.problem(&field("action"), format!("the `{}` action needs `jet`", kind_name(a.action)));
            return None;
        };
        let found = JetId::from_name(name);
        if found.is_none() {
            let names: Vec<&str> = JetId::ALL.iter().map(|j| j.name()).collect();
            c.problem(
                &field("jet"),
                format!("unknown jet `{}` (jets: {})", cap_echo(name), names.join(", ")),
            );
        }
        found
    };
    let factor = |c: &mut Checker, range: (f64, f64), rule: &str| -> Option<f64> {
        let Some(value) = a.factor else {
            c.problem(&field("action"), format!("the `{}` action needs `factor`", kind_name(a.action)));
            return None;
        };
        let fine = value.is_finite() && value > range.0 && value <= range.1;
        if !fine {
            c.problem(&field("factor"), format!("{value}: must be {rule}"));
        }
        fine.then_some(value)
    };
    match a.action {
        K::FailOff => jet(c).map(FaultAction::FailOff),
        K::StuckOn => jet(c).map(FaultAction::StuckOn),
        K::Degrade => {
            let (jet, factor) =
                (jet(c), factor(c, (0.0, 1.0 - f64::EPSILON), "within (0, 1) (a share of the rated thrust)"));
            Some(FaultAction::Degrade { jet: jet?, factor: factor? })
        }
        K::Density => {
            let rule = format!("within (0, {MAX_DENSITY_FACTOR}] (times the atmosphere model's density)");
            factor(c, (0.0, MAX_DENSITY_FACTOR), &rule).map(|factor| FaultAction::DensityScale { factor })
        }
        K::Bias => {
            let sensor = match a.sensor.as_deref() {
                None => {
                    c.problem(
                        &field("action"),
                        "the `bias` action needs `sensor` (alpha_rad or omega_x_rad_s)",
                    );
                    None
                }
                Some(name) => {
                    let found = Sensor::from_name(name);
                    if found.is_none() {
                        c.problem(
                            &field("sensor"),
                            format!(
                                "unknown sensor `{}` (sensors: alpha_rad, omega_x_rad_s)",
                                cap_echo(name)
                            ),
                        );
                    }
                    found
                }
            };
            let offset = match a.offset {
                None => {
                    c.problem(&field("action"), "the `bias` action needs `offset`");
                    None
                }
                Some(v) if !(v.is_finite() && v != 0.0 && v.abs() <= MAX_BIAS) => {
                    c.problem(
                        &field("offset"),
                        format!("{v}: must be non-zero and within [-{MAX_BIAS}, {MAX_BIAS}]"),
                    );
                    None
                }
                Some(v) => Some(v),
            };
            Some(FaultAction::Bias { sensor: sensor?, offset: offset? })
        }
    }
}

fn kind_name(kind: ActionKind) -> &'static str {
    match kind {
        ActionKind::FailOff => "fail_off",
        ActionKind::StuckOn => "stuck_on",
        ActionKind::Degrade => "degrade",
        ActionKind::Bias => "bias",
        ActionKind::Density => "density",
    }
}

fn check_expect(raw: Option<&RawExpect>, field: &dyn Fn(&str) -> KeyPath, c: &mut Checker) -> Expectation {
    let Some(raw) = raw else { return Expectation::default() };
    let mut expect = Expectation::default();
    if let Some(seconds) = raw.ack_within_s {
        if seconds.is_finite() && seconds > 0.0 {
            expect.ack_within_s = Some(seconds);
        } else {
            c.problem(&field("expect.ack_within_s"), format!("{seconds}: must be > 0"));
        }
    }
    match (&raw.command, raw.within_s) {
        (Some(command), Some(seconds)) if seconds.is_finite() && seconds > 0.0 => {
            match command.split_once('=').map(|(key, value)| (KeyPath::parse(key.trim()), value.trim())) {
                Some((Ok(key), value)) => {
                    let (key, value) = (key.to_string(), value.to_string());
                    expect.command = Some(ExpectedCommand { key, value, within_s: seconds });
                }
                Some((Err(e), _)) => c.problem(&field("expect.command"), e.to_string()),
                None => c.problem(&field("expect.command"), "a command as typed at `:`: KEY=VALUE"),
            }
        }
        (Some(_), Some(seconds)) => c.problem(&field("expect.within_s"), format!("{seconds}: must be > 0")),
        (Some(_), None) => c.problem(&field("expect.command"), "needs `within_s` beside it"),
        (None, Some(_)) => c.problem(&field("expect.within_s"), "is only used with `command`"),
        (None, None) => {}
    }
    if raw.ack_within_s.is_none() && raw.command.is_none() && raw.within_s.is_none() {
        c.problem(&field("expect"), "give `ack_within_s`, or `command` and `within_s`");
    }
    expect
}

/// `after` chains must end: a malfunction cannot wait, through others, on itself.
fn check_after_cycles(library: &Library, lists: &[Written<'_>], checkers: &mut [Checker]) {
    for (start, entry) in library.entries.iter().enumerate() {
        let mut seen = vec![start];
        let mut current = &entry.malfunction.trigger;
        while let Trigger::After { index, .. } = current {
            if seen.contains(index) {
                if *index == start {
                    let (list, position) = list_of(lists, start);
                    checkers[list].problem(
                        &key(&format!("malfunction[{position}].after")),
                        format!("`{}` waits on itself through other malfunctions", entry.id()),
                    );
                }
                break;
            }
            seen.push(*index);
            current = match library.entries.get(*index) {
                Some(next) => &next.malfunction.trigger,
                None => break,
            };
        }
    }
}

/// Which list the `index`-th entry of all the lists is in, and its position there.
fn list_of(lists: &[Written<'_>], mut index: usize) -> (usize, usize) {
    for (number, list) in lists.iter().enumerate() {
        if index < list.entries.len() {
            return (number, index);
        }
        index -= list.entries.len();
    }
    (0, 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Origin, Scenario, Source, TableReadError};
    use descent_core::malfunction::Quantity;

    /// bakry2022 with `own` appended and `library` as the file `lib.toml` beside it.
    fn load_with(own: &str, library: Option<&str>) -> Result<Scenario, ScenarioError> {
        let base = crate::builtin::scenario("bakry2022").unwrap().text;
        let head = if library.is_some() { "malfunctions = \"lib.toml\"\n" } else { "" };
        let text = format!("{head}{base}\n{own}");
        let library = library.map(str::to_string);
        let read = move |name: &str| -> Result<String, TableReadError> {
            match (name, &library) {
                ("lib.toml", Some(text)) => Ok(text.clone()),
                _ => crate::builtin::table(name)
                    .map(str::to_string)
                    .ok_or_else(|| TableReadError(format!("no file `{name}`"))),
            }
        };
        let source = Source { origin: Origin::File("/tmp/s/edl.toml".into()), text };
        Scenario::from_source(source, &[], &read)
    }

    fn problems(result: Result<Scenario, ScenarioError>) -> String {
        result.err().map(|e| e.to_string()).unwrap_or_else(|| "loaded".into())
    }

    const ROLL_OFF: &str =
        "[[malfunction]]\nid = \"a\"\nat_s = 5.0\nactions = [{ action = \"fail_off\", jet = \"roll-\" }]\n";

    #[test]
    fn the_shipped_library_offers_every_kind_of_malfunction() {
        let scenario = crate::load("bakry2022", &[]).unwrap();
        let entries = &scenario.malfunctions.entries;
        assert!(entries.len() >= 8, "{}", entries.len());
        let has = |test: &dyn Fn(&Entry) -> bool| entries.iter().any(test);
        let acts = |e: &Entry, test: fn(&FaultAction) -> bool| e.malfunction.actions.iter().any(test);
        assert!(has(
            &|e| e.malfunction.actions.len() == 1 && acts(e, |a| matches!(a, FaultAction::FailOff(_)))
        ));
        assert!(has(&|e| e.malfunction.actions.len() >= 2), "a stacked double fault");
        assert!(has(&|e| acts(e, |a| matches!(a, FaultAction::StuckOn(_)))
            && matches!(e.malfunction.trigger, Trigger::When(c) if c.quantity == Quantity::AltitudeM)));
        assert!(has(&|e| acts(e, |a| matches!(a, FaultAction::Bias { .. }))));
        assert!(has(&|e| acts(e, |a| matches!(a, FaultAction::DensityScale { .. }))));
        assert!(has(&|e| acts(e, |a| matches!(a, FaultAction::Degrade { .. }))));
        assert!(has(&|e| matches!(e.malfunction.trigger, Trigger::After { .. })));
        assert!(has(&|e| !e.malfunction.recoverable));
        assert!(entries.iter().all(|e| e.origin == "built-in:malfunctions/mars-edl.toml"));
        for name in crate::builtin::names() {
            assert_eq!(crate::load(&name, &[]).unwrap().malfunctions.entries.len(), entries.len(), "{name}");
        }
    }

    #[test]
    fn a_scenario_offers_its_own_entries_and_its_library_files() {
        let library = ROLL_OFF.replace("\"a\"", "\"b\"");
        let scenario = load_with(ROLL_OFF, Some(&library)).unwrap();
        assert_eq!(scenario.malfunctions.ids(), ["a", "b"]);
        assert_eq!(scenario.malfunctions.entries[1].origin, "/tmp/s/lib.toml");
        assert!(scenario.config.malfunctions.is_empty(), "nothing flies unless armed");
        let doc = scenario.drill_document();
        assert!(!doc.contains("fail_off"), "a drill's view of the scenario hides them: {doc}");
    }

    #[test]
    fn bad_entries_are_refused_with_their_line_and_column() {
        let cases = [
            (ROLL_OFF.replace("at_s = 5.0", "when = \"alfa_rad > 0.2\""), "unknown quantity `alfa_rad`"),
            (ROLL_OFF.replace("at_s = 5.0", "when = \"alpha_rad == 0.2\""), "unknown comparison `==`"),
            (ROLL_OFF.replace("at_s = 5.0", "when = \"alpha_rad >\""), "write QUANTITY OP NUMBER"),
            (ROLL_OFF.replace("roll-", "roll"), "unknown jet `roll`"),
            (ROLL_OFF.replace("at_s = 5.0", "after = \"zz\""), "no malfunction `zz`"),
            (ROLL_OFF.replace("at_s = 5.0", "at_s = 5.0\nwhen = \"mach < 3\""), "exactly one trigger"),
            (ROLL_OFF.replace("[{ action = \"fail_off\", jet = \"roll-\" }]", "[]"), "at least one action"),
            (
                ROLL_OFF.replace("jet = \"roll-\"", "jet = \"roll-\", factor = 0.5"),
                "not used by the `fail_off`",
            ),
            (
                ROLL_OFF
                    .replace("\"fail_off\", jet = \"roll-\"", "\"degrade\", jet = \"roll-\", factor = 1.5"),
                "within (0, 1)",
            ),
            (
                ROLL_OFF
                    .replace("\"fail_off\", jet = \"roll-\"", "\"bias\", sensor = \"mach\", offset = 0.1"),
                "unknown sensor `mach`",
            ),
            (format!("{ROLL_OFF}{ROLL_OFF}"), "already the id"),
            (
                ROLL_OFF.replace("at_s = 5.0", "at_s = 5.0\nexpect = { command = \"control.law=off\" }"),
                "needs `within_s`",
            ),
        ];
        for (text, wanted) in cases {
            let message = problems(load_with(&text, None));
            assert!(message.contains(wanted), "{wanted}: {message}");
            assert!(message.contains("/tmp/s/edl.toml:"), "located in the scenario: {message}");
            let line_column = message.split("/tmp/s/edl.toml:").nth(2).unwrap_or_default();
            assert!(line_column.split(':').take(2).all(|n| n.parse::<usize>().is_ok()), "{message}");
        }
    }

    #[test]
    fn a_library_files_problems_are_located_in_it() {
        let library = ROLL_OFF.replace("roll-", "roll~");
        let message = problems(load_with("", Some(&library)));
        assert!(message.contains("/tmp/s/lib.toml:4:"), "{message}");
        assert!(message.contains("unknown jet `roll~`"), "{message}");
        let missing = problems(load_with("", None).map(|_| ()).and_then(|_| {
            let source = Source {
                origin: Origin::File("/tmp/s/edl.toml".into()),
                text: format!(
                    "malfunctions = \"gone.toml\"\n{}",
                    crate::builtin::scenario("bakry2022").unwrap().text
                ),
            };
            Scenario::from_source(source, &[], &|name: &str| {
                crate::builtin::table(name)
                    .map(str::to_string)
                    .ok_or_else(|| TableReadError(format!("no file `{name}`")))
            })
        }));
        assert!(
            missing
                .contains("/tmp/s/edl.toml:1:1: malfunctions: cannot read `gone.toml`: no file `gone.toml`"),
            "{missing}"
        );
    }

    #[test]
    fn after_chains_must_end() {
        let text = "[[malfunction]]\nid = \"a\"\nafter = \"b\"\nactions = [{ action = \"fail_off\", jet = \"roll-\" }]\n\
                    [[malfunction]]\nid = \"b\"\nafter = \"a\"\nactions = [{ action = \"fail_off\", jet = \"roll+\" }]\n";
        assert!(problems(load_with(text, None)).contains("waits on itself"));
    }
}
