//! `descent check`: the resolved parameters of a scenario, the derived constants of
//! MODEL.md sections 4–9 and the Euler stability limits.

use std::fmt::Write;

use crate::analysis;
use crate::control::BellmanLaw;
use crate::integrate::{Method, seconds};
use crate::scenario::{EventAction, Scenario};

pub fn describe(s: &Scenario) -> String {
    let mut out = String::new();
    let m = &s.model;
    let a = &m.amplitudes;
    let law = BellmanLaw::from_weights(&s.control.weights);
    let h = seconds(s.integrator.step_ns);
    let eps = m.epsilon;
    let _ = writeln!(out, "scenario {} ({}): OK", s.name, s.source.label());
    if !s.description.is_empty() {
        let _ = writeln!(out, "  {}", s.description);
    }
    for o in &s.overrides {
        let _ = writeln!(out, "  override: {}", o.text);
    }
    let _ = writeln!(out, "\nasymmetry (MODEL.md section 4)");
    let _ = writeln!(out, "  m_A   = {:.6}   theta1 = {:+.6} rad", a.m_a, a.theta1_rad);
    let _ = writeln!(out, "  m_xA  = {:.6}   theta2 = {:+.6} rad", a.m_xa, a.theta2_rad);
    let _ = writeln!(out, "  I_x/I = {:.6}   epsilon = {eps}", m.vehicle.inertia_ratio());
    let entry_env = m.environment(&s.entry);
    let _ = writeln!(
        out,
        "  at entry: q = {:.4} Pa, omega = {:.6} rad/s, k_alpha = {:.5}, k_omega = {:.3e} (bound {})",
        entry_env.dynamic_pressure_pa,
        entry_env.precession_rad_s,
        entry_env.k_alpha,
        entry_env.k_omega,
        s.k_alpha_bound
    );
    let _ = writeln!(out, "\ncontrol law (MODEL.md section 6): {}", s.control.mode.name());
    let _ = writeln!(out, "  K_alpha = sqrt(a_alpha/b_alpha) = {:.6}", law.k_alpha);
    let _ = writeln!(out, "  K_omega = sqrt(a_omega/b_omega) = {:.6}", law.k_omega);
    let _ = writeln!(
        out,
        "  averaged time constants 1/(eps K): alpha {:.3} s, omega_x {:.3} s",
        1.0 / (eps * law.k_alpha),
        1.0 / (eps * law.k_omega)
    );
    let _ = writeln!(out, "\ndiscrete averaged solution (MODEL.md section 9), h = {h} s");
    for (name, gain) in [("alpha", law.k_alpha), ("omega_x", law.k_omega)] {
        let lambda = analysis::lambda(eps, gain, h);
        let _ = writeln!(
            out,
            "  lambda_{name:<7} = 1 - eps h K = {lambda:.9}   Euler stable for h < 2/(eps K) = {:.4} s",
            analysis::stability_limit_s(eps, gain)
        );
    }
    let t = &s.thrusters;
    let _ = writeln!(
        out,
        "\njets: mode {}, period {} s, min on {} s, Isp {} s",
        t.mode.name(),
        seconds(s.control.period_ns),
        seconds(t.min_on_ns),
        t.isp_s
    );
    let _ = writeln!(
        out,
        "  roll pair       {} N at {} m = {} N*m",
        t.roll.thrust_n,
        t.roll.arm_m,
        t.roll.authority_n_m()
    );
    let _ = writeln!(
        out,
        "  transverse pair {} N at {} m = {} N*m",
        t.transverse.thrust_n,
        t.transverse.arm_m,
        t.transverse.authority_n_m()
    );
    let i = &s.integrator;
    let method = match i.method {
        Method::Variable => format!(
            "variable Euler, first h {h} s, rtol {:e}, atol {:e}, h in [{}, {}] s",
            i.tolerance.rtol,
            i.tolerance.atol,
            seconds(i.min_step_ns),
            seconds(i.max_step_ns)
        ),
        Method::Fixed => format!("fixed Euler, h = {h} s"),
        Method::Rk4 => format!("RK4 (reference), h = {h} s"),
    };
    let _ = writeln!(out, "\nintegrator: {method}");
    let _ = writeln!(
        out,
        "atmosphere: {} (valid {:?} m); end at {} m or {} s; samples every {} s",
        m.atmosphere.label(),
        m.atmosphere.valid_range_m(),
        s.end.parachute_altitude_m,
        seconds(s.end.max_time_ns),
        seconds(s.sample_every_ns)
    );
    match crate::scenario::dispersion::Dispersions::parse(s) {
        Ok(d) if !d.is_empty() => {
            let _ = writeln!(out, "dispersions (for descent mc):");
            for (key, spread) in &d.keys {
                let text = match spread {
                    crate::scenario::dispersion::Spread::Normal { mean, sigma, min, max } => {
                        let bounds = match (min, max) {
                            (None, None) => String::new(),
                            (lo, hi) => format!(
                                " truncated to [{}, {}]",
                                lo.map_or("-inf".into(), |v| v.to_string()),
                                hi.map_or("inf".into(), |v| v.to_string())
                            ),
                        };
                        format!("normal, mean {mean}, sigma {sigma}{bounds}")
                    }
                    crate::scenario::dispersion::Spread::Uniform { min, max } => {
                        format!("uniform in [{min}, {max}]")
                    }
                };
                let _ = writeln!(out, "  {key:<32} {text}");
            }
            for (jet, risk) in &d.jets {
                let _ = writeln!(
                    out,
                    "  jet {jet:<28} fails off {} / sticks on {} per descent, between {} s and {} s",
                    risk.fail_off, risk.stuck_on, risk.from_s, risk.to_s
                );
            }
        }
        Ok(_) => {}
        Err(e) => {
            let _ = writeln!(out, "dispersions: {e}");
        }
    }
    if !s.events.is_empty() {
        let _ = writeln!(out, "events:");
        for e in &s.events {
            let what = match &e.action {
                EventAction::FailOff(j) => format!("{j} fails off"),
                EventAction::StuckOn(j) => format!("{j} sticks on"),
                EventAction::Restore(j) => format!("{j} restored"),
                EventAction::ControlOff => "control off".to_string(),
                EventAction::ControlOn => "control on".to_string(),
                EventAction::Set { key, value } => format!("set {key} = {value}"),
            };
            let _ = writeln!(out, "  t = {:>8.3} s  {what}", seconds(e.at_ns));
        }
    }
    out
}
