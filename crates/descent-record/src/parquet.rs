//! Campaign tables as Parquet files: written row by row from the same cell texts as the
//! CSV (so the two always hold the same columns and values), with a type per column, and
//! read back as those texts. A table is written to `PATH.partial` and renamed to PATH when
//! it is complete, so a file under its final name is never a cut-off one.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, StringBuilder, StringDictionaryBuilder, UInt64Builder,
};
use arrow_array::types::Int32Type;
use arrow_array::{
    Array, ArrayRef, BooleanArray, DictionaryArray, Float64Array, Int64Array, LargeStringArray, RecordBatch,
    StringArray, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::{ParquetRecordBatchReader, ParquetRecordBatchReaderBuilder};
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use super::shortest;
pub use super::table::ColumnKind;

/// What a table being written is called until it is complete.
pub const PARTIAL_SUFFIX: &str = ".partial";

/// The first four bytes of every Parquet file (and its last four).
pub const MAGIC: &[u8; 4] = b"PAR1";

/// Rows gathered before they go to the writer as one batch.
const BATCH_ROWS: usize = 8192;

/// Rows in one row group: what a reader decodes at a time, and what the writer holds.
const ROW_GROUP_ROWS: usize = 65_536;

/// The arrow type a column of `kind` is stored as.
fn data_type(kind: ColumnKind) -> DataType {
    match kind {
        ColumnKind::Whole => DataType::UInt64,
        ColumnKind::Real => DataType::Float64,
        ColumnKind::Flag => DataType::Boolean,
        ColumnKind::Label => DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8)),
        ColumnKind::Text => DataType::Utf8,
    }
}

/// The path a table is written under until it is complete.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(PARTIAL_SUFFIX);
    PathBuf::from(name)
}

/// A Parquet table being written, row by row; the first error is kept and reported by
/// `finish` (rows after it are dropped), as the CSV table does.
pub struct ParquetTable {
    writer: Option<ArrowWriter<File>>,
    schema: SchemaRef,
    columns: Vec<Column>,
    rows: usize,
    path: PathBuf,
    error: Option<std::io::Error>,
}

impl ParquetTable {
    /// Creates `PATH.partial` (and its folder) for the columns, with `metadata` as the
    /// file's key-value metadata, so an unwritable path is reported before any work.
    pub fn create(
        path: &Path,
        columns: &[(String, ColumnKind)],
        metadata: &[(String, String)],
    ) -> std::io::Result<Self> {
        let partial = partial_path(path);
        if let Some(folder) = partial.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(folder)?;
        }
        let file = File::create(&partial)?;
        let fields: Vec<Field> =
            columns.iter().map(|(name, kind)| Field::new(name, data_type(*kind), true)).collect();
        let schema = Arc::new(Schema::new(fields));
        let pairs = metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
        let properties = WriterProperties::builder()
            .set_compression(Compression::LZ4_RAW)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            .set_key_value_metadata(Some(pairs))
            .build();
        let writer =
            ArrowWriter::try_new(file, schema.clone(), Some(properties)).map_err(std::io::Error::other)?;
        Ok(Self {
            writer: Some(writer),
            schema,
            columns: columns.iter().map(|(_, kind)| Column::new(*kind)).collect(),
            rows: 0,
            path: path.to_path_buf(),
            error: None,
        })
    }

    /// Appends one row, its cells as the CSV writes them (one per column, in order).
    pub fn row<T: AsRef<str>>(&mut self, cells: &[T]) {
        if self.error.is_some() {
            return;
        }
        if cells.len() != self.columns.len() {
            let e = format!("a row of {} cells in a table of {} columns", cells.len(), self.columns.len());
            self.error = Some(std::io::Error::other(e));
            return;
        }
        for (at, cell) in cells.iter().enumerate() {
            if let Err(e) = self.columns[at].append(cell.as_ref()) {
                let name = self.schema.field(at).name();
                self.error = Some(std::io::Error::other(format!("column {name}: {e}")));
                return;
            }
        }
        self.rows += 1;
        if self.rows == BATCH_ROWS {
            self.write_batch();
        }
    }

    fn write_batch(&mut self) {
        if self.rows == 0 || self.error.is_some() {
            return;
        }
        self.rows = 0;
        let arrays: Vec<ArrayRef> = self.columns.iter_mut().map(Column::finish).collect();
        let written = RecordBatch::try_new(self.schema.clone(), arrays)
            .map_err(std::io::Error::other)
            .and_then(|batch| match &mut self.writer {
                Some(writer) => writer.write(&batch).map_err(parquet_io_error),
                None => Ok(()),
            });
        if let Err(e) = written {
            self.error = Some(e);
        }
    }

    /// Writes the last rows and the footer, then gives the file its final name; the first
    /// error of the whole table, if there was one (the `.partial` file is then left).
    pub fn finish(&mut self) -> std::io::Result<()> {
        self.write_batch();
        if let Some(e) = self.error.take() {
            return Err(self.with_path(e));
        }
        let Some(writer) = self.writer.take() else { return Ok(()) };
        let closed = writer.into_inner().map_err(parquet_io_error).and_then(|file| file.sync_all());
        closed
            .and_then(|()| std::fs::rename(partial_path(&self.path), &self.path))
            .map_err(|e| self.with_path(e))
    }

    fn with_path(&self, e: std::io::Error) -> std::io::Error {
        std::io::Error::new(e.kind(), format!("{}: {e}", partial_path(&self.path).display()))
    }

    /// The first write error so far, with the file's path.
    pub fn error(&self) -> Option<String> {
        self.error.as_ref().map(|e| format!("{}: {e}", partial_path(&self.path).display()))
    }
}

/// An I/O error of the writer as itself (a full disk stays a full disk).
fn parquet_io_error(error: parquet::errors::ParquetError) -> std::io::Error {
    match error {
        parquet::errors::ParquetError::External(e) => match e.downcast::<std::io::Error>() {
            Ok(io) => *io,
            Err(other) => std::io::Error::other(other),
        },
        other => std::io::Error::other(other),
    }
}

/// One column's values of the batch being gathered.
enum Column {
    Whole(UInt64Builder),
    Real(Float64Builder),
    Flag(BooleanBuilder),
    Label(StringDictionaryBuilder<Int32Type>),
    Text(StringBuilder),
}

impl Column {
    fn new(kind: ColumnKind) -> Self {
        match kind {
            ColumnKind::Whole => Self::Whole(UInt64Builder::new()),
            ColumnKind::Real => Self::Real(Float64Builder::new()),
            ColumnKind::Flag => Self::Flag(BooleanBuilder::new()),
            ColumnKind::Label => Self::Label(StringDictionaryBuilder::new()),
            ColumnKind::Text => Self::Text(StringBuilder::new()),
        }
    }

    /// Appends a cell's text; an empty cell is a null.
    fn append(&mut self, cell: &str) -> Result<(), String> {
        let empty = cell.is_empty();
        match self {
            Self::Whole(b) if empty => b.append_null(),
            Self::Whole(b) => {
                b.append_value(cell.parse().map_err(|_| format!("`{cell}` is not a whole number"))?)
            }
            Self::Real(b) if empty => b.append_null(),
            Self::Real(b) => b.append_value(cell.parse().map_err(|_| format!("`{cell}` is not a number"))?),
            Self::Flag(b) if empty => b.append_null(),
            Self::Flag(b) => b.append_value(match cell {
                "true" => true,
                "false" => false,
                _ => return Err(format!("`{cell}` is neither true nor false")),
            }),
            Self::Label(b) if empty => b.append_null(),
            Self::Label(b) => {
                b.append(cell).map_err(|e| e.to_string())?;
            }
            Self::Text(b) if empty => b.append_null(),
            Self::Text(b) => b.append_value(cell),
        }
        Ok(())
    }

    fn finish(&mut self) -> ArrayRef {
        match self {
            Self::Whole(b) => Arc::new(b.finish()),
            Self::Real(b) => Arc::new(b.finish()),
            Self::Flag(b) => Arc::new(b.finish()),
            Self::Label(b) => Arc::new(b.finish()),
            Self::Text(b) => Arc::new(b.finish()),
        }
    }
}

/// Whether `bytes` (a file's first bytes) begin as a Parquet file does.
pub fn is_parquet(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC)
}

/// A Parquet table read back row by row, each row as the cell texts the CSV would hold, for
/// the columns asked for.
pub struct ParquetRows {
    header: csv::StringRecord,
    metadata: Vec<(String, String)>,
    batches: ParquetRecordBatchReader,
    batch: Option<(Vec<TextColumn>, usize, usize)>,
    record: csv::StringRecord,
}

impl ParquetRows {
    /// Opens `path` and reads its footer; only the columns `wanted` says yes to are decoded.
    pub fn open(path: &Path, wanted: impl Fn(&str) -> bool) -> std::io::Result<Self> {
        let fail = |e: &dyn std::fmt::Display| std::io::Error::other(format!("{}: {e}", path.display()));
        let file = File::open(path).map_err(|e| fail(&e))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file)
            .map_err(|e| fail(&format!("not a complete Parquet file ({e})")))?;
        let metadata = builder
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .map(|pairs| {
                // The arrow schema the writer embeds is the reader's business, not the table's.
                let ours = pairs.iter().filter(|kv| !kv.key.starts_with("ARROW:"));
                ours.map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default())).collect()
            })
            .unwrap_or_default();
        let schema = builder.schema().clone();
        let chosen: Vec<usize> =
            schema.fields().iter().enumerate().filter(|(_, f)| wanted(f.name())).map(|(at, _)| at).collect();
        for &at in &chosen {
            let field = schema.field(at);
            if !TextColumn::supports(field.data_type()) {
                return Err(fail(&format!(
                    "column {} is of type {}, which no descent table has",
                    field.name(),
                    field.data_type()
                )));
            }
        }
        let header: csv::StringRecord = chosen.iter().map(|&at| schema.field(at).name().as_str()).collect();
        let mask = ProjectionMask::roots(builder.parquet_schema(), chosen.iter().copied());
        let batches = builder.with_projection(mask).build().map_err(|e| fail(&e))?;
        Ok(Self { header, metadata, batches, batch: None, record: csv::StringRecord::new() })
    }

    /// The names of the columns read, in the file's order.
    pub fn header(&self) -> &csv::StringRecord {
        &self.header
    }

    /// The file's key-value metadata.
    pub fn metadata(&self) -> &[(String, String)] {
        &self.metadata
    }

    /// The next row's cells, or None after the last.
    pub fn next_row(&mut self) -> Option<std::io::Result<&csv::StringRecord>> {
        loop {
            if let Some((columns, row, rows)) = &mut self.batch
                && *row < *rows
            {
                self.record.clear();
                for column in columns.iter() {
                    column.push_cell(*row, &mut self.record);
                }
                *row += 1;
                return Some(Ok(&self.record));
            }
            match self.batches.next()? {
                Ok(batch) => {
                    let columns = batch.columns().iter().map(TextColumn::of).collect();
                    self.batch = Some((columns, 0, batch.num_rows()));
                }
                Err(e) => return Some(Err(std::io::Error::other(e))),
            }
        }
    }
}

/// A decoded column, read cell by cell as text.
enum TextColumn {
    Whole(UInt64Array),
    /// Whole numbers as pandas and polars write them (int64).
    Signed(Int64Array),
    Real(Float64Array),
    Flag(BooleanArray),
    Label(DictionaryArray<Int32Type>, StringArray),
    Text(StringArray),
    /// Text as polars writes it (large_string).
    LargeText(LargeStringArray),
}

impl TextColumn {
    /// Whether a column of this type can be read: the types descent writes, and the int64
    /// and large_string that dataframe libraries write for the same columns.
    fn supports(data_type: &DataType) -> bool {
        let ours =
            [ColumnKind::Whole, ColumnKind::Real, ColumnKind::Flag, ColumnKind::Label, ColumnKind::Text]
                .into_iter()
                .any(|kind| &self::data_type(kind) == data_type);
        ours || matches!(data_type, DataType::Int64 | DataType::LargeUtf8)
    }

    /// The column of a batch (its type was checked when the file was opened).
    fn of(array: &ArrayRef) -> Self {
        let any = array.as_any();
        if let Some(a) = any.downcast_ref::<UInt64Array>() {
            Self::Whole(a.clone())
        } else if let Some(a) = any.downcast_ref::<Int64Array>() {
            Self::Signed(a.clone())
        } else if let Some(a) = any.downcast_ref::<LargeStringArray>() {
            Self::LargeText(a.clone())
        } else if let Some(a) = any.downcast_ref::<Float64Array>() {
            Self::Real(a.clone())
        } else if let Some(a) = any.downcast_ref::<BooleanArray>() {
            Self::Flag(a.clone())
        } else if let Some(a) = any.downcast_ref::<DictionaryArray<Int32Type>>() {
            let values = a.values().as_any().downcast_ref::<StringArray>().cloned();
            Self::Label(a.clone(), values.unwrap_or_else(|| StringArray::from(Vec::<&str>::new())))
        } else {
            Self::Text(
                any.downcast_ref::<StringArray>()
                    .cloned()
                    .unwrap_or_else(|| StringArray::new_null(array.len())),
            )
        }
    }

    fn push_cell(&self, row: usize, record: &mut csv::StringRecord) {
        let null = match self {
            Self::Whole(a) => a.is_null(row),
            Self::Signed(a) => a.is_null(row),
            Self::LargeText(a) => a.is_null(row),
            Self::Real(a) => a.is_null(row),
            Self::Flag(a) => a.is_null(row),
            Self::Label(a, _) => a.is_null(row),
            Self::Text(a) => a.is_null(row),
        };
        if null {
            record.push_field("");
            return;
        }
        match self {
            Self::Whole(a) => record.push_field(&a.value(row).to_string()),
            Self::Signed(a) => record.push_field(&a.value(row).to_string()),
            Self::LargeText(a) => record.push_field(a.value(row)),
            Self::Real(a) => {
                let value = a.value(row);
                if value.is_finite() {
                    // As `shortest` writes it, without a String per cell.
                    let mut buffer = ryu::Buffer::new();
                    let text = buffer.format_finite(value);
                    record.push_field(text.strip_suffix(".0").unwrap_or(text));
                } else {
                    record.push_field(&shortest(value));
                }
            }
            Self::Flag(a) => record.push_field(if a.value(row) { "true" } else { "false" }),
            Self::Label(a, values) => {
                let key = a.keys().value(row);
                let text =
                    usize::try_from(key).ok().filter(|&k| k < values.len()).map_or("", |k| values.value(k));
                record.push_field(text);
            }
            Self::Text(a) => record.push_field(a.value(row)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn columns() -> Vec<(String, ColumnKind)> {
        [
            ("run_index", ColumnKind::Whole),
            ("alpha_end_rad", ColumnKind::Real),
            ("criteria_met", ColumnKind::Flag),
            ("end_reason", ColumnKind::Label),
            ("error", ColumnKind::Text),
        ]
        .into_iter()
        .map(|(n, k)| (n.to_string(), k))
        .collect()
    }

    fn read_all(path: &Path) -> Vec<Vec<String>> {
        let mut rows = ParquetRows::open(path, |_| true).unwrap();
        let mut out = Vec::new();
        while let Some(row) = rows.next_row() {
            out.push(row.unwrap().iter().map(str::to_string).collect());
        }
        out
    }

    #[test]
    fn cells_read_back_as_they_were_written_across_batches_and_row_groups() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        let meta = [("descent.seed".to_string(), "7".to_string())];
        let mut table = ParquetTable::create(&path, &columns(), &meta).unwrap();
        assert!(partial_path(&path).exists() && !path.exists(), "written under .partial first");
        let rows: Vec<Vec<String>> = (0..(ROW_GROUP_ROWS + BATCH_ROWS + 3) as u64)
            .map(|i| {
                let alpha = shortest(i as f64 * 0.1 + 1e-300);
                let (reason, error) = if i % 3 == 0 { ("failed", "NaN state") } else { ("parachute", "") };
                let alpha = if i % 5 == 0 { String::new() } else { alpha };
                vec![i.to_string(), alpha, (i % 2 == 0).to_string(), reason.into(), error.into()]
            })
            .collect();
        for row in &rows {
            table.row(row);
        }
        table.finish().unwrap();
        assert!(path.exists() && !partial_path(&path).exists());
        assert_eq!(read_all(&path), rows);
        let reader = ParquetRows::open(&path, |c| c == "end_reason").unwrap();
        assert_eq!(reader.header().iter().collect::<Vec<_>>(), ["end_reason"]);
        assert_eq!(reader.metadata(), &meta);
        assert!(is_parquet(&std::fs::read(&path).unwrap()[..4]));
    }

    #[test]
    fn a_cell_its_column_cannot_hold_is_an_error_at_finish() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        let mut table = ParquetTable::create(&path, &columns(), &[]).unwrap();
        table.row(&["x", "1", "true", "parachute", ""]);
        let error = table.finish().unwrap_err().to_string();
        assert!(error.contains("run_index") && error.contains("`x` is not a whole number"), "{error}");
        assert!(!path.exists(), "no complete file");
    }

    #[test]
    fn a_table_that_was_not_finished_is_not_a_parquet_file_to_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        let mut table = ParquetTable::create(&path, &columns(), &[]).unwrap();
        for i in 0..BATCH_ROWS as u64 * 2 {
            table.row(&[i.to_string().as_str(), "1", "true", "parachute", ""]);
        }
        drop(table);
        let error = ParquetRows::open(&partial_path(&path), |_| true).err().unwrap().to_string();
        assert!(error.contains("not a complete Parquet file"), "{error}");
    }
}
