//! `descent compare SCENARIO --models`: the scenario flown on both attitude models (same
//! law, jets and step), side by side, with the largest differences of the α and ω_x
//! histories and, on request, both histories on one time grid as CSV.

use std::fmt::Write;
use std::path::Path;

use anyhow::Context;
use rayon::prelude::*;
use serde::Serialize;

use descent_core::motion::AttitudeModelKind;
use descent_record::{CsvTable, MemoryRecorder, shortest};
use descent_scenario::Scenario;
use crate::session::{Failure, Outcome, print};
use descent_core::sim::{Sample, Status, Summary};
use crate::session::Sim;

/// The two models, in column order.
pub const MODELS: [AttitudeModelKind; 2] = [AttitudeModelKind::Paper, AttitudeModelKind::RigidBody];

/// One model's flight, as the table shows it.
#[derive(Clone, Debug, Serialize)]
pub struct Column {
    pub model: &'static str,
    pub alpha_deploy_rad: f64,
    pub omega_x_deploy_rad_s: f64,
    pub alpha_first_below_s: Option<f64>,
    pub alpha_settle_s: Option<f64>,
    pub omega_x_first_below_s: Option<f64>,
    pub omega_x_settle_s: Option<f64>,
    pub pulses: u64,
    pub propellant_kg: f64,
    pub end_time_s: f64,
    pub error: Option<String>,
}

/// Both flights and how far apart their histories are.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub scenario: String,
    pub columns: Vec<Column>,
    /// max |α_paper − α_rigid_body| over the samples both flights have.
    pub max_alpha_difference_rad: f64,
    pub max_omega_x_difference_rad_s: f64,
    /// How many sample times the two histories share.
    pub common_samples: usize,
}

struct Flight {
    summary: Summary,
    samples: Vec<Sample>,
    error: Option<String>,
}

fn on_model(base: &Scenario, model: AttitudeModelKind) -> Scenario {
    let mut s = base.clone();
    s.config.attitude.model = model;
    s
}

fn fly(scenario: Scenario) -> Flight {
    let mut sim = Sim::new(scenario);
    let mut memory = MemoryRecorder::default();
    sim.run(&mut memory);
    let error = match sim.status() {
        Status::Failed(e) => Some(e.to_string()),
        _ => None,
    };
    Flight { summary: sim.summary(), samples: memory.samples, error }
}

fn column(model: AttitudeModelKind, flight: &Flight) -> Column {
    let s = &flight.summary;
    Column {
        model: model.name(),
        alpha_deploy_rad: s.alpha_end_rad,
        omega_x_deploy_rad_s: s.omega_x_end_rad_s,
        alpha_first_below_s: s.alpha_first_below_s,
        alpha_settle_s: s.alpha_settle_s,
        omega_x_first_below_s: s.omega_x_first_below_s,
        omega_x_settle_s: s.omega_x_settle_s,
        pulses: s.pulses.values().sum(),
        propellant_kg: s.propellant_kg,
        end_time_s: s.end_time_s,
        error: flight.error.clone(),
    }
}

/// The sample pairs at the ticks both histories have (both fly the same step and sample
/// grid, so these are all the grid's samples up to the earlier end).
fn common<'a>(paper: &'a [Sample], rigid: &'a [Sample]) -> Vec<(&'a Sample, &'a Sample)> {
    let (mut i, mut j, mut pairs) = (0, 0, Vec::new());
    while i < paper.len() && j < rigid.len() {
        match paper[i].t_ns.cmp(&rigid[j].t_ns) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                pairs.push((&paper[i], &rigid[j]));
                i += 1;
                j += 1;
            }
        }
    }
    pairs
}

/// Flies both models (in parallel) and compares them.
fn measure_flights(base: &Scenario) -> (Report, Vec<Flight>) {
    let flights: Vec<Flight> = MODELS.par_iter().map(|&m| fly(on_model(base, m))).collect();
    let pairs = common(&flights[0].samples, &flights[1].samples);
    let max = |f: fn(&Sample) -> f64| pairs.iter().map(|(p, r)| (f(p) - f(r)).abs()).fold(0.0, f64::max);
    let report = Report {
        scenario: base.config.name.clone(),
        columns: MODELS.iter().zip(&flights).map(|(&m, f)| column(m, f)).collect(),
        max_alpha_difference_rad: max(|s| s.state.alpha_rad),
        max_omega_x_difference_rad_s: max(|s| s.state.roll_rate_rad_s),
        common_samples: pairs.len(),
    };
    (report, flights)
}

pub fn measure(base: &Scenario) -> Report {
    measure_flights(base).0
}

/// Both histories on the common time grid.
fn write_csv(path: &Path, flights: &[Flight]) -> std::io::Result<()> {
    let header = [
        "time_s",
        "alpha_paper_rad",
        "alpha_rigid_body_rad",
        "omega_x_paper_rad_s",
        "omega_x_rigid_body_rad_s",
    ];
    let mut table = CsvTable::create(path, header)?;
    for (p, r) in common(&flights[0].samples, &flights[1].samples) {
        let values = [
            p.time_s(),
            p.state.alpha_rad,
            r.state.alpha_rad,
            p.state.roll_rate_rad_s,
            r.state.roll_rate_rad_s,
        ];
        table.row(values.map(shortest));
    }
    table.finish()
}

pub fn run(scenario: &Scenario, json: bool, csv: Option<&Path>) -> Result<Outcome, Failure> {
    let (report, flights) = measure_flights(scenario);
    if let Some(path) = csv {
        write_csv(path, &flights)
            .with_context(|| format!("cannot write CSV to {}", path.display()))
            .map_err(Failure::running)?;
    }
    if json {
        let text = serde_json::to_string_pretty(&report).map_err(Failure::running)?;
        print(&format!("{text}\n"))?;
    } else {
        print(&text(&report))?;
    }
    Ok(Outcome::Done)
}

fn seconds(value: Option<f64>) -> String {
    value.map_or("never".to_string(), |t| format!("{t:.2}"))
}

pub fn text(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "scenario {}: attitude models (same law, jets and step)\n", report.scenario);
    let [paper, rigid] = [&report.columns[0], &report.columns[1]];
    let _ = writeln!(out, "{:<28} {:>12} {:>12}", "", paper.model, rigid.model);
    let mut row = |name: &str, a: String, b: String| {
        let _ = writeln!(out, "{name:<28} {a:>12} {b:>12}");
    };
    row(
        "alpha at deploy (rad)",
        format!("{:.5}", paper.alpha_deploy_rad),
        format!("{:.5}", rigid.alpha_deploy_rad),
    );
    row(
        "omega_x at deploy (rad/s)",
        format!("{:.5}", paper.omega_x_deploy_rad_s),
        format!("{:.5}", rigid.omega_x_deploy_rad_s),
    );
    row("alpha first below (s)", seconds(paper.alpha_first_below_s), seconds(rigid.alpha_first_below_s));
    row("alpha settled (s)", seconds(paper.alpha_settle_s), seconds(rigid.alpha_settle_s));
    row(
        "omega_x first below (s)",
        seconds(paper.omega_x_first_below_s),
        seconds(rigid.omega_x_first_below_s),
    );
    row("omega_x settled (s)", seconds(paper.omega_x_settle_s), seconds(rigid.omega_x_settle_s));
    row("pulses", paper.pulses.to_string(), rigid.pulses.to_string());
    row("propellant (kg)", format!("{:.5}", paper.propellant_kg), format!("{:.5}", rigid.propellant_kg));
    for c in [paper, rigid] {
        if let Some(e) = &c.error {
            let _ = writeln!(out, "{} FAILED: {e}", c.model);
        }
    }
    let _ = writeln!(
        out,
        "\nlargest difference over {} common samples: |d alpha| = {:.5} rad, |d omega_x| = {:.5} rad/s",
        report.common_samples, report.max_alpha_difference_rad, report.max_omega_x_difference_rad_s
    );
    out
}
