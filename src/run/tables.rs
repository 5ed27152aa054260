//! Where a campaign's or a sweep's rows go: a CSV that grows as they come (flushed on
//! demand), a Parquet file written beside it with a type per column, or both. Both get the
//! same cells, so they always hold the same columns and values.

use crate::session::options::TablePaths;
use anyhow::Context;
use descent_record::{ColumnKind, CsvTable};

/// A campaign's Parquet key-value metadata (`descent.scenario`, `descent.overrides` as a JSON
/// array, `descent.scenario_hash`, `descent.seed`, `descent.runs`, `descent.shard`,
/// `descent.descent_version`), the same for a campaign's file and a joined one.
pub fn campaign_metadata(
    scenario: &str,
    overrides: &[&str],
    scenario_hash: &str,
    seed: u64,
    runs: u64,
    shard: &str,
) -> Vec<(String, String)> {
    [
        ("scenario", scenario.to_string()),
        ("overrides", serde_json::to_string(overrides).unwrap_or_default()),
        ("scenario_hash", scenario_hash.to_string()),
        ("seed", seed.to_string()),
        ("runs", runs.to_string()),
        ("shard", shard.to_string()),
        ("descent_version", env!("CARGO_PKG_VERSION").to_string()),
    ]
    .into_iter()
    .map(|(key, value)| (format!("descent.{key}"), value))
    .collect()
}

/// A table of rows being written to every file asked for.
pub struct RowsOut {
    csv: Option<CsvTable>,
    parquet: Option<ParquetOut>,
}

#[cfg(feature = "parquet")]
use descent_record::parquet::ParquetTable as ParquetOut;

/// A build without Parquet support has no Parquet table to write to.
#[cfg(not(feature = "parquet"))]
enum ParquetOut {}

#[cfg(not(feature = "parquet"))]
impl ParquetOut {
    fn row(&mut self, _cells: &[String]) {
        match *self {}
    }

    fn finish(&mut self) -> std::io::Result<()> {
        match *self {}
    }
}

impl RowsOut {
    /// Creates the files with the header (each column with its type), `metadata` going into
    /// the Parquet file's key-value metadata; None when no file is asked for.
    pub fn create(
        paths: &TablePaths,
        columns: &[(String, ColumnKind)],
        metadata: &[(String, String)],
    ) -> anyhow::Result<Option<Self>> {
        if paths.is_empty() {
            return Ok(None);
        }
        let csv = match &paths.csv {
            Some(path) => Some(
                CsvTable::create(path, columns.iter().map(|(name, _)| name))
                    .with_context(|| format!("cannot write CSV to {}", path.display()))?,
            ),
            None => None,
        };
        Ok(Some(Self { csv, parquet: create_parquet(paths, columns, metadata)? }))
    }

    pub fn row(&mut self, cells: &[String]) {
        if let Some(csv) = &mut self.csv {
            csv.row(cells);
        }
        if let Some(parquet) = &mut self.parquet {
            parquet.row(cells);
        }
    }

    /// Puts the CSV's buffered rows in the file (a Parquet file is readable only once
    /// complete, so it is not flushed).
    pub fn flush(&mut self) {
        if let Some(csv) = &mut self.csv {
            csv.flush();
        }
    }

    /// Closes every file (the Parquet file gets its final name); the first error.
    pub fn finish(&mut self) -> anyhow::Result<()> {
        let csv = self.csv.as_mut().map_or(Ok(()), |csv| csv.finish().context("writing the CSV"));
        let parquet =
            self.parquet.as_mut().map_or(Ok(()), |p| p.finish().context("writing the Parquet file"));
        csv.and(parquet)
    }
}

#[cfg(feature = "parquet")]
fn create_parquet(
    paths: &TablePaths,
    columns: &[(String, ColumnKind)],
    metadata: &[(String, String)],
) -> anyhow::Result<Option<ParquetOut>> {
    let Some(path) = &paths.parquet else { return Ok(None) };
    let table = ParquetOut::create(path, columns, metadata)
        .with_context(|| format!("cannot write Parquet to {}", path.display()))?;
    Ok(Some(table))
}

#[cfg(not(feature = "parquet"))]
fn create_parquet(
    paths: &TablePaths,
    _columns: &[(String, ColumnKind)],
    _metadata: &[(String, String)],
) -> anyhow::Result<Option<ParquetOut>> {
    match &paths.parquet {
        Some(_) => anyhow::bail!("this build has no Parquet support (feature `parquet`)"),
        None => Ok(None),
    }
}
