//! `descent summarize CSV...`: the summary of a whole campaign from the CSVs of its shards
//! (or their concatenation), as `descent mc` prints it for a campaign flown in one go. The
//! rows must come from one campaign (the same `campaign_*` columns), each run index at most
//! once; missing indices are reported.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::campaign::CAMPAIGN_COLUMNS;
use super::campaign_report::{self, InvalidDraw, NotACampaignCsv, RowOutcome, RunRow};
use crate::session::{Failure, Outcome, print, say};
use descent_core::control::{JetFault, JetId};
use descent_core::sim::{EndReason, RunEnd};

/// What `descent summarize` is asked for.
#[derive(Clone, Debug)]
pub struct SummarizeOptions {
    /// Campaign files: CSVs, Parquet files, or a mix.
    pub files: Vec<PathBuf>,
    /// Write the joined campaign, every column of every row, as one Parquet file.
    pub parquet: Option<PathBuf>,
    pub json: bool,
    /// Print the command that flies the missing runs.
    pub missing: bool,
}

/// The most runs a campaign CSV may say it has (`campaign_runs`): far beyond any campaign,
/// and small enough that every count and index fits.
const MAX_CAMPAIGN_RUNS: u64 = 1 << 48;

pub fn run(options: &SummarizeOptions) -> Result<Outcome, Failure> {
    if let Some(out) = &options.parquet
        && let Some(input) = options.files.iter().find(|input| crate::session::outputs::same_file(out, input))
    {
        return Err(Failure::setup(anyhow::anyhow!(
            "the --parquet output {} would overwrite the input {}",
            out.display(),
            input.display()
        )));
    }
    let (Campaign { identity, rows }, first_indices) = read_all(&options.files)?;
    // Everything the summary says of the campaign is in its rows: no scenario is read.
    let id = campaign_report::id_of_cells(&identity).map_err(|e| Failure::setup(anyhow::anyhow!(e)))?;
    let runs = id.planned_runs;
    if runs == 0 || runs > MAX_CAMPAIGN_RUNS {
        return Err(Failure::setup(anyhow::anyhow!(
            "campaign_runs `{runs}` is outside 1..={MAX_CAMPAIGN_RUNS}"
        )));
    }
    let missing = missing_ranges(&rows, runs)?;
    let retry = (options.missing && !missing.is_empty()).then(|| retry_command(&id, &missing));
    if options.json {
        let mut json = campaign_report::json(&id, &rows, &missing);
        if let (Some(command), Some(object)) = (&retry, json.as_object_mut()) {
            object.insert("missing_command".into(), command.clone().into());
        }
        let text =
            serde_json::to_string_pretty(&json).map_err(|e| Failure::running(anyhow::Error::new(e)))?;
        print(&format!("{text}\n"))?;
    } else {
        let mut text = campaign_report::header(&id, rows.len(), "") + &campaign_report::body(&id, &rows);
        if let Some(command) = &retry {
            text += &format!("{command}\n");
        }
        print(&text)?;
    }
    if let Some(out) = &options.parquet {
        write_joined(&options.files, &first_indices, out, &identity)?;
    }
    if missing.is_empty() {
        return Ok(Outcome::Done);
    }
    let count: u64 = missing.iter().map(|(first, last)| last - first + 1).sum();
    say(&format!("{count} of {runs} runs are missing: {}", ranges_text(&missing)));
    Ok(Outcome::Criteria { met: false })
}

/// The command that flies exactly the missing runs of the campaign, into a CSV of the
/// current folder that does not exist yet.
fn retry_command(id: &campaign_report::CampaignId, missing: &[(u64, u64)]) -> String {
    let indices: Vec<String> = missing
        .iter()
        .map(|&(first, last)| if first == last { first.to_string() } else { format!("{first}-{last}") })
        .collect();
    let stem: String =
        id.name.chars().map(|c| if c.is_alphanumeric() || "-_".contains(c) { c } else { '_' }).collect();
    let csv = (1..)
        .map(|n: u32| if n == 1 { format!("{stem}-missing.csv") } else { format!("{stem}-missing-{n}.csv") })
        .find(|name| !std::path::Path::new(name).exists())
        .unwrap_or_else(|| format!("{stem}-missing.csv"));
    format!(
        "descent mc {} --runs {} --seed {} --run-indices {} --csv {csv}",
        id.argument,
        id.planned_runs,
        id.seed,
        indices.join(",")
    )
}

/// The rows of every file, and the `campaign_*` cells they all share.
struct Campaign {
    identity: [String; CAMPAIGN_COLUMNS.len()],
    rows: Vec<RunRow>,
}

/// Every data row of every file (CSV or Parquet, told apart by their content), read into
/// the few numbers the summary needs as it goes (a row's text is not kept). Also each
/// file's first run index, the order in which the files join into one.
fn read_all(paths: &[PathBuf]) -> Result<(Campaign, Vec<u64>), Failure> {
    let mut campaign: Option<Campaign> = None;
    let mut first_indices = Vec::with_capacity(paths.len());
    for path in paths {
        let fail = in_file(path);
        let mut first = None;
        each_row(path, summary_column, |columns, record| {
            let row = row_of(columns, record).map_err(|e| fail(&e))?;
            first = first.or(Some(row.run_index));
            // The identity's cells are copied once; every other row is compared in place.
            let same = |known: &[String; CAMPAIGN_COLUMNS.len()]| columns.identity(record).eq(known.iter());
            let identity = || {
                let mut cells = columns.identity(record).map(str::to_string);
                std::array::from_fn(|_| cells.next().unwrap_or_default())
            };
            match &mut campaign {
                None => campaign = Some(Campaign { identity: identity(), rows: vec![row] }),
                Some(campaign) if same(&campaign.identity) => campaign.rows.push(row),
                Some(campaign) => return Err(different_campaigns(&campaign.identity, &identity())),
            }
            Ok(())
        })?;
        first_indices.push(first.unwrap_or(u64::MAX));
    }
    let campaign = campaign.ok_or_else(|| Failure::setup(anyhow::anyhow!("no runs in the files given")))?;
    Ok((campaign, first_indices))
}

/// A setup failure that names the file it is about.
fn in_file(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> Failure + '_ {
    move |e| Failure::setup(anyhow::anyhow!("{}: {e}", path.display()))
}

/// Whether the summary reads a column (a Parquet file's other columns are not decoded).
fn summary_column(name: &str) -> bool {
    READ.contains(&name)
        || CAMPAIGN_COLUMNS.contains(&name)
        || name.ends_with("_failure")
        || name.ends_with("_failure_at_s")
}

/// Calls `visit` with every data row of a campaign file and where its columns are. A CSV's
/// header line repeated inside it is skipped, so shards may be given apart or concatenated;
/// a last line without its newline is a row cut off by a kill: it is left out, with a note.
/// Of a Parquet file, only the columns `wanted` says yes to are read; one still being
/// written (`.partial`) is refused.
fn each_row(
    path: &Path,
    wanted: fn(&str) -> bool,
    mut visit: impl FnMut(&Columns, &csv::StringRecord) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let fail = in_file(path);
    if path.to_string_lossy().ends_with(".partial") {
        return Err(fail(
            &"an unfinished Parquet file: the campaign writing it was stopped before it ended \
                          (or is still flying); fly the missing runs again, or summarize its CSV",
        ));
    }
    if starts_as_parquet(path).map_err(|e| fail(&e))? {
        return each_parquet_row(path, wanted, visit);
    }
    let text = descent_scenario::read_input(path).map_err(|e| fail(&e))?;
    let whole = whole_lines(&text);
    if whole.len() < text.len() && whole.contains('\n') {
        say(&format!("{}: its last line is incomplete (a row cut off mid-write): left out", path.display()));
    }
    let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(whole.as_bytes());
    let header = reader.headers().map_err(|e| fail(&e))?.clone();
    let columns = Columns::of(&header).map_err(|e| fail(&e))?;
    for (line, result) in reader.records().enumerate() {
        let record = result.map_err(|e| fail(&e))?;
        if record == header {
            continue;
        }
        if record.len() != header.len() {
            return Err(fail(&format!(
                "row {} has {} cells, the header {}",
                line + 2,
                record.len(),
                header.len()
            )));
        }
        visit(&columns, &record)?;
    }
    Ok(())
}

/// Whether the file begins with Parquet's magic bytes (its name does not matter).
fn starts_as_parquet(path: &Path) -> std::io::Result<bool> {
    use std::io::Read as _;
    if !std::fs::metadata(path)?.is_file() {
        return Ok(false);
    }
    let mut magic = [0u8; 4];
    let mut file = std::fs::File::open(path)?;
    let mut read = 0;
    while read < magic.len() {
        match file.read(&mut magic[read..])? {
            0 => break,
            n => read += n,
        }
    }
    Ok(read == magic.len() && &magic == b"PAR1")
}

#[cfg(feature = "parquet")]
fn each_parquet_row(
    path: &Path,
    wanted: fn(&str) -> bool,
    mut visit: impl FnMut(&Columns, &csv::StringRecord) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let fail = in_file(path);
    let mut rows = descent_record::parquet::ParquetRows::open(path, wanted)
        .map_err(|e| Failure::setup(anyhow::Error::new(e)))?;
    let columns = Columns::of(rows.header()).map_err(|e| fail(&e))?;
    while let Some(record) = rows.next_row() {
        visit(&columns, record.map_err(|e| fail(&e))?)?;
    }
    Ok(())
}

#[cfg(not(feature = "parquet"))]
fn each_parquet_row(
    path: &Path,
    _wanted: fn(&str) -> bool,
    _visit: impl FnMut(&Columns, &csv::StringRecord) -> Result<(), Failure>,
) -> Result<(), Failure> {
    Err(Failure::setup(anyhow::anyhow!(
        "{}: a Parquet file, and this build has no Parquet support (feature `parquet`)",
        path.display()
    )))
}

/// Writes every column of every row of the files, the files in the order of their first
/// run index (a shard's rows are in index order), as one Parquet file at `out`.
#[cfg(feature = "parquet")]
fn write_joined(
    paths: &[PathBuf],
    first_indices: &[u64],
    out: &Path,
    identity: &[String; CAMPAIGN_COLUMNS.len()],
) -> Result<(), Failure> {
    use descent_record::parquet::ParquetTable;
    let mut order: Vec<usize> = (0..paths.len()).collect();
    order.sort_by_key(|&at| first_indices[at]);
    let mut joined: Option<(csv::StringRecord, ParquetTable)> = None;
    for at in order {
        let path = &paths[at];
        each_row(
            path,
            |_| true,
            |columns, record| {
                let (header, table) = match &mut joined {
                    Some(open) => open,
                    None => {
                        let kinds: Vec<(String, descent_record::ColumnKind)> = columns
                            .header
                            .iter()
                            .map(|name| (name.to_string(), super::campaign::column_kind(name)))
                            .collect();
                        let table =
                            ParquetTable::create(out, &kinds, &joined_metadata(identity)).map_err(|e| {
                                Failure::setup(anyhow::anyhow!(
                                    "cannot write Parquet to {}: {e}",
                                    out.display()
                                ))
                            })?;
                        joined.insert((columns.header.clone(), table))
                    }
                };
                if &columns.header != header {
                    return Err(Failure::setup(anyhow::anyhow!(
                        "{}: its columns are not those of the files before it, so they cannot join in one table",
                        path.display()
                    )));
                }
                table.row(&record.iter().collect::<Vec<_>>());
                Ok(())
            },
        )?;
    }
    match &mut joined {
        Some((_, table)) => table.finish().map_err(|e| Failure::running(anyhow::Error::new(e))),
        None => Ok(()),
    }
}

#[cfg(not(feature = "parquet"))]
fn write_joined(
    _paths: &[PathBuf],
    _first_indices: &[u64],
    _out: &Path,
    _identity: &[String; CAMPAIGN_COLUMNS.len()],
) -> Result<(), Failure> {
    Err(Failure::setup(anyhow::anyhow!("this build has no Parquet support (feature `parquet`)")))
}

/// The joined file's key-value metadata, from the campaign's identity cells (the scenario
/// argument splits back into the scenario and its `--set`s).
#[cfg(feature = "parquet")]
fn joined_metadata(identity: &[String; CAMPAIGN_COLUMNS.len()]) -> Vec<(String, String)> {
    let words = shlex::split(&identity[0]).unwrap_or_default();
    let scenario = words.first().map_or("", String::as_str);
    let overrides: Vec<&str> = words.iter().skip(1).map(String::as_str).filter(|w| *w != "--set").collect();
    // The identity was checked (id_of_cells) before anything is joined.
    let whole = |cell: &String| cell.parse::<u64>().unwrap_or_default();
    super::tables::campaign_metadata(
        scenario,
        &overrides,
        &identity[3],
        whole(&identity[1]),
        whole(&identity[2]),
        "all",
    )
}

/// The text up to and including its last newline (all of it when it ends with one).
fn whole_lines(text: &str) -> &str {
    if text.ends_with('\n') { text } else { text.rfind('\n').map_or(text, |end| &text[..=end]) }
}

/// The columns the summary reads of a row, in the order of [`Columns::read`].
const READ: [&str; 12] = [
    "run_index",
    "run_seed",
    "end_reason",
    "criteria_met",
    "end_time_s",
    "alpha_end_rad",
    "omega_x_end_rad_s",
    "alpha_settle_s",
    "omega_x_settle_s",
    "alpha_first_below_s",
    "propellant_kg",
    "error",
];
const RUN_INDEX: usize = 0;
const RUN_SEED: usize = 1;
const END_REASON: usize = 2;
const CRITERIA_MET: usize = 3;
const END_TIME: usize = 4;
const ALPHA_END: usize = 5;
const OMEGA_X_END: usize = 6;
const ALPHA_SETTLE: usize = 7;
const OMEGA_X_SETTLE: usize = 8;
const ALPHA_FIRST_BELOW: usize = 9;
const PROPELLANT: usize = 10;
const ERROR: usize = 11;

/// Where the columns the summary reads are in one file (found once per file: a row's cells
/// are then read by position), and the file's header.
struct Columns {
    read: [Option<usize>; READ.len()],
    identity: [Option<usize>; CAMPAIGN_COLUMNS.len()],
    /// Each jet's failure columns (`<jet>_failure`, `<jet>_failure_at_s`).
    failures: [[Option<usize>; 2]; 4],
    /// Read only to join files into one table.
    #[cfg_attr(not(feature = "parquet"), allow(dead_code))]
    header: csv::StringRecord,
}

impl Columns {
    fn of(header: &csv::StringRecord) -> Result<Self, NotACampaignCsv> {
        let positions: BTreeMap<&str, usize> =
            header.iter().enumerate().map(|(at, name)| (name, at)).collect();
        for column in ["run_index", "run_seed", "end_reason"].iter().chain(CAMPAIGN_COLUMNS.iter()) {
            if !positions.contains_key(*column) {
                return Err(NotACampaignCsv(format!(
                    "not a campaign CSV of this version (no `{column}` column)"
                )));
            }
        }
        let at = |name: &str| positions.get(name).copied();
        Ok(Self {
            read: READ.map(at),
            identity: CAMPAIGN_COLUMNS.map(at),
            failures: JetId::ALL
                .map(|jet| [at(&format!("{jet}_failure")), at(&format!("{jet}_failure_at_s"))]),
            header: header.clone(),
        })
    }

    /// The cell at `at` of the record (empty where the file has no such column).
    fn get(record: &csv::StringRecord, at: Option<usize>) -> &str {
        at.and_then(|at| record.get(at)).unwrap_or("")
    }

    /// The cell of one of the [`READ`] columns.
    fn cell<'a>(&self, record: &'a csv::StringRecord, column: usize) -> &'a str {
        Self::get(record, self.read[column])
    }

    /// The cells of the campaign's identity columns.
    fn identity<'a>(&self, record: &'a csv::StringRecord) -> impl Iterator<Item = &'a str> {
        self.identity.map(|at| Self::get(record, at)).into_iter()
    }
}

fn different_campaigns(first: &[String], other: &[String]) -> Failure {
    if first[..3] == other[..3] {
        // The same command line, another scenario: a file edited between shards.
        return Failure::setup(anyhow::anyhow!(
            "the rows come from different scenarios under one name: `{}` with content hash {} and {} \
             (was the file edited between shards?)",
            first[0],
            first[3],
            other[3]
        ));
    }
    Failure::setup(anyhow::anyhow!(
        "the rows come from different campaigns: `{}` seed {} of {} runs, and `{}` seed {} of {} runs",
        first[0],
        first[1],
        first[2],
        other[0],
        other[1],
        other[2]
    ))
}

/// A CSV cell that does not hold what its column needs.
#[derive(Debug, thiserror::Error)]
#[error("`{0}` is not a finite number")]
struct NotANumber(String);

fn optional(text: &str) -> Result<Option<f64>, NotANumber> {
    if text.is_empty() { Ok(None) } else { finite(text).map(Some) }
}

/// A number that must be finite (a time, a mass, a criterion's value).
fn finite(text: &str) -> Result<f64, NotANumber> {
    number(text).and_then(|v| if v.is_finite() { Ok(v) } else { Err(NotANumber(text.to_string())) })
}

/// How a campaign's runs can end in its CSV (a run cut off by an interrupt is not written).
const CAMPAIGN_ENDS: [RunEnd; 5] = [
    RunEnd::PARACHUTE,
    RunEnd::Ended(EndReason::Ground),
    RunEnd::Ended(EndReason::TimeLimit),
    RunEnd::Failed,
    RunEnd::LawFault,
];

fn number(text: &str) -> Result<f64, NotANumber> {
    text.parse::<f64>().map_err(|_| NotANumber(text.to_string()))
}

/// A CSV row as the campaign's summary keeps a run.
fn row_of(columns: &Columns, record: &csv::StringRecord) -> Result<RunRow, anyhow::Error> {
    let cell = |column: usize| columns.cell(record, column);
    let index_text = cell(RUN_INDEX);
    let whole = |column: usize| cell(column).parse::<u64>();
    let run_index =
        whole(RUN_INDEX).map_err(|_| anyhow::anyhow!("run_index `{index_text}` is not a whole number"))?;
    let bad = |e: NotANumber| anyhow::anyhow!("run {run_index}: {e}");
    let run_seed =
        whole(RUN_SEED).map_err(|_| anyhow::anyhow!("run {run_index}: run_seed is not a whole number"))?;
    let mut failures = Vec::new();
    for (jet, [fault_column, at_column]) in JetId::ALL.into_iter().zip(columns.failures) {
        let fault = match Columns::get(record, fault_column) {
            "fail_off" => JetFault::FailedOff,
            "stuck_on" => JetFault::StuckOn,
            _ => continue,
        };
        let at_s = finite(Columns::get(record, at_column)).map_err(bad)?;
        failures.push((jet, fault, at_s));
    }
    let reason = cell(END_REASON);
    let outcome = match RunEnd::from_name(reason) {
        None if reason == "invalid_draw" => Err(InvalidDraw(cell(ERROR).to_string())),
        Some(end_reason) if CAMPAIGN_ENDS.contains(&end_reason) => {
            // A failed flight may end on values that are not numbers; any other ends on
            // finite ones.
            let state = if matches!(end_reason, RunEnd::Failed | RunEnd::LawFault) { number } else { finite };
            Ok(RowOutcome {
                end_reason,
                criteria_met: cell(CRITERIA_MET) == "true",
                end_time_s: finite(cell(END_TIME)).map_err(bad)?,
                alpha_end_rad: state(cell(ALPHA_END)).map_err(bad)?,
                omega_x_end_rad_s: state(cell(OMEGA_X_END)).map_err(bad)?,
                alpha_settle_s: optional(cell(ALPHA_SETTLE)).map_err(bad)?,
                omega_x_settle_s: optional(cell(OMEGA_X_SETTLE)).map_err(bad)?,
                alpha_first_below_s: optional(cell(ALPHA_FIRST_BELOW)).map_err(bad)?,
                propellant_kg: finite(cell(PROPELLANT)).map_err(bad)?,
            })
        }
        _ => {
            return Err(anyhow::anyhow!(
                "run {run_index}: `{reason}` is not an end reason a campaign writes"
            ));
        }
    };
    Ok(RunRow { run_index, run_seed, failures, outcome })
}

/// The indices of `0..runs` no row has, as inclusive ranges (found from the sorted rows,
/// never by listing every index); a repeated or out-of-range index is an error.
fn missing_ranges(rows: &[RunRow], runs: u64) -> Result<Vec<(u64, u64)>, Failure> {
    let mut indices: Vec<u64> = rows.iter().map(|r| r.run_index).collect();
    indices.sort_unstable();
    if let Some(&beyond) = indices.iter().find(|&&i| i >= runs) {
        return Err(Failure::setup(anyhow::anyhow!("run {beyond} is outside the campaign's {runs} runs")));
    }
    if let Some(pair) = indices.windows(2).find(|w| w[0] == w[1]) {
        return Err(Failure::setup(anyhow::anyhow!("run {} appears twice (a shard given twice?)", pair[0])));
    }
    let mut missing = Vec::new();
    let mut next = 0;
    for index in indices.into_iter().chain([runs]) {
        if index > next {
            missing.push((next, index - 1));
        }
        next = index + 1;
    }
    Ok(missing)
}

/// `3-7, 12` for [(3, 7), (12, 12)].
fn ranges_text(ranges: &[(u64, u64)]) -> String {
    let text = |&(first, last): &(u64, u64)| {
        if first == last { first.to_string() } else { format!("{first}-{last}") }
    };
    ranges.iter().map(text).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(run_index: u64) -> RunRow {
        RunRow { run_index, run_seed: 0, failures: Vec::new(), outcome: Err(InvalidDraw(String::new())) }
    }

    #[test]
    fn missing_runs_are_found_as_ranges() {
        let rows: Vec<RunRow> = [5, 0, 3, 4, 8].into_iter().map(row).collect();
        assert_eq!(missing_ranges(&rows, 12).unwrap(), [(1, 2), (6, 7), (9, 11)]);
        assert_eq!(ranges_text(&[(3, 7), (12, 12)]), "3-7, 12");
        assert!(missing_ranges(&rows, 8).is_err(), "8 is outside 8 runs");
        assert!(missing_ranges(&[row(2), row(2)], 3).is_err(), "a repeated run");
        // A campaign of the most runs allowed is summarized without listing them.
        assert_eq!(missing_ranges(&[row(0)], MAX_CAMPAIGN_RUNS).unwrap(), [(1, MAX_CAMPAIGN_RUNS - 1)]);
    }

    #[test]
    fn a_torn_last_line_is_left_out() {
        assert_eq!(whole_lines("a,b\n1,2\n3,"), "a,b\n1,2\n");
        assert_eq!(whole_lines("a,b\n1,2\n"), "a,b\n1,2\n");
        assert_eq!(whole_lines("a,b"), "a,b");
    }
}
