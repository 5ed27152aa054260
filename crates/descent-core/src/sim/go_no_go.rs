//! The deploy decision: the go/no-go call a flight asks for once, when it first descends to
//! the rehearsal's altitude, and the operator's answer (a command, journaled like any).

use serde::{Deserialize, Serialize};

/// The operator's answer to `DEPLOY: go / no-go?`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Call {
    Go,
    NoGo,
}

impl Call {
    pub fn name(self) -> &'static str {
        match self {
            Call::Go => "go",
            Call::NoGo => "no-go",
        }
    }
}

/// When the call was asked for and how it was answered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GoNoGo {
    /// The tick the flight asked at (None: not yet, or it never descended that far).
    pub asked_ns: Option<i64>,
    /// The answer and its tick.
    pub call: Option<(i64, Call)>,
}

impl GoNoGo {
    /// Asked and not answered yet.
    pub fn is_pending(&self) -> bool {
        self.asked_ns.is_some() && self.call.is_none()
    }

    /// Asked at exactly `t_ns` and not answered: where a driver that waits for the call stops.
    pub fn awaits_at(&self, t_ns: i64) -> bool {
        self.asked_ns == Some(t_ns) && self.call.is_none()
    }

    /// Asks at `t_ns` if the flight is at or below `ask_altitude_m` for the first time.
    pub(super) fn review(&mut self, t_ns: i64, altitude_m: f64, ask_altitude_m: f64) {
        if self.asked_ns.is_none() && altitude_m <= ask_altitude_m {
            self.asked_ns = Some(t_ns);
        }
    }

    /// The operator's answer at `t_ns`, or why it cannot be taken.
    pub(super) fn answer(&mut self, t_ns: i64, call: Call) -> Result<(), String> {
        match (self.asked_ns, self.call) {
            (None, _) => Err("no go/no-go call has been asked for yet".to_string()),
            (Some(_), Some((at_ns, made))) => Err(format!(
                "the go/no-go call was made already: {} at t = {:.3} s",
                made.name(),
                crate::integrate::seconds(at_ns)
            )),
            (Some(_), None) => {
                self.call = Some((t_ns, call));
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_call_is_asked_once_at_the_first_tick_at_or_below_its_altitude_and_answered_once() {
        let mut go = GoNoGo::default();
        assert!(go.answer(5, Call::Go).unwrap_err().contains("has been asked for yet"));
        go.review(10, 15_000.5, 15_000.0);
        assert_eq!(go.asked_ns, None);
        go.review(20, 15_000.0, 15_000.0);
        go.review(30, 14_000.0, 15_000.0);
        assert_eq!(go.asked_ns, Some(20), "at or below, once");
        assert!(go.is_pending() && go.awaits_at(20) && !go.awaits_at(30));
        go.answer(25, Call::NoGo).unwrap();
        assert_eq!(go.call, Some((25, Call::NoGo)));
        assert!(!go.is_pending() && !go.awaits_at(20));
        let again = go.answer(26, Call::Go).unwrap_err();
        assert!(again.contains("made already: no-go at t = 0.000 s"), "{again}");
        assert_eq!(go.call, Some((25, Call::NoGo)), "the first call stands");
    }
}
