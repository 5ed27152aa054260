//! Keeps everything a run reports in memory (tests, the TUI's replays, comparisons).

use super::Recorder;
use crate::sim::{Firing, JetEdge, LogEntry, Observer, Sample, Summary};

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

impl Recorder for MemoryRecorder {
    fn finish(&mut self, summary: &Summary) -> std::io::Result<()> {
        self.summary = Some(summary.clone());
        Ok(())
    }
}
