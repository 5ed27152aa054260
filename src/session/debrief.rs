//! The debrief after a console flight (and of a journal, `descent debrief`): the operator's
//! flight beside the same flight flown by the law alone (no operator commands, headless, no
//! outputs), and the score of how the operator answered its malfunctions and the go/no-go
//! call; as a table for the terminal and the console's outcome panel, and as JSON.

use std::fmt;

use serde::Serialize;

use super::{Flight, Interrupt, Sim};
use descent_core::sim::{Score, Summary};
use descent_scenario::Scenario;
use descent_scenario::journal::JournalDebrief;

/// The operator's flight and the law's, side by side, and the score.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Debrief {
    pub score: Score,
    pub operator: Summary,
    pub law_alone: Summary,
}

impl Debrief {
    /// The debrief of `flown`, a flight of `scenario` (as it started: before any of the
    /// operator's commands), beside `scenario` flown with the law alone to its end.
    pub fn of(scenario: &Scenario, flown: &Sim) -> Self {
        let law_alone = law_alone(scenario);
        Self { score: flown.score(&law_alone), operator: flown.summary(), law_alone }
    }

    /// The score and its table, as the journal keeps them.
    pub fn record(&self) -> JournalDebrief {
        JournalDebrief { score: self.score.score, table: self.lines() }
    }

    /// The table's lines, without a trailing newline: what the outcome panel shows. α and
    /// ω_x are those at the end: at deploy when the flight reached the parachute.
    pub fn lines(&self) -> Vec<String> {
        let (op, law) = (&self.operator, &self.law_alone);
        let pulses = |s: &Summary| s.pulses.values().sum::<u64>().to_string();
        let row = |name: &str, op: String, law: String| format!("  {name:<18} {op:>12} {law:>12}");
        let number = |value: f64| format!("{value:.4}");
        let mut lines = vec![
            row("debrief, at end", "operator".into(), "law alone".into()),
            row("alpha rad", number(op.alpha_end_rad), number(law.alpha_end_rad)),
            row("omega_x rad/s", number(op.omega_x_end_rad_s), number(law.omega_x_end_rad_s)),
            row("propellant kg", number(op.propellant_kg), number(law.propellant_kg)),
            row("pulses", pulses(op), pulses(law)),
            row("end", op.end_reason.to_string(), law.end_reason.to_string()),
            row("criteria", met(op.criteria_met).into(), met(law.criteria_met).into()),
        ];
        lines.extend(self.score.lines());
        lines
    }
}

fn met(criteria_met: bool) -> &'static str {
    if criteria_met { "met" } else { "NOT MET" }
}

/// The flight of `scenario` with no command but its own events: the law in command alone.
pub fn law_alone(scenario: &Scenario) -> Summary {
    let mut flight = Flight::new(scenario.clone(), (), Vec::new());
    // No journal is replayed, so advancing cannot fail; nothing interrupts it.
    let _no_journal = flight.run_to_end(&Interrupt::never());
    flight.finish().summary
}

impl fmt::Display for Debrief {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for line in self.lines() {
            writeln!(f, "{line}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use descent_core::control::{ControlMode, JetId};
    use descent_core::integrate::ticks;
    use descent_core::sim::Command;

    fn case() -> Scenario {
        let base = descent_scenario::load("bakry2022-dispersed", &[]).unwrap();
        super::super::campaign_case(&base, 3, 5, None).unwrap()
    }

    #[test]
    fn the_law_alone_is_a_plain_headless_flight_of_the_case() {
        let scenario = case();
        let mut plain = crate::session::Sim::new(scenario.clone());
        plain.run(&mut ());
        assert!(scenario.has_jet_faults() || scenario.case.is_some());
        assert_eq!(law_alone(&scenario), plain.summary());
    }

    #[test]
    fn an_operators_extra_command_shows_against_the_law_alone() {
        let scenario = case();
        let never = Interrupt::never();
        let mut flight = Flight::new(scenario.clone(), (), Vec::new());
        flight.advance_to(ticks(30.0), &never).unwrap();
        flight.apply(Command::SetControl(ControlMode::Manual)).unwrap();
        flight.apply(Command::Fire { jet: JetId::RollPlus, duration_ns: ticks(2.0) }).unwrap();
        flight.apply(Command::SetControl(ControlMode::BELLMAN)).unwrap();
        flight.run_to_end(&never).unwrap();
        let finished = flight.finish();
        let debrief = Debrief::of(&scenario, flight.sim());
        assert_eq!(debrief.operator, finished.summary);
        assert_ne!(debrief.operator, debrief.law_alone);
        assert_ne!(debrief.operator.propellant_kg, debrief.law_alone.propellant_kg);
        let text = debrief.to_string();
        let lines: Vec<&str> = text.lines().collect();
        for (line, word) in lines.iter().zip([
            "operator",
            "alpha rad",
            "omega_x rad/s",
            "propellant",
            "pulses",
            "end",
            "criteria",
        ]) {
            assert!(line.contains(word), "{word} in\n{text}");
        }
        assert!(lines[7].contains("go/no-go: asked at"), "{text}");
        assert_eq!(lines.last().copied(), Some(format!("score {} / 100", debrief.score.score).as_str()));
        assert_eq!(debrief.record().table, lines);
        assert!(text.contains(&format!("{:.4}", debrief.law_alone.propellant_kg)), "{text}");
    }
}
