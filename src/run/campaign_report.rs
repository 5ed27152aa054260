//! The summary of a campaign from its per-run rows: the pass rate with its 95 % Wilson
//! interval, the end reasons, percentiles, the worst runs each with the command that flies
//! it in the console, and the command that flies the worst alone headless. `descent mc` (from the runs it flew) and `descent summarize` (from CSVs)
//! print it through the same functions, so their lines are the same.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use descent_core::analysis::stats::{Z_95, percentile, wilson_interval};
use descent_core::control::{JetFault, JetId};
use descent_core::sim::RunEnd;

/// What a run ended with, as the campaign keeps it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RowOutcome {
    pub end_reason: RunEnd,
    pub criteria_met: bool,
    pub end_time_s: f64,
    pub alpha_end_rad: f64,
    pub omega_x_end_rad_s: f64,
    pub alpha_settle_s: Option<f64>,
    pub omega_x_settle_s: Option<f64>,
    pub alpha_first_below_s: Option<f64>,
    pub propellant_kg: f64,
}

/// Why a run has no outcome: its draw gave no valid scenario.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[error("{0}")]
pub struct InvalidDraw(pub String);

/// One run of a campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRow {
    pub run_index: u64,
    pub run_seed: u64,
    pub failures: Vec<(JetId, JetFault, f64)>,
    /// The outcome, or why the run has none (its draw was invalid).
    pub outcome: Result<RowOutcome, InvalidDraw>,
}

impl RunRow {
    pub fn passed(&self) -> bool {
        self.outcome.as_ref().is_ok_and(|o| o.criteria_met)
    }

    /// How far past the criteria the run ended: the larger of |α|/α_max and |ω_x|/ω_max
    /// (infinite for a run without an outcome or that did not reach the parachute).
    pub fn badness(&self, limits: Limits) -> f64 {
        let Ok(o) = &self.outcome else { return f64::INFINITY };
        if o.end_reason != RunEnd::PARACHUTE {
            return f64::INFINITY;
        }
        let ratio = |value: f64, limit: f64| if limit > 0.0 { value.abs() / limit } else { value.abs() };
        ratio(o.alpha_end_rad, limits.alpha_max_rad).max(ratio(o.omega_x_end_rad_s, limits.omega_x_max_rad_s))
    }
}

/// The deploy criteria the worst runs are ranked against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub alpha_max_rad: f64,
    pub omega_x_max_rad_s: f64,
}

/// What identifies a campaign in its summary.
#[derive(Clone, Debug)]
pub struct CampaignId {
    /// The scenario's name.
    pub name: String,
    /// The scenario argument with its `--set`s, as `descent sim` takes it.
    pub argument: String,
    pub seed: u64,
    pub planned_runs: u64,
    pub dispersed_keys: usize,
    pub jets_with_failures: usize,
    pub limits: Limits,
}

/// The columns of every campaign CSV row that say which campaign it is.
pub const CAMPAIGN_COLUMNS: [&str; 9] = [
    "campaign_scenario",
    "campaign_seed",
    "campaign_runs",
    "campaign_scenario_hash",
    "campaign_name",
    "campaign_alpha_max_rad",
    "campaign_omega_x_max_rad_s",
    "campaign_dispersed_keys",
    "campaign_jets_with_failures",
];

/// The cells of [`CAMPAIGN_COLUMNS`] for a campaign and its scenario's content hash.
pub fn identity_cells(id: &CampaignId, scenario_hash: &str) -> [String; CAMPAIGN_COLUMNS.len()] {
    [
        id.argument.clone(),
        id.seed.to_string(),
        id.planned_runs.to_string(),
        scenario_hash.to_string(),
        id.name.clone(),
        descent_record::shortest(id.limits.alpha_max_rad),
        descent_record::shortest(id.limits.omega_x_max_rad_s),
        id.dispersed_keys.to_string(),
        id.jets_with_failures.to_string(),
    ]
}

/// A CSV that is not a campaign's of this version, or a cell of its identity that is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct NotACampaignCsv(pub String);

/// The campaign [`identity_cells`] wrote (the content hash is only compared).
pub fn id_of_cells(cells: &[String; CAMPAIGN_COLUMNS.len()]) -> Result<CampaignId, NotACampaignCsv> {
    let bad = |at: usize, what: &str| {
        NotACampaignCsv(format!("{} `{}` is not {what}", CAMPAIGN_COLUMNS[at], cells[at]))
    };
    let whole = |at: usize| cells[at].parse::<u64>().map_err(|_| bad(at, "a whole number"));
    let limit = |at: usize| match cells[at].parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(bad(at, "a finite number >= 0")),
    };
    let count = |at: usize| whole(at).and_then(|n| usize::try_from(n).map_err(|_| bad(at, "a count")));
    Ok(CampaignId {
        argument: cells[0].clone(),
        seed: whole(1)?,
        planned_runs: whole(2)?,
        name: cells[4].clone(),
        limits: Limits { alpha_max_rad: limit(5)?, omega_x_max_rad_s: limit(6)? },
        dispersed_keys: count(7)?,
        jets_with_failures: count(8)?,
    })
}

/// The first line: which campaign, how many of its runs.
pub fn header(id: &CampaignId, runs: usize, shard: &str) -> String {
    format!(
        "campaign {}: {runs} of {} runs (seed {}{shard}), {} dispersed keys, {} jets with failure chances\n",
        id.name, id.planned_runs, id.seed, id.dispersed_keys, id.jets_with_failures
    )
}

/// The runs the summary lists as the worst.
const WORST_LISTED: usize = 5;

/// The [`WORST_LISTED`] worst runs, worst first (ties by run index). Each run's badness is
/// computed once, and only the listed ones are sorted: a million rows take no full sort.
fn worst_first(rows: &[RunRow], limits: Limits) -> Vec<&RunRow> {
    let order =
        |a: &(f64, &RunRow), b: &(f64, &RunRow)| b.0.total_cmp(&a.0).then(a.1.run_index.cmp(&b.1.run_index));
    let mut ranked: Vec<(f64, &RunRow)> = rows.iter().map(|r| (r.badness(limits), r)).collect();
    if ranked.len() > WORST_LISTED {
        ranked.select_nth_unstable_by(WORST_LISTED, order);
        ranked.truncate(WORST_LISTED);
    }
    ranked.sort_by(order);
    ranked.into_iter().map(|(_, r)| r).collect()
}

/// The quantities the percentile table lists, and how each is read from an outcome.
type Pick = fn(&RowOutcome) -> Option<f64>;
const COLUMNS: [(&str, Pick); 6] = [
    ("|alpha| at deploy (rad)", |o| (o.end_reason == RunEnd::PARACHUTE).then_some(o.alpha_end_rad.abs())),
    ("|omega_x| at deploy (rad/s)", |o| {
        (o.end_reason == RunEnd::PARACHUTE).then_some(o.omega_x_end_rad_s.abs())
    }),
    ("alpha settle time (s)", |o| o.alpha_settle_s),
    ("omega_x settle time (s)", |o| o.omega_x_settle_s),
    ("alpha first below (s)", |o| o.alpha_first_below_s),
    ("propellant (kg)", |o| Some(o.propellant_kg)),
];

fn sorted_values(rows: &[RunRow], pick: Pick) -> Vec<f64> {
    let mut values: Vec<f64> = rows.iter().filter_map(|r| r.outcome.as_ref().ok().and_then(pick)).collect();
    // Unstable is enough: values that compare equal under total_cmp are the same bits.
    values.sort_unstable_by(f64::total_cmp);
    values
}

fn end_reasons(rows: &[RunRow]) -> BTreeMap<String, u64> {
    let mut reasons = BTreeMap::<String, u64>::new();
    for r in rows {
        let reason = r.outcome.as_ref().map_or("invalid draw".to_string(), |o| o.end_reason.to_string());
        *reasons.entry(reason).or_default() += 1;
    }
    reasons
}

fn failures_text(failures: &[(JetId, JetFault, f64)]) -> String {
    let list: Vec<String> =
        failures.iter().map(|(jet, fault, at)| format!("{jet} {} at {at:.1} s", fault.name())).collect();
    if list.is_empty() { String::new() } else { format!(" [{}]", list.join(", ")) }
}

/// Everything after the header (and `mc`'s jobs line): pass rate, end reasons,
/// percentiles, worst runs, the reproduce command.
pub fn body(id: &CampaignId, rows: &[RunRow]) -> String {
    let mut out = String::new();
    let n = rows.len() as u64;
    let passed = rows.iter().filter(|r| r.passed()).count() as u64;
    let (lo, hi) = wilson_interval(passed, n, Z_95);
    let rate = if n > 0 { 100.0 * passed as f64 / n as f64 } else { 0.0 };
    let _ = writeln!(
        out,
        "  pass rate {rate:.1} % ({passed} of {n}), 95 % Wilson interval [{:.1} %, {:.1} %]",
        100.0 * lo,
        100.0 * hi
    );
    let reasons: Vec<String> = end_reasons(rows).iter().map(|(k, v)| format!("{k} {v}")).collect();
    let _ = writeln!(out, "  end reasons: {}", reasons.join(", "));
    let _ = writeln!(out, "  {:<26} {:>11} {:>11} {:>11} {:>11}  of", "", "p5", "p50", "p95", "max");
    for (name, pick) in COLUMNS {
        let values = sorted_values(rows, pick);
        let p = |q: f64| percentile(&values, q).map_or("-".to_string(), |v| format!("{v:.4e}"));
        let max = values.last().map_or("-".to_string(), |v| format!("{v:.4e}"));
        let _ = writeln!(
            out,
            "  {name:<26} {:>11} {:>11} {:>11} {max:>11}  {}",
            p(0.05),
            p(0.5),
            p(0.95),
            values.len()
        );
    }
    let worst = worst_first(rows, id.limits);
    let _ = writeln!(out, "  worst runs (largest of |alpha|/alpha_max, |omega_x|/omega_max at the end):");
    for r in &worst {
        let what = match &r.outcome {
            Ok(o) => format!(
                "{} at {:.1} s, |alpha| {:.4}, |omega_x| {:.4}, {}",
                o.end_reason,
                o.end_time_s,
                o.alpha_end_rad.abs(),
                o.omega_x_end_rad_s.abs(),
                if o.criteria_met { "met" } else { "NOT met" }
            ),
            Err(e) => format!("invalid draw: {e}"),
        };
        let failures = failures_text(&r.failures);
        let _ = writeln!(out, "    run {:>6} (run seed {:#018x}): {what}{failures}", r.run_index, r.run_seed);
        let _ = writeln!(out, "      fly it in the console: {}", console_command(id, r.run_index));
    }
    if let Some(first) = worst.first() {
        let _ = writeln!(out, "  reproduce a run alone: {}", reproduce_command(id, first.run_index));
    }
    out
}

/// `descent run ARG --seed S --run-index K`: the same case in the console, drawn values and
/// jet faults included (add `--drill` to keep the faults hidden until they happen).
pub fn console_command(id: &CampaignId, run_index: u64) -> String {
    format!("descent run {} --seed {} --run-index {run_index}", id.argument, id.seed)
}

/// `descent sim ARG --seed S --run-index K`.
pub fn reproduce_command(id: &CampaignId, run_index: u64) -> String {
    format!("descent sim {} --seed {} --run-index {run_index}", id.argument, id.seed)
}

/// The same summary as one JSON object.
pub fn json(id: &CampaignId, rows: &[RunRow], missing: &[(u64, u64)]) -> serde_json::Value {
    let n = rows.len() as u64;
    let passed = rows.iter().filter(|r| r.passed()).count() as u64;
    let (lo, hi) = wilson_interval(passed, n, Z_95);
    let percentiles: serde_json::Map<String, serde_json::Value> = COLUMNS
        .iter()
        .map(|(name, pick)| {
            let values = sorted_values(rows, *pick);
            let p = |q: f64| percentile(&values, q);
            let entry = serde_json::json!({
                "p5": p(0.05), "p50": p(0.5), "p95": p(0.95), "max": values.last(), "count": values.len()
            });
            (name.to_string(), entry)
        })
        .collect();
    let worst: Vec<serde_json::Value> = worst_first(rows, id.limits)
        .into_iter()
        .map(|r| {
            let failures: Vec<serde_json::Value> = r
                .failures
                .iter()
                .map(|(jet, fault, at)| serde_json::json!({"jet": jet.name(), "fault": fault.name(), "at_s": at}))
                .collect();
            serde_json::json!({
                "run_index": r.run_index,
                "run_seed": r.run_seed,
                "outcome": r.outcome.as_ref().ok(),
                "error": r.outcome.as_ref().err(),
                "failures": failures,
                "reproduce": reproduce_command(id, r.run_index),
                "console": console_command(id, r.run_index),
            })
        })
        .collect();
    serde_json::json!({
        "campaign": id.name,
        "scenario": id.argument,
        "seed": id.seed,
        "runs_planned": id.planned_runs,
        "runs": n,
        "missing_runs": missing.iter().map(|(first, last)| last - first + 1).sum::<u64>(),
        "missing_run_ranges": missing,
        "passed": passed,
        "pass_rate_percent": if n > 0 { 100.0 * passed as f64 / n as f64 } else { 0.0 },
        "wilson_95_percent": [100.0 * lo, 100.0 * hi],
        "end_reasons": end_reasons(rows),
        "percentiles": percentiles,
        "worst_runs": worst,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(run_index: u64, alpha_end_rad: f64) -> RunRow {
        let outcome = RowOutcome {
            end_reason: RunEnd::PARACHUTE,
            criteria_met: alpha_end_rad < 0.1,
            end_time_s: 150.0,
            alpha_end_rad,
            omega_x_end_rad_s: 0.0,
            alpha_settle_s: None,
            omega_x_settle_s: None,
            alpha_first_below_s: None,
            propellant_kg: 0.1,
        };
        RunRow { run_index, run_seed: 0, failures: Vec::new(), outcome: Ok(outcome) }
    }

    #[test]
    fn the_worst_runs_are_the_five_largest_with_ties_by_run_index() {
        let limits = Limits { alpha_max_rad: 0.1, omega_x_max_rad_s: 0.1 };
        // Indices 0..40 with three levels of badness; the ties must come out by index.
        let rows: Vec<RunRow> = (0..40).rev().map(|i| run(i, [0.05, 0.3, 0.2][(i % 3) as usize])).collect();
        let worst: Vec<u64> = worst_first(&rows, limits).iter().map(|r| r.run_index).collect();
        assert_eq!(worst, [1, 4, 7, 10, 13]);
        let few: Vec<u64> = worst_first(&rows[..3], limits).iter().map(|r| r.run_index).collect();
        assert_eq!(few, [37, 38, 39], "fewer rows than listed: all, worst first");
    }
}
