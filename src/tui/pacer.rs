//! Wall clock → target simulation time, at a warp factor: pausing and resuming never
//! cause a catch-up sprint, and a machine that cannot keep up drops the backlog instead
//! of accumulating it. The [`PaceMeter`] says how the machine is keeping up.

use std::collections::VecDeque;

/// The warp factors the operator steps through; the last step is "max".
pub const WARPS: [f64; 13] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0];
const MAX_INDEX: usize = WARPS.len();
const DEFAULT_INDEX: usize = 3;

/// How far behind the wall clock the simulation may fall before the pacer stops trying to
/// catch up (s of wall time).
pub const MAX_LAG_S: f64 = 0.25;

#[derive(Clone, Debug, PartialEq)]
pub struct Pacer {
    warp_index: usize,
    paused: bool,
    anchor_wall_s: f64,
    anchor_sim_ns: i64,
}

impl Pacer {
    /// Real time (×1), running, anchored at `now_s` ↔ `sim_ns`.
    pub fn new(now_s: f64, sim_ns: i64) -> Self {
        Self { warp_index: DEFAULT_INDEX, paused: false, anchor_wall_s: now_s, anchor_sim_ns: sim_ns }
    }

    pub fn paused(&self) -> bool {
        self.paused
    }

    /// The warp factor, or None for "max".
    pub fn warp(&self) -> Option<f64> {
        WARPS.get(self.warp_index).copied()
    }

    pub fn warp_label(&self) -> String {
        match self.warp() {
            Some(w) if w < 1.0 => format!("x{w}"),
            Some(w) => format!("x{w:.0}"),
            None => "max".to_string(),
        }
    }

    /// Where the simulation should be at `now_s`: None while paused, i64::MAX at "max".
    pub fn target_ns(&self, now_s: f64) -> Option<i64> {
        if self.paused {
            return None;
        }
        match self.warp() {
            None => Some(i64::MAX),
            Some(warp) => {
                let elapsed_s = (now_s - self.anchor_wall_s).max(0.0);
                Some(self.anchor_sim_ns.saturating_add((elapsed_s * warp * 1e9) as i64))
            }
        }
    }

    fn reanchor(&mut self, now_s: f64, sim_ns: i64) {
        self.anchor_wall_s = now_s;
        self.anchor_sim_ns = sim_ns;
    }

    pub fn pause(&mut self) {
        self.paused = true;
    }

    /// Resumes from where the simulation stands, without making up the paused time.
    pub fn resume(&mut self, now_s: f64, sim_ns: i64) {
        self.paused = false;
        self.reanchor(now_s, sim_ns);
    }

    pub fn faster(&mut self, now_s: f64, sim_ns: i64) {
        self.warp_index = (self.warp_index + 1).min(MAX_INDEX);
        self.reanchor(now_s, sim_ns);
    }

    pub fn slower(&mut self, now_s: f64, sim_ns: i64) {
        self.warp_index = self.warp_index.saturating_sub(1);
        self.reanchor(now_s, sim_ns);
    }

    /// After a frame: if the simulation is more than [`MAX_LAG_S`] of wall time behind its
    /// target, forget the backlog. Returns whether it was behind.
    pub fn settle(&mut self, now_s: f64, sim_ns: i64) -> bool {
        let (Some(target), Some(warp)) = (self.target_ns(now_s), self.warp()) else { return false };
        let lag_s = (target - sim_ns) as f64 * 1e-9 / warp;
        if lag_s > MAX_LAG_S {
            self.reanchor(now_s, sim_ns);
        }
        lag_s > MAX_LAG_S
    }
}

/// Wall time the achieved rate is measured over (s).
const RATE_WINDOW_S: f64 = 1.0;
/// Wall time the machine must keep up before `BEHIND` clears (s): one bad frame in eight
/// must not make it blink.
const BEHIND_HOLD_S: f64 = 2.0;
/// Below this fraction of the asked warp, over a whole window, the machine is behind.
const BEHIND_FRACTION: f64 = 0.9;

/// What the header says about the pace.
#[derive(Clone, Debug, PartialEq)]
pub enum PaceReading {
    /// Paused, or not measured yet.
    Quiet,
    /// Keeping the warp, with this much to spare (computing speed over the asked warp).
    Margin(f64),
    /// Not keeping the warp: the achieved rate (sim s per wall s).
    Behind(f64),
    /// At "max": the achieved rate.
    Achieved(f64),
}

/// How well the simulation keeps the asked warp: the achieved rate over the last second,
/// a `BEHIND` latch with hysteresis, and the margin (how much faster it could go).
#[derive(Clone, Debug, Default)]
pub struct PaceMeter {
    frames: VecDeque<(f64, i64)>,
    behind: bool,
    /// The last time the machine fell behind (wall s).
    last_behind_s: f64,
    margin: Option<f64>,
}

impl PaceMeter {
    /// Forgets everything (after a pause, a warp change, a rewind): old frames say nothing
    /// about the new pace.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Sim seconds per wall second over the window, once it spans at least half of it.
    pub fn achieved(&self) -> Option<f64> {
        let (&(wall0, sim0), &(wall1, sim1)) = (self.frames.front()?, self.frames.back()?);
        let span_s = wall1 - wall0;
        (span_s >= 0.5 * RATE_WINDOW_S).then(|| (sim1 - sim0) as f64 * 1e-9 / span_s)
    }

    /// After a running frame at `warp` (None: max): where the simulation stands, whether the
    /// pacer dropped a backlog, and the computing speed this frame measured (sim s per
    /// wall s of stepping), if it stepped.
    pub fn frame(&mut self, now_s: f64, sim_ns: i64, warp: Option<f64>, dropped: bool, speed: Option<f64>) {
        self.frames.push_back((now_s, sim_ns));
        while self.frames.front().is_some_and(|&(t, _)| now_s - t > RATE_WINDOW_S) {
            self.frames.pop_front();
        }
        if let (Some(speed), Some(warp)) = (speed, warp) {
            let margin = speed / warp;
            self.margin = Some(self.margin.map_or(margin, |m| 0.8 * m + 0.2 * margin));
        }
        let Some(warp) = warp else {
            self.behind = false;
            return;
        };
        let slow = self.achieved().is_some_and(|rate| rate < BEHIND_FRACTION * warp);
        if dropped || slow {
            self.behind = true;
            self.last_behind_s = now_s;
        } else if self.behind && now_s - self.last_behind_s >= BEHIND_HOLD_S {
            self.behind = false;
        }
    }

    /// The reading for the header at `warp` (None: max).
    pub fn reading(&self, warp: Option<f64>, paused: bool) -> PaceReading {
        match (paused, warp, self.achieved(), self.margin) {
            (true, _, _, _) => PaceReading::Quiet,
            (false, None, Some(rate), _) => PaceReading::Achieved(rate),
            (false, Some(_), rate, _) if self.behind => PaceReading::Behind(rate.unwrap_or(0.0)),
            (false, Some(_), _, Some(margin)) => PaceReading::Margin(margin),
            _ => PaceReading::Quiet,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_time_follows_the_wall_clock() {
        let pacer = Pacer::new(10.0, 0);
        assert_eq!(pacer.target_ns(10.5), Some(500_000_000));
        assert_eq!(pacer.warp_label(), "x1");
    }

    #[test]
    fn resuming_does_not_catch_up_the_paused_time() {
        let mut pacer = Pacer::new(0.0, 0);
        pacer.pause();
        assert_eq!(pacer.target_ns(5.0), None);
        pacer.resume(100.0, 2_000_000_000);
        assert_eq!(pacer.target_ns(100.0), Some(2_000_000_000));
        assert_eq!(pacer.target_ns(101.0), Some(3_000_000_000));
    }

    #[test]
    fn warp_steps_up_to_max_and_down_to_a_tenth() {
        let mut pacer = Pacer::new(0.0, 0);
        for _ in 0..20 {
            pacer.faster(0.0, 0);
        }
        assert_eq!(pacer.warp(), None);
        assert_eq!(pacer.target_ns(0.0), Some(i64::MAX));
        for _ in 0..20 {
            pacer.slower(0.0, 0);
        }
        assert_eq!(pacer.warp(), Some(0.1));
        assert_eq!(pacer.warp_label(), "x0.1");
    }

    #[test]
    fn a_simulation_that_falls_behind_drops_its_backlog() {
        let mut pacer = Pacer::new(0.0, 0);
        assert!(!pacer.settle(0.1, 0), "0.1 s behind is within the allowance");
        assert!(pacer.settle(1.0, 0));
        assert_eq!(pacer.target_ns(1.0), Some(0), "re-anchored where the simulation is");
    }

    #[test]
    fn behind_latches_and_clears_only_after_keeping_up_for_a_while() {
        let mut meter = PaceMeter::default();
        let frame_s = 1.0 / 30.0;
        // Warp 1000 asked, 7 sim s per wall s achieved; one frame in eight drops a backlog.
        let mut sim_ns = 0i64;
        for i in 0..90 {
            sim_ns += (7.0 * frame_s * 1e9) as i64;
            meter.frame(i as f64 * frame_s, sim_ns, Some(1000.0), i % 8 == 0, Some(7.0));
            if i > 20 {
                assert!(matches!(meter.reading(Some(1000.0), false), PaceReading::Behind(_)), "frame {i}");
            }
        }
        let PaceReading::Behind(rate) = meter.reading(Some(1000.0), false) else { panic!("behind") };
        assert!((rate - 7.0).abs() < 0.5, "the real rate: {rate}");
        // Keeping up at x1 again: still BEHIND for the hold, then the margin.
        let start_s = 3.0;
        let mut kept = Vec::new();
        for i in 0..120 {
            let now_s = start_s + i as f64 * frame_s;
            sim_ns += (frame_s * 1e9) as i64;
            meter.frame(now_s, sim_ns, Some(1.0), false, Some(40.0));
            kept.push(matches!(meter.reading(Some(1.0), false), PaceReading::Behind(_)));
        }
        let cleared_at = kept.iter().position(|behind| !behind).expect("it clears");
        assert!(cleared_at as f64 * frame_s >= 1.9, "held {cleared_at} frames");
        assert!(kept[cleared_at..].iter().all(|behind| !behind), "and stays clear");
        assert!(matches!(meter.reading(Some(1.0), false), PaceReading::Margin(_)));
    }

    #[test]
    fn paused_says_nothing_and_max_says_the_achieved_rate() {
        let mut meter = PaceMeter::default();
        for i in 0..40 {
            meter.frame(i as f64 / 30.0, i * 100_000_000, None, false, Some(3.0));
        }
        let PaceReading::Achieved(rate) = meter.reading(None, false) else { panic!("achieved") };
        assert!((rate - 3.0).abs() < 0.01, "{rate}");
        assert_eq!(meter.reading(None, true), PaceReading::Quiet);
        meter.reset();
        assert_eq!(meter.reading(Some(1.0), false), PaceReading::Quiet);
    }
}
