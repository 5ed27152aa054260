//! Drawing the console from its state (reads only): header, charts of altitude, α and ω_x
//! with the averaged prediction, readouts, the jet panel with its strip chart, the event
//! log, the key line, and the help and outcome overlays.

use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Clear, Dataset, GraphType, LegendPosition, Paragraph, Wrap};

use super::app::{App, Prompt, Window};
use super::history::{History, Point};
use super::input::KEYS;
use crate::control::{JetFault, JetId, ThrusterMode};
use crate::integrate::{Method, seconds};
use crate::sim::{EndReason, Level, Sim, Status};

/// Colours, or none at all when NO_COLOR is set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Theme {
    pub color: bool,
}

impl Theme {
    /// Honours NO_COLOR (any non-empty value, see no-color.org).
    pub fn from_env() -> Self {
        Self { color: std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()) }
    }

    fn fg(&self, color: Color) -> Style {
        if self.color { Style::default().fg(color) } else { Style::default() }
    }

    /// A filled badge: coloured background, or reversed video without colour.
    fn highlight(&self, background: Color) -> Style {
        let bold = Style::default().add_modifier(Modifier::BOLD);
        if self.color { bold.fg(Color::Black).bg(background) } else { bold.add_modifier(Modifier::REVERSED) }
    }

    fn level(&self, level: Level) -> Style {
        match level {
            Level::Info => Style::default(),
            Level::Warning => self.fg(Color::Yellow),
            Level::Error => self.fg(Color::Red).add_modifier(Modifier::BOLD),
        }
    }
}

/// How the pacer is doing, for the header.
#[derive(Clone, Debug, PartialEq)]
pub struct Pace {
    pub warp: String,
    /// The machine could not keep up with the asked warp this frame.
    pub behind: bool,
    /// Sim seconds per wall second the machine achieves, over the asked warp.
    pub margin: Option<f64>,
}

/// Everything a frame shows.
pub struct Screen<'a> {
    pub app: &'a App,
    pub sim: &'a Sim,
    pub flight: &'a History,
    /// The recording's path, or why there is none.
    pub recording: &'a str,
    pub pace: Pace,
    pub theme: Theme,
    /// The flight against the law alone, once a drill or a campaign case has ended.
    pub debrief: Option<&'a crate::session::Debrief>,
}

pub fn draw(frame: &mut Frame, screen: &Screen) {
    let [header, body, footer] =
        Layout::vertical([Constraint::Length(2), Constraint::Min(10), Constraint::Length(1)])
            .areas(frame.area());
    draw_header(frame, header, screen);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(60), Constraint::Percentage(40)]).areas(body);
    let [charts, strip] = Layout::vertical([Constraint::Min(9), Constraint::Length(5)]).areas(left);
    draw_charts(frame, charts, screen);
    draw_strip(frame, strip, screen);
    let [readouts, jets, log] =
        Layout::vertical([Constraint::Length(7), Constraint::Length(6), Constraint::Min(3)]).areas(right);
    draw_readouts(frame, readouts, screen);
    draw_jets(frame, jets, screen);
    draw_log(frame, log, screen);
    draw_footer(frame, footer, screen);
    if screen.app.help {
        draw_help(frame, screen);
    } else if screen.sim.status() != &Status::Running {
        draw_outcome(frame, screen);
    }
}

/// RUNNING / PAUSED / DEPLOYED / FAILED / ENDED / STOPPED.
pub fn state_label(sim: &Sim, app: &App) -> &'static str {
    match sim.status() {
        Status::Running if app.paused => "PAUSED",
        Status::Running => "RUNNING",
        Status::Ended(EndReason::Parachute) => "DEPLOYED",
        Status::Ended(EndReason::Interrupted) => "STOPPED",
        Status::Ended(_) => "ENDED",
        Status::Failed(_) => "FAILED",
    }
}

fn integrator_label(sim: &Sim) -> String {
    let i = &sim.scenario().integrator;
    match i.method {
        Method::Fixed => format!("fixed Euler h={}", format_step(seconds(i.step_ns))),
        Method::Variable => format!(
            "variable Euler rtol={:e} h={}",
            i.tolerance.rtol,
            format_step(sim.stepper().current_step_s())
        ),
        Method::Rk4 => format!("RK4 h={}", format_step(seconds(i.step_ns))),
    }
}

fn format_step(step_s: f64) -> String {
    if step_s >= 1.0 {
        format!("{step_s} s")
    } else if step_s >= 1e-3 {
        format!("{} ms", round_sig(step_s * 1e3))
    } else {
        format!("{} us", round_sig(step_s * 1e6))
    }
}

fn round_sig(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

fn draw_header(frame: &mut Frame, area: Rect, s: &Screen) {
    let sim = s.sim;
    let state = state_label(sim, s.app);
    let state_style = match state {
        "RUNNING" => s.theme.fg(Color::Green),
        "PAUSED" => s.theme.fg(Color::Yellow),
        "DEPLOYED" => s.theme.fg(Color::Cyan),
        "FAILED" => s.theme.fg(Color::Red),
        _ => s.theme.fg(Color::Magenta),
    }
    .add_modifier(Modifier::BOLD | Modifier::REVERSED);
    let pace = match (s.pace.behind, s.pace.margin) {
        (true, Some(m)) => {
            Span::styled(format!(" BEHIND ({m:.2}x)"), s.theme.fg(Color::Red).add_modifier(Modifier::BOLD))
        }
        (true, None) => Span::styled(" BEHIND", s.theme.fg(Color::Red).add_modifier(Modifier::BOLD)),
        (false, Some(m)) => Span::raw(format!(" margin {}", format_margin(m))),
        (false, None) => Span::raw(""),
    };
    let line1 = Line::from(vec![
        Span::styled(" descent ", Style::default().add_modifier(Modifier::BOLD)),
        Span::raw(format!("{} ", sim.scenario().name)),
        Span::styled(format!(" {state} "), state_style),
        Span::raw(format!(
            "  t {:.3} s  H {:.0} m  warp {}",
            sim.time_s(),
            sim.state().altitude_m,
            s.pace.warp
        )),
        pace,
    ]);
    let control = match (sim.control_mode(), s.app.selected_parameter(sim)) {
        (crate::control::ControlMode::Manual, _) => format!("manual, {} ms pulses", s.app.pulse_ms),
        (mode, Some(parameter)) => format!(
            "{} {}={}",
            mode.name(),
            parameter.short_name(),
            sim.scenario().control.law_values.get(parameter.key)
        ),
        (mode, None) => mode.name().to_string(),
    };
    let replay = if s.app.replaying { "  REPLAY (t: take over)" } else { "" };
    // Which attitude model is flying, always: a rehearsal on the truth model must not be
    // mistaken for one on the paper's.
    let attitude = format!(" | attitude {}", sim.scenario().attitude.model.name());
    let line2 = Line::from(format!(
        " {}{attitude} | control {} | {} jets | rec {}{replay}",
        integrator_label(sim),
        control,
        sim.scenario().thrusters.mode.name(),
        s.recording
    ));
    frame.render_widget(Paragraph::new(vec![line1, line2]), area);
}

fn format_margin(margin: f64) -> String {
    if margin >= 100.0 { format!("{margin:.0}x") } else { format!("{margin:.1}x") }
}

/// The chart's time span for the window, so early on it does not jump.
fn time_span(window: Window, now_s: f64) -> (f64, f64) {
    match window {
        Window::Last(span) => {
            let span = f64::from(span);
            let end = now_s.max(span);
            (end - span, end)
        }
        Window::Whole => (0.0, now_s.max(1.0)),
    }
}

fn window_label(window: Window) -> String {
    match window {
        Window::Last(span) => format!("last {span} s"),
        Window::Whole => "whole flight".to_string(),
    }
}

fn draw_charts(frame: &mut Frame, area: Rect, s: &Screen) {
    let now_s = s.sim.time_s();
    let (t0, t1) = time_span(s.app.window, now_s);
    let visible: Vec<&Point> = s.flight.history.iter().filter(|p| p.time_s >= t0 && p.time_s <= t1).collect();
    let [altitude, alpha, omega] = Layout::vertical([Constraint::Ratio(1, 3); 3]).areas(area);
    let series = |f: fn(&Point) -> f64, scale: f64| -> Vec<(f64, f64)> {
        // NaN marks a value that does not exist (the averaged prediction of a gainless law).
        visible.iter().filter(|p| !f(p).is_nan()).map(|p| (p.time_s, f(p) * scale)).collect()
    };
    let span = window_label(s.app.window);
    let title = format!("altitude km, {span} ({t0:.0}-{t1:.0} s)");
    draw_chart(frame, altitude, s, &title, (t0, t1), &[("H", series(|p| p.altitude_m, 1e-3), Color::Cyan)]);
    draw_chart(
        frame,
        alpha,
        s,
        "alpha rad: simulated / averaged",
        (t0, t1),
        &[
            ("sim", series(|p| p.alpha_rad, 1.0), Color::Yellow),
            ("avg", series(|p| p.alpha_avg_rad, 1.0), Color::DarkGray),
        ],
    );
    draw_chart(
        frame,
        omega,
        s,
        "omega_x rad/s: simulated / averaged",
        (t0, t1),
        &[
            ("sim", series(|p| p.omega_x_rad_s, 1.0), Color::Magenta),
            ("avg", series(|p| p.omega_x_avg_rad_s, 1.0), Color::DarkGray),
        ],
    );
}

/// A chart series: legend name, points, colour.
type Series<'a> = (&'a str, Vec<(f64, f64)>, Color);

fn draw_chart(frame: &mut Frame, area: Rect, s: &Screen, title: &str, x: (f64, f64), series: &[Series]) {
    let (mut low, mut high) = series
        .iter()
        .flat_map(|(_, points, _)| points.iter().map(|(_, y)| *y))
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)));
    if !low.is_finite() {
        (low, high) = (0.0, 1.0);
    }
    if high - low < 1e-12 {
        (low, high) = (low - 0.5 * low.abs().max(1e-3), high + 0.5 * high.abs().max(1e-3));
    }
    let datasets = series
        .iter()
        .map(|(name, points, color)| {
            Dataset::default()
                .name(*name)
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(s.theme.fg(*color))
                .data(points)
        })
        .collect();
    let number = |v: f64| -> String {
        if v.abs() >= 100.0 {
            format!("{v:.0}")
        } else if v.abs() >= 1.0 {
            format!("{v:.2}")
        } else {
            format!("{v:.3}")
        }
    };
    // Time labels only where there is room: small charts keep their rows for the plot
    // (the window is in the altitude chart's title).
    let x_axis = Axis::default().bounds([x.0, x.1]);
    let x_axis = if area.height >= 12 {
        x_axis.labels([format!("{:.0}", x.0), format!("{:.0} s", x.1)])
    } else {
        x_axis
    };
    let chart = Chart::new(datasets)
        .block(Block::bordered().title(title.to_string()))
        .x_axis(x_axis)
        .y_axis(Axis::default().bounds([low, high]).labels([number(low), number(high)]))
        .legend_position(if series.len() > 1 { Some(LegendPosition::TopRight) } else { None })
        .hidden_legend_constraints((Constraint::Ratio(1, 3), Constraint::Ratio(1, 2)));
    frame.render_widget(chart, area);
}

fn draw_readouts(frame: &mut Frame, area: Rect, s: &Screen) {
    let sim = s.sim;
    let x = sim.state();
    let env = sim.environment();
    let sample = sim.sample_now();
    let bound = sim.scenario().k_alpha_bound;
    let k_style = if env.k_alpha > bound { s.theme.fg(Color::Red) } else { Style::default() };
    let phase_slow =
        sample.decay_limit_rad_s.is_some_and(|limit| limit > 0.0 && sample.phase_rate_rad_s.abs() < limit);
    let phase_style = if phase_slow { s.theme.fg(Color::Red) } else { Style::default() };
    let flag = if sample.averaging_violated {
        Span::styled("averaging assumption VIOLATED", s.theme.fg(Color::Red).add_modifier(Modifier::BOLD))
    } else {
        Span::styled("averaging assumptions hold", s.theme.fg(Color::Green))
    };
    let (v, q, mach, alpha, omega) =
        (x.velocity_m_s, env.dynamic_pressure_pa, sample.mach, x.alpha_rad, x.roll_rate_rad_s);
    let phase = sample.phase_rate_rad_s.abs();
    let limit = sample.decay_limit_rad_s.map_or_else(|| "n/a".to_string(), |l| format!("{l:.4}"));
    // Short labels where the column is narrow (80 columns).
    let lines = if area.width >= 42 {
        vec![
            Line::from(format!("V {v:.1} m/s  q {q:.1} Pa  Mach {mach:.2}")),
            Line::from(format!("alpha {alpha:.4} rad  omega_x {omega:.4} rad/s")),
            Line::from(Span::styled(
                format!("k_alpha {:.3} (bound {bound})  k_omega {:.2e}", env.k_alpha, env.k_omega),
                k_style,
            )),
            Line::from(Span::styled(format!("phase rate {phase:.4} vs eps*K {limit} rad/s"), phase_style)),
            Line::from(flag),
        ]
    } else {
        vec![
            Line::from(format!("V {v:.0} m/s q {q:.1} Pa M {mach:.1}")),
            Line::from(format!("alpha {alpha:.4} omega {omega:.4}")),
            Line::from(Span::styled(
                format!("k_a {:.3}/{bound} k_w {:.1e}", env.k_alpha, env.k_omega),
                k_style,
            )),
            Line::from(Span::styled(format!("phase {phase:.4} eps*K {limit}"), phase_style)),
            Line::from(flag),
        ]
    };
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title("readouts")), area);
}

fn draw_jets(frame: &mut Frame, area: Rect, s: &Screen) {
    let sim = s.sim;
    let on_mask = sim.sample_now().jets_on;
    let mut lines = Vec::new();
    for jet in JetId::ALL {
        let state = sim.jets().get(jet);
        let on = on_mask[jet.index()];
        let marker = match state.fault {
            // Five columns each, starting with a space: `transverse+` fills its name column.
            JetFault::FailedOff => Span::styled(" FAIL", s.theme.fg(Color::Red).add_modifier(Modifier::BOLD)),
            JetFault::StuckOn => Span::styled(" STCK", s.theme.fg(Color::Red).add_modifier(Modifier::BOLD)),
            JetFault::Nominal if on => Span::styled(" ON  ", s.theme.highlight(Color::Yellow)),
            JetFault::Nominal => Span::raw(" --  "),
        };
        let name_style = if jet == s.app.selected_jet {
            Style::default().add_modifier(Modifier::REVERSED)
        } else {
            Style::default()
        };
        let wide = area.width >= 48;
        let figures = if wide {
            format!(
                " {:>5} p {:>7.2} s {:>7.4} kg",
                state.pulses,
                seconds(state.on_ns),
                sim.propellant_kg_of(jet)
            )
        } else {
            format!(" {:>4}p{:>6.1}s", state.pulses, seconds(state.on_ns))
        };
        lines.push(Line::from(vec![
            Span::styled(format!("{:<11}", jet.name()), name_style),
            marker,
            Span::raw(figures),
        ]));
    }
    let title = match sim.scenario().thrusters.mode {
        ThrusterMode::Ideal => "jets (ideal)",
        ThrusterMode::Pulse => "jets",
    };
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
}

/// Firings along the charts' time axis: one row per jet, under a title line.
fn draw_strip(frame: &mut Frame, area: Rect, s: &Screen) {
    let (t0, t1) = time_span(s.app.window, s.sim.time_s());
    let label_width = 13;
    let width = (area.width as usize).saturating_sub(label_width + 1).max(1);
    let mut lines = vec![Line::from(Span::styled(
        format!(" jet firings, {t0:.0}-{t1:.0} s"),
        Style::default().add_modifier(Modifier::BOLD),
    ))];
    lines.extend(JetId::ALL.iter().map(|&jet| {
        Line::from(vec![
            Span::raw(format!(" {:<12}", jet.name())),
            Span::styled(strip(s.flight, jet, (t0, t1), width, s.sim.time_s()), s.theme.fg(Color::Yellow)),
        ])
    }));
    frame.render_widget(Paragraph::new(lines), area);
}

/// One character per time bucket: full where the jet fired in it.
/// One jet's firings over the window as `|` (on) and `.` (off), drawn up to `now_s` only: a
/// jet still on has not fired into the future.
fn strip(flight: &History, jet: JetId, (t0, t1): (f64, f64), width: usize, now_s: f64) -> String {
    let mut cells = vec![false; width];
    let bucket = (t1 - t0) / width as f64;
    for interval in flight.strip(jet).iter().rev() {
        let end = interval.end_s.unwrap_or(now_s).min(now_s);
        if end < t0 {
            break;
        }
        let first = (((interval.start_s - t0) / bucket).floor().max(0.0)) as usize;
        let last = (((end - t0) / bucket).floor().max(0.0) as usize).min(width.saturating_sub(1));
        for cell in cells.iter_mut().take(last + 1).skip(first) {
            *cell = true;
        }
    }
    cells.iter().map(|&on| if on { '|' } else { '.' }).collect()
}

fn draw_log(frame: &mut Frame, area: Rect, s: &Screen) {
    let rows = area.height.saturating_sub(2) as usize;
    let width = area.width.saturating_sub(2).max(10) as usize;
    // Newest at the bottom; long lines wrap (continuations indented under the text).
    let mut lines: Vec<Line> = Vec::new();
    for entry in s.flight.log.iter().rev() {
        let text = format!("{:>7.2} {}", entry.time_s, entry.text);
        let wrapped = wrap(&text, width, 8);
        for piece in wrapped.into_iter().rev() {
            lines.push(Line::from(Span::styled(piece, s.theme.level(entry.level))));
        }
        if lines.len() >= rows {
            break;
        }
    }
    lines.truncate(rows);
    lines.reverse();
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title("event log")), area);
}

/// Splits `text` into pieces of at most `width` characters, continuations indented.
fn wrap(text: &str, width: usize, indent: usize) -> Vec<String> {
    let chars: Vec<char> = text.chars().collect();
    let mut pieces = vec![chars.iter().take(width).collect::<String>()];
    let rest = width.saturating_sub(indent).max(1);
    let mut start = width;
    while start < chars.len() {
        let end = (start + rest).min(chars.len());
        pieces.push(format!("{}{}", " ".repeat(indent), chars[start..end].iter().collect::<String>()));
        start = end;
    }
    pieces
}

fn draw_footer(frame: &mut Frame, area: Rect, s: &Screen) {
    let line = match (&s.app.prompt, &s.app.status) {
        (Some(Prompt::Mark(text)), _) => {
            Line::from(format!(" mark note: {text}_   (Enter: drop the mark, Esc: cancel)"))
        }
        (Some(Prompt::Set(text)), _) => {
            Line::from(format!(" set key=value: {text}_   (Enter: apply, Esc: cancel)"))
        }
        (None, Some(status)) => Line::from(Span::styled(format!(" {status}"), s.theme.fg(Color::Yellow))),
        (None, None) => {
            let keys = if area.width >= 100 {
                " Space pause  . step  +/- warp  f fixed/variable  [ ] step  c control  1-4 fire  j x k r jets  z zoom  ? help  q quit"
            } else {
                " Spc pause . step +/- warp f method c ctrl 1-4 fire j/x/k/r jets ? help q quit"
            };
            Line::from(Span::styled(keys, Style::default().add_modifier(Modifier::DIM)))
        }
    };
    frame.render_widget(Paragraph::new(line), area);
}

fn centered(area: Rect, width: u16, height: u16) -> Rect {
    let width = width.min(area.width);
    let height = height.min(area.height);
    Rect { x: area.x + (area.width - width) / 2, y: area.y + (area.height - height) / 2, width, height }
}

fn draw_help(frame: &mut Frame, s: &Screen) {
    let area = centered(frame.area(), 78, KEYS.len() as u16 + 4);
    let mut lines: Vec<Line> = KEYS
        .iter()
        .map(|(keys, what)| {
            Line::from(vec![
                Span::styled(format!(" {keys:<9}"), Style::default().add_modifier(Modifier::BOLD)),
                Span::raw(*what),
            ])
        })
        .collect();
    lines.push(Line::from(Span::styled(" any key closes this help", s.theme.fg(Color::DarkGray))));
    frame.render_widget(Clear, area);
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title("keys")), area);
}

fn draw_outcome(frame: &mut Frame, s: &Screen) {
    let summary = s.sim.summary();
    let debrief = s.debrief.map(crate::session::Debrief::lines).unwrap_or_default();
    let area = centered(frame.area(), 70, 12 + debrief.len() as u16);
    let time = |t: Option<f64>| t.map_or_else(|| "never".to_string(), |t| format!("{t:.2} s"));
    let verdict = if summary.criteria_met { "criteria MET" } else { "criteria NOT MET" };
    let verdict_style = if summary.criteria_met { s.theme.fg(Color::Green) } else { s.theme.fg(Color::Red) }
        .add_modifier(Modifier::BOLD);
    let mut lines = vec![
        Line::from(format!(
            " {} at t = {:.3} s, H = {:.1} m",
            summary.end_reason.name().replace('_', " "),
            summary.end_time_s,
            summary.end_altitude_m
        )),
        Line::from(Span::styled(format!(" {verdict}"), verdict_style)),
    ];
    for c in &summary.criteria {
        lines.push(Line::from(format!("   {}", c.describe())));
    }
    lines.push(Line::from(format!(
        " settled: alpha {}, omega_x {}",
        time(summary.alpha_settle_s),
        time(summary.omega_x_settle_s)
    )));
    let pulses: u64 = summary.pulses.values().sum();
    lines.push(Line::from(format!(
        " {pulses} pulses, propellant {:.4} kg, Mach {:.2}",
        summary.propellant_kg, summary.mach_end
    )));
    if let Some(error) = &summary.error {
        lines.push(Line::from(Span::styled(format!(" {error}"), s.theme.fg(Color::Red))));
    }
    lines.extend(debrief.into_iter().map(Line::from));
    lines.push(Line::from(Span::styled(
        " q: quit   R: restart",
        Style::default().add_modifier(Modifier::DIM),
    )));
    frame.render_widget(Clear, area);
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .alignment(Alignment::Left)
            .block(Block::bordered().title("outcome")),
        area,
    );
}

#[cfg(test)]
mod strip_tests {
    use super::*;

    #[test]
    fn a_jet_still_on_is_drawn_up_to_now_not_to_the_window_edge() {
        let mut flight = History::default();
        flight.strips[JetId::RollPlus.index()]
            .push(super::super::history::Interval { start_s: 5.0, end_s: None });
        let text = strip(&flight, JetId::RollPlus, (0.0, 60.0), 60, 10.0);
        assert_eq!(&text[..5], ".....");
        assert_eq!(&text[5..11], "||||||");
        assert!(text[11..].chars().all(|c| c == '.'), "{text}");
    }
}
