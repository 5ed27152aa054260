//! The run summary as the block of text `descent sim` prints and the recording keeps.

use std::fmt;

use super::{EndReason, Summary};

/// What the averaged prediction and the phase-rate check say under a law without gains.
pub const NO_GAINS: &str = "n/a (law has no gains)";

fn time(t: Option<f64>) -> String {
    t.map_or_else(|| "never".to_string(), |t| format!("{t:.2} s"))
}

/// Why a run did not reach the parachute, in words.
fn no_deploy(end: super::RunEnd) -> &'static str {
    use super::RunEnd;
    match end {
        RunEnd::PARACHUTE => "it did",
        RunEnd::Ended(EndReason::Ground) => "the ground was reached first",
        RunEnd::Ended(EndReason::TimeLimit) => "the time limit came first",
        RunEnd::Ended(EndReason::Quit) => "the operator quit",
        RunEnd::Ended(EndReason::Interrupted) => "the run was interrupted",
        RunEnd::Failed => "the run failed",
        RunEnd::LawFault => "the external law failed",
        RunEnd::Running => "the run is still going",
    }
}

/// The summary of docs/model.md section 10 as a block of text.
impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self;
        writeln!(
            f,
            "scenario {}: {} at t = {:.3} s",
            s.scenario,
            s.end_reason.name().replace('_', " "),
            s.end_time_s
        )?;
        if let Some(error) = &s.error {
            writeln!(f, "  error: {error}")?;
        }
        writeln!(
            f,
            "  end state      H {:.3} m, V {:.2} m/s, gamma {:.4} rad, Mach {:.2}, q {:.1} Pa",
            s.end_altitude_m,
            s.end_velocity_m_s,
            s.end_flight_path_angle_rad,
            s.mach_end,
            s.dynamic_pressure_end_pa
        )?;
        match (s.alpha_avg_end_rad, s.omega_x_avg_end_rad_s) {
            (Some(alpha_avg), Some(omega_avg)) => writeln!(
                f,
                "  attitude       alpha {:.5} rad (averaged prediction {alpha_avg:.3e}), omega_x {:.5} rad/s (averaged {omega_avg:.3e})",
                s.alpha_end_rad, s.omega_x_end_rad_s
            )?,
            _ => writeln!(
                f,
                "  attitude       alpha {:.5} rad, omega_x {:.5} rad/s (averaged prediction {NO_GAINS})",
                s.alpha_end_rad, s.omega_x_end_rad_s
            )?,
        }
        writeln!(
            f,
            "  envelope       alpha {:.5} rad (slowly varying amplitude at the end), max |alpha| {:.5} rad over the last 10 s",
            s.alpha_envelope_end_rad, s.alpha_max_last_10s_rad
        )?;
        writeln!(
            f,
            "  convergence    alpha first below threshold {}, settled {}; omega_x first below {}, settled {}",
            time(s.alpha_first_below_s),
            time(s.alpha_settle_s),
            time(s.omega_x_first_below_s),
            time(s.omega_x_settle_s)
        )?;
        writeln!(
            f,
            "  peaks          q {:.0} Pa at {:.1} s, deceleration {:.2} g at {:.1} s, k_alpha {:.3}, k_omega {:.3}",
            s.peak_dynamic_pressure_pa,
            s.peak_dynamic_pressure_at_s,
            s.peak_deceleration_g,
            s.peak_deceleration_at_s,
            s.peak_k_alpha,
            s.peak_k_omega
        )?;
        let k_alpha = match s.k_alpha_bound_exceeded_at_s {
            Some(_) => {
                format!("k_alpha above {} from {}", s.k_alpha_bound, time(s.k_alpha_bound_exceeded_at_s))
            }
            None => format!("k_alpha never above {}", s.k_alpha_bound),
        };
        let phase = match (s.alpha_avg_end_rad, s.phase_rate_too_slow_at_s) {
            (None, _) => format!("phase rate against eps*K: {NO_GAINS}"),
            (Some(_), None) => "phase rate never below eps*K".to_string(),
            (Some(_), at) => format!("phase rate below eps*K from {}", time(at)),
        };
        writeln!(f, "  averaging      {k_alpha}; {phase}")?;
        let only = s.channels.map(|c| format!(" ({c} channel only)")).unwrap_or_default();
        match s.attitude_model {
            Some(model) => {
                writeln!(f, "  jets ({}, control {}{only}, attitude {model})", s.thrusters, s.control)?
            }
            None => writeln!(f, "  jets ({}, control {}{only})", s.thrusters, s.control)?,
        }
        for (jet, pulses) in &s.pulses {
            writeln!(
                f,
                "    {jet:<12} {pulses:>6} pulses  {:>9.3} s on  {:>9.5} kg",
                s.jet_on_time_s.get(jet).copied().unwrap_or_default(),
                s.propellant_kg_per_jet.get(jet).copied().unwrap_or_default()
            )?;
        }
        writeln!(f, "    propellant total {:.5} kg", s.propellant_kg)?;
        if !s.malfunctions_started_s.is_empty() {
            let started: Vec<String> = s
                .malfunctions_started_s
                .iter()
                .map(|(id, at)| match at {
                    Some(at) => format!("{id} at {at:.3} s"),
                    None => format!("{id} never started"),
                })
                .collect();
            writeln!(f, "  malfunctions   {}", started.join(", "))?;
        }
        writeln!(
            f,
            "  integrator     {}: {} steps, {} rejected, {} right-hand-side evaluations",
            s.integrator, s.steps, s.rejected_steps, s.rhs_evaluations
        )?;
        let verdict = match (s.criteria_met, s.end_reason) {
            (true, _) => "MET".to_string(),
            (false, super::RunEnd::PARACHUTE) => "NOT MET".to_string(),
            // The values may all be within their limits: what failed is the deploy itself.
            (false, end) => format!("NOT MET (no parachute deploy: {})", no_deploy(end)),
        };
        let details: Vec<String> = s.criteria.iter().map(|c| c.describe()).collect();
        writeln!(f, "  criteria       {verdict}: {}", details.join("; "))?;
        for warning in &s.warnings {
            writeln!(f, "  warning: {warning}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::reference;
    use crate::sim::{AnySim, MemoryRecorder};

    fn averaging_line(name: &str, edit: impl FnOnce(&mut crate::config::Config)) -> String {
        let mut config = reference::named(name).unwrap();
        config.end.max_time_ns = crate::integrate::ticks(40.0);
        edit(&mut config);
        let mut sim = AnySim::new(config);
        sim.run(&mut MemoryRecorder::default());
        let text = sim.summary().to_string();
        text.lines().find(|l| l.trim_start().starts_with("averaging")).unwrap_or_default().to_string()
    }

    #[test]
    fn the_averaging_line_says_never_rather_than_from_never() {
        let paper = averaging_line("bakry2022", |_| {});
        assert!(
            paper.contains("k_alpha above 0.3 from 30.04 s; phase rate below eps*K from 0.00 s"),
            "{paper}"
        );
        let quiet = averaging_line("bakry2022-averaging", |_| {});
        assert!(quiet.contains("k_alpha never above 0.3; phase rate never below eps*K"), "{quiet}");
        let gainless = averaging_line("bakry2022-averaging", |c| {
            c.control.mode = crate::control::ControlMode::Law(crate::control::LawKind::Deadband)
        });
        assert!(gainless.contains("phase rate against eps*K: n/a"), "{gainless}");
        assert!(!format!("{paper}{quiet}{gainless}").contains("from never"));
    }
}
