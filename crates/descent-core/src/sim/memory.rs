//! [`MemoryRecorder`]: an observer that keeps everything a run reports.

use super::{Firing, JetEdge, LogEntry, Observer, Sample, Summary};

/// Keeps everything a run reports in memory (tests, replays, comparisons); the recorders
/// make it a recorder too, which keeps the summary at the end.
#[derive(Clone, Debug, Default)]
pub struct MemoryRecorder {
    pub samples: Vec<Sample>,
    pub edges: Vec<JetEdge>,
    pub firings: Vec<Firing>,
    pub log: Vec<LogEntry>,
    pub summary: Option<Summary>,
}

impl Observer for MemoryRecorder {
    fn sample(&mut self, sample: &Sample) {
        self.samples.push(*sample);
    }
    fn jet_edge(&mut self, edge: &JetEdge) {
        self.edges.push(*edge);
    }
    fn firing(&mut self, firing: &Firing) {
        self.firings.push(*firing);
    }
    fn log(&mut self, entry: &LogEntry) {
        self.log.push(entry.clone());
    }
}
