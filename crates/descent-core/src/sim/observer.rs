//! What a running simulation tells its drivers (push model, like ripgrep's `Sink`):
//! samples at the output rate, every jet edge and firing exactly, and log lines.

use super::Command;
use crate::control::external::LawReply;
use crate::control::{JetId, Torque};
use crate::model::{Environment, State};

/// The state at one sample time (see `output.sample_every_s`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Steps taken so far.
    pub step: u64,
    pub t_ns: i64,
    pub state: State,
    pub env: Environment,
    /// (1 − Ī_x)·ω_x.
    pub phase_rate_rad_s: f64,
    /// The averaged closed loop beside the simulated motion (docs/model.md section 9);
    /// None under a law without linear gains.
    pub alpha_avg_rad: Option<f64>,
    pub omega_x_avg_rad_s: Option<f64>,
    pub jets_on: [bool; 4],
    /// The law's demand (pulse mode: held over the control period).
    pub commanded: Torque,
    /// What the jets give now.
    pub applied: Torque,
    pub propellant_kg: f64,
    /// Length of the last step (s).
    pub last_step_s: f64,
    /// k_α above its bound, or the phase turning slower than ε·K.
    pub averaging_violated: bool,
    pub mach: f64,
    /// The bound on k_α in force.
    pub k_alpha_bound: f64,
    /// ε·max(K) of the law in command (0 when none is, None for a law without gains):
    /// the phase rate must exceed it.
    pub decay_limit_rad_s: Option<f64>,
    /// The real orientation and body rates when the rigid body flies (None for the paper
    /// model, whose attitude is only α, θ).
    pub body: Option<crate::motion::BodyAttitude>,
    /// What the sensors add to the true α and ω_x (a malfunction's bias): the law and the
    /// console read `state` plus this.
    pub sensor_bias: crate::malfunction::SensorBias,
}

impl Sample {
    pub fn time_s(&self) -> f64 {
        crate::integrate::seconds(self.t_ns)
    }

    /// The state as the sensors read it (the truth when no bias is in force).
    pub fn sensed(&self) -> State {
        self.sensor_bias.applied_to(&self.state)
    }
}

/// A malfunction of the flight starting: the truth, for the instructor, the journal and the
/// debrief (the trainee sees only what the hardware reports of it, in the log).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MalfunctionStart<'a> {
    pub t_ns: i64,
    /// Its index in the flight's list (`Config::malfunctions`).
    pub index: usize,
    pub id: &'a str,
}

/// A jet switching on or off, at its exact tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JetEdge {
    pub t_ns: i64,
    pub jet: JetId,
    pub on: bool,
}

/// A firing as it starts: one per control period (or manual pulse) that fires a jet, and
/// one when a jet sticks on (with no planned duration).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Firing {
    pub t_ns: i64,
    pub jet: JetId,
    pub duration_ns: Option<i64>,
    pub thrust_n: f64,
}

impl Firing {
    /// F·duration (N·s), when the duration is planned.
    pub fn impulse_n_s(&self) -> Option<f64> {
        self.duration_ns.map(|d| self.thrust_n * crate::integrate::seconds(d))
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    Info,
    Warning,
    Error,
}

/// A line of the event log.
#[derive(Clone, Debug, PartialEq)]
pub struct LogEntry {
    pub t_ns: i64,
    pub level: Level,
    pub text: String,
}

/// Receives what the simulation reports. Every method has a no-op default.
pub trait Observer {
    fn sample(&mut self, _sample: &Sample) {}
    fn jet_edge(&mut self, _edge: &JetEdge) {}
    fn firing(&mut self, _firing: &Firing) {}
    fn log(&mut self, _entry: &LogEntry) {}
    /// An operator command took effect at `t_ns` (after its log line).
    fn command(&mut self, _t_ns: i64, _command: &Command) {}
    /// The external law answered at a control-period start (`t_ns`).
    fn law(&mut self, _t_ns: i64, _reply: &LawReply) {}
    /// A malfunction started (after the log lines of what the hardware reports).
    fn malfunction(&mut self, _start: &MalfunctionStart<'_>) {}
    /// An alarm was raised, acknowledged or cleared (at `t_ns`).
    fn alarm(&mut self, _t_ns: i64, _alarm: &super::Alarm, _change: super::AlarmChange) {}
}

/// Observes nothing (the fastest run).
impl Observer for () {}

/// Forwards every observer method to the observer behind a pointer (`**self`).
macro_rules! forward_observer {
    () => {
        fn sample(&mut self, sample: &Sample) {
            (**self).sample(sample)
        }
        fn jet_edge(&mut self, edge: &JetEdge) {
            (**self).jet_edge(edge)
        }
        fn firing(&mut self, firing: &Firing) {
            (**self).firing(firing)
        }
        fn log(&mut self, entry: &LogEntry) {
            (**self).log(entry)
        }
        fn command(&mut self, t_ns: i64, command: &Command) {
            (**self).command(t_ns, command)
        }
        fn law(&mut self, t_ns: i64, reply: &LawReply) {
            (**self).law(t_ns, reply)
        }
        fn malfunction(&mut self, start: &MalfunctionStart<'_>) {
            (**self).malfunction(start)
        }
        fn alarm(&mut self, t_ns: i64, alarm: &super::Alarm, change: super::AlarmChange) {
            (**self).alarm(t_ns, alarm, change)
        }
    };
}

impl<T: Observer + ?Sized> Observer for &mut T {
    forward_observer!();
}

impl<T: Observer + ?Sized> Observer for Box<T> {
    forward_observer!();
}

/// Two observers in turn.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn sample(&mut self, sample: &Sample) {
        self.0.sample(sample);
        self.1.sample(sample);
    }
    fn jet_edge(&mut self, edge: &JetEdge) {
        self.0.jet_edge(edge);
        self.1.jet_edge(edge);
    }
    fn firing(&mut self, firing: &Firing) {
        self.0.firing(firing);
        self.1.firing(firing);
    }
    fn log(&mut self, entry: &LogEntry) {
        self.0.log(entry);
        self.1.log(entry);
    }
    fn command(&mut self, t_ns: i64, command: &Command) {
        self.0.command(t_ns, command);
        self.1.command(t_ns, command);
    }
    fn law(&mut self, t_ns: i64, reply: &LawReply) {
        self.0.law(t_ns, reply);
        self.1.law(t_ns, reply);
    }
    fn malfunction(&mut self, start: &MalfunctionStart<'_>) {
        self.0.malfunction(start);
        self.1.malfunction(start);
    }
    fn alarm(&mut self, t_ns: i64, alarm: &super::Alarm, change: super::AlarmChange) {
        self.0.alarm(t_ns, alarm, change);
        self.1.alarm(t_ns, alarm, change);
    }
}

/// Any number of observers.
impl<T: Observer> Observer for Vec<T> {
    fn sample(&mut self, sample: &Sample) {
        self.iter_mut().for_each(|o| o.sample(sample));
    }
    fn jet_edge(&mut self, edge: &JetEdge) {
        self.iter_mut().for_each(|o| o.jet_edge(edge));
    }
    fn firing(&mut self, firing: &Firing) {
        self.iter_mut().for_each(|o| o.firing(firing));
    }
    fn log(&mut self, entry: &LogEntry) {
        self.iter_mut().for_each(|o| o.log(entry));
    }
    fn command(&mut self, t_ns: i64, command: &Command) {
        self.iter_mut().for_each(|o| o.command(t_ns, command));
    }
    fn law(&mut self, t_ns: i64, reply: &LawReply) {
        self.iter_mut().for_each(|o| o.law(t_ns, reply));
    }
    fn malfunction(&mut self, start: &MalfunctionStart<'_>) {
        self.iter_mut().for_each(|o| o.malfunction(start));
    }
    fn alarm(&mut self, t_ns: i64, alarm: &super::Alarm, change: super::AlarmChange) {
        self.iter_mut().for_each(|o| o.alarm(t_ns, alarm, change));
    }
}
