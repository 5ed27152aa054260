//! `descent mc`: Monte Carlo campaigns. Each run's values are drawn from the scenario's
//! `[dispersions]` with a seed derived from the master seed and the run index (never the
//! worker), runs go in parallel (rayon), a progress bar shows runs/s and the ETA, and the
//! result is a pass rate with its 95 % Wilson interval, percentiles, the worst runs and,
//! with `--csv`, one row per run in index order. `--shard I/N` runs one contiguous block
//! of the indices, so shards' CSVs concatenate into the whole campaign.

use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use super::campaign_report::{self, CampaignId, InvalidDraw, Limits, RowOutcome, RunRow};
use super::envelope::{self, Envelope, Grid, Trace, Tracer};
use super::ordered;
use super::tables::RowsOut;
use crate::session::law::{LawError, LawHandle, LawOptions, LawUnavailable, WorkerLaws};
use crate::session::options::TablePaths;
use crate::session::options::{CampaignOptions, RunIndices};
use crate::session::outputs::{RECORDINGS_FOLDER, default_recording_path};
use crate::session::{Failure, Finished, Flight, Interrupt, Outcome, interrupt, print, say};
use descent_core::control::{JetFault, JetId};
use descent_core::sim::{EndReason, RunEnd, Summary};
use descent_record::{ColumnKind, Recorder, shortest};
use descent_scenario::Scenario;
use descent_scenario::dispersion::{DispersionError, Dispersions, Draw};

/// One run of a campaign.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub draw: Draw,
    /// None when the draw gave an invalid scenario (the error says why).
    pub summary: Option<Summary>,
    pub error: Option<String>,
    /// |α| and ω_x on the envelope's grid, when the campaign records its envelope.
    pub trace: Option<Trace>,
}

impl RunResult {
    pub fn passed(&self) -> bool {
        self.summary.as_ref().is_some_and(|s| s.criteria_met)
    }

    /// The run as the campaign's summary keeps it.
    pub fn row(&self) -> RunRow {
        let outcome = match (&self.summary, &self.error) {
            (Some(s), _) => Ok(RowOutcome {
                end_reason: s.end_reason,
                criteria_met: s.criteria_met,
                end_time_s: s.end_time_s,
                alpha_end_rad: s.alpha_end_rad,
                omega_x_end_rad_s: s.omega_x_end_rad_s,
                alpha_settle_s: s.alpha_settle_s,
                omega_x_settle_s: s.omega_x_settle_s,
                alpha_first_below_s: s.alpha_first_below_s,
                propellant_kg: s.propellant_kg,
            }),
            (None, error) => Err(InvalidDraw(error.clone().unwrap_or_default())),
        };
        RunRow {
            run_index: self.draw.run_index,
            run_seed: self.draw.seed,
            failures: self.draw.failures.clone(),
            outcome,
        }
    }
}

/// Why a campaign run (or a sweep's point) was not flown: no valid scenario, or no law.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error(transparent)]
    NoLaw(#[from] LawUnavailable),
    #[error(transparent)]
    Law(#[from] LawError),
}

impl From<descent_scenario::ScenarioError> for RunError {
    fn from(error: descent_scenario::ScenarioError) -> Self {
        Self::Case(CaseError::Scenario(error))
    }
}

/// Why a campaign run has no valid scenario.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error(transparent)]
    Draw(#[from] DispersionError),
    #[error(transparent)]
    Scenario(#[from] descent_scenario::ScenarioError),
}

/// The scenario of run `index` (what `descent sim --run-index K --seed S` flies).
pub fn run_scenario(
    base: &Scenario,
    dispersions: &Dispersions,
    seed: u64,
    index: u64,
) -> Result<(Draw, Scenario), CaseError> {
    let draw = dispersions.draw(seed, index)?;
    let scenario = draw.apply(base)?;
    Ok((draw, scenario))
}

/// Flies one run to its end (or until an interrupt), headless, writing to `recorders`, with
/// the external law `law` if it has one (reset for this run).
pub fn fly(
    scenario: Scenario,
    recorders: Vec<Box<dyn Recorder>>,
    interrupt: &Interrupt,
    law: Option<LawHandle>,
) -> Result<Finished, LawError> {
    let mut flight = Flight::new(scenario, (), recorders);
    if let Some(law) = law {
        flight = flight.with_law(law)?;
    }
    // No journal is replayed, so advancing cannot fail.
    let _no_journal = flight.run_to_end(interrupt);
    Ok(flight.finish())
}

fn run_one(
    base: &Scenario,
    dispersions: &Dispersions,
    seed: u64,
    index: u64,
    laws: &WorkerLaws,
    grid: Option<Grid>,
) -> RunResult {
    let tracer = grid.map(Tracer::new);
    let flown =
        run_scenario(base, dispersions, seed, index).map_err(RunError::from).and_then(|(draw, scenario)| {
            let (recorders, trace) = match tracer {
                Some((tracer, trace)) => (vec![Box::new(tracer) as Box<dyn Recorder>], Some(trace)),
                None => (Vec::new(), None),
            };
            let finished = fly(scenario, recorders, &Interrupt::signals(), laws.get()?)?;
            Ok::<_, RunError>((draw, finished.summary, trace.map(|t| envelope::take(&t))))
        });
    match flown {
        Ok((draw, summary, trace)) => RunResult { draw, summary: Some(summary), error: None, trace },
        Err(error) => {
            let draw = dispersions.draw(seed, index).unwrap_or(Draw {
                run_index: index,
                master_seed: seed,
                seed: descent_scenario::dispersion::run_seed(seed, index),
                values: Vec::new(),
                failures: Vec::new(),
            });
            RunResult { draw, summary: None, error: Some(error.to_string()), trace: None }
        }
    }
}

pub fn run(base: Scenario, campaign: &CampaignOptions, law: &LawOptions) -> Result<Outcome, Failure> {
    let dispersions = Dispersions::parse(&base).map_err(Failure::setup)?;
    if dispersions.is_empty() && !campaign.quiet {
        say(&format!("{} has no [dispersions]: every run is the nominal flight", base.config.name));
    }
    crate::session::options::check_pass_rate(campaign.min_pass_rate).map_err(Failure::setup)?;
    if campaign.runs == 0 {
        return Err(Failure::setup(anyhow::anyhow!("--runs must be at least 1")));
    }
    let indices = flown_indices(campaign).map_err(Failure::setup)?;
    let mut outputs = campaign.tables.flagged();
    outputs.extend(campaign.record_envelope.as_deref().map(|p| ("--record-envelope", p)));
    crate::session::outputs::refuse_overwriting(&base, &[], &outputs)?;
    if let Some(path) = &campaign.record_envelope {
        if cfg!(not(feature = "rerun")) {
            return Err(Failure::setup(anyhow::anyhow!(
                "--record-envelope: this build has no Rerun support (feature `rerun`)"
            )));
        }
        // The envelope is written at the end: a path that cannot be is refused before.
        crate::session::outputs::probe_writable(path)
            .with_context(|| format!("cannot write the envelope to {}", path.display()))
            .map_err(Failure::setup)?;
    }
    let table = {
        let id = campaign_id(&base, &dispersions, campaign);
        let external = base.config.control.mode == descent_core::control::ControlMode::External;
        let hash = base.content_hash();
        let metadata = metadata(&base, campaign, &hash);
        RunTable::create(&campaign.tables, &dispersions, &id, &metadata, &hash, external)
            .map_err(Failure::setup)?
    };
    interrupt::install();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(crate::session::options::worker_threads(campaign.jobs).map_err(Failure::setup)?)
        .build()
        .map_err(|e| Failure::setup(anyhow::anyhow!("cannot start the worker threads: {e}")))?;
    let progress = progress_bar(indices.count(), campaign.quiet);
    let started = Instant::now();
    let laws = WorkerLaws::new(&base, law, campaign.tables.first(), pool.current_num_threads());
    let grid = campaign.record_envelope.as_ref().map(|_| envelope_grid(&base));
    let fly = |k| {
        let result = run_one(&base, &dispersions, campaign.seed, indices.nth(k), &laws, grid);
        let interrupted =
            result.summary.as_ref().is_some_and(|s| s.end_reason == RunEnd::Ended(EndReason::Interrupted));
        (!interrupted).then_some(result)
    };
    let mut kept = Kept {
        table,
        rows: Vec::new(),
        envelope: grid.map(Envelope::new),
        progress: &progress,
        laws: &laws,
        flushed: Instant::now(),
    };
    ordered::fly_in_order(&pool, 0..indices.count(), fly, interrupt::requested, &mut kept);
    progress.finish_and_clear();
    let elapsed_s = started.elapsed().as_secs_f64();
    let interrupted = interrupt::requested();
    let Kept { table, rows, envelope, .. } = kept;
    // The summary comes from the rows as they were flown: a table that could not be
    // written (a full disk) is reported after it, not instead of it.
    let table_error = table.and_then(|mut table| table.finish().err());
    let jobs = pool.current_num_threads();
    if !campaign.quiet {
        print(&report(&base, &dispersions, campaign, &rows, jobs, elapsed_s))?;
    }
    if let Some(error) = table_error {
        return Err(Failure::running(error));
    }
    let worst = if campaign.record_worst > 0 && !interrupted {
        record_worst(&base, &dispersions, campaign, &rows, &laws, grid)?
    } else {
        Vec::new()
    };
    if let (Some(path), Some(envelope)) = (&campaign.record_envelope, &envelope) {
        write_envelope(path, &base, envelope, &worst)?;
        if !campaign.quiet {
            say(&format!("recorded the envelope of {} runs to {}", envelope.runs(), path.display()));
        }
    }
    if interrupted {
        if !campaign.quiet {
            say(&format!("interrupted: {} finished runs kept", rows.len()));
        }
        return Ok(Outcome::Interrupted);
    }
    match campaign.min_pass_rate {
        Some(minimum) => {
            let passed = rows.iter().filter(|r| r.passed()).count() as f64;
            let rate = 100.0 * passed / rows.len().max(1) as f64;
            Ok(Outcome::Criteria { met: rate >= minimum })
        }
        None => Ok(Outcome::Done),
    }
}

/// What a campaign keeps of its runs as they come in index order: the table, whose CSV
/// grows as they do (flushed at least once a second), and a few numbers per run for the
/// summary.
struct Kept<'a> {
    table: Option<RunTable>,
    rows: Vec<RunRow>,
    /// The bands so far, when the campaign records its envelope.
    envelope: Option<Envelope>,
    progress: &'a ProgressBar,
    laws: &'a WorkerLaws<'a>,
    flushed: Instant,
}

/// How long a finished row may wait in memory before it is in the file.
pub const FLUSH_EVERY: Duration = Duration::from_secs(1);

impl Kept<'_> {
    fn flush_when_due(&mut self) {
        if let Some(table) = &mut self.table
            && self.flushed.elapsed() >= FLUSH_EVERY - ordered::IDLE_EVERY
        {
            table.out.flush();
            self.flushed = Instant::now();
        }
    }
}

impl ordered::Sink<RunResult> for Kept<'_> {
    fn deliver(&mut self, mut result: RunResult) {
        self.progress.inc(1);
        if let (Some(envelope), Some(trace)) = (&mut self.envelope, result.trace.take()) {
            envelope.add(&trace);
        }
        if let Some(table) = &mut self.table {
            // The law's name and version are known once a worker has started it, which is
            // before its first run ends.
            if let (Some(law), Some((name, version))) = (&mut table.law, self.laws.identity())
                && law[0].is_empty()
            {
                *law = [name, version];
            }
            table.row(&result);
        }
        self.rows.push(result.row());
        self.flush_when_due();
    }

    fn idle(&mut self) {
        self.flush_when_due();
    }
}

/// The run indices this process flies: the campaign's, a shard's block, or `--run-indices`.
fn flown_indices(campaign: &CampaignOptions) -> anyhow::Result<RunIndices> {
    match (&campaign.run_indices, campaign.shard) {
        (Some(indices), _) if indices.end() > campaign.runs => anyhow::bail!(
            "--run-indices {} goes beyond the campaign's {} runs (indices 0 to {})",
            indices.text(),
            campaign.runs,
            campaign.runs - 1
        ),
        (Some(indices), _) => Ok(indices.clone()),
        (None, Some(shard)) => Ok(RunIndices::all(shard.range(campaign.runs))),
        (None, None) => Ok(RunIndices::all(0..campaign.runs)),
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

/// The campaign's summary table: what `descent summarize` prints, with the jobs line.
pub fn report(
    base: &Scenario,
    dispersions: &Dispersions,
    campaign: &CampaignOptions,
    rows: &[RunRow],
    jobs: usize,
    elapsed_s: f64,
) -> String {
    let id = campaign_id(base, dispersions, campaign);
    let n = rows.len();
    let shard = match (&campaign.run_indices, campaign.shard) {
        (Some(indices), _) => format!(", runs {}", indices.text()),
        (None, Some(s)) => format!(", shard {}/{}", s.index, s.count),
        (None, None) => String::new(),
    };
    let planned = flown_indices(campaign).map_or(campaign.runs, |indices| indices.count());
    let mut out = campaign_report::header(&CampaignId { planned_runs: planned, ..id.clone() }, n, &shard);
    let _ =
        writeln!(out, "  {jobs} jobs, {elapsed_s:.2} s wall, {:.1} runs/s", n as f64 / elapsed_s.max(1e-9));
    out + &campaign_report::body(&id, rows)
}

/// What names this campaign in its summaries and in every CSV row.
fn campaign_id(base: &Scenario, dispersions: &Dispersions, campaign: &CampaignOptions) -> CampaignId {
    CampaignId {
        name: base.config.name.clone(),
        argument: scenario_argument(base),
        seed: campaign.seed,
        planned_runs: campaign.runs,
        dispersed_keys: dispersions.keys.len(),
        jets_with_failures: dispersions.jets.len(),
        limits: Limits {
            alpha_max_rad: base.config.criteria.alpha_max_rad,
            omega_x_max_rad_s: base.config.criteria.omega_x_max_rad_s,
        },
    }
}

/// The scenario as `descent sim` takes it: the argument and its `--set`s, each quoted as a
/// shell needs it (a path with a space, a set with quotes), so a printed command runs as is.
fn scenario_argument(base: &Scenario) -> String {
    let mut argument = match &base.source.origin {
        descent_scenario::Origin::Builtin(name) => name.to_string(),
        descent_scenario::Origin::File(path) => shell_word(&path.display().to_string()),
    };
    for o in &base.overrides {
        argument += &format!(" --set {}", shell_word(&o.text));
    }
    argument
}

/// `word` as a POSIX shell reads it back: unchanged when no character in it is special to
/// the shell, else in single quotes (a quote inside written `'\''`).
pub fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_./=:+,@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// Re-flies the worst runs with a recording each (the results are bit-identical), worst
/// first, and gives back each one's trace on the envelope's grid (when there is one).
fn record_worst(
    base: &Scenario,
    dispersions: &Dispersions,
    campaign: &CampaignOptions,
    rows: &[RunRow],
    laws: &WorkerLaws,
    grid: Option<Grid>,
) -> Result<Vec<(u64, Trace)>, Failure> {
    let limits = campaign_id(base, dispersions, campaign).limits;
    let mut traces = Vec::new();
    let mut worst: Vec<&RunRow> = rows.iter().filter(|r| r.outcome.is_ok()).collect();
    worst.sort_by(|a, b| b.badness(limits).total_cmp(&a.badness(limits)).then(a.run_index.cmp(&b.run_index)));
    for r in worst.into_iter().take(campaign.record_worst) {
        let (_, scenario) = run_scenario(base, dispersions, campaign.seed, r.run_index)
            .map_err(|e| Failure::running(anyhow::anyhow!(e)))?;
        let name = format!("{}-run{}", base.config.name, r.run_index);
        let path = default_recording_path(&name, Path::new(RECORDINGS_FOLDER));
        let law = laws.get().map_err(|e| Failure::setup(anyhow::Error::new(e)))?;
        let tracer = grid.map(Tracer::new);
        let (tracer, trace) = tracer.map_or((None, None), |(tracer, trace)| (Some(tracer), Some(trace)));
        record_one(scenario, &path, law, tracer)?;
        if let Some(trace) = trace {
            traces.push((r.run_index, envelope::take(&trace)));
        }
        if !campaign.quiet {
            say(&format!("recorded run {} to {}", r.run_index, path.display()));
        }
    }
    Ok(traces)
}

/// The envelope's grid: the scenario's sample times, at most [`envelope::MAX_GRID_POINTS`]
/// over its longest flight.
fn envelope_grid(base: &Scenario) -> Grid {
    Grid::new(base.config.sample_every_ns, base.config.end.max_time_ns)
}

#[cfg(feature = "rerun")]
fn write_envelope(
    path: &Path,
    base: &Scenario,
    envelope: &Envelope,
    worst: &[(u64, Trace)],
) -> Result<(), Failure> {
    use descent_record::envelope::EnvelopeRecording;
    let (alpha_bands, omega_bands) = (envelope.alpha_bands(), envelope.omega_x_bands());
    let times: Vec<Vec<i64>> = worst
        .iter()
        .map(|(_, t)| (0..t.alpha_rad.len()).map(|p| envelope.grid.time_ns(p)).collect())
        .collect();
    let mut alpha = band_lines(&alpha_bands, "alpha_rad", envelope.runs());
    alpha.extend(run_lines(worst, &times, "alpha_rad", |t| &t.alpha_rad));
    let mut omega_x = band_lines(&omega_bands, "omega_x_rad_s", envelope.runs());
    omega_x.extend(run_lines(worst, &times, "omega_x_rad_s", |t| &t.omega_x_rad_s));
    let recording = EnvelopeRecording {
        name: format!("descent {} envelope", base.config.name),
        alpha,
        omega_x,
        alpha_max_rad: base.config.criteria.alpha_max_rad,
        omega_x_max_rad_s: base.config.criteria.omega_x_max_rad_s,
    };
    descent_record::envelope::write(path, &recording).map_err(|e| Failure::running(anyhow::Error::new(e)))
}

/// The bands as lines under `/envelope/<leaf>/p<percent>`, the median drawn heavier.
#[cfg(feature = "rerun")]
fn band_lines<'a>(
    bands: &'a [envelope::Band],
    leaf: &str,
    runs: u64,
) -> Vec<descent_record::envelope::Line<'a>> {
    const EDGE: [u8; 4] = [120, 160, 230, 255];
    const MEDIAN: [u8; 4] = [20, 70, 200, 255];
    bands
        .iter()
        .map(|band| {
            let median = band.percent == 50.0;
            descent_record::envelope::Line {
                path: format!("/envelope/{leaf}/p{}", band.percent),
                name: format!("p{} of {runs} runs", band.percent),
                times_ns: &band.times_ns,
                values: &band.values,
                color: if median { MEDIAN } else { EDGE },
                width: if median { 2.0 } else { 1.0 },
            }
        })
        .collect()
}

/// The worst runs' traces as lines under `/runs/<index>/<leaf>`.
#[cfg(feature = "rerun")]
fn run_lines<'a>(
    worst: &'a [(u64, Trace)],
    times: &'a [Vec<i64>],
    leaf: &str,
    values: fn(&Trace) -> &Vec<f64>,
) -> Vec<descent_record::envelope::Line<'a>> {
    const COLORS: [[u8; 4]; 4] =
        [[240, 150, 30, 255], [40, 170, 90, 255], [170, 60, 200, 255], [120, 120, 120, 255]];
    worst
        .iter()
        .zip(times)
        .enumerate()
        .map(|(at, ((index, trace), times_ns))| descent_record::envelope::Line {
            path: format!("/runs/{index}/{leaf}"),
            name: format!("run {index}"),
            times_ns,
            values: values(trace),
            color: COLORS[at % COLORS.len()],
            width: 1.0,
        })
        .collect()
}

#[cfg(not(feature = "rerun"))]
fn write_envelope(
    _path: &Path,
    _base: &Scenario,
    _envelope: &Envelope,
    _worst: &[(u64, Trace)],
) -> Result<(), Failure> {
    Err(Failure::setup(anyhow::anyhow!("this build has no Rerun support (feature `rerun`)")))
}

#[cfg(feature = "rerun")]
fn record_one(
    scenario: Scenario,
    path: &Path,
    law: Option<LawHandle>,
    tracer: Option<Tracer>,
) -> Result<(), Failure> {
    use descent_record::rerun::{RerunRecorder, RerunTarget};
    let target = RerunTarget {
        path: Some(path.to_path_buf()),
        connect_url: None,
        exclusive: false,
        rewindable: false,
    };
    let recorder = RerunRecorder::start(&scenario, &target).map_err(Failure::setup)?;
    let mut recorders: Vec<Box<dyn Recorder>> = vec![Box::new(recorder)];
    recorders.extend(tracer.map(|t| Box::new(t) as Box<dyn Recorder>));
    let finished = fly(scenario, recorders, &Interrupt::never(), law)
        .map_err(|e| Failure::running(anyhow::anyhow!(e)))?;
    finished.output_error.map_or(Ok(()), |e| Err(Failure::running(anyhow::Error::new(e))))
}

#[cfg(not(feature = "rerun"))]
fn record_one(
    _scenario: Scenario,
    _path: &Path,
    _law: Option<LawHandle>,
    _tracer: Option<Tracer>,
) -> Result<(), Failure> {
    Err(Failure::setup(anyhow::anyhow!("this build has no Rerun support (feature `rerun`)")))
}

/// The per-run table (CSV, Parquet or both): index, seed, every dispersed value, the jet
/// failures, the outcomes, the campaign's identity.
struct RunTable {
    out: RowsOut,
    keys: Vec<String>,
    jets: Vec<JetId>,
    /// The campaign's identity (its scenario, seed, runs, content hash, criteria): the same
    /// in every row and every shard, so shards still concatenate and `descent summarize`
    /// can check they belong together and needs nothing but the rows.
    campaign: [String; CAMPAIGN_COLUMNS.len()],
    /// The external law's name and version, in every row of a campaign that flies one.
    law: Option<[String; 2]>,
}

/// The columns after the campaign's of a campaign flown by an external law.
pub const LAW_COLUMNS: [&str; 2] = ["law_name", "law_version"];

/// The last columns of a campaign's (and a sweep's) rows, added after every earlier column so
/// that none moves: α's slowly varying amplitude at deploy and |α|'s maximum over the last
/// 10 s (empty for a run that did not fly).
pub const ENVELOPE_COLUMNS: [&str; 2] = ["alpha_envelope_end_rad", "alpha_max_last_10s_rad"];

/// The cells of [`ENVELOPE_COLUMNS`] for a run's summary.
pub fn envelope_cells(summary: Option<&Summary>) -> [String; 2] {
    match summary {
        Some(s) => [shortest(s.alpha_envelope_end_rad), shortest(s.alpha_max_last_10s_rad)],
        None => [String::new(), String::new()],
    }
}

/// The columns after the outcomes that name the campaign (see `campaign_report::identity_cells`).
pub const CAMPAIGN_COLUMNS: [&str; 9] = campaign_report::CAMPAIGN_COLUMNS;

pub const OUTCOMES: [&str; 18] = [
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

/// What a campaign's (or a sweep's) column holds, by its name: counts and indices are whole, the
/// end reason, the faults and the names are labels, the error is text, the rest numbers.
pub fn column_kind(name: &str) -> ColumnKind {
    const WHOLE: [&str; 9] = [
        "run_index",
        "run_seed",
        "pulses",
        "steps",
        "rhs_evaluations",
        "campaign_seed",
        "campaign_runs",
        "campaign_dispersed_keys",
        "campaign_jets_with_failures",
    ];
    const LABELS: [&str; 6] = [
        "end_reason",
        "campaign_scenario",
        "campaign_scenario_hash",
        "campaign_name",
        "law_name",
        "law_version",
    ];
    if WHOLE.contains(&name) {
        ColumnKind::Whole
    } else if LABELS.contains(&name) || name.ends_with("_failure") {
        ColumnKind::Label
    } else if name == "criteria_met" {
        ColumnKind::Flag
    } else if name == "error" {
        ColumnKind::Text
    } else {
        ColumnKind::Real
    }
}

/// The Parquet file's key-value metadata: what the campaign is, for a reader without the
/// rows' identity columns at hand.
fn metadata(base: &Scenario, campaign: &CampaignOptions, scenario_hash: &str) -> Vec<(String, String)> {
    let scenario = match &base.source.origin {
        descent_scenario::Origin::Builtin(name) => name.to_string(),
        descent_scenario::Origin::File(path) => path.display().to_string(),
    };
    let overrides: Vec<&str> = base.overrides.iter().map(|o| o.text.as_str()).collect();
    let shard = match (&campaign.run_indices, campaign.shard) {
        (Some(indices), _) => format!("runs {}", indices.text()),
        (None, Some(s)) => format!("{}/{}", s.index, s.count),
        (None, None) => "all".to_string(),
    };
    super::tables::campaign_metadata(
        &scenario,
        &overrides,
        scenario_hash,
        campaign.seed,
        campaign.runs,
        &shard,
    )
}

impl RunTable {
    fn create(
        paths: &TablePaths,
        dispersions: &Dispersions,
        id: &CampaignId,
        metadata: &[(String, String)],
        scenario_hash: &str,
        external_law: bool,
    ) -> anyhow::Result<Option<Self>> {
        let jets: Vec<JetId> = dispersions.jets.keys().copied().collect();
        let mut header: Vec<String> = vec!["run_index".into(), "run_seed".into()];
        header.extend(dispersions.keys.keys().cloned());
        for jet in &jets {
            header.push(format!("{jet}_failure"));
            header.push(format!("{jet}_failure_at_s"));
        }
        header.extend(OUTCOMES.iter().map(|s| s.to_string()));
        header.extend(CAMPAIGN_COLUMNS.iter().map(|s| s.to_string()));
        if external_law {
            header.extend(LAW_COLUMNS.iter().map(|s| s.to_string()));
        }
        header.extend(ENVELOPE_COLUMNS.iter().map(|s| s.to_string()));
        let columns: Vec<(String, ColumnKind)> = header
            .into_iter()
            .map(|name| {
                let kind = column_kind(&name);
                (name, kind)
            })
            .collect();
        let Some(out) = RowsOut::create(paths, &columns, metadata)? else { return Ok(None) };
        let campaign = campaign_report::identity_cells(id, scenario_hash);
        let law = external_law.then(|| [String::new(), String::new()]);
        Ok(Some(Self { out, keys: dispersions.keys.keys().cloned().collect(), jets, campaign, law }))
    }

    fn row(&mut self, r: &RunResult) {
        let opt = |v: Option<f64>| v.map_or(String::new(), shortest);
        let mut fields: Vec<String> = vec![r.draw.run_index.to_string(), r.draw.seed.to_string()];
        // One cell per dispersed key, empty where the draw has no value: a row is never
        // shorter than the header.
        fields.extend(self.keys.iter().map(|key| {
            r.draw.values.iter().find(|(k, _)| k == key).map_or(String::new(), |(_, v)| shortest(*v))
        }));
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
                s.end_reason.to_string(),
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
                s.error.clone().unwrap_or_default(),
            ]),
            None => {
                fields.push("invalid_draw".into());
                fields.push("false".into());
                fields.extend(std::iter::repeat_n(String::new(), OUTCOMES.len() - 3));
                fields.push(r.error.clone().unwrap_or_default());
            }
        }
        fields.extend(self.campaign.iter().cloned());
        fields.extend(self.law.iter().flatten().cloned());
        fields.extend(envelope_cells(r.summary.as_ref()));
        self.out.row(&fields);
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        self.out.finish().context("writing the campaign's rows")
    }
}

#[cfg(test)]
mod tests {
    use super::shell_word;

    #[test]
    fn words_are_quoted_only_where_a_shell_needs_it() {
        assert_eq!(shell_word("scenarios/case.toml"), "scenarios/case.toml");
        assert_eq!(shell_word("control.a_alpha=4"), "control.a_alpha=4");
        assert_eq!(shell_word("my case.toml"), "'my case.toml'");
        assert_eq!(shell_word("a'b"), "'a'\\''b'");
        assert_eq!(shell_word("x --set y"), "'x --set y'");
        assert_eq!(shell_word(""), "''");
    }
}
