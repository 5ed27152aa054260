//! Replaying a flight's commands: the [`Replayer`] applies journaled commands at their ticks
//! (and ends the flight where the flown one stopped early), and [`Expected`] is the flown
//! flight's end to the bit, which a replay must reproduce. The journal file that holds them
//! is the scenario crate's.

use serde::{Deserialize, Serialize};

use super::{AnySim, Command, EndReason, Observer, RunEnd, Summary};
use crate::config::Reconfigurable;
use crate::control::external::TapeEntry;

/// The end of the flown flight, to the bit: what a replay must reproduce.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expected {
    pub end_reason: RunEnd,
    pub end_time_s: f64,
    pub end_altitude_m: f64,
    pub alpha_end_rad: f64,
    pub omega_x_end_rad_s: f64,
    pub propellant_kg: f64,
    pub steps: u64,
    pub rhs_evaluations: u64,
}

impl Expected {
    pub fn of(summary: &Summary) -> Self {
        Self {
            end_reason: summary.end_reason,
            end_time_s: summary.end_time_s,
            end_altitude_m: summary.end_altitude_m,
            alpha_end_rad: summary.alpha_end_rad,
            omega_x_end_rad_s: summary.omega_x_end_rad_s,
            propellant_kg: summary.propellant_kg,
            steps: summary.steps,
            rhs_evaluations: summary.rhs_evaluations,
        }
    }

    /// What differs between this and `summary` (empty when the replay matches bit for bit).
    pub fn differences(&self, summary: &Summary) -> Vec<String> {
        let actual = Self::of(summary);
        let mut out = Vec::new();
        let mut float = |name: &str, want: f64, got: f64| {
            if want.to_bits() != got.to_bits() {
                out.push(format!("{name}: journal {want:e}, replay {got:e}"));
            }
        };
        float("end_time_s", self.end_time_s, actual.end_time_s);
        float("end_altitude_m", self.end_altitude_m, actual.end_altitude_m);
        float("alpha_end_rad", self.alpha_end_rad, actual.alpha_end_rad);
        float("omega_x_end_rad_s", self.omega_x_end_rad_s, actual.omega_x_end_rad_s);
        float("propellant_kg", self.propellant_kg, actual.propellant_kg);
        if self.end_reason != actual.end_reason {
            out.push(format!("end_reason: journal {}, replay {}", self.end_reason, actual.end_reason));
        }
        if (self.steps, self.rhs_evaluations) != (actual.steps, actual.rhs_evaluations) {
            out.push(format!(
                "steps/rhs evaluations: journal {}/{}, replay {}/{}",
                self.steps, self.rhs_evaluations, actual.steps, actual.rhs_evaluations
            ));
        }
        out
    }
}

/// A journaled command that cannot be replayed on this flight.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("command {index} (t = {t_ns} ns): {message}")]
pub struct ReplayError {
    pub index: usize,
    pub t_ns: i64,
    pub message: String,
}

/// Applies journal commands to a simulation as it reaches their ticks.
pub struct Replayer {
    commands: Vec<(i64, Command)>,
    next: usize,
    /// Where and why the flown flight stopped early (a quit, a signal), if it did.
    stop: Option<(i64, EndReason)>,
    /// The flown flight's end, if the journal recorded it.
    pub expected: Option<Expected>,
    /// What the flight's external law answered, period by period (empty without one).
    pub law_tape: Vec<TapeEntry>,
}

impl Replayer {
    /// A replayer of `commands` (in time order) that ends the flight at `stop`, where the
    /// flown flight quit or was interrupted, and checks itself against `expected`.
    pub fn new(
        commands: Vec<(i64, Command)>,
        stop: Option<(i64, EndReason)>,
        expected: Option<Expected>,
    ) -> Self {
        Self { commands, next: 0, stop, expected, law_tape: Vec::new() }
    }

    /// The same, answering the flight's external law from `tape`.
    pub fn with_law_tape(mut self, tape: Vec<TapeEntry>) -> Self {
        self.law_tape = tape;
        self
    }

    /// The tick of the next command (or of the recorded early stop), if any remains.
    pub fn next_tick(&self) -> Option<i64> {
        self.commands.get(self.next).map(|(t, _)| *t).or(self.stop.map(|(t, _)| t))
    }

    /// A replayer of `commands` and no early stop (a rewind re-flies the flight up to
    /// where it goes back to with the commands it keeps).
    pub fn first(commands: &[(i64, Command)]) -> Self {
        Self { commands: commands.to_vec(), next: 0, stop: None, expected: None, law_tape: Vec::new() }
    }

    /// The first command not applied yet (its index and tick), if any.
    pub fn unapplied(&self) -> Option<(usize, i64)> {
        self.commands.get(self.next).map(|(t_ns, _)| (self.next, *t_ns))
    }

    /// Whether every command has been applied.
    pub fn is_done(&self) -> bool {
        self.next >= self.commands.len()
    }

    /// Applies the commands due at the simulation's current tick; ends the flight where the
    /// operator quit. A command whose tick the simulation stepped past means the journal
    /// does not belong to this scenario (or this build).
    pub fn apply_due<S: Reconfigurable, O: Observer + ?Sized>(
        &mut self,
        sim: &mut AnySim<S>,
        observer: &mut O,
    ) -> Result<(), ReplayError> {
        while let Some((t_ns, command)) = self.commands.get(self.next) {
            if *t_ns > sim.t_ns() {
                break;
            }
            let index = self.next;
            if *t_ns < sim.t_ns() {
                let message =
                    format!("the flight reached t = {} ns without a step boundary there", sim.t_ns());
                return Err(ReplayError { index, t_ns: *t_ns, message });
            }
            sim.apply(command.clone(), observer).map_err(|e| ReplayError {
                index,
                t_ns: *t_ns,
                message: e.to_string(),
            })?;
            self.next += 1;
        }
        match self.stop {
            Some((t, EndReason::Quit)) if self.is_done() && sim.t_ns() >= t => sim.quit(observer),
            Some((t, _)) if self.is_done() && sim.t_ns() >= t => sim.interrupt(observer),
            _ => {}
        }
        Ok(())
    }

    /// Stops applying the journal (the operator takes over).
    pub fn take_over(&mut self) {
        self.next = self.commands.len();
        self.stop = None;
        self.expected = None;
    }
}
