//! Which of a scenario's malfunctions a flight arms (`--malfunction ID,…`, or an instructor
//! later): the library's entries in its order, an `after` chain mapped onto the flight's list.

use std::sync::Arc;

use super::Scenario;
use super::library::Entry;
use descent_core::control::ThrusterMode;
use descent_core::malfunction::{FaultAction, Trigger};

/// Why a flight cannot arm the malfunctions asked for.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ArmError {
    #[error("no malfunction `{id}` in {scenario}'s library ({})", available_text(available))]
    Unknown { id: String, scenario: String, available: Vec<String> },
    #[error("malfunction `{id}` starts after `{first}`: arm `{first}` too (--malfunction {first},{id})")]
    NeedsFirst { id: String, first: String },
    #[error(
        "malfunction `{id}` degrades a jet or biases a sensor, which needs thrusters.mode = \"pulse\" (ideal jets have no thrust to lose and no sensor sample)"
    )]
    NeedsPulseJets { id: String },
}

fn available_text(available: &[String]) -> String {
    if available.is_empty() { "it has none".to_string() } else { format!("it has: {}", available.join(", ")) }
}

impl Scenario {
    /// The same scenario flying the library's malfunctions `ids` (in library order, each
    /// once), armed from the start. An empty list flies none.
    pub fn arming(&self, ids: &[String]) -> Result<Scenario, ArmError> {
        let library = &self.malfunctions;
        let mut chosen = Vec::new();
        for id in ids {
            let index = library.find(id).ok_or_else(|| ArmError::Unknown {
                id: id.clone(),
                scenario: self.config.name.clone(),
                available: library.ids().iter().map(|s| s.to_string()).collect(),
            })?;
            if !chosen.contains(&index) {
                chosen.push(index);
            }
        }
        chosen.sort_unstable();
        let mut armed = Vec::new();
        for &index in &chosen {
            let mut malfunction = library.entries[index].malfunction.clone();
            let needs_pulse = malfunction
                .actions
                .iter()
                .any(|a| matches!(a, FaultAction::Degrade { .. } | FaultAction::Bias { .. }));
            if needs_pulse && self.config.thrusters.mode == ThrusterMode::Ideal {
                return Err(ArmError::NeedsPulseJets { id: malfunction.id.clone() });
            }
            if let Trigger::After { index: first, delay_ns } = malfunction.trigger {
                let position =
                    chosen.iter().position(|&c| c == first).ok_or_else(|| ArmError::NeedsFirst {
                        id: malfunction.id.clone(),
                        first: library.entries[first].id().to_string(),
                    })?;
                malfunction.trigger = Trigger::After { index: position, delay_ns };
            }
            armed.push(malfunction);
        }
        let mut scenario = self.clone();
        scenario.config.malfunctions = Arc::new(armed);
        Ok(scenario)
    }

    /// The library entries of the malfunctions this flight flies, in its order.
    pub fn armed_entries(&self) -> Vec<&Entry> {
        self.config
            .malfunctions
            .iter()
            .filter_map(|m| self.malfunctions.find(&m.id).map(|i| &self.malfunctions.entries[i]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use descent_core::config::KeyPath;

    #[test]
    fn arming_finds_ids_maps_after_chains_and_refuses_what_cannot_fly() {
        let scenario = crate::load("bakry2022", &[]).unwrap();
        let ids = |list: &[&str]| list.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let armed = scenario.arming(&ids(&["transverse-plus-stuck-after-roll", "roll-minus-off"])).unwrap();
        let flown: Vec<&str> = armed.config.malfunctions.iter().map(|m| m.id.as_str()).collect();
        assert_eq!(flown, ["roll-minus-off", "transverse-plus-stuck-after-roll"], "library order");
        assert!(matches!(armed.config.malfunctions[1].trigger, Trigger::After { index: 0, .. }));
        assert_eq!(armed.armed_entries().len(), 2);
        let unknown = scenario.arming(&ids(&["nope"])).unwrap_err().to_string();
        assert!(unknown.contains("no malfunction `nope`") && unknown.contains("roll-minus-off"), "{unknown}");
        let alone = scenario.arming(&ids(&["transverse-plus-stuck-after-roll"])).unwrap_err();
        assert!(matches!(alone, ArmError::NeedsFirst { .. }), "{alone}");
        let set = crate::Override::parse("thrusters.mode=ideal").unwrap();
        let ideal = crate::load("bakry2022", &[set]).unwrap();
        assert!(matches!(ideal.arming(&ids(&["roll-plus-weak"])), Err(ArmError::NeedsPulseJets { .. })));
        assert!(ideal.arming(&ids(&["roll-minus-off"])).is_ok());
        // A set during the flight keeps them armed.
        let later =
            armed.with_value(&KeyPath::parse("control.period_s").unwrap(), toml::Value::Float(0.5)).unwrap();
        assert_eq!(later.config.malfunctions, armed.config.malfunctions);
    }
}
