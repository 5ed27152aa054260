//! The scored debrief of a flight: how the operator answered each malfunction (its cue, the
//! acknowledgement, the first corrective action, the response the library expects), the
//! go/no-go call against the truth at deploy, and the flight against the same flight flown
//! by the law alone; a score out of 100 with the rule behind every deduction. A pure
//! function of what the flight recorded, so the same journal scores the same.

use serde::Serialize;

use super::alarms::{Alarm, AlarmClass};
use super::end::RunEnd;
use super::go_no_go::{Call, GoNoGo};
use super::{Command, JournalEntry, Sim, Summary};
use crate::config::Reconfigurable;
use crate::integrate::seconds;
use crate::malfunction::{ExpectedCommand, Malfunction};
use crate::model::deploy::{DEPLOY_DYNAMIC_PRESSURE_RANGE_PA, DEPLOY_MACH_RANGE};
use crate::motion::AttitudeModel;

/// Points off for an alarm the library expects acknowledged and nobody acknowledged.
pub const ACK_MISSED: u32 = 10;
/// Points off for an acknowledgement later than the library expects.
pub const ACK_LATE: u32 = 5;
/// Points off for an expected command never given.
pub const COMMAND_MISSED: u32 = 15;
/// Points off for an expected command given later than expected.
pub const COMMAND_LATE: u32 = 8;
/// Points off when the flight asked for the go/no-go call and got none.
pub const NO_CALL: u32 = 15;
/// Points off for a go/no-go call the truth at deploy contradicts.
pub const WRONG_CALL: u32 = 25;
/// Points off when the flight misses criteria the law alone met.
pub const CRITERIA_LOST: u32 = 20;
/// Points off for propellant more than `PROPELLANT_OVER_RATIO` times the law alone's…
pub const PROPELLANT_OVER: u32 = 5;
pub const PROPELLANT_OVER_RATIO: f64 = 1.25;
/// …and more than `PROPELLANT_FAR_OVER_RATIO` times.
pub const PROPELLANT_FAR_OVER: u32 = 10;
pub const PROPELLANT_FAR_OVER_RATIO: f64 = 1.5;

/// What a flight recorded that the debrief scores.
#[derive(Clone, Copy, Debug)]
pub struct Record<'a> {
    pub malfunctions: &'a [Malfunction],
    /// Each malfunction's start tick, in the same order.
    pub started_ns: &'a [Option<i64>],
    pub alarms: &'a [Alarm],
    pub journal: &'a [JournalEntry],
    pub go_no_go: GoNoGo,
}

impl<M: AttitudeModel, S: Reconfigurable> Sim<M, S> {
    /// The scored debrief of the flight so far, beside `law_alone` (the same flight flown by
    /// the law alone, to its end).
    pub fn score(&self, law_alone: &Summary) -> Score {
        let malfunctions = &self.scenario.config().malfunctions;
        let started_ns: Vec<Option<i64>> =
            (0..malfunctions.len()).map(|index| self.malfunction_started_ns(index)).collect();
        let record = Record {
            malfunctions,
            started_ns: &started_ns,
            alarms: self.alarms.list(),
            journal: &self.journal,
            go_no_go: self.go_no_go,
        };
        Score::of(record, &self.summary(), law_alone)
    }
}

/// How the operator answered one malfunction.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Response {
    pub id: String,
    /// None: it never started (nothing to answer).
    pub started_s: Option<f64>,
    /// The first caution or warning at or after its start; its start when it raised none.
    pub cue_s: Option<f64>,
    pub cue: String,
    pub acknowledged_s: Option<f64>,
    pub ack_latency_s: Option<f64>,
    /// The first command after its start that changes how the vehicle flies.
    pub first_action: Option<String>,
    pub first_action_s: Option<f64>,
    pub action_latency_s: Option<f64>,
    /// The expected response, as the library states it (empty: none stated).
    pub expected: String,
    /// Whether the expected response was met; None when none was stated or it never started.
    pub met: Option<bool>,
}

/// The go/no-go call against the truth at deploy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CallReview {
    /// None: the flight ended before it asked.
    pub asked_s: Option<f64>,
    pub call: Option<Call>,
    pub call_s: Option<f64>,
    /// The call the end of the flight bears out: go only at a parachute deploy meeting the
    /// criteria inside the parachute's envelope.
    pub truth: Call,
    pub why: String,
    /// None when no call was asked for or made.
    pub correct: Option<bool>,
}

/// Points off, and the rule they come from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Deduction {
    pub points: u32,
    pub rule: String,
}

/// The scored debrief.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    pub malfunctions: Vec<Response>,
    pub go_no_go: CallReview,
    pub deductions: Vec<Deduction>,
    /// 100 less the deductions, at least 0.
    pub score: u32,
}

impl Score {
    /// The score of a flight that ended with `operator`, beside the law alone's `law_alone`.
    pub fn of(record: Record<'_>, operator: &Summary, law_alone: &Summary) -> Self {
        let mut deductions = Vec::new();
        let malfunctions = record
            .malfunctions
            .iter()
            .zip(record.started_ns)
            .map(|(malfunction, started)| respond(malfunction, *started, &record, &mut deductions))
            .collect();
        let go_no_go = review_call(record.go_no_go, operator, &mut deductions);
        compare_with_the_law(operator, law_alone, &mut deductions);
        let lost: u32 = deductions.iter().map(|d| d.points).sum();
        Score { malfunctions, go_no_go, deductions, score: 100u32.saturating_sub(lost) }
    }

    /// The table: a row per malfunction, the call, every deduction and the `score` line.
    pub fn lines(&self) -> Vec<String> {
        let mut lines = Vec::new();
        if !self.malfunctions.is_empty() {
            lines.push(format!(
                "  {:<20} {:>7} {:>7} {:>8}  {:<12} {}",
                "malfunction", "cue s", "ack +s", "act +s", "expected", "met"
            ));
        }
        for r in &self.malfunctions {
            lines.push(r.row());
        }
        lines.push(format!("  go/no-go: {}", self.go_no_go.describe()));
        lines.push(format!("    truth {}: {}", self.go_no_go.truth.name(), self.go_no_go.why));
        for d in &self.deductions {
            lines.push(format!("  -{:<3} {}", d.points, d.rule));
        }
        lines.push(format!("score {} / 100", self.score));
        lines
    }
}

fn optional(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.2}"))
}

impl Response {
    fn row(&self) -> String {
        let met = match (self.started_s, self.met) {
            (None, _) => "not started",
            (_, None) => "-",
            (_, Some(true)) => "yes",
            (_, Some(false)) => "NO",
        };
        let expected = if self.expected.is_empty() { "-" } else { &self.expected };
        format!(
            "  {:<20} {:>7} {:>7} {:>8}  {:<12} {met}",
            self.id,
            optional(self.cue_s),
            optional(self.ack_latency_s),
            optional(self.action_latency_s),
            expected
        )
    }
}

impl CallReview {
    /// `asked at 98.21 s, no-go at 99.00 s: right` (the truth's reason is a line of its own).
    pub fn describe(&self) -> String {
        let Some(asked_s) = self.asked_s else {
            return "not asked (the flight ended above its altitude)".to_string();
        };
        let answer = match (self.call, self.call_s) {
            (Some(call), Some(at_s)) => format!("{} at {at_s:.2} s", call.name()),
            _ => "no call".to_string(),
        };
        let verdict = match self.correct {
            Some(true) => "right",
            Some(false) => "WRONG",
            None => "nothing to judge",
        };
        format!("asked at {asked_s:.2} s, {answer}: {verdict}")
    }
}

/// Whether `command` changes how the vehicle flies (a mark, an acknowledgement or the
/// go/no-go call does not).
pub(super) fn is_corrective_command(command: &Command) -> bool {
    match command {
        Command::SetJetFault { .. } | Command::SetControl(_) | Command::Set { .. } | Command::Fire { .. } => {
            true
        }
        Command::Mark { .. } | Command::Acknowledge | Command::GoNoGo(_) | Command::CheckStep { .. } => false,
    }
}

/// Whether `command` is the expected one: the same `KEY=VALUE`, or the control key's
/// change of law for `control.law=NAME`.
pub(super) fn is_expected_command(command: &Command, expected: &ExpectedCommand) -> bool {
    match command {
        Command::Set { key, value } => key.to_string() == expected.key && value.as_str() == expected.value,
        Command::SetControl(mode) => expected.key == "control.law" && mode.name() == expected.value,
        _ => false,
    }
}

fn respond(
    malfunction: &Malfunction,
    started_ns: Option<i64>,
    record: &Record<'_>,
    deductions: &mut Vec<Deduction>,
) -> Response {
    let expect = &malfunction.expect;
    let mut stated = Vec::new();
    if let Some(s) = expect.ack_within_s {
        stated.push(format!("ack {s} s"));
    }
    if let Some(c) = &expect.command {
        stated.push(format!("{} {} s", c.text(), c.within_s));
    }
    let mut response = Response {
        id: malfunction.id.clone(),
        started_s: started_ns.map(seconds),
        cue_s: None,
        cue: String::new(),
        acknowledged_s: None,
        ack_latency_s: None,
        first_action: None,
        first_action_s: None,
        action_latency_s: None,
        expected: stated.join(", "),
        met: None,
    };
    let Some(start_ns) = started_ns else { return response };
    let cue_alarm = record.alarms.iter().find(|a| a.raised_ns >= start_ns && a.class != AlarmClass::Advisory);
    let cue_ns = cue_alarm.map_or(start_ns, |a| a.raised_ns);
    let latency = |t_ns: i64| seconds(t_ns - cue_ns);
    response.cue_s = Some(seconds(cue_ns));
    response.cue = cue_alarm.map_or_else(|| "its start (no alarm)".to_string(), |a| a.text.clone());
    let acknowledged_ns = cue_alarm.and_then(|a| a.acknowledged_ns);
    response.acknowledged_s = acknowledged_ns.map(seconds);
    response.ack_latency_s = acknowledged_ns.map(latency);
    let after_start = || record.journal.iter().filter(move |e| e.t_ns >= start_ns);
    if let Some(first) = after_start().find(|e| is_corrective_command(&e.command)) {
        response.first_action = Some(first.command.describe());
        response.first_action_s = Some(seconds(first.t_ns));
        response.action_latency_s = Some(latency(first.t_ns));
    }
    let mut met = None;
    let id = &malfunction.id;
    if let Some(within_s) = expect.ack_within_s {
        let on_time = match response.ack_latency_s {
            None if cue_alarm.is_none() => true, // nothing to acknowledge
            None => {
                deductions.push(Deduction {
                    points: ACK_MISSED,
                    rule: format!("{id}: its alarm was never acknowledged (expected within {within_s} s)"),
                });
                false
            }
            Some(late_s) if late_s > within_s => {
                deductions.push(Deduction {
                    points: ACK_LATE,
                    rule: format!(
                        "{id}: acknowledged {late_s:.2} s after the cue (expected within {within_s} s)"
                    ),
                });
                false
            }
            Some(_) => true,
        };
        met = Some(on_time);
    }
    if let Some(command) = &expect.command {
        let given = after_start().find(|e| is_expected_command(&e.command, command)).map(|e| latency(e.t_ns));
        let on_time = match given {
            None => {
                deductions.push(Deduction {
                    points: COMMAND_MISSED,
                    rule: format!(
                        "{id}: `{}` was never given (expected within {} s)",
                        command.text(),
                        command.within_s
                    ),
                });
                false
            }
            Some(late_s) if late_s > command.within_s => {
                deductions.push(Deduction {
                    points: COMMAND_LATE,
                    rule: format!(
                        "{id}: `{}` given {late_s:.2} s after the cue (expected within {} s)",
                        command.text(),
                        command.within_s
                    ),
                });
                false
            }
            Some(_) => true,
        };
        met = Some(met.unwrap_or(true) && on_time);
    }
    response.met = met;
    response
}

/// The call the end of the flight bears out, and why.
fn truth_at_deploy(operator: &Summary) -> (Call, String) {
    if operator.end_reason != RunEnd::PARACHUTE {
        return (Call::NoGo, format!("the flight ended without a deploy: {}", operator.end_reason));
    }
    if !operator.criteria_met {
        return (Call::NoGo, "criteria not met at deploy".to_string());
    }
    let ((mach_low, mach_high), (q_low, q_high)) = (DEPLOY_MACH_RANGE, DEPLOY_DYNAMIC_PRESSURE_RANGE_PA);
    let (mach, q) = (operator.mach_end, operator.dynamic_pressure_end_pa);
    if !(mach_low..=mach_high).contains(&mach) || !(q_low..=q_high).contains(&q) {
        return (
            Call::NoGo,
            format!(
                "deploy at Mach {mach:.2}, q {q:.0} Pa: outside Mach {mach_low}-{mach_high}, q {q_low}-{q_high} Pa"
            ),
        );
    }
    (Call::Go, format!("criteria met, deploy at Mach {mach:.2}, q {q:.0} Pa inside the envelope"))
}

fn review_call(go_no_go: GoNoGo, operator: &Summary, deductions: &mut Vec<Deduction>) -> CallReview {
    let (truth, why) = truth_at_deploy(operator);
    let call = go_no_go.call.map(|(_, call)| call);
    let correct = call.map(|call| call == truth);
    if go_no_go.asked_ns.is_some() {
        match call {
            None => deductions.push(Deduction {
                points: NO_CALL,
                rule: "no go/no-go call was made when the flight asked for it".to_string(),
            }),
            Some(call) if call != truth => deductions.push(Deduction {
                points: WRONG_CALL,
                rule: format!(
                    "the go/no-go call was {}, the truth at deploy {} ({why})",
                    call.name(),
                    truth.name()
                ),
            }),
            Some(_) => {}
        }
    }
    CallReview {
        asked_s: go_no_go.asked_ns.map(seconds),
        call,
        call_s: go_no_go.call.map(|(t_ns, _)| seconds(t_ns)),
        truth,
        why,
        correct,
    }
}

fn compare_with_the_law(operator: &Summary, law_alone: &Summary, deductions: &mut Vec<Deduction>) {
    if !operator.criteria_met && law_alone.criteria_met {
        deductions.push(Deduction {
            points: CRITERIA_LOST,
            rule: "criteria not met, where the law alone met them".to_string(),
        });
    }
    if law_alone.propellant_kg > 0.0 {
        let ratio = operator.propellant_kg / law_alone.propellant_kg;
        let over =
            [(PROPELLANT_FAR_OVER_RATIO, PROPELLANT_FAR_OVER), (PROPELLANT_OVER_RATIO, PROPELLANT_OVER)]
                .into_iter()
                .find(|(limit, _)| ratio > *limit);
        if let Some((limit, points)) = over {
            deductions.push(Deduction {
                points,
                rule: format!(
                    "propellant {:.5} kg, {ratio:.2} times the law alone's {:.5} kg (more than {limit} times)",
                    operator.propellant_kg, law_alone.propellant_kg
                ),
            });
        }
    }
}
