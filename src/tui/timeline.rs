//! The timeline (`T`): what happened in the flight so far (events, alarms and their
//! acknowledgements, procedures called, the deploy call asked, the operator's commands and
//! marks, rewinds) and what is scheduled and not hidden (the scenario's events; a drill's
//! jet faults stay hidden), in time order. Pure.

use super::history::{History, TickKind};
use crate::session::Sim;
use descent_core::config::Event;
use descent_core::integrate::seconds;
use descent_core::sim::{AlarmClass, Command};

/// One line of the timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub time_s: f64,
    pub kind: &'static str,
    pub text: String,
    /// Scheduled, not yet happened.
    pub ahead: bool,
}

/// The timeline of `sim` (with the console's own record in `history`), hiding a drill's jet
/// faults when `drill`.
pub fn timeline(sim: &Sim, history: &History, drill: bool) -> Vec<Entry> {
    let now_ns = sim.t_ns();
    let mut entries = Vec::new();
    let mut push = |t_ns: i64, kind: &'static str, text: String| {
        entries.push(Entry { time_s: seconds(t_ns), kind, text, ahead: t_ns > now_ns });
    };
    for event in sim.config().events.iter() {
        let fault = event.file_index == Event::DRAWN || event.action.is_jet_fault();
        if !(drill && fault) {
            push(event.at_ns, "event", event.action.describe());
        }
    }
    for alarm in sim.alarms().list().iter().filter(|a| a.class != AlarmClass::Advisory) {
        push(alarm.raised_ns, "alarm", format!("{}: {}", alarm.class.name(), alarm.text));
        if let Some(t_ns) = alarm.acknowledged_ns {
            push(t_ns, "ack", alarm.text.clone());
        }
        if let Some(t_ns) = alarm.cleared_ns {
            push(t_ns, "cleared", alarm.text.clone());
        }
    }
    for (procedure, progress) in sim.config().procedures.iter().zip(sim.procedures()) {
        if let Some(t_ns) = progress.called_ns {
            push(t_ns, "procedure", procedure.title.clone());
        }
    }
    if let Some(t_ns) = sim.go_no_go().asked_ns {
        push(t_ns, "deploy", "go / no-go asked".to_string());
    }
    for entry in sim.journal() {
        let kind = if matches!(entry.command, Command::Mark { .. }) { "mark" } else { "command" };
        push(entry.t_ns, kind, entry.command.describe());
    }
    for tick in history.ticks.iter().filter(|t| t.kind == TickKind::Rewind) {
        entries.push(Entry {
            time_s: tick.time_s,
            kind: "rewind",
            text: "the flight flew on from here".into(),
            ahead: false,
        });
    }
    // Stable: what happened at one tick keeps the order it was listed in.
    entries.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    entries
}

#[cfg(test)]
mod tests {
    use super::*;
    use descent_core::control::ControlMode;
    use descent_core::integrate::ticks;
    use descent_scenario::{Override, load};

    #[test]
    fn the_past_and_what_is_scheduled_in_order_with_a_drills_faults_hidden() {
        let set = Override::parse("control.a_alpha=8").unwrap();
        let mut sim = Sim::new(load("bakry2022-jet-failure", &[set]).unwrap());
        let mut history = History::default();
        sim.advance_to(ticks(10.0), &mut history);
        sim.apply(Command::Mark { note: "look".into() }, &mut history).unwrap();
        sim.apply(Command::SetControl(ControlMode::Off), &mut history).unwrap();
        let lines = timeline(&sim, &history, false);
        let kinds: Vec<&str> = lines.iter().map(|e| e.kind).collect();
        assert!(
            kinds.contains(&"mark") && kinds.contains(&"command") && kinds.contains(&"alarm"),
            "{lines:?}"
        );
        assert!(lines.windows(2).all(|w| w[0].time_s <= w[1].time_s), "in time order");
        let fault = lines
            .iter()
            .find(|e| e.kind == "event" && e.text.contains("fails off"))
            .expect("the failure ahead");
        assert!(fault.ahead && fault.time_s > 10.0, "{fault:?}");
        assert!(lines.iter().filter(|e| e.ahead).all(|e| e.time_s > 10.0));
        let drill = timeline(&sim, &history, true);
        assert!(!drill.iter().any(|e| e.text.contains("fails off")), "hidden in a drill: {drill:?}");
    }
}
