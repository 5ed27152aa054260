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
    /// The columns of the external law's logged values, and the last value of each (empty
    /// cells until the law first logs it).
    law: Vec<(String, Option<f64>)>,
    /// The header waits for the first row: the external law's columns join it before.
    header: Option<Vec<String>>,
}

impl CsvRecorder {
    /// Creates the file (and its folder), so an unwritable path is reported before the run
    /// starts; the header is written with the first row.
    pub fn create(path: &Path, model: AttitudeModelKind) -> std::io::Result<Self> {
        let table = CsvTable::create_without_header(path)?;
        let fields: Vec<_> = fields::fields_for(model).filter(|f| f.column.is_some()).collect();
        let header = fields::columns_for(model).map(str::to_string).collect();
        Ok(Self {
            table,
            cells: Vec::with_capacity(fields.len()),
            fields,
            law: Vec::new(),
            header: Some(header),
        })
    }

    fn write_header(&mut self) {
        if let Some(mut header) = self.header.take() {
            header.extend(self.law.iter().map(|(name, _)| format!("law_{name}")));
            self.table.row(&header);
        }
    }
}

impl Observer for CsvRecorder {
    fn sample(&mut self, sample: &Sample) {
        self.write_header();
        self.cells.clear();
        self.cells.extend(self.fields.iter().map(|f| (f.read)(sample).map(shortest).unwrap_or_default()));
        self.cells.extend(self.law.iter().map(|(_, value)| value.map(shortest).unwrap_or_default()));
        self.table.row(&self.cells);
    }

    fn law(&mut self, _t_ns: i64, reply: &descent_core::control::external::LawReply) {
        for (name, value) in &reply.log {
            if let Some(column) = self.law.iter_mut().find(|(n, _)| n == name) {
                column.1 = Some(*value);
            }
        }
    }
}

impl Recorder for CsvRecorder {
    fn law_columns(&mut self, names: &[String]) {
        if self.header.is_some() {
            self.law = names.iter().map(|name| (name.clone(), None)).collect();
        }
    }

    fn finish(&mut self, _summary: &Summary) -> std::io::Result<()> {
        self.write_header();
        self.table.finish()
    }

    fn error(&self) -> Option<String> {
        self.table.error()
    }
}
