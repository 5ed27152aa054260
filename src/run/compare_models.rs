//! `descent compare SCENARIO --models`: the scenario flown on every attitude model (same law,
//! jets and step), side by side, with the largest differences of the α and ω_x histories and,
//! on request, every history on one time grid as CSV. The flights go in lockstep through the
//! flight driver and are compared as they fly: memory holds the samples of one chunk, not the
//! flights.

use std::collections::VecDeque;
use std::fmt::Write;
use std::path::Path;

use anyhow::Context;
use serde::Serialize;

use crate::session::{Failure, Flight, Interrupt, Outcome, print};
use descent_core::integrate::ticks;
use descent_core::motion::AttitudeModelKind;
use descent_core::sim::{Observer, Sample, Summary};
use descent_record::{CsvTable, shortest};
use descent_scenario::Scenario;

/// The models, in column order: every registered one.
pub const MODELS: &[AttitudeModelKind] = AttitudeModelKind::ALL;

/// Simulated time the flights advance together before their samples are matched.
const LOCKSTEP_S: f64 = 0.01;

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

/// Every flight and how far apart their histories are.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub scenario: String,
    pub columns: Vec<Column>,
    /// The largest |α_a − α_b| over every pair of models, over the samples all flights have.
    pub max_alpha_difference_rad: f64,
    pub max_omega_x_difference_rad_s: f64,
    /// How many sample times the histories share.
    pub common_samples: usize,
}

/// What a flight keeps of its samples until the others have reached them.
#[derive(Default)]
struct Pending {
    samples: VecDeque<(i64, f64, f64)>,
}

impl Observer for Pending {
    fn sample(&mut self, sample: &Sample) {
        self.samples.push_back((sample.t_ns, sample.state.alpha_rad, sample.state.roll_rate_rad_s));
    }
}

/// The largest differences so far and the CSV being written.
struct Comparison {
    max_alpha_difference_rad: f64,
    max_omega_x_difference_rad_s: f64,
    common_samples: usize,
    csv: Option<CsvTable>,
}

impl Comparison {
    /// Takes the sample times every flight has reached, in order; a time one flight lacks
    /// (a step split differently by its own jet edges) is dropped.
    fn take_common(&mut self, flights: &mut [Flight<Pending>]) {
        loop {
            let heads: Option<Vec<i64>> =
                flights.iter().map(|f| f.view().samples.front().map(|s| s.0)).collect();
            let Some(heads) = heads else { return };
            let (earliest, latest) = (heads.iter().min(), heads.iter().max());
            let (Some(&earliest), Some(&latest)) = (earliest, latest) else { return };
            if earliest != latest {
                for flight in
                    flights.iter_mut().filter(|f| f.view().samples.front().map(|s| s.0) == Some(earliest))
                {
                    flight.view_mut().samples.pop_front();
                }
                continue;
            }
            let row: Vec<(i64, f64, f64)> =
                flights.iter_mut().filter_map(|f| f.view_mut().samples.pop_front()).collect();
            self.add(&row);
        }
    }

    fn add(&mut self, row: &[(i64, f64, f64)]) {
        self.common_samples += 1;
        for (i, a) in row.iter().enumerate() {
            for b in &row[i + 1..] {
                self.max_alpha_difference_rad = self.max_alpha_difference_rad.max((a.1 - b.1).abs());
                self.max_omega_x_difference_rad_s = self.max_omega_x_difference_rad_s.max((a.2 - b.2).abs());
            }
        }
        if let Some(table) = &mut self.csv {
            let time_s = descent_core::integrate::seconds(row[0].0);
            let cells = std::iter::once(time_s)
                .chain(row.iter().map(|s| s.1))
                .chain(row.iter().map(|s| s.2))
                .map(shortest);
            table.row(cells);
        }
    }
}

fn on_model(base: &Scenario, model: AttitudeModelKind) -> Scenario {
    let mut s = base.clone();
    s.config.attitude.model = model;
    s
}

fn column(model: AttitudeModelKind, summary: &Summary) -> Column {
    Column {
        model: model.name(),
        alpha_deploy_rad: summary.alpha_end_rad,
        omega_x_deploy_rad_s: summary.omega_x_end_rad_s,
        alpha_first_below_s: summary.alpha_first_below_s,
        alpha_settle_s: summary.alpha_settle_s,
        omega_x_first_below_s: summary.omega_x_first_below_s,
        omega_x_settle_s: summary.omega_x_settle_s,
        pulses: summary.pulses.values().sum(),
        propellant_kg: summary.propellant_kg,
        end_time_s: summary.end_time_s,
        error: summary.error.clone(),
    }
}

/// The CSV's columns: the time, then α of each model, then ω_x of each model.
fn csv_header() -> Vec<String> {
    let mut header = vec!["time_s".to_string()];
    header.extend(MODELS.iter().map(|m| format!("alpha_{}_rad", m.name())));
    header.extend(MODELS.iter().map(|m| format!("omega_x_{}_rad_s", m.name())));
    header
}

/// Flies every model in lockstep and compares them as they go; `csv` gets the common
/// samples as they are found.
fn measure_into(base: &Scenario, csv: Option<CsvTable>) -> (Report, Option<CsvTable>) {
    let mut flights: Vec<Flight<Pending>> =
        MODELS.iter().map(|&m| Flight::new(on_model(base, m), Pending::default(), Vec::new())).collect();
    let mut comparison = Comparison {
        max_alpha_difference_rad: 0.0,
        max_omega_x_difference_rad_s: 0.0,
        common_samples: 0,
        csv,
    };
    let chunk_ns = ticks(LOCKSTEP_S);
    let mut target_ns = 0_i64;
    while flights.iter().any(|f| f.sim().is_running()) {
        target_ns = target_ns.saturating_add(chunk_ns);
        for flight in &mut flights {
            // No journal is replayed, so advancing cannot fail.
            let _no_journal = flight.advance_to(target_ns, &Interrupt::never());
        }
        comparison.take_common(&mut flights);
    }
    comparison.take_common(&mut flights);
    let columns = MODELS.iter().zip(&mut flights).map(|(&m, f)| column(m, &f.finish().summary)).collect();
    let report = Report {
        scenario: base.config.name.clone(),
        columns,
        max_alpha_difference_rad: comparison.max_alpha_difference_rad,
        max_omega_x_difference_rad_s: comparison.max_omega_x_difference_rad_s,
        common_samples: comparison.common_samples,
    };
    (report, comparison.csv)
}

pub fn measure(base: &Scenario) -> Report {
    measure_into(base, None).0
}

pub fn run(scenario: &Scenario, json: bool, csv: Option<&Path>) -> Result<Outcome, Failure> {
    let table = csv
        .map(|path| {
            CsvTable::create(path, csv_header())
                .with_context(|| format!("cannot write CSV to {}", path.display()))
                .map_err(Failure::setup)
        })
        .transpose()?;
    let (report, table) = measure_into(scenario, table);
    if let (Some(mut table), Some(path)) = (table, csv) {
        table
            .finish()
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
    let columns = &report.columns;
    let mut row = |name: &str, cell: &dyn Fn(&Column) -> String| {
        let cells: String = columns.iter().map(|c| format!(" {:>12}", cell(c))).collect();
        let _ = writeln!(out, "{name:<28}{cells}");
    };
    row("", &|c| c.model.to_string());
    row("alpha at deploy (rad)", &|c| format!("{:.5}", c.alpha_deploy_rad));
    row("omega_x at deploy (rad/s)", &|c| format!("{:.5}", c.omega_x_deploy_rad_s));
    row("alpha first below (s)", &|c| seconds(c.alpha_first_below_s));
    row("alpha settled (s)", &|c| seconds(c.alpha_settle_s));
    row("omega_x first below (s)", &|c| seconds(c.omega_x_first_below_s));
    row("omega_x settled (s)", &|c| seconds(c.omega_x_settle_s));
    row("pulses", &|c| c.pulses.to_string());
    row("propellant (kg)", &|c| format!("{:.5}", c.propellant_kg));
    for c in columns {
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

#[cfg(test)]
mod tests {
    use super::*;
    use descent_core::sim::Status;

    #[test]
    fn the_lockstep_comparison_matches_a_comparison_of_whole_histories() {
        let base = descent_scenario::load(
            "bakry2022",
            &[descent_scenario::Override::parse("end.max_time_s=15").unwrap()],
        )
        .unwrap();
        let report = measure(&base);
        // The same flights kept whole, compared afterwards.
        let histories: Vec<Vec<Sample>> = MODELS
            .iter()
            .map(|&m| {
                let mut memory = descent_record::MemoryRecorder::default();
                let mut sim = crate::session::Sim::new(on_model(&base, m));
                sim.run(&mut memory);
                assert!(matches!(sim.status(), Status::Ended(_)));
                memory.samples
            })
            .collect();
        let times: Vec<i64> = histories[0]
            .iter()
            .map(|s| s.t_ns)
            .filter(|t| histories.iter().all(|h| h.iter().any(|s| s.t_ns == *t)))
            .collect();
        assert_eq!(report.common_samples, times.len());
        let at = |h: &[Sample], t: i64| *h.iter().find(|s| s.t_ns == t).unwrap();
        let mut max_alpha = 0.0_f64;
        for &t in &times {
            let (a, b) = (at(&histories[0], t), at(&histories[1], t));
            max_alpha = max_alpha.max((a.state.alpha_rad - b.state.alpha_rad).abs());
        }
        assert_eq!(report.max_alpha_difference_rad, max_alpha);
        assert_eq!(report.columns.len(), MODELS.len());
    }
}
