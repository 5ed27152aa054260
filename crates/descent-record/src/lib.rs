#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

//! Recorders: observers that keep what a run reports — CSV time series, an in-memory
//! copy for tests, and (feature `rerun`) a Rerun recording. Each is told when the console
//! rewinds (the Rerun recording keeps the abandoned branch apart) and when the run is over
//! so it can flush; a recorder's I/O error is reported once, at the end.

#[cfg(feature = "rerun")]
pub mod blueprint;
#[cfg(feature = "rerun")]
pub mod columns;
pub mod csv;
#[cfg(feature = "rerun")]
pub mod entities;
#[cfg(feature = "rerun")]
pub mod envelope;
pub mod fields;
#[cfg(feature = "rerun")]
pub mod layout;
pub mod memory;
#[cfg(feature = "parquet")]
pub mod parquet;
#[cfg(feature = "rerun")]
pub mod rerun;
#[cfg(feature = "rerun")]
pub mod rewrite;
#[cfg(feature = "rerun")]
pub mod rrd_file;
#[cfg(feature = "rerun")]
pub mod statics;
#[cfg(feature = "rerun")]
pub mod streams;
pub mod table;
#[cfg(feature = "rerun")]
pub mod track;
#[cfg(feature = "rerun")]
pub mod viewer;

pub use self::csv::CsvRecorder;
/// The Rerun SDK this crate writes with, for what reads its recordings back (the tests).
#[cfg(feature = "rerun")]
pub use ::rerun as rerun_sdk;
pub use memory::MemoryRecorder;
pub use table::{ColumnKind, CsvTable};

use descent_core::sim::{Observer, Summary};

/// An observer that writes somewhere and must be closed.
pub trait Recorder: Observer {
    /// Keeps a named document (e.g. the console's journal) with the run, if the output
    /// has a place for one.
    fn attach_document(&mut self, _name: &str, _text: &str) {}

    /// The console went back in the flight (rewind number `number`, from `from_ns` to
    /// `to_ns`): what was recorded after `to_ns` is an abandoned branch, and the flight
    /// from `to_ns` on will be reported again. An output that can keep the branch apart
    /// does (the Rerun recording); the default keeps everything as it was written.
    fn rewind(&mut self, _number: usize, _from_ns: i64, _to_ns: i64) {}

    /// The external law said it logs these values (its hello): an output with columns gives
    /// them columns, called before the flight's first sample.
    fn law_columns(&mut self, _names: &[String]) {}

    /// Writes what is buffered and closes the output; called once, after the run.
    fn finish(&mut self, summary: &Summary) -> std::io::Result<()>;

    /// The output's first write error so far, naming the file and the OS error: the
    /// flight driver polls it and stops the flight (a full disk must not go unnoticed).
    fn error(&self) -> Option<String> {
        None
    }
}

/// Creates `path` (and its folder) for buffered writing.
pub fn create_file(path: &std::path::Path) -> std::io::Result<std::io::BufWriter<std::fs::File>> {
    if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder)?;
    }
    Ok(std::io::BufWriter::new(std::fs::File::create(path)?))
}

/// Formats a float in the shortest form that reads back to the same bits.
pub fn shortest(value: f64) -> String {
    if value.is_finite() {
        let mut buffer = ryu::Buffer::new();
        let text = buffer.format_finite(value);
        text.strip_suffix(".0").unwrap_or(text).to_string()
    } else if value.is_nan() {
        "NaN".to_string()
    } else if value > 0.0 {
        "inf".to_string()
    } else {
        "-inf".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::shortest;

    #[test]
    fn shortest_round_trips() {
        for value in [0.0, -0.0, 1.0, 0.1, 1e-300, 6.02e23, std::f64::consts::PI, -3.5e-8, 123456.789] {
            let text = shortest(value);
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), value.to_bits(), "{text}");
        }
        assert_eq!(shortest(2.0), "2");
        assert_eq!(shortest(0.25), "0.25");
    }
}
