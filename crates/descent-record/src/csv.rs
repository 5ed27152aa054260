//! The time series as CSV, one row per sample, numbers in shortest round-trip form; the
//! columns are the sample fields' table ([`super::fields`]).

use std::path::Path;

use super::table::CsvTable;
use super::{Recorder, fields, shortest};
use descent_core::motion::AttitudeModelKind;
use descent_core::sim::{Observer, Sample, Summary};

/// The header line.
pub fn header() -> String {
    fields::columns().collect::<Vec<_>>().join(",")
}

/// Writes samples to a file; the first write error is reported by `finish`.
pub struct CsvRecorder {
    table: CsvTable,
    fields: Vec<&'static fields::Field>,
    cells: Vec<String>,
}

impl CsvRecorder {
    /// Creates the file (and its folder) and writes the header, so an unwritable path is
    /// reported before the run starts.
    pub fn create(path: &Path, model: AttitudeModelKind) -> std::io::Result<Self> {
        let table = CsvTable::create(path, fields::columns_for(model))?;
        let fields: Vec<_> = fields::fields_for(model).filter(|f| f.column.is_some()).collect();
        Ok(Self { table, cells: Vec::with_capacity(fields.len()), fields })
    }
}

impl Observer for CsvRecorder {
    fn sample(&mut self, sample: &Sample) {
        self.cells.clear();
        self.cells.extend(self.fields.iter().map(|f| (f.read)(sample).map(shortest).unwrap_or_default()));
        self.table.row(&self.cells);
    }
}

impl Recorder for CsvRecorder {
    fn finish(&mut self, _summary: &Summary) -> std::io::Result<()> {
        self.table.finish()
    }

    fn error(&self) -> Option<String> {
        self.table.error()
    }
}
