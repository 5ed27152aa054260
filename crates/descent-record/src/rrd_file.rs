//! The recording's file sink: encodes the SDK's messages into the `.rrd` file on the
//! logging thread, so a write error (a full disk) is seen at once, kept, and reported by
//! the recorder, instead of stopping a writer thread the SDK then waits on. Each message is
//! written as it comes (a file cut short by a kill still reads); the footer (the file's
//! index) is written when the recording stream drops the sink.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use rerun::external::re_log_encoding::{CrateVersion, Encoder, EncodingOptions};
use rerun::log::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};

/// A write to the recording file that failed (the file and the OS error).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct SinkError(pub String);

/// The first error of a sink, shared with the recorder that watches it.
#[derive(Clone, Debug, Default)]
pub struct SinkHealth(Arc<Mutex<Option<String>>>);

impl SinkHealth {
    /// Keeps `message` unless the sink has failed already (also a failure around the sink:
    /// a rewritten file that cannot be renamed into place).
    pub fn fail(&self, message: String) {
        let mut error = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        error.get_or_insert(message);
    }

    /// The first error, if the sink has failed.
    pub fn error(&self) -> Option<String> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }
}

/// Writes a recording to one file.
pub struct RrdFileSink {
    encoder: Mutex<Option<Encoder<BufWriter<File>>>>,
    path: PathBuf,
    health: SinkHealth,
}

impl RrdFileSink {
    /// Writes the stream header to `file` (already created at `path`).
    pub fn new(file: File, path: &Path) -> Result<Self, SinkError> {
        let writer = BufWriter::new(file);
        let encoder = Encoder::new_eager(CrateVersion::LOCAL, EncodingOptions::PROTOBUF_COMPRESSED, writer)
            .map_err(|e| SinkError(format!("{}: {e}", path.display())))?;
        Ok(Self {
            encoder: Mutex::new(Some(encoder)),
            path: path.to_path_buf(),
            health: SinkHealth::default(),
        })
    }

    pub fn health(&self) -> SinkHealth {
        self.health.clone()
    }

    /// Runs `write` on the encoder unless the sink has already failed; a failure closes the
    /// file (nothing more is written) and is kept.
    fn with_encoder(&self, write: impl FnOnce(&mut Encoder<BufWriter<File>>) -> Result<(), SinkError>) {
        let mut slot = self.encoder.lock().unwrap_or_else(PoisonError::into_inner);
        let Some(encoder) = slot.as_mut() else { return };
        if let Err(SinkError(message)) = write(encoder) {
            self.health.fail(format!("{}: {message}", self.path.display()));
            // Dropping a failed encoder would try its footer again: take its writer instead.
            if let Some(failed) = slot.take() {
                drop(failed.into_inner());
            }
        }
    }
}

impl LogSink for RrdFileSink {
    fn send(&self, msg: LogMsg) {
        self.with_encoder(|encoder| encoder.append(&msg).map(|_| ()).map_err(|e| SinkError(e.to_string())));
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        self.with_encoder(|encoder| encoder.flush_blocking().map_err(|e| SinkError(e.to_string())));
        match self.health.error() {
            Some(message) => Err(SinkFlushError::Failed { message }),
            None => Ok(()),
        }
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

impl Drop for RrdFileSink {
    /// The footer and the last bytes, once the stream lets go of the sink.
    fn drop(&mut self) {
        self.with_encoder(|encoder| {
            encoder.finish().map_err(|e| SinkError(e.to_string()))?;
            encoder.flush_blocking().map_err(|e| SinkError(e.to_string()))
        });
    }
}
