//! `descent check`: the resolved parameters of a scenario, the derived constants of
//! docs/model.md sections 4–9 and the Euler stability limits.

use std::fmt::Write;

use descent_core::analysis;
use descent_core::control::{ControlMode, LawKind};
use descent_core::integrate::{StepControl, seconds};
use descent_core::motion::AttitudeModelKind;
use descent_core::sim::NO_GAINS;
use descent_scenario::{Briefing, Scenario};

pub fn describe(s: &Scenario) -> String {
    let mut out = String::new();
    let m = &s.config.model;
    let a = &m.amplitudes;
    let h = seconds(s.config.integrator.step_ns);
    let eps = m.epsilon;
    let _ = writeln!(out, "scenario {} ({}): OK", s.config.name, s.source.label());
    if !s.description.is_empty() {
        let _ = writeln!(out, "  {}", s.description);
    }
    for o in &s.overrides {
        let _ = writeln!(out, "  override: {}", o.text);
    }
    let _ = writeln!(out, "\nasymmetry (docs/model.md section 4)");
    let _ = writeln!(out, "  m_A   = {:.6}   theta1 = {:+.6} rad", a.m_a, a.theta1_rad);
    let _ = writeln!(out, "  m_xA  = {:.6}   theta2 = {:+.6} rad", a.m_xa, a.theta2_rad);
    let _ = writeln!(out, "  I_x/I = {:.6}   epsilon = {eps}", m.vehicle.inertia_ratio());
    let entry_env = m.environment(&s.config.entry);
    let _ = writeln!(
        out,
        "  at entry: q = {:.4} Pa, omega = {:.6} rad/s, k_alpha = {:.5}, k_omega = {:.3e} (bound {})",
        entry_env.dynamic_pressure_pa,
        entry_env.precession_rad_s,
        entry_env.k_alpha,
        entry_env.k_omega,
        s.config.k_alpha_bound
    );
    describe_rigid_body(&mut out, s, entry_env.precession_rad_s);
    describe_unread_inputs(&mut out, s);
    describe_law(&mut out, s, h);
    let t = &s.config.thrusters;
    let _ = writeln!(
        out,
        "\njets: mode {}, period {} s, min on {} s, Isp {} s",
        t.mode.name(),
        seconds(s.config.control.period_ns),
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
    let i = &s.config.integrator;
    let label = i.method.label();
    let method = match i.method.step_control() {
        StepControl::ErrorEstimate => format!(
            "{label}, first h {h} s, rtol {:e}, atol {:e}, h in [{}, {}] s",
            i.tolerance.rtol,
            i.tolerance.atol,
            seconds(i.min_step_ns),
            seconds(i.max_step_ns)
        ),
        StepControl::Grid => format!("{label}, h = {h} s"),
    };
    let _ = writeln!(out, "\nintegrator: {method}");
    describe_coning_energy(&mut out, s);
    let _ = writeln!(
        out,
        "atmosphere: {} (valid from {} to {} m); end at {} m or {} s; samples every {} s",
        m.atmosphere.label(),
        m.atmosphere.valid_range_m().0,
        m.atmosphere.valid_range_m().1,
        s.config.end.parachute_altitude_m,
        seconds(s.config.end.max_time_ns),
        seconds(s.config.sample_every_ns)
    );
    match descent_scenario::dispersion::Dispersions::parse(s) {
        Ok(d) if !d.is_empty() => {
            let _ = writeln!(out, "dispersions (for descent mc):");
            for (key, spread) in &d.keys {
                let text = match spread {
                    descent_scenario::dispersion::Spread::Normal { mean, sigma, min, max } => {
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
                    descent_scenario::dispersion::Spread::Uniform { min, max } => {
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
    if !s.config.events.is_empty() {
        let _ = writeln!(out, "events:");
        for line in s.event_lines(Briefing::Full) {
            let _ = writeln!(out, "  {line}");
        }
    }
    describe_malfunctions(&mut out, s);
    describe_procedures(&mut out, s);
    out
}

/// The procedures alarms and malfunctions call, with their steps.
fn describe_procedures(out: &mut String, s: &Scenario) {
    if s.config.procedures.is_empty() {
        return;
    }
    let _ = writeln!(out, "procedures (the console shows them when called; Enter or :step N checks a step):");
    for procedure in s.config.procedures.iter() {
        let _ = writeln!(
            out,
            "  {}: {}, called by {}",
            procedure.id,
            procedure.title,
            procedure.caller.describe()
        );
        for (number, step) in procedure.steps.iter().enumerate() {
            let _ = writeln!(out, "      {}. {step}", number + 1);
        }
    }
}

/// The scenario's malfunction library: what each does, what starts it and what the debrief
/// expects of the operator.
fn describe_malfunctions(out: &mut String, s: &Scenario) {
    let library = &s.malfunctions;
    if library.entries.is_empty() {
        return;
    }
    let _ = writeln!(out, "malfunctions (fly them with --malfunction ID[,ID...]):");
    for entry in &library.entries {
        let m = &entry.malfunction;
        let actions: Vec<String> = m.actions.iter().map(|a| a.describe()).collect();
        let recoverable = if m.recoverable { "" } else { "; not recoverable" };
        let _ = writeln!(out, "  {}: {}", m.id, entry.title);
        let _ = writeln!(out, "      {}: {}{recoverable}", entry.trigger_text(library), actions.join(", "));
        let mut expected = Vec::new();
        if let Some(seconds) = m.expect.ack_within_s {
            expected.push(format!("acknowledge within {seconds} s"));
        }
        if let Some(command) = &m.expect.command {
            expected.push(format!("`{}` within {} s", command.text(), command.within_s));
        }
        if !expected.is_empty() {
            let _ = writeln!(out, "      expected: {}", expected.join(", "));
        }
    }
}

/// A body model's coning modes at entry (docs/model.md section 13) and the inputs it reads
/// beyond the paper's (section 14); nothing for the paper model, whose check reads as it
/// always did.
fn describe_rigid_body(out: &mut String, s: &Scenario, omega_rad_s: f64) {
    let model = s.config.attitude.model;
    if !model.has_body() {
        return;
    }
    let (lambda_plus, lambda_minus, omega_alpha) = descent_core::model::rigid_body::mode_frequencies(
        s.config.model.vehicle.inertia_ratio(),
        s.config.entry.roll_rate_rad_s,
        omega_rad_s,
    );
    let section = if model == AttitudeModelKind::SixDof { 14 } else { 13 };
    let _ = writeln!(
        out,
        "\n{model} attitude (docs/model.md section {section}), transverse gate {} rad",
        s.config.attitude.transverse_gate_rad
    );
    let _ = writeln!(
        out,
        "  at entry: omega_alpha = {omega_alpha:.6} rad/s, lambda+ = {:+.6}, lambda- = {:+.6} rad/s",
        lambda_plus, lambda_minus
    );
    if omega_alpha > 0.0 {
        let _ = writeln!(
            out,
            "  transverse authority against the paper's mapping: omega/omega_alpha = {:.4}",
            omega_rad_s / omega_alpha
        );
    }
    let body = &s.config.attitude.body;
    let _ = writeln!(out, "  pitch damping C_mq + C_malphadot = {} (negative damps)", body.c_mq);
    if model == AttitudeModelKind::SixDof {
        describe_six_dof_inputs(out, s);
    }
}

/// The inputs the scenario gives that the model flying does not read (they are read by
/// six_dof, or by the body models), so that setting one on another model is not a silent
/// no-op.
fn describe_unread_inputs(out: &mut String, s: &Scenario) {
    let model = s.config.attitude.model;
    let body = &s.config.attitude.body;
    let mut unread: Vec<&str> = Vec::new();
    if model != AttitudeModelKind::SixDof {
        if body.cm_offset_m.is_some() {
            unread.push("vehicle.cm_offset_m");
        }
        if body.shape_moment.is_some() {
            unread.push("aero.shape_moment");
        }
        if body.planet_rotation_rad_s != 0.0 {
            unread.push("planet.rotation_rad_s");
        }
    }
    if !model.has_body() && body.c_mq != 0.0 {
        unread.push("aero.c_mq");
    }
    if !unread.is_empty() {
        let _ = writeln!(out, "  note: attitude.model = \"{model}\" does not read {}", unread.join(", "));
    }
}

/// The physical inputs six_dof flies, each given or mapped from the paper's Δ, ε, m_y0, m_z0.
fn describe_six_dof_inputs(out: &mut String, s: &Scenario) {
    let body = &s.config.attitude.body;
    let inputs = descent_core::motion::SixDof::inputs(&s.config.model, &s.config.attitude);
    let origin = |given: bool| if given { "given" } else { "mapped from the paper's inputs" };
    let [y, z] = inputs.cm_offset_m;
    let _ = writeln!(
        out,
        "  centre of mass off the axis: y {:.6} m, z {:.6} m ({})",
        y,
        z,
        origin(body.cm_offset_m.is_some())
    );
    let [my, mz] = inputs.shape_moment;
    let _ = writeln!(
        out,
        "  shape moment coefficients: y {my:.6e}, z {mz:.6e} ({})",
        origin(body.shape_moment.is_some())
    );
    let _ = writeln!(
        out,
        "  Mars rotation {} rad/s about the entry plane's normal; the normal force opposes the transverse wind",
        body.planet_rotation_rad_s
    );
}

/// What the fixed step does to a body's coning energy over the flight (nothing for the
/// paper model or an error-controlled step).
fn describe_coning_energy(out: &mut String, s: &Scenario) {
    let Some(growth) = analysis::energy::coning_energy_growth(&s.config) else {
        return;
    };
    let _ = writeln!(
        out,
        "  coning energy over the flight (uncontrolled trajectory): x{} in the fast mode (limit {}), x{} in the slow",
        analysis::energy::factor_text(growth.factor),
        analysis::energy::ENERGY_FACTOR_LIMIT,
        analysis::energy::factor_text(growth.slow_factor)
    );
    if growth.exceeds_limit() {
        let _ = writeln!(out, "  warning: {}", growth.warning());
    }
}

/// The law the scenario names, its parameters, and what its gains imply (the averaged time
/// constants and the discrete averaged solution) when it has gains.
fn describe_law(out: &mut String, s: &Scenario, h: f64) {
    let eps = s.config.model.epsilon;
    let _ =
        writeln!(out, "\ncontrol law (docs/model.md sections 6 and 12): {}", s.config.control.mode.name());
    let kind = s.config.control.mode.law().unwrap_or(LawKind::Bellman);
    if s.config.control.mode == ControlMode::Off {
        let _ = writeln!(out, "  off; a control_on event would put the {} law in command", kind.name());
    }
    for parameter in kind.parameters() {
        let value = s.config.control.law_values.get(parameter.key);
        let _ = writeln!(out, "  {:<38} = {value}   ({})", parameter.key, parameter.about);
    }
    let Some(gains) = kind.build(&s.config.control.law_values).gains() else {
        let _ = writeln!(out, "  gains, averaged time constants and discrete averaged solution: {NO_GAINS}");
        return;
    };
    if kind == LawKind::Bellman {
        let _ = writeln!(out, "  K_alpha = sqrt(a_alpha/b_alpha) = {:.6}", gains.k_alpha);
        let _ = writeln!(out, "  K_omega = sqrt(a_omega/b_omega) = {:.6}", gains.k_omega);
    } else {
        let _ = writeln!(out, "  K_alpha = {:.6}, K_omega = {:.6}", gains.k_alpha, gains.k_omega);
    }
    let _ = writeln!(
        out,
        "  averaged time constants 1/(eps K): alpha {:.3} s, omega_x {:.3} s",
        1.0 / (eps * gains.k_alpha),
        1.0 / (eps * gains.k_omega)
    );
    let _ = writeln!(out, "\ndiscrete averaged solution (docs/model.md section 9), h = {h} s");
    for (name, gain) in [("alpha", gains.k_alpha), ("omega_x", gains.k_omega)] {
        let lambda = analysis::lambda(eps, gain, h);
        let _ = writeln!(
            out,
            "  lambda_{name:<7} = 1 - eps h K = {lambda:.9}   Euler stable for h < 2/(eps K) = {:.4} s",
            analysis::stability_limit_s(eps, gain)
        );
    }
}
