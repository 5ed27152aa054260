//! What the Rerun recording has been told of one flight, column by column: samples (the
//! sample-field table's values, attitude, velocity), jet edges and firings, log lines. The
//! recorder keeps its main flight here so that a rewind can write the recording again: the
//! track is cut at the rewind's time into what the final flight keeps and the abandoned
//! branch. Rows are kept in the order they came, which is time order (the simulation
//! reports nothing out of order), so a cut is a binary search per column.

use descent_core::sim::Level;

/// A log line, and whether it is an operator's mark (logged apart).
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub t_ns: i64,
    pub level: Level,
    pub text: String,
    pub mark: bool,
}

/// The samples, one entry per sample in every column.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampleRows {
    pub t_ns: Vec<i64>,
    pub steps: Vec<i64>,
    /// One column per series, in the order of the recorder's series.
    pub values: Vec<Vec<f64>>,
    /// The capsule's orientation, x, y, z, w.
    pub attitude_xyzw: Vec<[f32; 4]>,
    /// The velocity arrow (m, world frame).
    pub velocity_m: Vec<[f32; 3]>,
}

/// One jet's on/off edges and its firings.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JetRows {
    pub edge_ns: Vec<i64>,
    /// 1 on, 0 off.
    pub edge_on: Vec<f64>,
    pub firing_ns: Vec<i64>,
    pub firing_duration_s: Vec<f64>,
    pub firing_impulse_n_s: Vec<f64>,
}

/// Everything logged of a flight (or of an abandoned branch).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Track {
    pub samples: SampleRows,
    pub jets: [JetRows; 4],
    pub lines: Vec<Line>,
}

/// How far into a track the outputs have been sent: rows before it are out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cursor {
    pub samples: usize,
    pub edges: [usize; 4],
    pub firings: [usize; 4],
    pub lines: usize,
}

impl Track {
    /// An empty track of `series` series.
    pub fn new(series: usize) -> Self {
        let samples = SampleRows { values: vec![Vec::new(); series], ..SampleRows::default() };
        Self { samples, ..Self::default() }
    }

    /// Rows kept (samples, edges, firings, lines): what the recorder bounds.
    pub fn rows(&self) -> usize {
        let jets: usize = self.jets.iter().map(|j| j.edge_ns.len() + j.firing_ns.len()).sum();
        self.samples.t_ns.len() + jets + self.lines.len()
    }

    /// The cursor past every row.
    pub fn end(&self) -> Cursor {
        Cursor {
            samples: self.samples.t_ns.len(),
            edges: self.jets.each_ref().map(|j| j.edge_ns.len()),
            firings: self.jets.each_ref().map(|j| j.firing_ns.len()),
            lines: self.lines.len(),
        }
    }

    /// Samples not sent yet.
    pub fn pending_samples(&self, sent: &Cursor) -> usize {
        self.samples.t_ns.len() - sent.samples
    }

    /// Moves every row after `t_ns` into the returned track; rows at `t_ns` and before stay.
    pub fn split_after(&mut self, t_ns: i64) -> Track {
        let cut = |times: &[i64]| times.partition_point(|&t| t <= t_ns);
        let samples = &mut self.samples;
        let at = cut(&samples.t_ns);
        let later_samples = SampleRows {
            t_ns: samples.t_ns.split_off(at),
            steps: samples.steps.split_off(at),
            values: samples.values.iter_mut().map(|column| column.split_off(at)).collect(),
            attitude_xyzw: samples.attitude_xyzw.split_off(at),
            velocity_m: samples.velocity_m.split_off(at),
        };
        let later_jets = self.jets.each_mut().map(|jet| {
            let (edge, firing) = (cut(&jet.edge_ns), cut(&jet.firing_ns));
            JetRows {
                edge_ns: jet.edge_ns.split_off(edge),
                edge_on: jet.edge_on.split_off(edge),
                firing_ns: jet.firing_ns.split_off(firing),
                firing_duration_s: jet.firing_duration_s.split_off(firing),
                firing_impulse_n_s: jet.firing_impulse_n_s.split_off(firing),
            }
        });
        let line = self.lines.partition_point(|l| l.t_ns <= t_ns);
        Track { samples: later_samples, jets: later_jets, lines: self.lines.split_off(line) }
    }

    /// Drops the rows before `sent` (they are out, and will not be needed again), so a
    /// recorder that has stopped keeping its flight holds only what it has not sent.
    pub fn forget(&mut self, sent: &Cursor) {
        let samples = &mut self.samples;
        samples.t_ns.drain(..sent.samples);
        samples.steps.drain(..sent.samples);
        samples.values.iter_mut().for_each(|column| drop(column.drain(..sent.samples)));
        samples.attitude_xyzw.drain(..sent.samples);
        samples.velocity_m.drain(..sent.samples);
        for (i, jet) in self.jets.iter_mut().enumerate() {
            jet.edge_ns.drain(..sent.edges[i]);
            jet.edge_on.drain(..sent.edges[i]);
            jet.firing_ns.drain(..sent.firings[i]);
            jet.firing_duration_s.drain(..sent.firings[i]);
            jet.firing_impulse_n_s.drain(..sent.firings[i]);
        }
        self.lines.drain(..sent.lines);
    }
}

impl Cursor {
    /// The cursor of a track after its rows were cut at `end` (rows past the end are gone).
    pub fn clamped(&self, end: &Cursor) -> Cursor {
        Cursor {
            samples: self.samples.min(end.samples),
            edges: std::array::from_fn(|i| self.edges[i].min(end.edges[i])),
            firings: std::array::from_fn(|i| self.firings[i].min(end.firings[i])),
            lines: self.lines.min(end.lines),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples at 0, 10, 20, …, 90 ns; an edge and a firing of jet 1 at each multiple of
    /// 30 ns; a line at each multiple of 20 ns.
    fn track() -> Track {
        let mut track = Track::new(2);
        for t in (0..100).step_by(10) {
            let s = &mut track.samples;
            s.t_ns.push(t);
            s.steps.push(t / 10);
            s.values[0].push(t as f64);
            s.values[1].push(-t as f64);
            s.attitude_xyzw.push([0.0, 0.0, 0.0, 1.0]);
            s.velocity_m.push([t as f32, 0.0, 0.0]);
            if t % 30 == 0 {
                let jet = &mut track.jets[1];
                jet.edge_ns.push(t);
                jet.edge_on.push(1.0);
                jet.firing_ns.push(t);
                jet.firing_duration_s.push(0.1);
                jet.firing_impulse_n_s.push(0.2);
            }
            if t % 20 == 0 {
                track.lines.push(Line { t_ns: t, level: Level::Info, text: format!("{t}"), mark: false });
            }
        }
        track
    }

    #[test]
    fn a_split_keeps_rows_up_to_its_time_and_moves_the_later_ones() {
        let whole = track();
        let mut kept = whole.clone();
        let later = kept.split_after(40);
        assert_eq!(kept.samples.t_ns, [0, 10, 20, 30, 40], "a row at the time itself stays");
        assert_eq!(later.samples.t_ns, [50, 60, 70, 80, 90]);
        assert_eq!(later.samples.values[1], [-50.0, -60.0, -70.0, -80.0, -90.0]);
        assert_eq!(later.samples.steps.len(), 5);
        assert_eq!(kept.jets[1].edge_ns, [0, 30]);
        assert_eq!(later.jets[1].firing_ns, [60, 90]);
        assert_eq!(later.jets[0], JetRows::default());
        let times: Vec<i64> = later.lines.iter().map(|l| l.t_ns).collect();
        assert_eq!(times, [60, 80]);
        assert_eq!(kept.rows() + later.rows(), whole.rows(), "nothing lost");
    }

    #[test]
    fn a_cursor_past_the_cut_is_clamped_to_what_stays() {
        let mut kept = track();
        let sent = kept.end();
        kept.split_after(25);
        let clamped = sent.clamped(&kept.end());
        assert_eq!(clamped, kept.end());
        assert_eq!(kept.pending_samples(&clamped), 0);
    }

    #[test]
    fn forgetting_drops_only_what_was_sent() {
        let mut kept = track();
        let mut sent = Cursor { samples: 4, lines: 1, ..Cursor::default() };
        sent.edges[1] = 2;
        kept.forget(&sent);
        assert_eq!(kept.samples.t_ns, [40, 50, 60, 70, 80, 90]);
        assert_eq!(kept.samples.values[0][0], 40.0);
        assert_eq!(kept.jets[1].edge_ns, [60, 90]);
        assert_eq!(kept.jets[1].firing_ns.len(), 4, "no firing was sent");
        assert_eq!(kept.lines[0].t_ns, 20);
    }
}
