//! The flight's malfunctions in progress: which have started and when, which are due at a
//! tick, and when the next timed one is due (a step must land on it).

use crate::malfunction::{Malfunction, Trigger, Truth};

/// Where each of a flight's malfunctions stands.
#[derive(Clone, Debug, Default)]
pub(super) struct Progress {
    /// The tick each started at, by its index in the flight's list.
    started_ns: Vec<Option<i64>>,
    /// Whether a malfunction not yet started waits on a condition (read at every step end).
    pub conditions_pending: bool,
}

impl Progress {
    pub fn new(list: &[Malfunction]) -> Self {
        let mut progress = Progress { started_ns: vec![None; list.len()], conditions_pending: false };
        progress.conditions_pending = progress.any_condition_pending(list);
        progress
    }

    pub fn started_ns(&self, index: usize) -> Option<i64> {
        self.started_ns.get(index).copied().flatten()
    }

    /// The tick a timed malfunction not yet started is due at (an `after` one only once the
    /// one it follows has started), the earliest.
    pub fn next_due_ns(&self, list: &[Malfunction]) -> Option<i64> {
        (0..list.len()).filter_map(|index| self.due_at_ns(list, index)).min()
    }

    /// The first malfunction not yet started that is due at `t_ns` with the truth there, if
    /// any (in list order: the caller starts it and asks again, so a chain with no delay
    /// starts at one tick).
    pub fn first_due(&self, list: &[Malfunction], t_ns: i64, truth: &Truth<'_>) -> Option<usize> {
        (0..list.len()).find(|&index| {
            self.started_ns[index].is_none()
                && match &list[index].trigger {
                    Trigger::When(condition) => condition.holds(truth),
                    _ => self.due_at_ns(list, index).is_some_and(|due| due <= t_ns),
                }
        })
    }

    pub fn mark_started(&mut self, list: &[Malfunction], index: usize, t_ns: i64) {
        self.started_ns[index] = Some(t_ns);
        self.conditions_pending = self.any_condition_pending(list);
    }

    fn due_at_ns(&self, list: &[Malfunction], index: usize) -> Option<i64> {
        if self.started_ns[index].is_some() {
            return None;
        }
        match list[index].trigger {
            Trigger::At { at_ns } => Some(at_ns),
            Trigger::After { index: first, delay_ns } => {
                self.started_ns(first).map(|started| started.saturating_add(delay_ns))
            }
            Trigger::When(_) => None,
        }
    }

    fn any_condition_pending(&self, list: &[Malfunction]) -> bool {
        list.iter()
            .zip(&self.started_ns)
            .any(|(m, started)| started.is_none() && matches!(m.trigger, Trigger::When(_)))
    }
}
