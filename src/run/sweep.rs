//! `descent sweep`: a grid over one or two scenario keys (`--set-range KEY=START:STOP:COUNT`,
//! `log:START:STOP:COUNT`, or a list `a,b,c`), flown in parallel, with an outcome table.

use std::fmt::Write as _;

use std::time::Instant;

use super::campaign::RunError;
use super::ordered;
use super::tables::RowsOut;
use crate::session::law::{LawOptions, WorkerLaws};
use crate::session::options::TablePaths;
use crate::session::options::{Range, SweepOptions};
use crate::session::{Failure, Interrupt, Outcome, interrupt, print, say};
use descent_core::sim::{EndReason, RunEnd, Summary};
use descent_record::{ColumnKind, shortest};
use descent_scenario::{Override, Scenario};

/// A grid point whose flight failed while running.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct FlightFailed(String);

struct Point {
    values: Vec<toml::Value>,
    /// The summary, or the error the flight failed with.
    outcome: Result<Summary, FlightFailed>,
}

pub fn run(base: Scenario, options: &SweepOptions, law: &LawOptions) -> Result<Outcome, Failure> {
    let (ranges, jobs) = (options.ranges.as_slice(), options.jobs);
    if ranges.is_empty() || ranges.len() > 2 {
        return Err(Failure::setup(anyhow::anyhow!("give one or two --set-range KEY=SPEC")));
    }
    if let [a, b] = ranges
        && a.key == b.key
    {
        return Err(Failure::setup(anyhow::anyhow!(
            "--set-range names `{}` twice: sweep two different keys",
            a.key
        )));
    }
    let grid = Grid::of(ranges).map_err(Failure::setup)?;
    // Every grid point must make a valid scenario: check them all before flying any (one at
    // a time: a point's scenario is built again when it flies, so memory stays flat).
    for at in 0..grid.points {
        grid.scenario(&base, &grid.values(at)).map_err(Failure::setup)?;
    }
    crate::session::outputs::refuse_overwriting(&base, &[], &options.tables.flagged())?;
    let out = open_table(&options.tables, ranges).map_err(Failure::setup)?;
    interrupt::install();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(crate::session::options::worker_threads(jobs).map_err(Failure::setup)?)
        .build()
        .map_err(|e| Failure::setup(anyhow::anyhow!("cannot start the worker threads: {e}")))?;
    let laws = WorkerLaws::new(&base, law, options.tables.first(), pool.current_num_threads());
    let fly = |index: u64| {
        let values = grid.values(usize::try_from(index).ok()?);
        let flown = grid.scenario(&base, &values).map_err(RunError::from).and_then(|scenario| {
            let law = laws.get()?;
            Ok::<_, RunError>(super::campaign::fly(scenario, Vec::new(), &Interrupt::signals(), law)?)
        });
        let outcome = match flown {
            Ok(finished) if finished.summary.end_reason == RunEnd::Ended(EndReason::Interrupted) => {
                return None;
            }
            Ok(finished) => match &finished.summary.error {
                Some(e) => Err(FlightFailed(e.clone())),
                None => Ok(finished.summary),
            },
            Err(e) => Err(FlightFailed(e.to_string())),
        };
        Some(Point { values, outcome })
    };
    let mut kept = Kept { table: out, points: Vec::new(), flushed: Instant::now() };
    ordered::fly_in_order(&pool, 0..grid.points as u64, fly, interrupt::requested, &mut kept);
    let Kept { table: out, points, .. } = kept;
    // The table comes from the points as they were flown, even when a file could not be
    // written (a full disk); the error follows it.
    let out_error = out.and_then(|mut out| out.finish().err());
    print(&table(&base, ranges, &points))?;
    if let Some(error) = out_error {
        return Err(Failure::running(error));
    }
    if interrupt::requested() {
        say(&format!("interrupted: {} of {} grid points flown", points.len(), grid.points));
        return Ok(Outcome::Interrupted);
    }
    Ok(Outcome::Done)
}

/// The most points a sweep flies: beyond it the grid is refused (a 1000 × 1000 grid was
/// 7.8 GB of scenarios before any flew).
pub const MAX_GRID_POINTS: usize = 100_000;

/// The grid of one or two swept keys, its points numbered row by row.
struct Grid<'a> {
    ranges: &'a [Range],
    points: usize,
}

impl<'a> Grid<'a> {
    fn of(ranges: &'a [Range]) -> anyhow::Result<Self> {
        let points = ranges.iter().try_fold(1usize, |n, r| n.checked_mul(r.values.len()));
        match points {
            Some(points) if points <= MAX_GRID_POINTS => Ok(Self { ranges, points }),
            _ => anyhow::bail!(
                "the grid has {} points; a sweep flies at most {MAX_GRID_POINTS} (lower a COUNT or \
                 narrow a range)",
                ranges.iter().map(|r| r.values.len().to_string()).collect::<Vec<_>>().join(" x ")
            ),
        }
    }

    /// The swept values of point `at` (the last key varies fastest).
    fn values(&self, at: usize) -> Vec<toml::Value> {
        let mut rest = at;
        let mut values: Vec<toml::Value> = self
            .ranges
            .iter()
            .rev()
            .map(|r| {
                let value = r.values[rest % r.values.len()].clone();
                rest /= r.values.len();
                value
            })
            .collect();
        values.reverse();
        values
    }

    fn scenario(
        &self,
        base: &Scenario,
        values: &[toml::Value],
    ) -> Result<Scenario, descent_scenario::ScenarioError> {
        let overrides: Vec<Override> = self
            .ranges
            .iter()
            .zip(values)
            .map(|(r, v)| Override { path: r.key.clone(), value: v.clone(), text: format!("{}={v}", r.key) })
            .collect();
        base.with_overrides(&overrides)
    }
}

/// The grid points as they come in order: the files, whose CSV grows as they do (flushed
/// at least once a second), and the points for the table.
struct Kept {
    table: Option<RowsOut>,
    points: Vec<Point>,
    flushed: Instant,
}

impl Kept {
    fn flush_when_due(&mut self) {
        if let Some(table) = &mut self.table
            && self.flushed.elapsed() >= super::campaign::FLUSH_EVERY - ordered::IDLE_EVERY
        {
            table.flush();
            self.flushed = Instant::now();
        }
    }
}

impl ordered::Sink<Point> for Kept {
    fn deliver(&mut self, point: Point) {
        if let Some(table) = &mut self.table {
            write_row(table, &point);
        }
        self.points.push(point);
        self.flush_when_due();
    }

    fn idle(&mut self) {
        self.flush_when_due();
    }
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => shortest(*f),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

const COLUMNS: [&str; 9] = [
    "end_reason",
    "criteria_met",
    "alpha_end_rad",
    "omega_x_end_rad_s",
    "alpha_settle_s",
    "omega_x_settle_s",
    "propellant_kg",
    "steps",
    "rhs_evaluations",
];

/// The sweep's files (none when none is asked for): a column per swept key (numbers, or
/// labels when a key takes words), then the outcomes.
fn open_table(paths: &TablePaths, ranges: &[Range]) -> anyhow::Result<Option<RowsOut>> {
    let numeric =
        |r: &Range| r.values.iter().all(|v| matches!(v, toml::Value::Float(_) | toml::Value::Integer(_)));
    let mut columns: Vec<(String, ColumnKind)> = ranges
        .iter()
        .map(|r| (r.key.to_string(), if numeric(r) { ColumnKind::Real } else { ColumnKind::Label }))
        .collect();
    columns.extend(COLUMNS.iter().map(|name| (name.to_string(), super::campaign::column_kind(name))));
    columns.push(("error".into(), ColumnKind::Text));
    columns.extend(super::campaign::ENVELOPE_COLUMNS.iter().map(|name| (name.to_string(), ColumnKind::Real)));
    RowsOut::create(paths, &columns, &[("descent.descent_version".into(), env!("CARGO_PKG_VERSION").into())])
}

fn write_row(out: &mut RowsOut, p: &Point) {
    let opt = |v: Option<f64>| v.map_or(String::new(), shortest);
    let mut fields: Vec<String> = p.values.iter().map(value_text).collect();
    match &p.outcome {
        Ok(s) => fields.extend([
            s.end_reason.to_string(),
            s.criteria_met.to_string(),
            shortest(s.alpha_end_rad),
            shortest(s.omega_x_end_rad_s),
            opt(s.alpha_settle_s),
            opt(s.omega_x_settle_s),
            shortest(s.propellant_kg),
            s.steps.to_string(),
            s.rhs_evaluations.to_string(),
            String::new(),
        ]),
        Err(e) => {
            fields.push("failed".into());
            fields.push("false".into());
            fields.extend(std::iter::repeat_n(String::new(), COLUMNS.len() - 2));
            fields.push(e.to_string());
        }
    }
    fields.extend(super::campaign::envelope_cells(p.outcome.as_ref().ok()));
    out.row(&fields);
}

fn table(base: &Scenario, ranges: &[Range], points: &[Point]) -> String {
    let mut out = String::new();
    let keys: Vec<String> = ranges.iter().map(|r| r.key.to_string()).collect();
    let _ = writeln!(out, "sweep of {} over {}: {} points", base.config.name, keys.join(" x "), points.len());
    let mut header = keys.iter().map(|k| format!("{k:>22}")).collect::<Vec<_>>().join(" ");
    header += &format!(
        " {:>11} {:>5} {:>11} {:>11} {:>9} {:>9} {:>10} {:>10}",
        "end", "met", "|alpha|", "|omega_x|", "a settle", "w settle", "prop kg", "rhs evals"
    );
    let _ = writeln!(out, "{header}");
    for p in points {
        let mut line =
            p.values.iter().map(|v| format!("{:>22}", value_text(v))).collect::<Vec<_>>().join(" ");
        match &p.outcome {
            Ok(s) => {
                let t = |v: Option<f64>| v.map_or("-".to_string(), |t| format!("{t:.2}"));
                line += &format!(
                    " {:>11} {:>5} {:>11.4e} {:>11.4e} {:>9} {:>9} {:>10.5} {:>10}",
                    s.end_reason,
                    if s.criteria_met { "yes" } else { "no" },
                    s.alpha_end_rad.abs(),
                    s.omega_x_end_rad_s.abs(),
                    t(s.alpha_settle_s),
                    t(s.omega_x_settle_s),
                    s.propellant_kg,
                    s.rhs_evaluations
                );
            }
            Err(e) => line += &format!(" FAILED: {e}"),
        }
        let _ = writeln!(out, "{line}");
    }
    out
}
