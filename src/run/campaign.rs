//! `descent mc`: Monte Carlo campaigns. Each run's values are drawn from the scenario's
//! `[dispersions]` with a seed derived from the master seed and the run index (never the
//! worker), runs go in parallel (rayon), a progress bar shows runs/s and the ETA, and the
//! result is a pass rate with its 95 % Wilson interval, percentiles, the worst runs and,
//! with `--csv`, one row per run in index order. `--shard I/N` runs one contiguous block
//! of the indices, so shards' CSVs concatenate into the whole campaign.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::{Failure, Outcome, interrupt, say};
use crate::analysis::stats::{Z_95, percentile, wilson_interval};
use crate::control::{JetFault, JetId};
use crate::integrate::ticks;
use crate::record::{Recorder, shortest};
use crate::scenario::Scenario;
use crate::scenario::dispersion::{Dispersions, Draw};
use crate::sim::{Observer, Sim, Summary};

/// `--shard I/N`: the I-th (1-based) of N contiguous blocks of run indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let (i, n) = text.split_once('/').ok_or_else(|| format!("`{text}`: expected I/N, e.g. 2/8"))?;
        let parse = |s: &str| {
            s.trim().parse::<u64>().map_err(|_| format!("`{text}`: expected I/N with whole numbers"))
        };
        let shard = Shard { index: parse(i)?, count: parse(n)? };
        if shard.count == 0 || shard.index == 0 || shard.index > shard.count {
            return Err(format!("`{text}`: need 1 <= I <= N"));
        }
        Ok(shard)
    }
}

impl Shard {
    /// The run indices of this shard out of `runs`.
    pub fn range(&self, runs: u64) -> std::ops::Range<u64> {
        let bound = |k: u64| ((k as u128 * runs as u128) / self.count as u128) as u64;
        bound(self.index - 1)..bound(self.index)
    }
}

/// What a campaign asks for.
#[derive(Clone, Debug)]
pub struct Campaign {
    pub runs: u64,
    pub seed: u64,
    pub jobs: Option<usize>,
    pub shard: Option<Shard>,
    pub csv: Option<std::path::PathBuf>,
    pub record_worst: usize,
    /// Exit 1 when the pass rate (%) is below this.
    pub min_pass_rate: Option<f64>,
    pub quiet: bool,
}

/// One run of a campaign.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub draw: Draw,
    /// None when the draw gave an invalid scenario (the error says why).
    pub summary: Option<Summary>,
    pub error: Option<String>,
}

impl RunResult {
    pub fn passed(&self) -> bool {
        self.summary.as_ref().is_some_and(|s| s.criteria_met)
    }

    /// How far past the criteria the run ended: the larger of |α|/α_max and |ω_x|/ω_max
    /// (infinite for a run that failed or did not reach the parachute).
    pub fn badness(&self, scenario: &Scenario) -> f64 {
        let Some(s) = &self.summary else { return f64::INFINITY };
        if s.end_reason != "parachute" {
            return f64::INFINITY;
        }
        let c = &scenario.criteria;
        let ratio = |value: f64, limit: f64| if limit > 0.0 { value.abs() / limit } else { value.abs() };
        ratio(s.alpha_end_rad, c.alpha_max_rad).max(ratio(s.omega_x_end_rad_s, c.omega_x_max_rad_s))
    }
}

/// The scenario of run `index` (what `descent sim --run-index K --seed S` flies).
pub fn run_scenario(
    base: &Scenario,
    dispersions: &Dispersions,
    seed: u64,
    index: u64,
) -> Result<(Draw, Scenario), String> {
    let draw = dispersions.draw(seed, index)?;
    let scenario = draw.apply(base).map_err(|e| e.to_string())?;
    Ok((draw, scenario))
}

/// Flies one run to its end (or until an interrupt), headless and unrecorded unless an
/// observer is given.
pub fn fly(scenario: Scenario, observer: &mut dyn Observer) -> Summary {
    let mut sim = Sim::new(scenario);
    let chunk_ns = ticks(1.0);
    while sim.is_running() {
        let target = sim.t_ns().saturating_add(chunk_ns);
        sim.advance_to(target, observer);
        if interrupt::requested() {
            sim.interrupt(observer);
        }
    }
    sim.summary()
}

fn run_one(base: &Scenario, dispersions: &Dispersions, seed: u64, index: u64) -> RunResult {
    match run_scenario(base, dispersions, seed, index) {
        Ok((draw, scenario)) => RunResult { draw, summary: Some(fly(scenario, &mut ())), error: None },
        Err(error) => {
            let draw = dispersions.draw(seed, index).unwrap_or(Draw {
                run_index: index,
                seed: crate::scenario::dispersion::run_seed(seed, index),
                values: Vec::new(),
                failures: Vec::new(),
            });
            RunResult { draw, summary: None, error: Some(error) }
        }
    }
}

pub fn run(base: Scenario, campaign: &Campaign) -> Result<Outcome, Failure> {
    let dispersions = Dispersions::parse(&base).map_err(Failure::setup)?;
    if dispersions.is_empty() && !campaign.quiet {
        say(&format!("{} has no [dispersions]: every run is the nominal flight", base.name));
    }
    if campaign.runs == 0 {
        return Err(Failure::setup(anyhow::anyhow!("--runs must be at least 1")));
    }
    let range = campaign.shard.map_or(0..campaign.runs, |s| s.range(campaign.runs));
    let mut csv = match &campaign.csv {
        Some(path) => Some(CsvOut::create(path, &dispersions).map_err(Failure::setup)?),
        None => None,
    };
    interrupt::install();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(campaign.jobs.unwrap_or(0))
        .build()
        .map_err(|e| Failure::setup(anyhow::anyhow!("cannot start the worker threads: {e}")))?;
    let progress = progress_bar(range.end - range.start, campaign.quiet);
    let started = std::time::Instant::now();
    let results: Vec<RunResult> = pool.install(|| {
        range
            .clone()
            .into_par_iter()
            .filter_map(|index| {
                if interrupt::requested() {
                    return None;
                }
                let result = run_one(&base, &dispersions, campaign.seed, index);
                let interrupted = result.summary.as_ref().is_some_and(|s| s.end_reason == "interrupted");
                progress.inc(1);
                (!interrupted).then_some(result)
            })
            .collect()
    });
    progress.finish_and_clear();
    let elapsed_s = started.elapsed().as_secs_f64();
    let interrupted = interrupt::requested();

    if let Some(csv) = &mut csv {
        for result in &results {
            csv.row(result).map_err(Failure::running)?;
        }
        csv.finish().map_err(Failure::running)?;
    }
    let jobs = pool.current_num_threads();
    if !campaign.quiet {
        let planned = range.end - range.start;
        super::print(&report(&base, &dispersions, campaign, &results, planned, jobs, elapsed_s))?;
    }
    if campaign.record_worst > 0 && !interrupted {
        record_worst(&base, &dispersions, campaign, &results)?;
    }
    if interrupted {
        if !campaign.quiet {
            say(&format!("interrupted: {} finished runs kept", results.len()));
        }
        return Ok(Outcome::Interrupted);
    }
    match campaign.min_pass_rate {
        Some(minimum) => {
            let passed = results.iter().filter(|r| r.passed()).count() as f64;
            let rate = 100.0 * passed / results.len().max(1) as f64;
            Ok(Outcome::Criteria { met: rate >= minimum })
        }
        None => Ok(Outcome::Done),
    }
}

fn progress_bar(runs: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(runs);
    let style = ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {per_sec}, ETA {eta}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// The campaign's summary table.
pub fn report(
    base: &Scenario,
    dispersions: &Dispersions,
    campaign: &Campaign,
    results: &[RunResult],
    planned: u64,
    jobs: usize,
    elapsed_s: f64,
) -> String {
    let mut out = String::new();
    let n = results.len() as u64;
    let shard = campaign.shard.map_or(String::new(), |s| format!(", shard {}/{}", s.index, s.count));
    let _ = writeln!(
        out,
        "campaign {}: {n} of {planned} runs (seed {}{shard}), {} dispersed keys, {} jets with failure chances",
        base.name,
        campaign.seed,
        dispersions.keys.len(),
        dispersions.jets.len()
    );
    let _ =
        writeln!(out, "  {jobs} jobs, {elapsed_s:.2} s wall, {:.1} runs/s", n as f64 / elapsed_s.max(1e-9));
    let passed = results.iter().filter(|r| r.passed()).count() as u64;
    let (lo, hi) = wilson_interval(passed, n, Z_95);
    let rate = if n > 0 { 100.0 * passed as f64 / n as f64 } else { 0.0 };
    let _ = writeln!(
        out,
        "  pass rate {rate:.1} % ({passed} of {n}), 95 % Wilson interval [{:.1} %, {:.1} %]",
        100.0 * lo,
        100.0 * hi
    );
    let mut reasons = std::collections::BTreeMap::<String, u64>::new();
    for r in results {
        let reason = r.summary.as_ref().map_or("invalid draw".to_string(), |s| s.end_reason.clone());
        *reasons.entry(reason).or_default() += 1;
    }
    let reasons: Vec<String> = reasons.iter().map(|(k, v)| format!("{k} {v}")).collect();
    let _ = writeln!(out, "  end reasons: {}", reasons.join(", "));
    let _ = writeln!(out, "  {:<26} {:>11} {:>11} {:>11} {:>11}  of", "", "p5", "p50", "p95", "max");
    let column = |name: &str, pick: &dyn Fn(&Summary) -> Option<f64>| -> String {
        let mut values: Vec<f64> = results.iter().filter_map(|r| r.summary.as_ref().and_then(pick)).collect();
        values.sort_by(f64::total_cmp);
        let p = |q: f64| percentile(&values, q).map_or("-".to_string(), |v| format!("{v:.4e}"));
        let max = values.last().map_or("-".to_string(), |v| format!("{v:.4e}"));
        format!("  {name:<26} {:>11} {:>11} {:>11} {max:>11}  {}\n", p(0.05), p(0.5), p(0.95), values.len())
    };
    let at_deploy = |s: &Summary| s.end_reason == "parachute";
    out += &column("|alpha| at deploy (rad)", &|s| at_deploy(s).then_some(s.alpha_end_rad.abs()));
    out += &column("|omega_x| at deploy (rad/s)", &|s| at_deploy(s).then_some(s.omega_x_end_rad_s.abs()));
    out += &column("alpha settle time (s)", &|s| s.alpha_settle_s);
    out += &column("omega_x settle time (s)", &|s| s.omega_x_settle_s);
    out += &column("alpha first below (s)", &|s| s.alpha_first_below_s);
    out += &column("propellant (kg)", &|s| Some(s.propellant_kg));
    let mut worst: Vec<&RunResult> = results.iter().collect();
    worst.sort_by(|a, b| {
        b.badness(base).total_cmp(&a.badness(base)).then(a.draw.run_index.cmp(&b.draw.run_index))
    });
    let _ = writeln!(out, "  worst runs (largest of |alpha|/alpha_max, |omega_x|/omega_max at the end):");
    for r in worst.iter().take(5) {
        let what = match (&r.summary, &r.error) {
            (Some(s), _) => format!(
                "{} at {:.1} s, |alpha| {:.4}, |omega_x| {:.4}, {}",
                s.end_reason,
                s.end_time_s,
                s.alpha_end_rad.abs(),
                s.omega_x_end_rad_s.abs(),
                if s.criteria_met { "met" } else { "NOT met" }
            ),
            (None, Some(e)) => format!("invalid draw: {e}"),
            (None, None) => String::new(),
        };
        let failures: Vec<String> = r
            .draw
            .failures
            .iter()
            .map(|(jet, fault, at)| format!("{jet} {} at {at:.1} s", fault.name()))
            .collect();
        let failures =
            if failures.is_empty() { String::new() } else { format!(" [{}]", failures.join(", ")) };
        let _ = writeln!(
            out,
            "    run {:>6} (run seed {:#018x}): {what}{failures}",
            r.draw.run_index, r.draw.seed
        );
    }
    if let Some(first) = worst.first() {
        let _ = writeln!(
            out,
            "  reproduce a run alone: descent sim {} --seed {} --run-index {}",
            scenario_argument(base),
            campaign.seed,
            first.draw.run_index
        );
    }
    out
}

fn scenario_argument(base: &Scenario) -> String {
    match &base.source.origin {
        crate::scenario::Origin::Builtin(name) => name.to_string(),
        crate::scenario::Origin::File(path) => path.display().to_string(),
    }
}

/// Re-flies the worst runs with a recording each (the results are bit-identical).
fn record_worst(
    base: &Scenario,
    dispersions: &Dispersions,
    campaign: &Campaign,
    results: &[RunResult],
) -> Result<(), Failure> {
    let mut worst: Vec<&RunResult> = results.iter().filter(|r| r.summary.is_some()).collect();
    worst.sort_by(|a, b| {
        b.badness(base).total_cmp(&a.badness(base)).then(a.draw.run_index.cmp(&b.draw.run_index))
    });
    for r in worst.into_iter().take(campaign.record_worst) {
        let (_, scenario) = run_scenario(base, dispersions, campaign.seed, r.draw.run_index)
            .map_err(|e| Failure::running(anyhow::anyhow!(e)))?;
        let name = format!("{}-run{}", base.name, r.draw.run_index);
        let path = super::output::default_recording_path(&name, Path::new(super::output::RECORDINGS_FOLDER));
        record_one(scenario, &path)?;
        if !campaign.quiet {
            say(&format!("recorded run {} to {}", r.draw.run_index, path.display()));
        }
    }
    Ok(())
}

#[cfg(feature = "rerun")]
fn record_one(scenario: Scenario, path: &Path) -> Result<(), Failure> {
    use crate::record::rerun::{RerunRecorder, RerunTarget};
    let target = RerunTarget { path: Some(path.to_path_buf()), connect_url: None };
    let mut recorder = RerunRecorder::start(&scenario, &target).map_err(Failure::setup)?;
    let summary = fly(scenario, &mut recorder);
    recorder.finish(&summary).map_err(|e| Failure::running(anyhow::Error::new(e)))
}

#[cfg(not(feature = "rerun"))]
fn record_one(_scenario: Scenario, _path: &Path) -> Result<(), Failure> {
    Err(Failure::setup(anyhow::anyhow!("this build has no Rerun support (feature `rerun`)")))
}

/// The per-run CSV: index, seed, every dispersed value, the jet failures, the outcomes.
struct CsvOut {
    out: std::io::BufWriter<std::fs::File>,
    jets: Vec<JetId>,
}

const OUTCOMES: [&str; 18] = [
    "end_reason",
    "criteria_met",
    "end_time_s",
    "end_altitude_m",
    "alpha_end_rad",
    "omega_x_end_rad_s",
    "alpha_first_below_s",
    "omega_x_first_below_s",
    "alpha_settle_s",
    "omega_x_settle_s",
    "mach_end",
    "dynamic_pressure_end_pa",
    "peak_dynamic_pressure_pa",
    "peak_k_alpha",
    "propellant_kg",
    "pulses",
    "steps",
    "error",
];

impl CsvOut {
    fn create(path: &Path, dispersions: &Dispersions) -> anyhow::Result<Self> {
        let mut out = crate::record::create_file(path)
            .with_context(|| format!("cannot write CSV to {}", path.display()))?;
        let jets: Vec<JetId> = dispersions.jets.keys().copied().collect();
        let mut header: Vec<String> = vec!["run_index".into(), "run_seed".into()];
        header.extend(dispersions.keys.keys().cloned());
        for jet in &jets {
            header.push(format!("{jet}_failure"));
            header.push(format!("{jet}_failure_at_s"));
        }
        header.extend(OUTCOMES.iter().map(|s| s.to_string()));
        writeln!(out, "{}", header.join(","))?;
        Ok(Self { out, jets })
    }

    fn row(&mut self, r: &RunResult) -> anyhow::Result<()> {
        let opt = |v: Option<f64>| v.map_or(String::new(), shortest);
        let mut fields: Vec<String> = vec![r.draw.run_index.to_string(), r.draw.seed.to_string()];
        fields.extend(r.draw.values.iter().map(|(_, v)| shortest(*v)));
        for jet in &self.jets {
            match r.draw.failures.iter().find(|(j, _, _)| j == jet) {
                Some((_, fault, at)) => {
                    let name = if *fault == JetFault::StuckOn { "stuck_on" } else { "fail_off" };
                    fields.push(name.into());
                    fields.push(shortest(*at));
                }
                None => {
                    fields.push("none".into());
                    fields.push(String::new());
                }
            }
        }
        match &r.summary {
            Some(s) => fields.extend([
                s.end_reason.clone(),
                s.criteria_met.to_string(),
                shortest(s.end_time_s),
                shortest(s.end_altitude_m),
                shortest(s.alpha_end_rad),
                shortest(s.omega_x_end_rad_s),
                opt(s.alpha_first_below_s),
                opt(s.omega_x_first_below_s),
                opt(s.alpha_settle_s),
                opt(s.omega_x_settle_s),
                shortest(s.mach_end),
                shortest(s.dynamic_pressure_end_pa),
                shortest(s.peak_dynamic_pressure_pa),
                shortest(s.peak_k_alpha),
                shortest(s.propellant_kg),
                s.pulses.values().sum::<u64>().to_string(),
                s.steps.to_string(),
                csv_text(s.error.as_deref().unwrap_or("")),
            ]),
            None => {
                fields.push("invalid_draw".into());
                fields.push("false".into());
                fields.extend(std::iter::repeat_n(String::new(), OUTCOMES.len() - 3));
                fields.push(csv_text(r.error.as_deref().unwrap_or("")));
            }
        }
        writeln!(self.out, "{}", fields.join(","))?;
        Ok(())
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        self.out.flush().context("writing the CSV")
    }
}

/// A CSV field: quoted when it holds a comma, quote or newline.
fn csv_text(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_the_runs_in_contiguous_blocks() {
        for runs in [0_u64, 1, 7, 10, 1000] {
            for count in [1_u64, 2, 3, 8] {
                let mut next = 0;
                for index in 1..=count {
                    let range = Shard { index, count }.range(runs);
                    assert_eq!(range.start, next);
                    next = range.end;
                }
                assert_eq!(next, runs);
            }
        }
    }

    #[test]
    fn shard_specs_are_checked() {
        assert_eq!("2/8".parse::<Shard>(), Ok(Shard { index: 2, count: 8 }));
        for bad in ["0/8", "9/8", "2", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn csv_text_quotes_when_needed() {
        assert_eq!(csv_text("plain"), "plain");
        assert_eq!(csv_text("a, \"b\""), "\"a, \"\"b\"\"\"");
    }
}
