//! The debrief after a drill or a console flight of a campaign case: the operator's flight
//! beside the same case flown by the law alone (no operator commands, headless, no outputs),
//! as a short table for the terminal and as lines for the console's outcome panel.

use std::fmt;

use super::{Flight, Interrupt};
use descent_core::sim::Summary;
use descent_scenario::Scenario;

/// The operator's flight and the law's, side by side.
#[derive(Clone, Debug, PartialEq)]
pub struct Debrief {
    pub operator: Summary,
    pub law_alone: Summary,
}

impl Debrief {
    /// Flies `scenario` (as the operator's flight started: before any of their commands)
    /// with the law alone, to its end.
    pub fn of(scenario: &Scenario, operator: Summary) -> Self {
        Self { operator, law_alone: law_alone(scenario) }
    }

    /// The table's lines, without a trailing newline: what the outcome panel shows. α and
    /// ω_x are those at the end: at deploy when the flight reached the parachute.
    pub fn lines(&self) -> Vec<String> {
        let (op, law) = (&self.operator, &self.law_alone);
        let pulses = |s: &Summary| s.pulses.values().sum::<u64>().to_string();
        let row = |name: &str, op: String, law: String| format!("  {name:<18} {op:>12} {law:>12}");
        let number = |value: f64| format!("{value:.4}");
        vec![
            row("debrief, at end", "operator".into(), "law alone".into()),
            row("alpha rad", number(op.alpha_end_rad), number(law.alpha_end_rad)),
            row("omega_x rad/s", number(op.omega_x_end_rad_s), number(law.omega_x_end_rad_s)),
            row("propellant kg", number(op.propellant_kg), number(law.propellant_kg)),
            row("pulses", pulses(op), pulses(law)),
            row("end", op.end_reason.to_string(), law.end_reason.to_string()),
        ]
    }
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
        let debrief = Debrief::of(&scenario, flight.finish().summary);
        assert_ne!(debrief.operator, debrief.law_alone);
        assert_ne!(debrief.operator.propellant_kg, debrief.law_alone.propellant_kg);
        let text = debrief.to_string();
        assert_eq!(text.lines().count(), 6, "{text}");
        for word in ["operator", "law alone", "alpha rad", "omega_x rad/s", "propellant", "pulses", "end"] {
            assert!(text.contains(word), "{word} in\n{text}");
        }
        assert!(text.contains(&format!("{:.4}", debrief.law_alone.propellant_kg)), "{text}");
    }
}
