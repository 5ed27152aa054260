//! `descent summarize CSV...`: the summary of a whole campaign from the CSVs of its shards
//! (or their concatenation), as `descent mc` prints it for a campaign flown in one go. The
//! rows must come from one campaign (the same `campaign_*` columns), each run index at most
//! once; missing indices are reported.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use super::campaign::CAMPAIGN_COLUMNS;
use super::campaign_report::{self, CampaignId, InvalidDraw, Limits, RowOutcome, RunRow};
use crate::session::{Failure, Outcome, load_scenario, print, say};
use descent_core::control::{JetFault, JetId};
use descent_core::sim::RunEnd;
use descent_scenario::dispersion::Dispersions;

/// What `descent summarize` is asked for.
#[derive(Clone, Debug)]
pub struct SummarizeOptions {
    pub csvs: Vec<PathBuf>,
    pub json: bool,
}

/// One CSV row by column name.
type Record = BTreeMap<String, String>;

pub fn run(options: &SummarizeOptions) -> Result<Outcome, Failure> {
    let records = read_all(&options.csvs)?;
    let (argument, seed, runs) = one_campaign(&records)?;
    let rows = records.iter().map(row_of).collect::<Result<Vec<_>, _>>().map_err(Failure::setup)?;
    let missing = missing_indices(&rows, runs)?;
    let id = campaign_id(&argument, seed, runs)?;
    if options.json {
        let text = serde_json::to_string_pretty(&campaign_report::json(&id, &rows, &missing))
            .map_err(|e| Failure::running(anyhow::Error::new(e)))?;
        print(&format!("{text}\n"))?;
    } else {
        print(&(campaign_report::header(&id, rows.len(), "") + &campaign_report::body(&id, &rows)))?;
    }
    if missing.is_empty() {
        return Ok(Outcome::Done);
    }
    say(&format!("{} of {runs} runs are missing: {}", missing.len(), ranges_text(&missing)));
    Ok(Outcome::Criteria { met: false })
}

/// Every data row of every file; a header line repeated inside a file is skipped, so the
/// shards may be given apart or concatenated.
fn read_all(paths: &[PathBuf]) -> Result<Vec<Record>, Failure> {
    let mut records = Vec::new();
    for path in paths {
        let fail = |e: &dyn std::fmt::Display| Failure::setup(anyhow::anyhow!("{}: {e}", path.display()));
        let text = descent_scenario::read_input(path).map_err(|e| fail(&e))?;
        let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_bytes());
        let header = reader.headers().map_err(|e| fail(&e))?.clone();
        for column in ["run_index", "run_seed", "end_reason"].iter().chain(CAMPAIGN_COLUMNS.iter()) {
            if !header.iter().any(|h| h == *column) {
                return Err(fail(&format!("not a campaign CSV of this version (no `{column}` column)")));
            }
        }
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
            records.push(
                header.iter().zip(record.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect(),
            );
        }
    }
    if records.is_empty() {
        return Err(Failure::setup(anyhow::anyhow!("no runs in the CSVs given")));
    }
    Ok(records)
}

fn cell<'a>(record: &'a Record, column: &str) -> &'a str {
    record.get(column).map_or("", String::as_str)
}

/// The campaign every row belongs to: (scenario argument, seed, planned runs).
fn one_campaign(records: &[Record]) -> Result<(String, u64, u64), Failure> {
    let identity = |r: &Record| CAMPAIGN_COLUMNS.map(|c| cell(r, c).to_string());
    let first = identity(&records[0]);
    if let Some(other) = records.iter().map(identity).find(|i| *i != first) {
        return Err(Failure::setup(anyhow::anyhow!(
            "the rows come from different campaigns: `{}` seed {} of {} runs, and `{}` seed {} of {} runs",
            first[0],
            first[1],
            first[2],
            other[0],
            other[1],
            other[2]
        )));
    }
    let number = |text: &str, what: &str| {
        text.parse::<u64>()
            .map_err(|_| Failure::setup(anyhow::anyhow!("{what} `{text}` is not a whole number")))
    };
    Ok((first[0].clone(), number(&first[1], "campaign_seed")?, number(&first[2], "campaign_runs")?))
}

/// A CSV cell that does not hold what its column needs.
#[derive(Debug, thiserror::Error)]
#[error("`{0}` is not a number")]
struct NotANumber(String);

fn optional(text: &str) -> Result<Option<f64>, NotANumber> {
    if text.is_empty() { Ok(None) } else { number(text).map(Some) }
}

fn number(text: &str) -> Result<f64, NotANumber> {
    text.parse::<f64>().map_err(|_| NotANumber(text.to_string()))
}

/// A CSV row as the campaign's summary keeps a run.
fn row_of(record: &Record) -> Result<RunRow, anyhow::Error> {
    let index_text = cell(record, "run_index");
    let whole = |column: &str| cell(record, column).parse::<u64>();
    let run_index =
        whole("run_index").map_err(|_| anyhow::anyhow!("run_index `{index_text}` is not a whole number"))?;
    let bad = |e: NotANumber| anyhow::anyhow!("run {run_index}: {e}");
    let run_seed =
        whole("run_seed").map_err(|_| anyhow::anyhow!("run {run_index}: run_seed is not a whole number"))?;
    let mut failures = Vec::new();
    for jet in JetId::ALL {
        let fault = match cell(record, &format!("{jet}_failure")) {
            "fail_off" => JetFault::FailedOff,
            "stuck_on" => JetFault::StuckOn,
            _ => continue,
        };
        failures.push((jet, fault, number(cell(record, &format!("{jet}_failure_at_s"))).map_err(bad)?));
    }
    let reason = cell(record, "end_reason");
    let outcome = match RunEnd::from_name(reason) {
        None if reason == "invalid_draw" => Err(InvalidDraw(cell(record, "error").to_string())),
        None => return Err(anyhow::anyhow!("run {run_index}: unknown end_reason `{reason}`")),
        Some(end_reason) => Ok(RowOutcome {
            end_reason,
            criteria_met: cell(record, "criteria_met") == "true",
            end_time_s: number(cell(record, "end_time_s")).map_err(bad)?,
            alpha_end_rad: number(cell(record, "alpha_end_rad")).map_err(bad)?,
            omega_x_end_rad_s: number(cell(record, "omega_x_end_rad_s")).map_err(bad)?,
            alpha_settle_s: optional(cell(record, "alpha_settle_s")).map_err(bad)?,
            omega_x_settle_s: optional(cell(record, "omega_x_settle_s")).map_err(bad)?,
            alpha_first_below_s: optional(cell(record, "alpha_first_below_s")).map_err(bad)?,
            propellant_kg: number(cell(record, "propellant_kg")).map_err(bad)?,
        }),
    };
    Ok(RunRow { run_index, run_seed, failures, outcome })
}

/// The indices of `0..runs` no row has; a repeated or out-of-range index is an error.
fn missing_indices(rows: &[RunRow], runs: u64) -> Result<Vec<u64>, Failure> {
    let mut seen = BTreeSet::new();
    for row in rows {
        if row.run_index >= runs {
            return Err(Failure::setup(anyhow::anyhow!(
                "run {} is outside the campaign's {runs} runs",
                row.run_index
            )));
        }
        if !seen.insert(row.run_index) {
            return Err(Failure::setup(anyhow::anyhow!(
                "run {} appears twice (a shard given twice?)",
                row.run_index
            )));
        }
    }
    Ok((0..runs).filter(|i| !seen.contains(i)).collect())
}

/// `3-7, 12` for [3, 4, 5, 6, 7, 12].
fn ranges_text(indices: &[u64]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        while i + 1 < indices.len() && indices[i + 1] == indices[i] + 1 {
            i += 1;
        }
        parts.push(if indices[i] == start { start.to_string() } else { format!("{start}-{}", indices[i]) });
        i += 1;
    }
    parts.join(", ")
}

/// The campaign's scenario loaded again from its argument (`NAME --set K=V …`), for its name,
/// criteria and dispersions.
fn campaign_id(argument: &str, seed: u64, runs: u64) -> Result<CampaignId, Failure> {
    let mut parts = argument.split(" --set ");
    let scenario_argument = parts.next().unwrap_or_default();
    let sets: Vec<String> = parts.map(str::to_string).collect();
    let scenario = load_scenario(scenario_argument, &sets)?;
    let dispersions = Dispersions::parse(&scenario).map_err(Failure::setup)?;
    Ok(CampaignId {
        name: scenario.config.name.clone(),
        argument: argument.to_string(),
        seed,
        planned_runs: runs,
        dispersed_keys: dispersions.keys.len(),
        jets_with_failures: dispersions.jets.len(),
        limits: Limits {
            alpha_max_rad: scenario.config.criteria.alpha_max_rad,
            omega_x_max_rad_s: scenario.config.criteria.omega_x_max_rad_s,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_indices_read_as_ranges() {
        assert_eq!(ranges_text(&[3, 4, 5, 6, 7, 12]), "3-7, 12");
        assert_eq!(ranges_text(&[0]), "0");
    }
}
