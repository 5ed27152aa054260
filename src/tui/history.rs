//! What the console keeps of a flight for drawing, in bounded buffers: chart history,
//! the jets' firing intervals for the strip chart, and the event log. It is an observer,
//! fed by the same simulation calls as every recorder.

use std::collections::VecDeque;

use descent_core::control::JetId;
use descent_core::integrate::seconds;
use descent_core::sim::{Command, JetEdge, Level, LogEntry, Observer, Sample};

/// Points kept per chart series (at the 0.05 s minimum spacing: 1000 s of flight).
pub const HISTORY_POINTS: usize = 20_000;
/// History points closer than this are skipped (s), so `sample_every_s = 0` stays bounded.
pub const HISTORY_SPACING_S: f64 = 0.05;
/// Firing intervals kept per jet.
pub const STRIP_INTERVALS: usize = 4_096;
/// Log lines kept.
pub const LOG_LINES: usize = 20_000;
/// Marks (and rewinds) kept for the charts.
pub const MARKS: usize = 500;

/// A FIFO that drops its oldest element when full.
#[derive(Clone, Debug)]
pub struct Ring<T> {
    items: VecDeque<T>,
    capacity: usize,
}

impl<T> Ring<T> {
    pub fn new(capacity: usize) -> Self {
        Self { items: VecDeque::with_capacity(capacity.min(1024)), capacity }
    }

    pub fn push(&mut self, item: T) {
        if self.items.len() == self.capacity {
            self.items.pop_front();
        }
        self.items.push_back(item);
    }

    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &T> + ExactSizeIterator + '_ {
        self.items.iter()
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    pub fn back(&self) -> Option<&T> {
        self.items.back()
    }

    pub fn back_mut(&mut self) -> Option<&mut T> {
        self.items.back_mut()
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }
}

/// One history point of the charted quantities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub time_s: f64,
    pub altitude_m: f64,
    pub alpha_rad: f64,
    /// NaN where the averaged prediction does not exist (a law without gains).
    pub alpha_avg_rad: f64,
    pub omega_x_rad_s: f64,
    pub omega_x_avg_rad_s: f64,
}

/// A jet's firing interval; `end_s` is None while it is on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub start_s: f64,
    pub end_s: Option<f64>,
}

/// A line of the console's event log.
#[derive(Clone, Debug, PartialEq)]
pub struct LogLine {
    pub time_s: f64,
    pub level: Level,
    pub text: String,
}

/// A vertical tick on the charts: an operator's mark, or where a rewind went back to.
#[derive(Clone, Debug, PartialEq)]
pub struct Tick {
    pub time_s: f64,
    pub kind: TickKind,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TickKind {
    Mark(String),
    Rewind,
}

/// The console's copy of a flight.
#[derive(Clone, Debug)]
pub struct History {
    pub history: Ring<Point>,
    pub strips: [Ring<Interval>; 4],
    pub log: Ring<LogLine>,
    pub ticks: Ring<Tick>,
    /// The latest sample (drawn as the present state).
    pub latest: Option<Sample>,
    /// Tick of the last history point (spacing is measured on the integer clock).
    last_point_ns: Option<i64>,
    /// What the external law logged at its last answer.
    pub law_log: Vec<(String, f64)>,
    /// The external law's faults so far (a warning in the log tells each).
    pub law_faults: usize,
}

impl Default for History {
    fn default() -> Self {
        Self {
            history: Ring::new(HISTORY_POINTS),
            strips: std::array::from_fn(|_| Ring::new(STRIP_INTERVALS)),
            log: Ring::new(LOG_LINES),
            ticks: Ring::new(MARKS),
            latest: None,
            last_point_ns: None,
            law_log: Vec::new(),
            law_faults: 0,
        }
    }
}

impl History {
    /// A console message (not from the simulation) in the log.
    pub fn note(&mut self, time_s: f64, level: Level, text: impl Into<String>) {
        self.log.push(LogLine { time_s, level, text: text.into() });
    }

    pub fn strip(&self, jet: JetId) -> &Ring<Interval> {
        &self.strips[jet.index()]
    }
}

impl Observer for History {
    fn law(&mut self, _t_ns: i64, reply: &descent_core::control::external::LawReply) {
        self.law_log.clone_from(&reply.log);
    }

    fn sample(&mut self, sample: &Sample) {
        self.latest = Some(*sample);
        let time_s = sample.time_s();
        let spacing_ns = descent_core::integrate::ticks(HISTORY_SPACING_S);
        let due = self.last_point_ns.is_none_or(|last| sample.t_ns - last >= spacing_ns);
        if due {
            self.last_point_ns = Some(sample.t_ns);
            // The console shows what the sensors read (a biased sensor fools it too).
            let x = &sample.sensed();
            self.history.push(Point {
                time_s,
                altitude_m: x.altitude_m,
                alpha_rad: x.alpha_rad,
                alpha_avg_rad: sample.alpha_avg_rad.unwrap_or(f64::NAN),
                omega_x_rad_s: x.roll_rate_rad_s,
                omega_x_avg_rad_s: sample.omega_x_avg_rad_s.unwrap_or(f64::NAN),
            });
        }
    }

    fn jet_edge(&mut self, edge: &JetEdge) {
        let strip = &mut self.strips[edge.jet.index()];
        let time_s = seconds(edge.t_ns);
        if edge.on {
            strip.push(Interval { start_s: time_s, end_s: None });
        } else if let Some(open) = strip.back_mut().filter(|i| i.end_s.is_none()) {
            open.end_s = Some(time_s);
        }
    }

    fn log(&mut self, entry: &LogEntry) {
        if entry.text.contains("the external law failed") {
            self.law_faults += 1;
        }
        self.note(seconds(entry.t_ns), entry.level, entry.text.clone());
    }

    /// A warning or caution raised is a log line of its class; one cleared, a line that
    /// says so (advisories are the engine's own log lines already).
    fn alarm(&mut self, t_ns: i64, alarm: &descent_core::sim::Alarm, change: descent_core::sim::AlarmChange) {
        use descent_core::sim::{AlarmChange, AlarmClass};
        let (level, class) = match alarm.class {
            AlarmClass::Warning => (Level::Error, "WARNING"),
            AlarmClass::Caution => (Level::Warning, "CAUTION"),
            AlarmClass::Advisory => return,
        };
        match change {
            AlarmChange::Raised => self.note(seconds(t_ns), level, format!("{class}: {}", alarm.text)),
            AlarmChange::Cleared => self.note(seconds(t_ns), Level::Info, format!("cleared: {}", alarm.text)),
            AlarmChange::Acknowledged => {}
        }
    }

    fn command(&mut self, t_ns: i64, command: &Command) {
        if let Command::Mark { note } = command {
            self.ticks.push(Tick { time_s: seconds(t_ns), kind: TickKind::Mark(note.clone()) });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_keep_the_newest_items() {
        let mut ring = Ring::new(3);
        for i in 0..10 {
            ring.push(i);
        }
        assert_eq!(ring.iter().copied().collect::<Vec<_>>(), vec![7, 8, 9]);
        assert_eq!(ring.capacity(), 3);
    }

    #[test]
    fn edges_become_intervals() {
        let mut flight = History::default();
        flight.jet_edge(&JetEdge { t_ns: 1_000_000_000, jet: JetId::RollMinus, on: true });
        flight.jet_edge(&JetEdge { t_ns: 1_050_000_000, jet: JetId::RollMinus, on: false });
        flight.jet_edge(&JetEdge { t_ns: 2_000_000_000, jet: JetId::RollMinus, on: true });
        let strip: Vec<Interval> = flight.strip(JetId::RollMinus).iter().copied().collect();
        assert_eq!(
            strip,
            vec![Interval { start_s: 1.0, end_s: Some(1.05) }, Interval { start_s: 2.0, end_s: None }]
        );
    }

    #[test]
    fn a_whole_flight_at_every_step_stays_bounded() {
        let scenario = descent_scenario::load(
            "bakry2022",
            &[descent_scenario::Override::parse("output.sample_every_s=0").unwrap()],
        )
        .unwrap();
        let mut flight = History::default();
        crate::session::Sim::new(scenario).run(&mut flight);
        assert!(flight.history.len() <= HISTORY_POINTS);
        // 156 s at one point per 0.05 s.
        assert!(
            (flight.history.len() as f64 - 156.4 / HISTORY_SPACING_S).abs() < 20.0,
            "{}",
            flight.history.len()
        );
        assert!(flight.strips.iter().all(|s| s.len() <= STRIP_INTERVALS));
        assert!(flight.log.len() <= LOG_LINES);
    }
}
