//! The journal of a flight: the scenario it flew (its full text and overrides, and which
//! campaign run it was) and every operator command with the tick it took effect at, so that
//! replaying it reproduces the flight bit for bit. Serialised as TOML (`*.journal.toml`).

use serde::{Deserialize, Serialize};

use crate::{KeyPath, Override, Scenario, ScenarioError, Source};
use descent_core::control::external::{LawReply, TapeEntry};
use descent_core::control::{ControlMode, JetFault, JetId};
use descent_core::control::{Demand, Signals, Torque};
use descent_core::sim::{Call, Command, EndReason, Expected, JournalEntry, ReplayError, Replayer};

/// Version of the journal format.
pub const JOURNAL_VERSION: u32 = 1;

/// A journal as written to disk.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Journal {
    pub version: u32,
    /// The scenario's name (for messages).
    pub scenario: String,
    /// Where the scenario came from: `built-in:NAME` or the file's path.
    pub origin: String,
    /// The `--set` overrides the flight started with, as typed.
    #[serde(default)]
    pub overrides: Vec<String>,
    /// When the flight was flown (UTC, RFC 3339), for people.
    #[serde(default)]
    pub created: String,
    /// The tick a signal (Ctrl-C, SIGTERM…) stopped the flight at, before its natural end.
    pub interrupted_at_ns: Option<i64>,
    /// The tick the operator quit at, before the flight's natural end.
    #[serde(default)]
    pub quit_at_ns: Option<i64>,
    /// The rewinds of the flight, in order: the commands here are the final flight's.
    #[serde(default, rename = "rewind")]
    pub rewinds: Vec<Rewind>,
    /// The scenario file's text, so the journal replays without it.
    pub scenario_toml: String,
    /// The campaign run flown (`descent run --seed S --run-index K`): its drawn values and
    /// jet faults are in neither `scenario_toml` nor `overrides`, so a replay draws them
    /// again. Absent from journals of other flights (and from those of older builds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub campaign: Option<CampaignRun>,
    /// The ids of the library's malfunctions the flight armed from its start
    /// (`--malfunction`), so a replay arms them again.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub malfunctions: Vec<String>,
    /// How the flight ended, so a replay can check itself against it.
    pub expected: Option<Expected>,
    #[serde(default, rename = "command")]
    pub commands: Vec<JournalLine>,
    /// The scored debrief the console gave at the end of the flight (`descent debrief`
    /// works it out again from the journal and checks it against this).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub debrief: Option<JournalDebrief>,
    /// Every answer of the flight's external law, period by period (its tape), so a replay
    /// flies the flight again without the law.
    #[serde(default, rename = "law", skip_serializing_if = "Vec::is_empty")]
    pub law_tape: Vec<LawLine>,
}

/// One period of the external law: its demand (the paper's signals or torques) and the
/// values it logged, or the fault.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawLine {
    pub seq: u64,
    pub t_ns: i64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_omega: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_alpha: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_roll_n_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_transverse_n_m: Option<f64>,
    /// The names of the logged values and, in the same order, the values.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub log_names: Vec<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub log_values: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault: Option<String>,
}

impl LawLine {
    pub fn of(entry: &TapeEntry) -> Self {
        let mut line = LawLine {
            seq: entry.seq,
            t_ns: entry.t_ns,
            u_omega: None,
            u_alpha: None,
            torque_roll_n_m: None,
            torque_transverse_n_m: None,
            log_names: Vec::new(),
            log_values: Vec::new(),
            fault: None,
        };
        match &entry.answer {
            Ok(reply) => {
                match reply.demand {
                    Demand::Signals(u) => (line.u_omega, line.u_alpha) = (Some(u.u_omega), Some(u.u_alpha)),
                    Demand::Torque(m) => {
                        (line.torque_roll_n_m, line.torque_transverse_n_m) =
                            (Some(m.roll_n_m), Some(m.transverse_n_m))
                    }
                }
                (line.log_names, line.log_values) = reply.log.iter().cloned().unzip();
            }
            Err(fault) => line.fault = Some(fault.clone()),
        }
        line
    }

    /// The tape entry this line stands for.
    pub fn to_entry(&self) -> Result<TapeEntry, LineError> {
        let answer = match (
            &self.fault,
            self.u_omega,
            self.u_alpha,
            self.torque_roll_n_m,
            self.torque_transverse_n_m,
        ) {
            (Some(fault), None, None, None, None) => Err(fault.clone()),
            (None, Some(u_omega), Some(u_alpha), None, None) => {
                Ok(Demand::Signals(Signals { u_omega, u_alpha }))
            }
            (None, None, None, Some(roll_n_m), Some(transverse_n_m)) => {
                Ok(Demand::Torque(Torque { roll_n_m, transverse_n_m }))
            }
            _ => {
                return Err(LineError(format!(
                    "law period {}: give u_omega and u_alpha, or torque_roll_n_m and torque_transverse_n_m, or a fault",
                    self.seq
                )));
            }
        };
        if self.log_names.len() != self.log_values.len() {
            return Err(LineError(format!(
                "law period {}: log_names and log_values differ in length",
                self.seq
            )));
        }
        let log: Vec<(String, f64)> =
            self.log_names.iter().cloned().zip(self.log_values.iter().copied()).collect();
        Ok(TapeEntry {
            seq: self.seq,
            t_ns: self.t_ns,
            answer: answer.map(|demand| LawReply { demand, log }),
        })
    }
}

/// The debrief as the journal keeps it: the score and the table it came with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JournalDebrief {
    pub score: u32,
    pub table: Vec<String>,
}

/// A rewind: at `from_ns` the operator went back to `to_ns`; the commands after `to_ns`
/// (`discarded` of them) were dropped and the flight was flown on from there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rewind {
    pub from_ns: i64,
    pub to_ns: i64,
    pub discarded: usize,
}

/// Which run of which campaign a journal's flight flew.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignRun {
    #[serde(with = "wide")]
    pub seed: u64,
    #[serde(with = "wide")]
    pub run_index: u64,
}

/// A u64 in TOML, whose integers are i64: as an integer when it fits, else as its decimal
/// text (a master seed may be any u64).
mod wide {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Wide {
        Integer(i64),
        Text(String),
    }

    pub fn serialize<S: Serializer>(value: &u64, serializer: S) -> Result<S::Ok, S::Error> {
        match i64::try_from(*value) {
            Ok(small) => Wide::Integer(small),
            Err(_) => Wide::Text(value.to_string()),
        }
        .serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<u64, D::Error> {
        match Wide::deserialize(deserializer)? {
            Wide::Integer(small) => u64::try_from(small).map_err(serde::de::Error::custom),
            Wide::Text(text) => text.parse().map_err(serde::de::Error::custom),
        }
    }
}

/// One command in the journal (`deny_unknown_fields` does not combine with the flattened
/// action, so unknown keys of a command line are ignored).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JournalLine {
    pub t_ns: i64,
    #[serde(flatten)]
    pub action: JournalCommand,
}

/// A command as the journal spells it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "action", rename_all = "snake_case")]
pub enum JournalCommand {
    JetFault { jet: String, fault: JetFault },
    Control { mode: ControlMode },
    Set { key: String, value: toml::Value },
    Fire { jet: String, duration_ns: i64 },
    Mark { note: String },
    Acknowledge,
    GoNoGo { call: Call },
    CheckStep { procedure: String, step: usize },
}

impl From<&Command> for JournalCommand {
    fn from(command: &Command) -> Self {
        match command {
            Command::SetJetFault { jet, fault } => {
                JournalCommand::JetFault { jet: jet.name().into(), fault: *fault }
            }
            Command::SetControl(mode) => JournalCommand::Control { mode: *mode },
            Command::Set { key, value } => {
                JournalCommand::Set { key: key.to_string(), value: crate::doc::parse_value(value.as_str()) }
            }
            Command::Fire { jet, duration_ns } => {
                JournalCommand::Fire { jet: jet.name().into(), duration_ns: *duration_ns }
            }
            Command::Mark { note } => JournalCommand::Mark { note: note.clone() },
            Command::Acknowledge => JournalCommand::Acknowledge,
            Command::GoNoGo(call) => JournalCommand::GoNoGo { call: *call },
            Command::CheckStep { procedure, step } => {
                JournalCommand::CheckStep { procedure: procedure.clone(), step: *step }
            }
        }
    }
}

/// A journal line that names no command.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct LineError(pub String);

/// Why a journal cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    #[error("not a journal: {0}")]
    Format(String),
    #[error("journal version {0} is not supported (this build reads version {JOURNAL_VERSION})")]
    Version(u32),
    #[error("command {index} (t = {t_ns} ns): {message}")]
    Command { index: usize, t_ns: i64, message: String },
    #[error("the journal's scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// What the flight cannot do with its journal (a rewind with an external law).
    #[error("{0}")]
    Unavailable(String),
}

impl JournalCommand {
    /// The command this line stands for.
    pub fn to_command(&self) -> Result<Command, LineError> {
        let jet =
            |name: &str| JetId::from_name(name).ok_or_else(|| LineError(format!("unknown jet `{name}`")));
        Ok(match self {
            JournalCommand::JetFault { jet: name, fault } => {
                Command::SetJetFault { jet: jet(name)?, fault: *fault }
            }
            JournalCommand::Control { mode } => Command::SetControl(*mode),
            JournalCommand::Set { key, value } => Command::Set {
                key: KeyPath::parse(key).map_err(|e| LineError(e.to_string()))?,
                value: crate::set_value(value),
            },
            JournalCommand::Fire { jet: name, duration_ns } => {
                Command::Fire { jet: jet(name)?, duration_ns: *duration_ns }
            }
            JournalCommand::Mark { note } => Command::Mark { note: note.clone() },
            JournalCommand::Acknowledge => Command::Acknowledge,
            JournalCommand::GoNoGo { call } => Command::GoNoGo(*call),
            JournalCommand::CheckStep { procedure, step } => {
                Command::CheckStep { procedure: procedure.clone(), step: *step }
            }
        })
    }
}

impl Journal {
    /// An empty journal for a flight of `scenario`, as the flight starts (a scenario changed
    /// by `set` commands during the flight carries them as overrides: not what to replay).
    /// A campaign run keeps its base's overrides and its seed and index: the draw's own
    /// overrides are drawn again on replay, with the faults they come with.
    pub fn new(scenario: &Scenario, created: String) -> Self {
        let own = scenario.case.map_or(scenario.overrides.len(), |c| c.base_overrides);
        Self {
            version: JOURNAL_VERSION,
            scenario: scenario.config.name.clone(),
            origin: scenario.source.label(),
            overrides: scenario.overrides.iter().take(own).map(|o| o.text.clone()).collect(),
            created,
            interrupted_at_ns: None,
            quit_at_ns: None,
            rewinds: Vec::new(),
            scenario_toml: scenario.source.text.clone(),
            campaign: scenario.case.map(|c| CampaignRun { seed: c.seed, run_index: c.run_index }),
            malfunctions: scenario.config.malfunctions.iter().map(|m| m.id.clone()).collect(),
            expected: None,
            commands: Vec::new(),
            debrief: None,
            law_tape: Vec::new(),
        }
    }

    /// Takes over a simulation's journal entries.
    pub fn record(&mut self, entries: &[JournalEntry]) {
        self.commands = entries
            .iter()
            .map(|e| JournalLine { t_ns: e.t_ns, action: JournalCommand::from(&e.command) })
            .collect();
    }

    /// Takes over the tape of a simulation's external law.
    pub fn record_law_tape(&mut self, tape: &[TapeEntry]) {
        self.law_tape = tape.iter().map(LawLine::of).collect();
    }

    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        let body = toml::to_string(self)?;
        Ok(format!(
            "# descent flight journal: replay it with `descent replay FILE` (headless) or\n# `descent run --replay FILE` (in the console).\n{body}"
        ))
    }

    pub fn from_toml(text: &str) -> Result<Self, JournalError> {
        let (tables, limit) = (crate::load::tables_at_most(text), crate::load::JOURNAL_TABLE_LIMIT);
        if tables > limit {
            return Err(JournalError::Format(format!(
                "opens {tables} TOML tables ([[command]], [[law]], [[rewind]]…); a journal may open at most {limit}"
            )));
        }
        let journal: Journal =
            toml::from_str(text).map_err(|e| JournalError::Format(e.message().to_string()))?;
        if journal.version != JOURNAL_VERSION {
            return Err(JournalError::Version(journal.version));
        }
        Ok(journal)
    }

    /// The scenario source this journal flew (its text, under its original label).
    pub fn source(&self) -> Source {
        let origin = match self.origin.strip_prefix("built-in:") {
            Some(name) => match crate::builtin::scenario(name) {
                Some(b) => crate::Origin::Builtin(b.name),
                None => crate::Origin::File(self.origin.clone().into()),
            },
            None => crate::Origin::File(self.origin.clone().into()),
        };
        Source { origin, text: self.scenario_toml.clone() }
    }

    /// The overrides, parsed.
    pub fn parsed_overrides(&self) -> Result<Vec<Override>, JournalError> {
        self.overrides
            .iter()
            .map(|o| Override::parse(o).map_err(|e| JournalError::Format(format!("override `{o}`: {e}"))))
            .collect()
    }

    /// The commands, parsed, with their ticks.
    pub fn parsed_commands(&self) -> Result<Vec<(i64, Command)>, JournalError> {
        let mut previous = 0;
        self.commands
            .iter()
            .enumerate()
            .map(|(index, line)| {
                let fail = |message: String| JournalError::Command { index, t_ns: line.t_ns, message };
                if line.t_ns < 0 {
                    return Err(fail("a time before the flight's start (t = 0)".into()));
                }
                if line.t_ns < previous {
                    return Err(fail("commands must be in time order".into()));
                }
                previous = line.t_ns;
                line.action.to_command().map(|c| (line.t_ns, c)).map_err(|e| fail(e.to_string()))
            })
            .collect()
    }

    /// What replays the journal on a flight of its scenario: its commands at their ticks, the
    /// early stop (a quit, a signal) where the flown flight had one, and the end to check.
    pub fn replayer(&self) -> Result<Replayer, JournalError> {
        self.check_times()?;
        let stop = self
            .quit_at_ns
            .map(|t| (t, EndReason::Quit))
            .or(self.interrupted_at_ns.map(|t| (t, EndReason::Interrupted)));
        let tape = self
            .law_tape
            .iter()
            .enumerate()
            .map(|(index, line)| {
                line.to_entry().map_err(|e| JournalError::Command {
                    index,
                    t_ns: line.t_ns,
                    message: e.to_string(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Replayer::new(self.parsed_commands()?, stop, self.expected.clone()).with_law_tape(tape))
    }
}

impl Journal {
    /// The times a journal states beside its commands: an end at or after the start, one
    /// end at most, and rewinds that go back from a time to an earlier one.
    fn check_times(&self) -> Result<(), JournalError> {
        let bad = |message: String| Err(JournalError::Format(message));
        for (name, at) in [("quit_at_ns", self.quit_at_ns), ("interrupted_at_ns", self.interrupted_at_ns)] {
            if let Some(t) = at.filter(|t| *t < 0) {
                return bad(format!("{name} = {t}: a time before the flight's start (t = 0)"));
            }
        }
        if self.quit_at_ns.is_some() && self.interrupted_at_ns.is_some() {
            return bad("both quit_at_ns and interrupted_at_ns: a flight ends once".into());
        }
        for (index, rewind) in self.rewinds.iter().enumerate() {
            let Rewind { from_ns, to_ns, .. } = *rewind;
            if to_ns < 0 || from_ns < to_ns {
                return bad(format!(
                    "rewind {index}: from_ns = {from_ns}, to_ns = {to_ns}: a rewind goes back from a \
                     time to an earlier one, at or after the start (t = 0)"
                ));
            }
        }
        Ok(())
    }
}

impl From<ReplayError> for JournalError {
    fn from(e: ReplayError) -> Self {
        JournalError::Command { index: e.index, t_ns: e.t_ns, message: e.message }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use descent_core::config::SetValue;
    use descent_core::integrate::ticks;

    fn scenario() -> Scenario {
        crate::load("bakry2022", &[Override::parse("end.max_time_s=60").unwrap()]).unwrap()
    }

    #[test]
    fn a_journal_round_trips_through_toml() {
        let mut sim = descent_core::sim::AnySim::new(scenario());
        sim.advance_to(ticks(3.0), &mut ());
        sim.apply(Command::SetControl(ControlMode::Manual), &mut ()).unwrap();
        sim.apply(Command::Fire { jet: JetId::RollMinus, duration_ns: 50_000_000 }, &mut ()).unwrap();
        sim.apply(Command::SetJetFault { jet: JetId::TransversePlus, fault: JetFault::StuckOn }, &mut ())
            .unwrap();
        let set =
            Command::Set { key: KeyPath::parse("control.a_alpha").unwrap(), value: SetValue::new("8.0") };
        sim.apply(set, &mut ()).unwrap();
        sim.apply(Command::Mark { note: "look \"here\"".into() }, &mut ()).unwrap();
        let mut journal = Journal::new(sim.scenario(), "2026-12-12T00:00:00Z".into());
        journal.record(sim.journal());
        journal.interrupted_at_ns = Some(ticks(7.5));
        journal
            .commands
            .push(JournalLine { t_ns: ticks(7.0), action: JournalCommand::GoNoGo { call: Call::NoGo } });
        journal.debrief = Some(JournalDebrief { score: 85, table: vec!["score 85 / 100".into()] });
        let text = journal.to_toml().unwrap();
        assert!(text.contains("action = \"go_no_go\"\ncall = \"no_go\""), "{text}");
        let back = Journal::from_toml(&text).unwrap();
        assert_eq!(back, journal);
        let commands = back.parsed_commands().unwrap();
        assert_eq!(commands.len(), 6);
        assert_eq!(commands[5], (ticks(7.0), Command::GoNoGo(Call::NoGo)));
        let commands = &commands[..5];
        assert!(commands.iter().zip(sim.journal()).all(|((t, c), e)| *t == e.t_ns && *c == e.command));
    }

    #[test]
    fn a_journal_with_more_tables_than_the_limit_is_refused_before_it_is_parsed() {
        let mut journal = Journal::new(&scenario(), String::new());
        journal.commands.push(JournalLine { t_ns: 1, action: JournalCommand::Mark { note: "m".into() } });
        let text = journal.to_toml().unwrap();
        let command = "[[command]]\nt_ns = 1\naction = \"mark\"\nnote = \"m\"\n";
        let parsed = Journal::from_toml(&(text.clone() + &command.repeat(1000))).unwrap();
        assert_eq!(parsed.commands.len(), 1001, "the appended commands are journal commands");
        let over = crate::load::JOURNAL_TABLE_LIMIT + 1 - crate::load::tables_at_most(&text);
        // A valid journal, refused only for its size.
        let error = Journal::from_toml(&(text + &command.repeat(over))).unwrap_err().to_string();
        assert!(error.contains("a journal may open at most 100000"), "{error}");
    }

    #[test]
    fn bad_journals_are_refused_with_a_reason() {
        assert!(matches!(Journal::from_toml("x = 1"), Err(JournalError::Format(_))));
        let mut journal = Journal::new(&scenario(), String::new());
        journal.version = 99;
        let text = journal.to_toml().unwrap();
        assert!(matches!(Journal::from_toml(&text), Err(JournalError::Version(99))));
        journal.version = JOURNAL_VERSION;
        journal.commands.push(JournalLine {
            t_ns: 0,
            action: JournalCommand::Fire { jet: "roll".into(), duration_ns: 1 },
        });
        assert!(journal.parsed_commands().unwrap_err().to_string().contains("unknown jet"));
    }
}
