//! The in-memory copy of a run ([`MemoryRecorder`], the engine's) as a recorder: it keeps
//! the summary when the run is over.

use super::Recorder;
pub use descent_core::sim::MemoryRecorder;
use descent_core::sim::Summary;

impl Recorder for MemoryRecorder {
    fn finish(&mut self, summary: &Summary) -> std::io::Result<()> {
        self.summary = Some(summary.clone());
        Ok(())
    }
}
