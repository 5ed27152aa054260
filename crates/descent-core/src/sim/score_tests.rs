//! The go/no-go call and the scored debrief on the shipped averaging case (whose own flight
//! raises no caution or warning and deploys inside the parachute's envelope): when the call
//! is asked, what answers it, and each rule of the score.

use std::sync::Arc;

use super::score::*;
use super::*;
use crate::config::{Config, KeyPath, SetValue};
use crate::integrate::ticks;
use crate::malfunction::{Expectation, ExpectedCommand, FaultAction, Malfunction, Trigger};
use crate::model::deploy::{DEPLOY_DYNAMIC_PRESSURE_RANGE_PA, DEPLOY_MACH_RANGE};
use crate::motion::Paper;
use crate::reference;

type PaperSim = Sim<Paper, Config>;

/// Roll- fails off at 20 s; the library expects an acknowledgement within 5 s and the law
/// switched off within 30 s.
fn with_a_failure() -> Config {
    let mut config = reference::averaging();
    config.malfunctions = Arc::new(vec![Malfunction {
        id: "roll-off".into(),
        trigger: Trigger::At { at_ns: ticks(20.0) },
        actions: vec![FaultAction::FailOff(JetId::RollMinus)],
        recoverable: true,
        expect: Expectation {
            ack_within_s: Some(5.0),
            command: Some(ExpectedCommand { key: "control.law".into(), value: "off".into(), within_s: 30.0 }),
        },
    }]);
    config
}

fn law_alone(config: &Config) -> Summary {
    let mut sim = PaperSim::new(config.clone());
    sim.run(&mut ());
    sim.summary()
}

/// Flies `config`, giving each command at its time, to the end.
fn fly(config: &Config, commands: &[(f64, Command)]) -> PaperSim {
    let mut sim = PaperSim::new(config.clone());
    for (t_s, command) in commands {
        sim.advance_to(ticks(*t_s), &mut ());
        sim.apply(command.clone(), &mut ()).unwrap();
    }
    sim.run(&mut ());
    sim
}

fn points(score: &Score) -> Vec<u32> {
    score.deductions.iter().map(|d| d.points).collect()
}

#[test]
fn the_call_is_asked_at_the_first_step_at_or_below_its_altitude_and_the_flight_can_stop_there() {
    let config = reference::averaging();
    let mut sim = PaperSim::new(config.clone());
    sim.advance_to(ticks(1.0), &mut ());
    let early = sim.apply(Command::GoNoGo(Call::Go), &mut ()).unwrap_err();
    assert!(early.to_string().contains("no go/no-go call has been asked for yet"), "{early}");
    sim.stop_at_call(true);
    sim.advance_to(i64::MAX, &mut ());
    assert!(sim.is_running(), "stopped at the call, not at the end");
    let asked_ns = sim.go_no_go().asked_ns.expect("asked");
    assert_eq!(asked_ns, sim.t_ns());
    assert!(sim.state().altitude_m <= 15_000.0);
    // Every step before, it was above: fly it again step by step without stopping.
    let mut plain = PaperSim::new(config);
    plain.advance_to(asked_ns - ticks(1.0), &mut ());
    while plain.t_ns() < asked_ns {
        assert!(plain.state().altitude_m > 15_000.0 && plain.go_no_go().asked_ns.is_none());
        plain.advance_to(plain.t_ns() + 1, &mut ());
    }
    assert_eq!(plain.go_no_go().asked_ns, Some(asked_ns));
    sim.apply(Command::GoNoGo(Call::NoGo), &mut ()).unwrap();
    assert_eq!(
        sim.journal().last().map(|e| (e.t_ns, e.command.clone())),
        Some((asked_ns, Command::GoNoGo(Call::NoGo)))
    );
    assert!(sim.apply(Command::GoNoGo(Call::Go), &mut ()).is_err(), "one call");
    sim.advance_to(i64::MAX, &mut ());
    assert!(!sim.is_running(), "once answered, the flight flies to its end");
}

#[test]
fn a_flight_that_does_not_stop_for_the_call_flies_as_it_always_did() {
    let config = reference::averaging();
    let mut asked = PaperSim::new(config.clone());
    asked.run(&mut ());
    let mut stopping = PaperSim::new(config);
    stopping.stop_at_call(true);
    while stopping.is_running() {
        stopping.advance_to(i64::MAX, &mut ());
    }
    assert_eq!(asked.summary(), stopping.summary());
    assert!(asked.go_no_go().asked_ns.is_some() && asked.go_no_go().call.is_none());
}

/// Flies `config` with `commands`, stops where the go/no-go call is asked and answers it
/// with `call` (None: the right one, as the flight bears it out), then flies to the end.
fn fly_answering(
    config: &Config,
    commands: &[(f64, Command)],
    call: Option<Call>,
    law: &Summary,
) -> PaperSim {
    let right = fly(config, commands).score(law).go_no_go.truth;
    let mut sim = PaperSim::new(config.clone());
    for (t_s, command) in commands {
        sim.advance_to(ticks(*t_s), &mut ());
        sim.apply(command.clone(), &mut ()).unwrap();
    }
    sim.stop_at_call(true);
    sim.advance_to(i64::MAX, &mut ());
    sim.apply(Command::GoNoGo(call.unwrap_or(right)), &mut ()).unwrap();
    sim.run(&mut ());
    sim
}

#[test]
fn a_prompt_answer_and_the_right_call_lose_nothing() {
    let config = with_a_failure();
    let law = law_alone(&config);
    let commands = [(21.0, Command::Acknowledge), (25.0, Command::SetControl(ControlMode::Off))];
    let sim = fly_answering(&config, &commands, None, &law);
    let score = sim.score(&law);
    let response = &score.malfunctions[0];
    assert_eq!(response.cue_s, Some(20.0));
    assert_eq!(response.cue, "JET roll- FAILED OFF");
    assert_eq!(response.ack_latency_s, Some(1.0));
    assert_eq!(response.action_latency_s, Some(5.0));
    assert_eq!(response.first_action.as_deref(), Some("control off"));
    assert_eq!(response.met, Some(true));
    assert_eq!(score.go_no_go.correct, Some(true));
    // The law off from 25 s loses criteria the law alone met, or spends less: only that
    // rule may cost points here.
    assert!(score.deductions.iter().all(|d| d.points == CRITERIA_LOST), "{:?}", score.deductions);
    assert_eq!(score.score, 100 - points(&score).iter().sum::<u32>());
    let lines = score.lines();
    assert!(lines.last().unwrap().starts_with("score "), "{lines:?}");
    assert!(lines.iter().any(|l| l.contains("roll-off") && l.contains("yes")), "{lines:?}");
}

#[test]
fn each_late_or_missing_response_costs_its_rule() {
    let config = with_a_failure();
    let law = law_alone(&config);
    let none = fly(&config, &[]).score(&law);
    assert_eq!(none.malfunctions[0].met, Some(false));
    let rules: Vec<&str> = none.deductions.iter().map(|d| d.rule.as_str()).collect();
    assert!(
        rules[0].contains("roll-off: its alarm was never acknowledged (expected within 5 s)"),
        "{rules:?}"
    );
    assert!(rules[1].contains("`control.law=off` was never given (expected within 30 s)"), "{rules:?}");
    assert!(rules[2].contains("no go/no-go call"), "{rules:?}");
    assert_eq!(points(&none)[..3], [ACK_MISSED, COMMAND_MISSED, NO_CALL]);

    let late = fly(&config, &[(26.0, Command::Acknowledge), (60.0, Command::SetControl(ControlMode::Off))])
        .score(&law);
    assert_eq!(points(&late)[..2], [ACK_LATE, COMMAND_LATE], "{:?}", late.deductions);
    assert!(late.deductions[0].rule.contains("acknowledged 6.00 s after the cue"), "{:?}", late.deductions);
    assert!(late.deductions[1].rule.contains("given 40.00 s after the cue"), "{:?}", late.deductions);
    assert_eq!(late.malfunctions[0].action_latency_s, Some(40.0), "the set is the first corrective action");
}

#[test]
fn a_call_the_truth_contradicts_costs_more_than_none() {
    let config = reference::averaging();
    let law = law_alone(&config);
    let truth = fly(&config, &[]).score(&law).go_no_go.truth;
    let wrong = if truth == Call::Go { Call::NoGo } else { Call::Go };
    let sim = fly_answering(&config, &[], Some(wrong), &law);
    let score = sim.score(&law);
    assert_eq!(score.go_no_go.correct, Some(false));
    assert_eq!(points(&score), [WRONG_CALL]);
    assert!(score.deductions[0].rule.contains(&format!(
        "was {}, the truth at deploy {}",
        wrong.name(),
        truth.name()
    )));
    assert_eq!(score.score, 100 - WRONG_CALL);
    const { assert!(WRONG_CALL > NO_CALL) };
}

#[test]
fn the_truth_at_deploy_is_go_only_inside_the_envelope_with_the_criteria_met() {
    let (law, _) = flown(reference::averaging());
    let record =
        Record { malfunctions: &[], started_ns: &[], alarms: &[], journal: &[], go_no_go: GoNoGo::default() };
    let mut s = law.clone();
    let review = |s: &Summary| Score::of(record, s, &law).go_no_go;
    assert_eq!(review(&s).truth, Call::Go, "{}", review(&s).why);
    assert!(review(&s).why.contains("inside the envelope"));
    assert!(review(&s).describe().starts_with("not asked"), "{}", review(&s).describe());
    s.mach_end = DEPLOY_MACH_RANGE.1 + 0.01;
    assert_eq!(review(&s).truth, Call::NoGo);
    s.mach_end = DEPLOY_MACH_RANGE.0 - 0.01;
    assert_eq!(review(&s).truth, Call::NoGo);
    s = law.clone();
    s.dynamic_pressure_end_pa = DEPLOY_DYNAMIC_PRESSURE_RANGE_PA.1 + 1.0;
    assert_eq!(review(&s).truth, Call::NoGo);
    s.dynamic_pressure_end_pa = DEPLOY_DYNAMIC_PRESSURE_RANGE_PA.0 - 1.0;
    assert_eq!(review(&s).truth, Call::NoGo);
    s = law.clone();
    s.criteria_met = false;
    assert_eq!(review(&s).why, "criteria not met at deploy");
    s = law.clone();
    s.end_reason = RunEnd::Ended(EndReason::Quit);
    assert!(review(&s).why.contains("without a deploy"));
    assert_eq!(review(&s).truth, Call::NoGo);
}

fn flown(config: Config) -> (Summary, PaperSim) {
    let mut sim = PaperSim::new(config);
    sim.run(&mut ());
    (sim.summary(), sim)
}

#[test]
fn propellant_beyond_the_law_alones_and_lost_criteria_cost_their_rules() {
    let (law, _) = flown(reference::averaging());
    let record =
        Record { malfunctions: &[], started_ns: &[], alarms: &[], journal: &[], go_no_go: GoNoGo::default() };
    let with = |ratio: f64, met: bool| {
        let mut s = law.clone();
        s.propellant_kg = law.propellant_kg * ratio;
        s.criteria_met = met;
        points(&Score::of(record, &s, &law))
    };
    assert!(law.criteria_met && law.propellant_kg > 0.0);
    assert_eq!(with(1.0, true), Vec::<u32>::new());
    assert_eq!(with(PROPELLANT_OVER_RATIO, true), Vec::<u32>::new(), "at the ratio: not more than it");
    assert_eq!(with(PROPELLANT_OVER_RATIO + 0.01, true), [PROPELLANT_OVER]);
    assert_eq!(with(PROPELLANT_FAR_OVER_RATIO, true), [PROPELLANT_OVER]);
    assert_eq!(with(PROPELLANT_FAR_OVER_RATIO + 0.01, true), [PROPELLANT_FAR_OVER]);
    assert_eq!(with(1.0, false), [CRITERIA_LOST]);
    let mut missed_too = law.clone();
    missed_too.criteria_met = false;
    let both_missed = Score::of(record, &missed_too, &missed_too);
    assert!(both_missed.deductions.is_empty(), "the law alone missed them too: {:?}", both_missed.deductions);
    let mut no_law_propellant = law.clone();
    no_law_propellant.propellant_kg = 0.0;
    assert!(
        Score::of(record, &law, &no_law_propellant).deductions.is_empty(),
        "no ratio to a law that spent none"
    );
    let many: Vec<Deduction> =
        (0..20).map(|_| Deduction { points: WRONG_CALL, rule: String::new() }).collect();
    assert_eq!(100u32.saturating_sub(many.iter().map(|d| d.points).sum()), 0);
}

#[test]
fn a_malfunction_that_never_started_is_not_scored_and_one_without_an_alarm_is_cued_by_its_start() {
    let mut config = with_a_failure();
    let mut later = config.malfunctions[0].clone();
    later.id = "never".into();
    later.trigger = Trigger::At { at_ns: ticks(5000.0) };
    let mut quiet = config.malfunctions[0].clone();
    quiet.id = "quiet".into();
    quiet.trigger = Trigger::At { at_ns: ticks(10.0) };
    quiet.actions = vec![FaultAction::DensityScale { factor: 1.01 }];
    quiet.expect = Expectation { ack_within_s: Some(1.0), command: None };
    config.malfunctions = Arc::new(vec![quiet, later]);
    let law = law_alone(&config);
    let score = fly(&config, &[]).score(&law);
    let (quiet, never) = (&score.malfunctions[0], &score.malfunctions[1]);
    assert_eq!((quiet.cue_s, quiet.cue.as_str()), (Some(10.0), "its start (no alarm)"));
    assert_eq!(quiet.met, Some(true), "nothing to acknowledge");
    assert_eq!((never.started_s, never.cue_s, never.met), (None, None, None));
    assert!(score.lines().iter().any(|l| l.contains("never") && l.ends_with("not started")));
    assert!(score.deductions.iter().all(|d| !d.rule.starts_with("never") && !d.rule.starts_with("quiet")));
}

#[test]
fn the_expected_command_is_met_by_its_set_or_by_the_control_key_and_nothing_else_corrects() {
    let expected = ExpectedCommand { key: "control.law".into(), value: "off".into(), within_s: 1.0 };
    let set = |key: &str, value: &str| Command::Set {
        key: KeyPath::parse(key).unwrap(),
        value: SetValue::new(value),
    };
    assert!(is_expected_command(&set("control.law", "off"), &expected));
    assert!(!is_expected_command(&set("control.law", "manual"), &expected));
    assert!(!is_expected_command(&set("control.period_s", "off"), &expected));
    assert!(is_expected_command(&Command::SetControl(ControlMode::Off), &expected));
    assert!(!is_expected_command(&Command::SetControl(ControlMode::Manual), &expected));
    let weights = ExpectedCommand { key: "control.a_alpha".into(), value: "off".into(), within_s: 1.0 };
    assert!(
        !is_expected_command(&Command::SetControl(ControlMode::Off), &weights),
        "the control key sets the law only"
    );
    for quiet in [Command::Acknowledge, Command::GoNoGo(Call::Go), Command::Mark { note: "x".into() }] {
        assert!(!is_corrective_command(&quiet), "{quiet:?}");
        assert!(!is_expected_command(&quiet, &expected));
    }
    let jet = Command::SetJetFault { jet: JetId::RollPlus, fault: JetFault::Nominal };
    let fire = Command::Fire { jet: JetId::RollPlus, duration_ns: 1 };
    for flying in [jet, fire, set("control.a_alpha", "8"), Command::SetControl(ControlMode::Off)] {
        assert!(is_corrective_command(&flying), "{flying:?}");
    }
}

#[test]
fn responses_on_the_limit_meet_it_and_one_late_part_fails_the_whole() {
    let config = with_a_failure();
    let law = law_alone(&config);
    // Exactly 5 s and 30 s after the cue: within.
    let on_the_limit =
        fly(&config, &[(25.0, Command::Acknowledge), (50.0, Command::SetControl(ControlMode::Off))])
            .score(&law);
    assert_eq!(on_the_limit.malfunctions[0].ack_latency_s, Some(5.0));
    assert_eq!(on_the_limit.malfunctions[0].met, Some(true), "{:?}", on_the_limit.deductions);
    assert!(
        on_the_limit.deductions.iter().all(|d| !d.rule.starts_with("roll-off")),
        "{:?}",
        on_the_limit.deductions
    );
    // The command on time, the acknowledgement late: not met.
    let half = fly(&config, &[(21.0, Command::SetControl(ControlMode::Off)), (26.0, Command::Acknowledge)])
        .score(&law);
    assert_eq!(half.malfunctions[0].met, Some(false), "{:?}", half.deductions);
    assert_eq!(points(&half)[0], ACK_LATE);
}

#[test]
fn the_table_shows_each_time_or_a_dash_and_the_call_as_made() {
    let config = with_a_failure();
    let law = law_alone(&config);
    let silent = fly(&config, &[]).score(&law);
    let row = silent.lines().into_iter().find(|l| l.contains("roll-off")).unwrap();
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cells[..4], ["roll-off", "20.00", "-", "-"], "{row}");
    assert!(silent.lines()[0].trim_start().starts_with("malfunction"), "a header over the rows");
    let answered =
        fly_answering(&config, &[(21.0, Command::Acknowledge)], Some(Call::NoGo), &law).score(&law);
    let row = answered.lines().into_iter().find(|l| l.contains("roll-off")).unwrap();
    assert!(row.split_whitespace().nth(2) == Some("1.00"), "{row}");
    let asked_s = answered.go_no_go.asked_s.unwrap();
    assert!(
        answered
            .go_no_go
            .describe()
            .starts_with(&format!("asked at {asked_s:.2} s, no-go at {asked_s:.2} s: "))
    );
    let plain = reference::averaging();
    let none = fly(&plain, &[]).score(&law_alone(&plain));
    assert!(
        none.lines().iter().all(|l| !l.contains("malfunction")),
        "no header without malfunctions: {:?}",
        none.lines()
    );
}
