//! `descent compare`: fixed- and variable-step Euler over a range of steps and tolerances,
//! each against a high-accuracy reference (RK4 on a fine grid, landing on the same events),
//! with the error at the end state and the work done.

use std::fmt::Write;

use rayon::prelude::*;
use serde::Serialize;

use crate::session::{Failure, Flight, Interrupt, Outcome, print};
use descent_core::integrate::{Method, Tolerance, ticks};
use descent_core::sim::Summary;
use descent_scenario::Scenario;

/// Fixed steps tried (s).
pub const FIXED_STEPS_S: [f64; 6] = [0.01, 0.005, 0.002, 0.001, 0.0005, 0.0002];
/// Variable-step relative tolerances tried (atol = rtol·1e-3).
pub const RTOLS: [f64; 6] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7];
/// The reference: RK4 at this step, checked against RK4 at twice the step.
pub const REFERENCE_STEP_S: f64 = 0.0001;

/// One integrator setting and how it did.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub method: String,
    /// The reference solution the errors are measured against.
    pub reference: String,
    pub step_s: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub alpha_end_rad: f64,
    pub omega_x_end_rad_s: f64,
    pub alpha_error_rad: f64,
    pub omega_x_error_rad_s: f64,
    pub end_time_s: f64,
    pub rhs_evaluations: u64,
    pub steps: u64,
    pub rejected_steps: u64,
    pub error: Option<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub scenario: String,
    pub reference: String,
    /// |end α| and |end ω_x| difference between the reference and RK4 at twice its step.
    pub reference_self_check: (f64, f64),
    pub rows: Vec<Row>,
}

fn with_integrator(base: &Scenario, method: Method, step_s: f64, tolerance: Option<Tolerance>) -> Scenario {
    let mut s = base.clone();
    s.config.integrator.method = method;
    s.config.integrator.step_ns = ticks(step_s);
    if let Some(t) = tolerance {
        s.config.integrator.tolerance = t;
        s.config.integrator.min_step_ns = s.config.integrator.min_step_ns.min(ticks(1e-6));
        s.config.integrator.step_ns = s
            .config
            .integrator
            .step_ns
            .clamp(s.config.integrator.min_step_ns, s.config.integrator.max_step_ns);
    }
    // Outputs are not needed: only the end state.
    s
}

/// One flight through the flight driver, with no output: only its end counts.
fn fly(scenario: Scenario) -> (Summary, Option<String>) {
    let mut flight = Flight::new(scenario, (), Vec::new());
    // No journal is replayed, so advancing cannot fail.
    let _no_journal = flight.run_to_end(&Interrupt::never());
    let summary = flight.finish().summary;
    let error = summary.error.clone();
    (summary, error)
}

pub fn measure(base: &Scenario) -> Report {
    let mut jobs: Vec<(Method, f64, Option<Tolerance>)> =
        vec![(Method::Rk4, REFERENCE_STEP_S, None), (Method::Rk4, 2.0 * REFERENCE_STEP_S, None)];
    jobs.extend(FIXED_STEPS_S.iter().map(|&h| (Method::Fixed, h, None)));
    jobs.extend(RTOLS.iter().map(|&rtol| {
        (
            Method::Variable,
            base.config.integrator.step_ns as f64 * 1e-9,
            Some(Tolerance { rtol, atol: rtol * 1e-3 }),
        )
    }));
    let results: Vec<(Summary, Option<String>)> =
        jobs.par_iter().map(|&(m, h, tol)| fly(with_integrator(base, m, h, tol))).collect();
    let reference = &results[0].0;
    let coarse = &results[1].0;
    let rows = jobs
        .iter()
        .zip(&results)
        .skip(2)
        .map(|(&(method, h, tol), (summary, error))| Row {
            method: method.name().to_string(),
            reference: reference_label(base),
            step_s: (method == Method::Fixed).then_some(h),
            rtol: tol.map(|t| t.rtol),
            atol: tol.map(|t| t.atol),
            alpha_end_rad: summary.alpha_end_rad,
            omega_x_end_rad_s: summary.omega_x_end_rad_s,
            alpha_error_rad: (summary.alpha_end_rad - reference.alpha_end_rad).abs(),
            omega_x_error_rad_s: (summary.omega_x_end_rad_s - reference.omega_x_end_rad_s).abs(),
            end_time_s: summary.end_time_s,
            rhs_evaluations: summary.rhs_evaluations,
            steps: summary.steps,
            rejected_steps: summary.rejected_steps,
            error: error.clone(),
        })
        .collect();
    Report {
        scenario: base.config.name.clone(),
        reference: reference_label(base),
        reference_self_check: (
            (reference.alpha_end_rad - coarse.alpha_end_rad).abs(),
            (reference.omega_x_end_rad_s - coarse.omega_x_end_rad_s).abs(),
        ),
        rows,
    }
}

fn reference_label(base: &Scenario) -> String {
    format!(
        "classical RK4 at h = {REFERENCE_STEP_S} s on the same event grid ({} thrusters), end state at the parachute altitude",
        base.config.thrusters.mode.name()
    )
}

pub fn run(scenario: &Scenario, json: bool) -> Result<Outcome, Failure> {
    let report = measure(scenario);
    if json {
        // An array of rows; each names the reference it was measured against.
        let text = serde_json::to_string_pretty(&report.rows).map_err(Failure::running)?;
        print(&format!("{text}\n"))?;
    } else {
        print(&text(&report))?;
    }
    Ok(Outcome::Done)
}

pub fn text(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "scenario {}: integrator comparison", report.scenario);
    let _ = writeln!(out, "reference: {}", report.reference);
    let _ = writeln!(
        out,
        "reference self-check (RK4 at h vs 2h): |d alpha| = {:.2e} rad, |d omega_x| = {:.2e} rad/s\n",
        report.reference_self_check.0, report.reference_self_check.1
    );
    let _ = writeln!(
        out,
        "{:<9} {:>10} {:>9}  {:>12} {:>12}  {:>12} {:>10} {:>8}",
        "method", "step s", "rtol", "|d alpha|", "|d omega_x|", "rhs evals", "steps", "rejected"
    );
    for r in &report.rows {
        let step = r.step_s.map_or("-".to_string(), |h| format!("{h}"));
        let rtol = r.rtol.map_or("-".to_string(), |t| format!("{t:.0e}"));
        let _ = writeln!(
            out,
            "{:<9} {:>10} {:>9}  {:>12.3e} {:>12.3e}  {:>12} {:>10} {:>8}{}",
            r.method,
            step,
            rtol,
            r.alpha_error_rad,
            r.omega_x_error_rad_s,
            r.rhs_evaluations,
            r.steps,
            r.rejected_steps,
            r.error.as_ref().map(|e| format!("  FAILED: {e}")).unwrap_or_default()
        );
    }
    out
}
