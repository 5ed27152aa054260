//! Caution and warning on the shipped cases: what each flight raises by itself, what a
//! jet's health raises and clears, the predictions and when they stay quiet, and the
//! acknowledgement that puts the master alarms out.

use std::sync::Arc;

use super::*;
use crate::config::Config;
use crate::integrate::ticks;
use crate::malfunction::{FaultAction, Malfunction, Sensor, Trigger};
use crate::motion::Paper;
use crate::reference;

type PaperSim = Sim<Paper, Config>;

/// Every alarm change a flight reports, in order.
#[derive(Default)]
struct AlarmLog(Vec<(i64, AlarmKind, AlarmClass, AlarmChange)>);

impl Observer for AlarmLog {
    fn alarm(&mut self, t_ns: i64, alarm: &Alarm, change: AlarmChange) {
        self.0.push((t_ns, alarm.kind, alarm.class, change));
    }
}

fn fly(config: Config) -> (PaperSim, AlarmLog) {
    let mut sim = PaperSim::new(config);
    let mut log = AlarmLog::default();
    sim.run(&mut log);
    (sim, log)
}

fn raised(log: &AlarmLog, class: AlarmClass) -> Vec<AlarmKind> {
    log.0.iter().filter(|e| e.2 == class && e.3 == AlarmChange::Raised).map(|e| e.1).collect()
}

fn at(t_s: f64, actions: Vec<FaultAction>) -> Malfunction {
    Malfunction {
        id: "m".into(),
        trigger: Trigger::At { at_ns: ticks(t_s) },
        actions,
        recoverable: true,
        expect: Default::default(),
    }
}

#[test]
fn the_averaging_case_raises_no_caution_or_warning_of_its_own() {
    let (sim, log) = fly(reference::averaging());
    assert!(raised(&log, AlarmClass::Warning).is_empty(), "{:?}", log.0);
    assert!(raised(&log, AlarmClass::Caution).is_empty(), "{:?}", log.0);
    assert!(!sim.alarms().master(AlarmClass::Warning) && !sim.alarms().master(AlarmClass::Caution));
}

#[test]
fn the_papers_case_predicts_its_deploy_outside_the_envelope_from_the_start_and_advises_only() {
    let (sim, log) = fly(reference::bakry2022());
    assert_eq!(raised(&log, AlarmClass::Caution), [AlarmKind::EnvelopePredicted]);
    assert_eq!(log.0[0].0, 0, "at entry: Mach 9 at 10 km is known from the start");
    assert!(raised(&log, AlarmClass::Warning).is_empty(), "the law meets the criteria: {:?}", log.0);
    let advisories = raised(&log, AlarmClass::Advisory);
    assert!(advisories.contains(&AlarmKind::PhaseRateSlow) && advisories.contains(&AlarmKind::KAlphaBound));
    assert!(sim.alarms().master(AlarmClass::Caution) && !sim.alarms().master(AlarmClass::Warning));
}

#[test]
fn a_stuck_jet_warns_a_failed_one_cautions_and_a_restore_clears_both() {
    let mut config = reference::averaging();
    config.malfunctions = Arc::new(vec![
        at(20.0, vec![FaultAction::StuckOn(JetId::TransversePlus)]),
        Malfunction { id: "n".into(), ..at(30.0, vec![FaultAction::FailOff(JetId::RollMinus)]) },
    ]);
    let mut sim = PaperSim::new(config);
    let mut log = AlarmLog::default();
    sim.advance_to(ticks(20.0), &mut log);
    assert_eq!(
        log.0,
        [(
            ticks(20.0),
            AlarmKind::JetStuckOn(JetId::TransversePlus),
            AlarmClass::Warning,
            AlarmChange::Raised
        )]
    );
    assert!(sim.alarms().master(AlarmClass::Warning));
    sim.apply(Command::Acknowledge, &mut log).unwrap();
    assert!(!sim.alarms().master(AlarmClass::Warning), "acknowledged");
    assert_eq!(log.0.last().unwrap().3, AlarmChange::Acknowledged);
    sim.advance_to(ticks(30.0), &mut log);
    assert!(sim.alarms().master(AlarmClass::Caution), "roll- failed off");
    let restore = |jet| Command::SetJetFault { jet, fault: JetFault::Nominal };
    sim.apply(restore(JetId::TransversePlus), &mut log).unwrap();
    sim.apply(restore(JetId::RollMinus), &mut log).unwrap();
    let cleared: Vec<AlarmKind> = log.0.iter().filter(|e| e.3 == AlarmChange::Cleared).map(|e| e.1).collect();
    assert!(cleared.contains(&AlarmKind::JetStuckOn(JetId::TransversePlus)));
    assert!(cleared.contains(&AlarmKind::JetFailedOff(JetId::RollMinus)));
    assert!(sim.alarms().master(AlarmClass::Caution), "cleared, but latched until acknowledged");
    assert_eq!(sim.journal().iter().filter(|e| e.command == Command::Acknowledge).count(), 1);
}

#[test]
fn a_degraded_jet_and_a_biased_sensor_caution() {
    let mut config = reference::averaging();
    config.malfunctions = Arc::new(vec![at(
        5.0,
        vec![
            FaultAction::Degrade { jet: JetId::RollPlus, factor: 0.4 },
            FaultAction::Bias { sensor: Sensor::AlphaRad, offset: 0.01 },
        ],
    )]);
    let (sim, log) = fly(config);
    assert_eq!(sim.malfunction_started_ns(0), Some(ticks(5.0)), "{:?}", log.0);
    let cautions = raised(&log, AlarmClass::Caution);
    assert!(cautions.contains(&AlarmKind::JetDegraded(JetId::RollPlus)), "{cautions:?}");
    assert!(cautions.contains(&AlarmKind::SensorDisagree(Sensor::AlphaRad)), "{cautions:?}");
}

#[test]
fn the_criteria_prediction_warns_without_the_law_and_says_nothing_under_a_law_without_gains() {
    let mut off = reference::averaging();
    off.control.mode = ControlMode::Off;
    let (_, log) = fly(off);
    assert_eq!(log.0.iter().find(|e| e.1 == AlarmKind::CriteriaPredicted).map(|e| e.0), Some(0));
    let mut deadband = reference::averaging();
    deadband.control.mode = ControlMode::Law(crate::control::LawKind::Deadband);
    let (_, log) = fly(deadband);
    assert!(log.0.iter().all(|e| e.1 != AlarmKind::CriteriaPredicted), "{:?}", log.0);
}

#[test]
fn a_prediction_is_reviewed_every_second_and_clears_when_it_no_longer_holds() {
    // Off until 5 s (the criteria would be missed), then the law: the warning clears.
    let mut config = reference::averaging();
    config.control.mode = ControlMode::Off;
    config.events = Arc::new(vec![crate::config::Event {
        at_ns: ticks(5.0),
        action: crate::config::EventAction::ControlOn,
        file_index: 0,
    }]);
    let (_, log) = fly(config);
    let changes: Vec<(i64, AlarmChange)> =
        log.0.iter().filter(|e| e.1 == AlarmKind::CriteriaPredicted).map(|e| (e.0, e.3)).collect();
    assert_eq!(changes.first(), Some(&(0, AlarmChange::Raised)));
    let cleared = changes.iter().find(|c| c.1 == AlarmChange::Cleared).expect("the law brings it back");
    assert!(cleared.0 >= ticks(5.0) && cleared.0 <= ticks(6.0) + ticks(0.01), "{changes:?}");
}

#[test]
fn an_alarm_and_a_malfunction_call_their_procedures_whose_steps_are_checked_off_as_commands() {
    use crate::procedure::{Caller, Procedure};
    let mut config = reference::averaging();
    let procedure = |id: &str, caller: Caller| Procedure {
        id: id.into(),
        title: id.into(),
        caller,
        steps: vec!["a".into(), "b".into()],
    };
    config.procedures = Arc::new(vec![
        procedure("failed", Caller::Alarm("jet_failed_off")),
        procedure("stuck", Caller::Alarm("jet_stuck_on")),
        procedure("by-id", Caller::Malfunction("m".into())),
    ]);
    config.malfunctions = Arc::new(vec![at(20.0, vec![FaultAction::FailOff(JetId::RollMinus)])]);
    let mut sim = PaperSim::new(config);
    sim.advance_to(ticks(10.0), &mut ());
    let check = |step| Command::CheckStep { procedure: "failed".into(), step };
    assert!(sim.apply(check(1), &mut ()).unwrap_err().to_string().contains("has not been called"));
    assert!(sim.procedures().iter().all(|p| p.called_ns.is_none()));
    sim.advance_to(ticks(20.0), &mut ());
    let called: Vec<Option<i64>> = sim.procedures().iter().map(|p| p.called_ns).collect();
    assert_eq!(called, [Some(ticks(20.0)), None, Some(ticks(20.0))]);
    sim.advance_to(ticks(21.0), &mut ());
    sim.apply(check(2), &mut ()).unwrap();
    assert_eq!(sim.procedures()[0].checked_ns, [None, Some(ticks(21.0))]);
    assert_eq!(sim.journal().last().map(|e| &e.command), Some(&check(2)));
    assert!(sim.apply(check(3), &mut ()).is_err());
}
