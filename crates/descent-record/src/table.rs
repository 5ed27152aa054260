//! The one CSV writer (the `csv` crate) behind every table the program writes: time
//! series, campaign rows and sweep points. It keeps the first write error and reports it
//! once, when the table is closed.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The type a column holds, for outputs that keep types (Parquet). Every kind is nullable: an empty CSV cell is a null.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    /// An unsigned integer (an index, a seed, a count).
    Whole,
    /// A float.
    Real,
    /// `true` or `false`.
    Flag,
    /// One of a few strings (an end reason, a fault): dictionary-encoded.
    Label,
    /// Free text (an error message).
    Text,
}

/// A CSV file being written, row by row.
pub struct CsvTable {
    out: csv::Writer<BufWriter<File>>,
    path: PathBuf,
    error: Option<std::io::Error>,
}

fn io_error(error: csv::Error) -> std::io::Error {
    let text = error.to_string();
    match error.into_kind() {
        csv::ErrorKind::Io(e) => e,
        _ => std::io::Error::other(text),
    }
}

impl CsvTable {
    /// Creates `path` (and its folder) and writes the header, so an unwritable path is
    /// reported before any work starts.
    pub fn create<I, T>(path: &Path, header: I) -> std::io::Result<Self>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let file = super::create_file(path)?;
        let mut out = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(file);
        out.write_record(header).map_err(io_error)?;
        Ok(Self { out, path: path.to_path_buf(), error: None })
    }

    /// Creates `path` (and its folder) with no header yet (the first row is the header).
    pub fn create_without_header(path: &Path) -> std::io::Result<Self> {
        let file = super::create_file(path)?;
        let out = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(file);
        Ok(Self { out, path: path.to_path_buf(), error: None })
    }

    /// Appends one row (after an error, rows are dropped: the error is reported by `finish`).
    pub fn row<I, T>(&mut self, cells: I)
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.out.write_record(cells) {
            self.error = Some(io_error(e));
        }
    }

    /// Writes what is buffered to the file now, so that a reader (or a kill) finds every
    /// row so far; an error is kept for `finish`, as a row's is.
    pub fn flush(&mut self) {
        if self.error.is_none()
            && let Err(e) = self.out.flush()
        {
            self.error = Some(e);
        }
    }

    /// Writes what is buffered; the first error of the whole table, if there was one.
    pub fn finish(&mut self) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(self.with_path(e));
        }
        self.out.flush().map_err(|e| self.with_path(e))
    }

    fn with_path(&self, e: std::io::Error) -> std::io::Error {
        std::io::Error::new(e.kind(), format!("{}: {e}", self.path.display()))
    }

    /// The first write error so far, with the file's path.
    pub fn error(&self) -> Option<String> {
        self.error.as_ref().map(|e| format!("{}: {e}", self.path.display()))
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}
