//! Wall clock → target simulation time, at a warp factor: pausing and resuming never
//! cause a catch-up sprint, and a machine that cannot keep up drops the backlog instead
//! of accumulating it.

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
}
