//! The scheduled events as people read them: the list `descent check` prints and the
//! console logs, and the same list for a drill, where the jet faults (and their repairs,
//! which would give them away) are hidden until they happen.

use super::Scenario;
use descent_core::config::Event;
use descent_core::integrate::seconds;

/// What a drill shows in place of a jet fault: neither the jet nor the time.
pub const HIDDEN_FAULT: &str = "jet fault: hidden until it happens";

/// What a drill's list of events shows in place of its scheduled jet faults: one line however
/// many there are, since the count is a clue too.
pub const HIDDEN_FAULTS: &str = "jet faults: hidden until they happen";

/// What a drill's list of events shows in place of the malfunctions it arms.
pub const HIDDEN_MALFUNCTIONS: &str = "malfunctions: hidden until they happen";

/// What a drill of a campaign case shows in place of the faults it drew: one line whether it
/// drew none or several, since even that is a clue.
pub const HIDDEN_DRAWN_FAULTS: &str = "jet faults the campaign drew, if any: hidden until they happen";

/// What the operator is told of the jet faults a flight will have before they happen: all of
/// them, or (a drill) nothing until each happens.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Briefing {
    #[default]
    Full,
    /// A drill: the operator learns of a fault when it happens.
    Drill,
}

/// `t =   40.000 s  roll- fails off`, or [`HIDDEN_FAULT`] alone for a hidden fault.
pub fn event_line(event: &Event, faults: Briefing) -> String {
    if faults == Briefing::Drill && event.action.is_jet_fault() {
        return HIDDEN_FAULT.to_string();
    }
    format!("t = {:>8.3} s  {}", seconds(event.at_ns), event.action.describe())
}

impl Scenario {
    /// One line per scheduled event (a campaign case's drawn faults included), in time order;
    /// in a drill the jet faults (and their repairs) are one line at the end, whatever their
    /// number: [`HIDDEN_DRAWN_FAULTS`] for a campaign case, whether it drew any or not, and
    /// [`HIDDEN_FAULTS`] for a scenario's own.
    pub fn event_lines(&self, faults: Briefing) -> Vec<String> {
        let hidden = faults == Briefing::Drill;
        let mut lines: Vec<String> = self
            .config
            .events
            .iter()
            .filter(|e| !(hidden && (e.file_index == Event::DRAWN || e.action.is_jet_fault())))
            .map(|e| event_line(e, faults))
            .collect();
        if hidden && self.case.is_some() {
            lines.push(HIDDEN_DRAWN_FAULTS.to_string());
        } else if hidden && self.has_jet_faults() {
            lines.push(HIDDEN_FAULTS.to_string());
        }
        if hidden && !self.config.malfunctions.is_empty() {
            lines.push(HIDDEN_MALFUNCTIONS.to_string());
        } else if !hidden {
            for entry in self.armed_entries() {
                lines.push(format!(
                    "malfunction {}: {}, {}",
                    entry.id(),
                    entry.title,
                    entry.trigger_text(&self.malfunctions)
                ));
            }
        }
        lines
    }

    /// Whether any jet fault is scheduled (in the file, or drawn for a campaign case).
    pub fn has_jet_faults(&self) -> bool {
        self.config.events.iter().any(|e| e.action.is_jet_fault())
    }

    /// The scenario's document as TOML with its jet-fault events hidden, for what shows the
    /// scenario during a drill (the file's own text is left out: its comments and
    /// description may tell the faults in words).
    pub fn drill_document(&self) -> String {
        let mut doc = self.doc.clone();
        if let Some(toml::Value::Array(events)) = self.events_doc.as_deref() {
            let shown: Vec<toml::Value> = events
                .iter()
                .map(|event| {
                    let action = event.get("action").and_then(toml::Value::as_str).unwrap_or_default();
                    if ["fail_off", "stuck_on", "restore"].contains(&action) {
                        let mut hidden = toml::Table::new();
                        hidden.insert("hidden".into(), HIDDEN_FAULT.into());
                        toml::Value::Table(hidden)
                    } else {
                        event.clone()
                    }
                })
                .collect();
            doc.insert("events".into(), toml::Value::Array(shown));
        }
        if let Some(toml::Value::Table(meta)) = doc.get_mut("scenario") {
            meta.remove("description");
        }
        toml::to_string(&doc).unwrap_or_default()
    }
}

impl Scenario {
    /// The scenario as a drill shows it to what displays it (the recording's scenario
    /// document): its text is [`Scenario::drill_document`], without a description. Only for
    /// showing: the flight flies the scenario itself.
    pub fn drill_view(&self) -> Scenario {
        let mut shown = self.clone();
        let text = self.drill_document();
        shown.source = std::sync::Arc::new(super::Source { origin: self.source.origin.clone(), text });
        shown.description = String::new();
        shown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jet_failure() -> Scenario {
        super::super::load("bakry2022-jet-failure", &[]).unwrap()
    }

    #[test]
    fn the_event_list_shows_every_event_outside_a_drill() {
        let lines = jet_failure().event_lines(Briefing::Full);
        assert_eq!(
            lines,
            [
                "t =   40.000 s  roll- fails off",
                "t =  100.000 s  transverse+ sticks on",
                "t =  102.000 s  transverse+ restored"
            ]
        );
    }

    #[test]
    fn a_drill_hides_the_faults_jet_and_time_but_not_other_events() {
        let set = "events=[{time_s = 5.0, action = \"control_off\"}, \
                   {time_s = 40.0, action = \"fail_off\", jet = \"roll-\"}]";
        let scenario =
            super::super::load("bakry2022", &[super::super::Override::parse(set).unwrap()]).unwrap();
        let lines = scenario.event_lines(Briefing::Drill);
        assert_eq!(lines, ["t =    5.000 s  control off", HIDDEN_FAULTS]);
        let text = lines.join("\n");
        assert!(!text.contains("roll") && !text.contains("40"), "{text}");
        assert!(text.contains("hidden until they happen"));
        // Three faults read as one line too: the count would be a clue.
        let three = "events=[{time_s = 5.0, action = \"control_off\"}, \
                     {time_s = 40.0, action = \"fail_off\", jet = \"roll-\"}, \
                     {time_s = 50.0, action = \"stuck_on\", jet = \"roll+\"}, \
                     {time_s = 60.0, action = \"restore\", jet = \"roll-\"}]";
        let scenario =
            super::super::load("bakry2022", &[super::super::Override::parse(three).unwrap()]).unwrap();
        assert_eq!(scenario.event_lines(Briefing::Drill), ["t =    5.000 s  control off", HIDDEN_FAULTS]);
        assert_eq!(scenario.event_lines(Briefing::Full).len(), 4);
    }

    #[test]
    fn a_drill_of_a_campaign_case_does_not_tell_whether_it_drew_a_fault() {
        let base = super::super::load("bakry2022-dispersed", &[]).unwrap();
        let dispersions = super::super::dispersion::Dispersions::parse(&base).unwrap();
        let case = |index| dispersions.draw(3, index).unwrap().apply(&base).unwrap();
        // Run 52 of seed 3 draws transverse+ failing off at 48.7 s; run 5 draws no failure.
        let (faulty, clean) = (case(52), case(5));
        assert!(faulty.has_jet_faults() && !clean.has_jet_faults());
        assert!(faulty.event_lines(Briefing::Full)[0].contains("transverse+ fails off"));
        assert_eq!(faulty.event_lines(Briefing::Drill), clean.event_lines(Briefing::Drill));
        assert_eq!(faulty.event_lines(Briefing::Drill), [HIDDEN_DRAWN_FAULTS]);
    }

    #[test]
    fn the_drill_document_keeps_the_scenario_but_not_its_faults() {
        let scenario = jet_failure();
        let text = scenario.drill_document();
        assert!(text.contains("hidden until it happens"), "{text}");
        for clue in ["roll-", "transverse+", "fail_off", "stuck_on", "restore"] {
            assert!(!text.contains(clue), "`{clue}` shows in\n{text}");
        }
        let doc: toml::Table = toml::from_str(&text).unwrap();
        assert_eq!(doc["events"].as_array().map(Vec::len), Some(3));
        assert_eq!(doc["control"]["period_s"].as_float(), Some(0.25));
    }
}
