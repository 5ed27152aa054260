//! Human-readable text: the run summary and the list of built-in scenarios.

use std::fmt::Write;

use crate::scenario::builtin;
use crate::sim::Summary;

fn time(t: Option<f64>) -> String {
    t.map_or_else(|| "never".to_string(), |t| format!("{t:.2} s"))
}

/// The summary of MODEL.md section 10 as a block of text.
pub fn summary_text(s: &Summary) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "scenario {}: {} at t = {:.3} s",
        s.scenario,
        s.end_reason.replace('_', " "),
        s.end_time_s
    );
    if let Some(error) = &s.error {
        let _ = writeln!(out, "  error: {error}");
    }
    let _ = writeln!(
        out,
        "  end state      H {:.3} m, V {:.2} m/s, gamma {:.4} rad, Mach {:.2}, q {:.1} Pa",
        s.end_altitude_m,
        s.end_velocity_m_s,
        s.end_flight_path_angle_rad,
        s.mach_end,
        s.dynamic_pressure_end_pa
    );
    let _ = writeln!(
        out,
        "  attitude       alpha {:.5} rad (averaged prediction {:.3e}), omega_x {:.5} rad/s (averaged {:.3e})",
        s.alpha_end_rad, s.alpha_avg_end_rad, s.omega_x_end_rad_s, s.omega_x_avg_end_rad_s
    );
    let _ = writeln!(
        out,
        "  convergence    alpha first below threshold {}, settled {}; omega_x first below {}, settled {}",
        time(s.alpha_first_below_s),
        time(s.alpha_settle_s),
        time(s.omega_x_first_below_s),
        time(s.omega_x_settle_s)
    );
    let _ = writeln!(
        out,
        "  peaks          q {:.0} Pa at {:.1} s, deceleration {:.2} g at {:.1} s, k_alpha {:.3}, k_omega {:.3}",
        s.peak_dynamic_pressure_pa,
        s.peak_dynamic_pressure_at_s,
        s.peak_deceleration_g,
        s.peak_deceleration_at_s,
        s.peak_k_alpha,
        s.peak_k_omega
    );
    let _ = writeln!(
        out,
        "  averaging      k_alpha above {} from {}; phase rate below eps*K from {}",
        s.k_alpha_bound,
        time(s.k_alpha_bound_exceeded_at_s),
        time(s.phase_rate_too_slow_at_s)
    );
    let _ = writeln!(out, "  jets ({}, control {})", s.thrusters, s.control);
    for (jet, pulses) in &s.pulses {
        let _ = writeln!(
            out,
            "    {jet:<12} {pulses:>6} pulses  {:>9.3} s on  {:>9.5} kg",
            s.jet_on_time_s.get(jet).copied().unwrap_or_default(),
            s.propellant_kg_per_jet.get(jet).copied().unwrap_or_default()
        );
    }
    let _ = writeln!(out, "    propellant total {:.5} kg", s.propellant_kg);
    let _ = writeln!(
        out,
        "  integrator     {}: {} steps, {} rejected, {} right-hand-side evaluations",
        s.integrator, s.steps, s.rejected_steps, s.rhs_evaluations
    );
    let verdict = if s.criteria_met { "MET" } else { "NOT MET" };
    let details: Vec<String> = s.criteria.iter().map(|c| c.describe()).collect();
    let _ = writeln!(out, "  criteria       {verdict}: {}", details.join("; "));
    for warning in &s.warnings {
        let _ = writeln!(out, "  warning: {warning}");
    }
    out
}

/// `descent scenarios`.
pub fn scenario_list() -> String {
    let mut out = String::from("built-in scenarios (also in scenarios/*.toml):\n");
    for b in builtin::SCENARIOS {
        let description = toml::from_str::<toml::Table>(b.text)
            .ok()
            .and_then(|t| t.get("scenario")?.get("description")?.as_str().map(str::to_string))
            .unwrap_or_default();
        let marker = if b.name == builtin::DEFAULT { " (default)" } else { "" };
        let _ = writeln!(out, "  {:<24} {description}{marker}", b.name);
    }
    out
}
