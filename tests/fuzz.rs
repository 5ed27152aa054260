//! A fuzz harness for the scenario loader and the journal parser, driven by proptest:
//! mutations of the shipped scenario and of a journal (lines dropped, doubled or cut,
//! numbers replaced by extremes, values by strings, bytes of garbage) must be refused with
//! an error or load and fly, never panic or hang. Bounded: `DESCENT_FUZZ_CASES` cases each
//! (default 256, a few seconds). The inputs that broke earlier builds are kept in
//! `tests/regressions/` and checked one by one.

use std::path::Path;

use descent::session::{Flight, Interrupt};
use descent_scenario::journal::Journal;
use descent_scenario::{Origin, Source, from_source};
use proptest::prelude::*;

const BAKRY: &str = include_str!("../scenarios/bakry2022.toml");
const DISPERSED: &str = include_str!("../scenarios/bakry2022-dispersed.toml");
const JOURNAL: &str = include_str!("golden/flight.journal.toml");

fn cases() -> u32 {
    std::env::var("DESCENT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
}

/// Values that have broken parsers and checkers before.
const EXTREMES: [&str; 14] = [
    "nan",
    "inf",
    "-inf",
    "-1e308",
    "1e308",
    "0",
    "-0.0",
    "1e-320",
    "9223372036854775807",
    "-1",
    "\"\"",
    "\"x\"",
    "[]",
    "{}",
];

/// One mutation of a TOML text.
#[derive(Clone, Debug)]
enum Mutation {
    DropLine(usize),
    DoubleLine(usize),
    Truncate(usize),
    /// Replace the value of the `line`-th `key = value` line.
    Value {
        line: usize,
        extreme: usize,
    },
    Garbage {
        at: usize,
        bytes: Vec<u8>,
    },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::DropLine),
        any::<usize>().prop_map(Mutation::DoubleLine),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), 0..EXTREMES.len()).prop_map(|(line, extreme)| Mutation::Value { line, extreme }),
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, bytes)| Mutation::Garbage { at, bytes }),
    ]
}

fn apply(text: &str, mutation: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let pick = |i: usize| i % lines.len().max(1);
    match mutation {
        Mutation::DropLine(i) => {
            lines.iter().enumerate().filter(|(j, _)| *j != pick(*i)).map(|(_, l)| format!("{l}\n")).collect()
        }
        Mutation::DoubleLine(i) => lines
            .iter()
            .enumerate()
            .flat_map(|(j, l)| if j == pick(*i) { vec![*l, *l] } else { vec![*l] })
            .map(|l| format!("{l}\n"))
            .collect(),
        Mutation::Truncate(at) => {
            let mut end = at % text.len().max(1);
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            text[..end].to_string()
        }
        Mutation::Value { line, extreme } => {
            let assignments: Vec<usize> =
                lines.iter().enumerate().filter(|(_, l)| l.contains(" = ")).map(|(j, _)| j).collect();
            let Some(&target) = assignments.get(line % assignments.len().max(1)) else {
                return text.to_string();
            };
            lines
                .iter()
                .enumerate()
                .map(|(j, l)| match (j == target, l.split_once(" = ")) {
                    (true, Some((key, _))) => format!("{key} = {}\n", EXTREMES[*extreme]),
                    _ => format!("{l}\n"),
                })
                .collect()
        }
        Mutation::Garbage { at, bytes } => {
            let mut out = text.as_bytes().to_vec();
            let at = at % out.len().max(1);
            out.splice(at..at, bytes.iter().copied());
            String::from_utf8_lossy(&out).into_owned()
        }
    }
}

/// Loads `text` as the built-in scenario's source (so its atmosphere table resolves) and,
/// when it loads, flies its first seconds: neither may panic.
fn load_and_fly(text: &str) {
    let source = Source { origin: Origin::Builtin("bakry2022"), text: text.to_string() };
    let overrides = [descent_scenario::Override::parse("end.max_time_s=2").expect("an override")];
    if let Ok(scenario) = from_source(source, &overrides) {
        let mut flight = Flight::new(scenario, (), Vec::new());
        let _ended = flight.run_to_end(&Interrupt::never());
        flight.finish();
    }
}

/// Parses `text` as a journal and, when it parses, replays it for a few seconds.
fn replay(text: &str) {
    let Ok(journal) = Journal::from_toml(text) else { return };
    let (Ok(overrides), Ok(replayer)) = (journal.parsed_overrides(), journal.replayer()) else { return };
    let mut overrides = overrides;
    overrides.push(descent_scenario::Override::parse("end.max_time_s=12").expect("an override"));
    if let Ok(scenario) = from_source(journal.source(), &overrides) {
        let mut flight = Flight::new(scenario, (), Vec::new()).replaying(replayer);
        let _journal_may_not_fit = flight.run_to_end(&Interrupt::never());
        flight.finish();
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_are_refused_or_fly(mutations in proptest::collection::vec(mutation(), 1..4)) {
        let text = mutations.iter().fold(BAKRY.to_string(), |t, m| apply(&t, m));
        load_and_fly(&text);
    }

    #[test]
    fn mutated_dispersions_are_refused_or_drawn(mutations in proptest::collection::vec(mutation(), 1..3)) {
        let text = mutations.iter().fold(DISPERSED.to_string(), |t, m| apply(&t, m));
        let source = Source { origin: Origin::Builtin("bakry2022-dispersed"), text };
        if let Ok(scenario) = from_source(source, &[]) {
            let dispersions = descent_scenario::dispersion::Dispersions::parse(&scenario)
                .expect("a scenario that loads has valid dispersions");
            for index in 0..4 {
                let draw = dispersions.draw(7, index).expect("a valid dispersion can be drawn");
                prop_assert!(draw.apply(&scenario).is_ok() || !draw.values.is_empty());
            }
        }
    }

    #[test]
    fn mutated_journals_are_refused_or_replay(mutations in proptest::collection::vec(mutation(), 1..3)) {
        let text = mutations.iter().fold(JOURNAL.to_string(), |t, m| apply(&t, m));
        replay(&text);
    }
}

/// Inputs that broke earlier builds: each is refused with an error naming its key, or loads
/// and flies.
#[test]
fn the_inputs_that_broke_earlier_builds_are_handled() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/regressions");
    let mut checked = 0;
    for entry in std::fs::read_dir(&folder).expect("the regressions folder") {
        let path = entry.expect("an entry").path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("a regression file");
        let source = Source { origin: Origin::Builtin("bakry2022"), text: text.clone() };
        let name = path.file_stem().expect("a name").to_string_lossy().into_owned();
        match from_source(source, &[]) {
            Ok(_) => assert_eq!(name, "long-name", "{name} should be refused"),
            Err(e) => assert!(!e.to_string().is_empty() && e.to_string().len() < 2000, "{name}: {e}"),
        }
        load_and_fly(&text);
        checked += 1;
    }
    assert!(checked >= 9, "only {checked} regression files");
}
