//! Caution and warning: the alarms a flight raises from what its hardware reports and what
//! its predictions say, in three classes, each latched until the operator acknowledges it.

use crate::control::JetId;
use crate::malfunction::Sensor;

/// How loud an alarm is: a warning and a caution light their master alarm until
/// acknowledged; an advisory is listed only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AlarmClass {
    Warning,
    Caution,
    Advisory,
}

impl AlarmClass {
    pub fn name(self) -> &'static str {
        match self {
            AlarmClass::Warning => "warning",
            AlarmClass::Caution => "caution",
            AlarmClass::Advisory => "advisory",
        }
    }
}

/// What an alarm is about (one active alarm of each at a time).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlarmKind {
    JetStuckOn(JetId),
    JetFailedOff(JetId),
    JetDegraded(JetId),
    /// The averaged prediction misses a criterion at the predicted deploy.
    CriteriaPredicted,
    /// The ballistic prediction deploys outside the parachute envelope.
    EnvelopePredicted,
    SensorDisagree(Sensor),
    KAlphaBound,
    PhaseRateSlow,
    BranchLeft,
}

impl AlarmKind {
    /// Every topic, as a procedure names the alarms that call it.
    pub const TOPICS: [&'static str; 9] = [
        "jet_stuck_on",
        "jet_failed_off",
        "jet_degraded",
        "criteria_predicted",
        "envelope_predicted",
        "sensor_disagree",
        "k_alpha_bound",
        "phase_rate_slow",
        "branch_left",
    ];

    /// What the alarm is about, whichever jet or sensor it names.
    pub fn topic(self) -> &'static str {
        let index = match self {
            AlarmKind::JetStuckOn(_) => 0,
            AlarmKind::JetFailedOff(_) => 1,
            AlarmKind::JetDegraded(_) => 2,
            AlarmKind::CriteriaPredicted => 3,
            AlarmKind::EnvelopePredicted => 4,
            AlarmKind::SensorDisagree(_) => 5,
            AlarmKind::KAlphaBound => 6,
            AlarmKind::PhaseRateSlow => 7,
            AlarmKind::BranchLeft => 8,
        };
        Self::TOPICS[index]
    }

    pub fn class(self) -> AlarmClass {
        match self {
            AlarmKind::JetStuckOn(_) | AlarmKind::CriteriaPredicted => AlarmClass::Warning,
            AlarmKind::JetFailedOff(_)
            | AlarmKind::JetDegraded(_)
            | AlarmKind::EnvelopePredicted
            | AlarmKind::SensorDisagree(_) => AlarmClass::Caution,
            AlarmKind::KAlphaBound | AlarmKind::PhaseRateSlow | AlarmKind::BranchLeft => AlarmClass::Advisory,
        }
    }
}

/// One alarm: when it was raised, acknowledged and cleared (its condition gone).
#[derive(Clone, Debug, PartialEq)]
pub struct Alarm {
    pub kind: AlarmKind,
    pub class: AlarmClass,
    pub text: String,
    pub raised_ns: i64,
    pub acknowledged_ns: Option<i64>,
    pub cleared_ns: Option<i64>,
}

impl Alarm {
    pub fn is_active(&self) -> bool {
        self.cleared_ns.is_none()
    }
}

/// What changed about an alarm, as the drivers are told.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlarmChange {
    Raised,
    Acknowledged,
    Cleared,
}

/// Every alarm of the flight, in the order raised.
#[derive(Clone, Debug, Default)]
pub struct Alarms {
    list: Vec<Alarm>,
}

impl Alarms {
    pub fn list(&self) -> &[Alarm] {
        &self.list
    }

    /// Whether an alarm of `class` waits for its acknowledgement (the master alarm's light).
    pub fn master(&self, class: AlarmClass) -> bool {
        class != AlarmClass::Advisory
            && self.list.iter().any(|a| a.class == class && a.acknowledged_ns.is_none())
    }

    /// Raises an alarm of `kind` unless one is active; its index when raised.
    pub(super) fn raise(&mut self, kind: AlarmKind, text: String, t_ns: i64) -> Option<usize> {
        if self.list.iter().any(|a| a.kind == kind && a.is_active()) {
            return None;
        }
        let acknowledged_ns = (kind.class() == AlarmClass::Advisory).then_some(t_ns);
        self.list.push(Alarm {
            kind,
            class: kind.class(),
            text,
            raised_ns: t_ns,
            acknowledged_ns,
            cleared_ns: None,
        });
        Some(self.list.len() - 1)
    }

    /// Clears the active alarm of `kind`; its index when there was one.
    pub(super) fn clear(&mut self, kind: AlarmKind, t_ns: i64) -> Option<usize> {
        let index = self.list.iter().position(|a| a.kind == kind && a.is_active())?;
        self.list[index].cleared_ns = Some(t_ns);
        Some(index)
    }

    /// Acknowledges every alarm not yet acknowledged; their indices.
    pub(super) fn acknowledge_all(&mut self, t_ns: i64) -> Vec<usize> {
        let mut acknowledged = Vec::new();
        for (index, alarm) in self.list.iter_mut().enumerate() {
            if alarm.acknowledged_ns.is_none() {
                alarm.acknowledged_ns = Some(t_ns);
                acknowledged.push(index);
            }
        }
        acknowledged
    }

    pub fn is_active(&self, kind: AlarmKind) -> bool {
        self.list.iter().any(|a| a.kind == kind && a.is_active())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_alarm_latches_its_master_until_acknowledged_even_once_cleared() {
        let mut alarms = Alarms::default();
        let stuck = AlarmKind::JetStuckOn(JetId::RollPlus);
        assert_eq!(alarms.raise(stuck, "stuck".into(), 5), Some(0));
        assert_eq!(alarms.raise(stuck, "again".into(), 6), None, "one active alarm per kind");
        assert!(alarms.master(AlarmClass::Warning) && !alarms.master(AlarmClass::Caution));
        assert_eq!(alarms.clear(stuck, 7), Some(0));
        assert!(alarms.master(AlarmClass::Warning), "latched");
        assert_eq!(alarms.acknowledge_all(8), [0]);
        assert!(!alarms.master(AlarmClass::Warning));
        assert_eq!(alarms.raise(stuck, "stuck again".into(), 9), Some(1), "a new one once cleared");
        assert_eq!(alarms.acknowledge_all(10), [1]);
        assert!(alarms.acknowledge_all(11).is_empty());
    }

    #[test]
    fn an_advisory_never_lights_a_master_alarm() {
        let mut alarms = Alarms::default();
        alarms.raise(AlarmKind::KAlphaBound, "k".into(), 0);
        assert!(!alarms.master(AlarmClass::Advisory) && !alarms.master(AlarmClass::Caution));
        assert!(alarms.acknowledge_all(1).is_empty(), "nothing to acknowledge");
        alarms.raise(AlarmKind::EnvelopePredicted, "env".into(), 2);
        assert!(alarms.master(AlarmClass::Caution) && !alarms.master(AlarmClass::Warning));
    }
}
