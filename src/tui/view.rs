//! Drawing the console from its state (reads only): header, charts of altitude, α and ω_x
//! with the averaged prediction, readouts, the jet panel with its strip chart, the event
//! log, the key line, and the help and outcome overlays.

use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Clear, Dataset, GraphType, LegendPosition, Paragraph, Wrap};

use super::app::{App, Window};
use super::history::{History, Point, TickKind};
use super::keys::KEY_TABLE;
use super::pacer::PaceReading;
use super::prompt::{Prompt, PromptKind};
use crate::session::Sim;
use descent_core::control::{JetFault, JetId, ThrusterMode};
use descent_core::integrate::{StepControl, seconds};
use descent_core::sim::{AlarmClass, EndReason, Level, Status};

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
    pub reading: PaceReading,
}

/// The smallest terminal the console draws in.
pub const MIN_WIDTH: u16 = 80;
pub const MIN_HEIGHT: u16 = 24;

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
    /// The external law (name, version, last round trip), when one flies.
    pub law: Option<String>,
    /// While the deploy go/no-go question is open: the wall seconds left to answer it.
    pub deploy_call_left_s: Option<f64>,
    /// A drill: the timeline hides the scheduled jet faults.
    pub drill: bool,
}

pub fn draw(frame: &mut Frame, screen: &Screen) {
    let area = frame.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        draw_too_small(frame, area);
        return;
    }
    let [header, body, footer] =
        Layout::vertical([Constraint::Length(2), Constraint::Min(10), Constraint::Length(1)])
            .areas(frame.area());
    draw_header(frame, header, screen);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(60), Constraint::Percentage(40)]).areas(body);
    let [charts, strip] = Layout::vertical([Constraint::Min(9), Constraint::Length(5)]).areas(left);
    draw_charts(frame, charts, screen);
    draw_strip(frame, strip, screen);
    let alarms_height = alarm_panel_height(screen.sim.alarms().list().len(), right.height);
    let procedure = crate::tui::app::current_procedure(screen.sim);
    let procedure_height = procedure.map_or(0, |index| {
        let steps = screen.sim.config().procedures[index].steps.len() as u16;
        (steps + 2).min(right.height.saturating_sub(7 + 6 + alarms_height + 3))
    });
    let [readouts, jets, alarms, procedure_area, log] = Layout::vertical([
        Constraint::Length(7),
        Constraint::Length(6),
        Constraint::Length(alarms_height),
        Constraint::Length(procedure_height),
        Constraint::Min(3),
    ])
    .areas(right);
    draw_readouts(frame, readouts, screen);
    draw_jets(frame, jets, screen);
    if alarms_height > 0 {
        draw_alarms(frame, alarms, screen);
    }
    if let Some(index) = procedure.filter(|_| procedure_height >= 3) {
        draw_procedure(frame, procedure_area, screen, index);
    }
    draw_log(frame, log, screen);
    draw_footer(frame, footer, screen);
    if screen.app.help {
        draw_help(frame, screen);
    } else if screen.app.timeline {
        draw_timeline(frame, screen);
    } else if screen.sim.status() != &Status::Running && !screen.app.outcome_hidden {
        draw_outcome(frame, screen);
    }
}

/// The alarm list's rows: one per alarm (up to five) and its border, when the column keeps
/// five rows of log below it; none without alarms.
fn alarm_panel_height(alarms: usize, column_height: u16) -> u16 {
    let room = column_height.saturating_sub(7 + 6 + 5);
    let wanted = if alarms == 0 { 0 } else { 2 + alarms.min(5) as u16 };
    if room >= 3 { wanted.min(room) } else { 0 }
}

/// The procedure on screen: its steps, checked `[x]` with their time or open `[ ]`, the
/// next one marked `>` (what Enter checks).
fn draw_procedure(frame: &mut Frame, area: Rect, s: &Screen, index: usize) {
    let procedure = &s.sim.config().procedures[index];
    let progress = &s.sim.procedures()[index];
    let next = progress.next_step();
    let width = area.width.saturating_sub(2) as usize;
    let lines: Vec<Line> = procedure
        .steps
        .iter()
        .zip(&progress.checked_ns)
        .enumerate()
        .map(|(i, (step, checked))| {
            let number = i + 1;
            let (mark, style) = match checked {
                Some(_) => ("[x]", Style::default().add_modifier(Modifier::DIM)),
                None if next == Some(number) => ("[ ]", s.theme.fg(Color::Cyan).add_modifier(Modifier::BOLD)),
                None => ("[ ]", Style::default()),
            };
            let pointer = if next == Some(number) { '>' } else { ' ' };
            let text = format!("{pointer}{number} {mark} {step}");
            Line::from(Span::styled(shorten_end(&text, width), style))
        })
        .collect();
    let title = format!("{} (Enter: step {})", procedure.title, next.unwrap_or(0));
    let block = Block::bordered().title(shorten_end(&title, width));
    frame.render_widget(Paragraph::new(lines).block(block), area);
}

/// The alarms, those waiting for an acknowledgement first, then the newest: time, class,
/// text, and when acknowledged (an unacknowledged warning or caution in its colour).
fn draw_alarms(frame: &mut Frame, area: Rect, s: &Screen) {
    let rows = area.height.saturating_sub(2) as usize;
    let list = s.sim.alarms().list();
    // Those waiting for an acknowledgement first, warnings before cautions; then the newest.
    let mut shown: Vec<&descent_core::sim::Alarm> = list.iter().rev().collect();
    shown.sort_by_key(|a| (a.acknowledged_ns.is_some(), a.class));
    let lines: Vec<Line> = shown
        .into_iter()
        .take(rows)
        .map(|alarm| {
            let (tag, color) = match alarm.class {
                AlarmClass::Warning => ("WARN", Color::Red),
                AlarmClass::Caution => ("CAUT", Color::Yellow),
                AlarmClass::Advisory => ("ADV ", Color::DarkGray),
            };
            let pending = alarm.acknowledged_ns.is_none();
            let style =
                if pending { s.theme.fg(color).add_modifier(Modifier::BOLD) } else { Style::default() };
            let state = match (alarm.acknowledged_ns, alarm.cleared_ns) {
                (None, _) => "  unack".to_string(),
                (Some(_), _) if alarm.class == AlarmClass::Advisory => String::new(),
                (Some(t), None) => format!("  ack {:.2}", seconds(t)),
                (Some(t), Some(_)) => format!("  ack {:.2}, cleared", seconds(t)),
            };
            Line::from(vec![
                Span::raw(format!("{:>7.2} ", seconds(alarm.raised_ns))),
                Span::styled(format!("{tag} {}", alarm.text), style),
                Span::styled(state, s.theme.fg(Color::DarkGray)),
            ])
        })
        .collect();
    let more = list.len().saturating_sub(rows);
    let title =
        if more > 0 { format!("alarms ({more} more)") } else { "alarms (a acknowledges)".to_string() };
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
}

fn draw_too_small(frame: &mut Frame, area: Rect) {
    let text = format!(
        "terminal too small: {}x{}, need {MIN_WIDTH}x{MIN_HEIGHT}; the flight is paused until then",
        area.width, area.height
    );
    // Wrapped over as many rows as it takes, centred.
    let rows = (text.chars().count() as u16).div_ceil(area.width.max(1)).saturating_add(1).min(area.height);
    let y = area.y + area.height.saturating_sub(rows) / 2;
    let lines = Rect { x: area.x, y, width: area.width, height: rows };
    frame.render_widget(Paragraph::new(text).alignment(Alignment::Center).wrap(Wrap { trim: true }), lines);
}

/// Pieces of a line with priorities: the lowest go first when the line is too narrow.
struct Fitted<'a> {
    pieces: Vec<(u8, Span<'a>)>,
}

impl<'a> Fitted<'a> {
    fn new() -> Self {
        Self { pieces: Vec::new() }
    }

    fn push(&mut self, priority: u8, span: Span<'a>) {
        self.pieces.push((priority, span));
    }

    fn width(&self) -> usize {
        self.pieces.iter().map(|(_, s)| s.width()).sum()
    }

    /// Drops the lowest-priority pieces (the latest of equals first) until the line fits.
    fn fit(mut self, width: usize) -> Line<'a> {
        while self.width() > width {
            let Some(lowest) = self.pieces.iter().map(|(p, _)| *p).min() else { break };
            let Some(at) = self.pieces.iter().rposition(|(p, _)| *p == lowest) else { break };
            self.pieces.remove(at);
        }
        Line::from(self.pieces.into_iter().map(|(_, s)| s).collect::<Vec<_>>())
    }
}

/// `text` cut to `max` characters by an ellipsis at the end (a step keeps its start).
fn shorten_end(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        return text.to_string();
    }
    let kept: String = text.chars().take(max.saturating_sub(3)).collect();
    format!("{kept}...")
}

/// `text` cut to `max` characters by an ellipsis in the middle (paths keep both ends).
pub fn shorten_middle(text: &str, max: usize) -> String {
    let chars: Vec<char> = text.chars().collect();
    if chars.len() <= max {
        return text.to_string();
    }
    if max < 5 {
        return chars[chars.len() - max..].iter().collect();
    }
    let head = (max - 3) / 2;
    let tail = max - 3 - head;
    format!(
        "{}...{}",
        chars[..head].iter().collect::<String>(),
        chars[chars.len() - tail..].iter().collect::<String>()
    )
}

/// Time and altitude to the parachute at the present descent rate, if descending.
pub fn to_go(sim: &Sim) -> Option<(f64, f64)> {
    let x = sim.state();
    let height_m = x.altitude_m - sim.config().end_altitude_m();
    let sink_m_s = -x.velocity_m_s * x.flight_path_rad.sin();
    (sim.is_running() && height_m > 0.0 && sink_m_s > 0.0).then(|| (height_m / sink_m_s, height_m))
}

/// RUNNING / PAUSED / DEPLOYED / FAILED / ENDED / STOPPED.
pub fn state_label(sim: &Sim, app: &App) -> &'static str {
    match sim.status() {
        Status::Running if app.paused => "PAUSED",
        Status::Running => "RUNNING",
        Status::Ended(EndReason::Parachute) => "DEPLOYED",
        Status::Ended(EndReason::Interrupted) => "STOPPED",
        Status::Ended(EndReason::Quit) => "QUIT",
        Status::Ended(_) => "ENDED",
        Status::Failed(_) => "FAILED",
    }
}

fn integrator_label(sim: &Sim) -> String {
    let i = &sim.config().integrator;
    let h = format_step(sim.stepper().current_step_s());
    match i.method.step_control() {
        StepControl::Grid => format!("{} h={h}", i.method.label()),
        StepControl::ErrorEstimate => format!("{} rtol={:e} h={h}", i.method.label(), i.tolerance.rtol),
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
    let width = area.width as usize;
    let state = state_label(sim, s.app);
    let state_style = match state {
        "RUNNING" => s.theme.fg(Color::Green),
        "PAUSED" => s.theme.fg(Color::Yellow),
        "DEPLOYED" => s.theme.fg(Color::Cyan),
        "FAILED" => s.theme.fg(Color::Red),
        _ => s.theme.fg(Color::Magenta),
    }
    .add_modifier(Modifier::BOLD | Modifier::REVERSED);
    let bold = Style::default().add_modifier(Modifier::BOLD);
    let mut line1 = Fitted::new();
    // Narrow, the scenario's name and the time to go outrank the program's name and the
    // margin (a BEHIND reading stays: it says the warp is not kept).
    line1.push(2, Span::styled(" descent ", bold));
    line1.push(6, Span::raw(format!(" {} ", shorten_middle(&sim.config().name, 28))));
    line1.push(10, Span::styled(format!(" {state} "), state_style));
    if s.app.replaying {
        line1.push(9, Span::styled(" REPLAY ", s.theme.highlight(Color::Magenta)));
    }
    // The master alarms outrank everything but the state: an operator must see them.
    let alarms = sim.alarms();
    if alarms.master(AlarmClass::Warning) {
        line1.push(
            10,
            Span::styled(" MASTER WARNING ", s.theme.highlight(Color::Red).add_modifier(Modifier::BOLD)),
        );
    }
    if alarms.master(AlarmClass::Caution) {
        line1.push(
            10,
            Span::styled(" MASTER CAUTION ", s.theme.highlight(Color::Yellow).add_modifier(Modifier::BOLD)),
        );
    }
    line1.push(10, Span::raw(format!("  t {:.3} s", sim.time_s())));
    line1.push(6, Span::raw(format!("  H {:.0} m", sim.state().altitude_m)));
    if let Some((time_s, height_m)) = to_go(sim) {
        line1.push(5, Span::raw(format!("  to go \u{2248}{time_s:.0} s / {:.1} km", height_m * 1e-3)));
    }
    line1.push(8, Span::raw(format!("  warp {}", s.pace.warp)));
    let pace_priority = if matches!(s.pace.reading, PaceReading::Behind(_)) { 8 } else { 4 };
    line1.push(pace_priority, pace_span(s));
    let control = match (sim.control_mode(), s.app.selected_parameter(sim)) {
        (descent_core::control::ControlMode::Manual, _) => format!("manual, {} ms pulses", s.app.pulse_ms),
        // Off and external have no parameter of ours to show.
        (mode, Some(parameter)) if mode.law().is_some() => format!(
            "{} {}={}",
            mode.name(),
            parameter.short_name(),
            sim.config().control.law_values.get(parameter.key)
        ),
        (mode, _) => mode.name().to_string(),
    };
    let mut line2 = Fitted::new();
    line2.push(6, Span::raw(format!(" {}", integrator_label(sim))));
    // Which attitude model is flying: a rehearsal on the truth model must not be
    // mistaken for one on the paper's.
    line2.push(7, Span::raw(format!(" | attitude {}", sim.config().attitude.model.name())));
    line2.push(9, Span::raw(format!(" | control {control}")));
    line2.push(3, Span::raw(format!(" | {} jets", sim.config().thrusters.mode.name())));
    let rec_room = width.saturating_sub(line2.width() + 7).max(12);
    line2.push(2, Span::raw(format!(" | rec {}", shorten_middle(s.recording, rec_room))));
    frame.render_widget(Paragraph::new(vec![line1.fit(width), line2.fit(width)]), area);
}

fn pace_span<'a>(s: &Screen) -> Span<'a> {
    let red = s.theme.fg(Color::Red).add_modifier(Modifier::BOLD);
    match s.pace.reading {
        PaceReading::Quiet => Span::raw(""),
        PaceReading::Margin(m) => Span::raw(format!("  margin {}", format_margin(m))),
        PaceReading::Behind(rate) => {
            Span::styled(format!("  BEHIND x{} of {}", format_rate(rate), s.pace.warp), red)
        }
        PaceReading::Achieved(rate) => Span::raw(format!("  achieved x{}", format_rate(rate))),
    }
}

fn format_rate(rate: f64) -> String {
    if rate >= 10.0 { format!("{rate:.0}") } else { format!("{rate:.1}") }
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
    let criteria = &s.sim.config().criteria;
    let level = |y: f64| vec![(t0, y), (t1, y)];
    let span = window_label(s.app.window);
    let title = format!("altitude km, {span} ({t0:.0}-{t1:.0} s)");
    let x = (t0, t1);
    let ticks = ticks_in(s.flight, x);
    let altitude_series = [Series::line("H", series(|p| p.altitude_m, 1e-3), Color::Cyan)];
    draw_chart(frame, altitude, s, &title, x, &altitude_series, &ticks);
    let alpha_series = [
        Series::line("sim", series(|p| p.alpha_rad, 1.0), Color::Yellow),
        Series::averaged(series(|p| p.alpha_avg_rad, 1.0)),
        Series::limit(level(criteria.alpha_max_rad)),
    ];
    draw_chart(frame, alpha, s, "alpha rad: sim, avg (dotted), deploy limit", x, &alpha_series, &ticks);
    let omega_series = [
        Series::line("sim", series(|p| p.omega_x_rad_s, 1.0), Color::Magenta),
        Series::averaged(series(|p| p.omega_x_avg_rad_s, 1.0)),
        Series::limit(level(criteria.omega_x_max_rad_s)),
        Series { name: "", ..Series::limit(level(-criteria.omega_x_max_rad_s)) },
    ];
    draw_chart(frame, omega, s, "omega_x rad/s: sim, avg, limit", x, &omega_series, &ticks);
}

/// A vertical tick on the charts: a mark (white, solid) or a rewind (magenta, dotted, so the
/// two stay apart without colour).
#[derive(Clone, Copy)]
struct Tick {
    time_s: f64,
    color: Color,
    dotted: bool,
}

/// How many dots a rewind's tick has from the bottom of a chart to its top.
const REWIND_DOTS: usize = 9;

/// The marks and rewinds inside the window.
fn ticks_in(flight: &History, (t0, t1): (f64, f64)) -> Vec<Tick> {
    flight
        .ticks
        .iter()
        .filter(|t| (t0..=t1).contains(&t.time_s))
        .map(|t| match t.kind {
            TickKind::Mark(_) => Tick { time_s: t.time_s, color: Color::White, dotted: false },
            TickKind::Rewind => Tick { time_s: t.time_s, color: Color::Magenta, dotted: true },
        })
        .collect()
}

/// A chart series: legend name, points, colour, and how it is drawn (the averaged
/// prediction is dotted, so it stays distinct from the simulated line without colour).
struct Series<'a> {
    name: &'a str,
    points: Vec<(f64, f64)>,
    color: Color,
    graph: GraphType,
    /// A reference line (a limit): the legend may cover it.
    reference: bool,
}

/// Every how many history points the dotted averaged prediction shows one.
const DOT_EVERY: usize = 8;

impl<'a> Series<'a> {
    fn line(name: &'a str, points: Vec<(f64, f64)>, color: Color) -> Self {
        Self { name, points, color, graph: GraphType::Line, reference: false }
    }

    fn averaged(points: Vec<(f64, f64)>) -> Self {
        let dots = points.into_iter().step_by(DOT_EVERY).collect();
        Self {
            name: "avg",
            points: dots,
            color: Color::LightBlue,
            graph: GraphType::Scatter,
            reference: false,
        }
    }

    fn limit(points: Vec<(f64, f64)>) -> Self {
        Self { name: "limit", points, color: Color::Red, graph: GraphType::Line, reference: true }
    }
}

/// The y range of every series, limits included: how far the state is from its deploy
/// limit is what the operator reads off these charts.
fn y_range(series: &[Series]) -> (f64, f64) {
    let (mut low, mut high) = series
        .iter()
        .flat_map(|s| s.points.iter().map(|(_, y)| *y))
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)));
    if !low.is_finite() {
        (low, high) = (0.0, 1.0);
    }
    if high - low < 1e-12 {
        (low, high) = (low - 0.5 * low.abs().max(1e-3), high + 0.5 * high.abs().max(1e-3));
    }
    (low, high)
}

/// The legend's corner: the one with the fewest points of the data series near it, so it
/// does not cover the newest data (top right, where a decaying α starts, is preferred).
fn legend_corner(series: &[Series], (t0, t1): (f64, f64), (low, high): (f64, f64)) -> LegendPosition {
    let corners = [
        (LegendPosition::TopRight, true, true),
        (LegendPosition::BottomRight, true, false),
        (LegendPosition::TopLeft, false, true),
        (LegendPosition::BottomLeft, false, false),
    ];
    let near = |(right, top): (bool, bool)| {
        series
            .iter()
            .filter(|s| !s.reference)
            .flat_map(|s| s.points.iter())
            .filter(|(t, y)| {
                let fx = (t - t0) / (t1 - t0).max(1e-9);
                let fy = (y - low) / (high - low).max(1e-12);
                (if right { fx > 0.7 } else { fx < 0.3 }) && (if top { fy > 0.6 } else { fy < 0.4 })
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|&(_, right, top)| near((right, top)))
        .map_or(LegendPosition::TopRight, |c| c.0)
}

fn draw_chart(
    frame: &mut Frame,
    area: Rect,
    s: &Screen,
    title: &str,
    x: (f64, f64),
    series: &[Series],
    ticks: &[Tick],
) {
    let (low, high) = y_range(series);
    let tick_lines: Vec<(Vec<(f64, f64)>, Tick)> = ticks
        .iter()
        .map(|&tick| {
            let points = if tick.dotted {
                let gap = (high - low) / (REWIND_DOTS - 1) as f64;
                (0..REWIND_DOTS).map(|i| (tick.time_s, low + gap * i as f64)).collect()
            } else {
                vec![(tick.time_s, low), (tick.time_s, high)]
            };
            (points, tick)
        })
        .collect();
    let mut datasets: Vec<Dataset> = series
        .iter()
        .map(|series| {
            let dataset = Dataset::default()
                .marker(Marker::Braille)
                .graph_type(series.graph)
                .style(s.theme.fg(series.color))
                .data(&series.points);
            if series.name.is_empty() { dataset } else { dataset.name(series.name) }
        })
        .collect();
    datasets.extend(tick_lines.iter().map(|(points, tick)| {
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(if tick.dotted { GraphType::Scatter } else { GraphType::Line })
            .style(s.theme.fg(tick.color))
            .data(points)
    }));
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
    let named = series.iter().filter(|s| !s.name.is_empty()).count();
    let chart = Chart::new(datasets)
        .block(Block::bordered().title(title.to_string()))
        .x_axis(x_axis)
        .y_axis(Axis::default().bounds([low, high]).labels([number(low), number(high)]))
        .legend_position((named > 1).then(|| legend_corner(series, x, (low, high))))
        .hidden_legend_constraints((Constraint::Ratio(1, 3), Constraint::Ratio(1, 2)));
    frame.render_widget(chart, area);
}

fn draw_readouts(frame: &mut Frame, area: Rect, s: &Screen) {
    let sim = s.sim;
    let env = sim.environment();
    let sample = sim.sample_now();
    // What the sensors read: a biased sensor fools the operator as it fools the law.
    let x = &sample.sensed();
    let bound = sim.config().k_alpha_bound;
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
    let mut lines = lines;
    if let Some(label) = &s.law {
        // The external law's line takes the phase rate's: without known gains there is no
        // eps*K to compare it with.
        let logged: Vec<String> =
            s.flight.law_log.iter().map(|(name, value)| format!("{name} {value:.3}")).collect();
        let text = if logged.is_empty() { label.clone() } else { format!("{label} | {}", logged.join(" ")) };
        let faulted = s.flight.law_faults > 0;
        lines[3] = Line::from(Span::styled(
            text,
            if faulted { s.theme.fg(Color::Yellow) } else { Style::default() },
        ));
    }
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
    let title = match sim.config().thrusters.mode {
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
    // Newest at the bottom; an entry is shown whole (its first line included) or not at
    // all, except the newest, which keeps its last rows if it alone is too long.
    let mut blocks: Vec<Vec<Line>> = Vec::new();
    let mut used = 0;
    let entries = s.flight.log.len();
    let scroll = crate::tui::app::clamp_log_scroll(s.app.log_scroll, entries);
    let found = s.app.log_search.as_deref().map(str::to_lowercase);
    for entry in s.flight.log.iter().rev().skip(scroll) {
        let text = format!("{:>7.2} {}", entry.time_s, entry.text);
        let pieces = wrap(&text, width, 8);
        if used + pieces.len() > rows && !blocks.is_empty() {
            break;
        }
        used += pieces.len();
        let mut style = s.theme.level(entry.level);
        if found.as_ref().is_some_and(|f| entry.text.to_lowercase().contains(f)) {
            style = style.add_modifier(Modifier::REVERSED);
        }
        blocks.push(pieces.into_iter().map(|piece| Line::from(Span::styled(piece, style))).collect());
        if used >= rows {
            break;
        }
    }
    let mut lines: Vec<Line> = blocks.into_iter().rev().flatten().collect();
    let excess = lines.len().saturating_sub(rows);
    lines.drain(..excess);
    let title = match scroll {
        0 => "event log".to_string(),
        newer => format!("event log ({newer} newer below; End follows)"),
    };
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
}

/// Splits `text` at spaces into lines of at most `width` characters, continuations
/// indented by `indent`; a word longer than a line is cut.
pub fn wrap(text: &str, width: usize, indent: usize) -> Vec<String> {
    let width = width.max(indent + 4);
    let mut lines = Vec::new();
    // Leading spaces (the log's right-aligned times) are kept.
    let body = text.trim_start_matches(' ');
    let mut line = " ".repeat((text.len() - body.len()).min(width / 2));
    let mut line_chars = line.len();
    for word in body.split(' ') {
        let mut word: Vec<char> = word.chars().collect();
        loop {
            let room = width - line_chars;
            let gap = usize::from(line_chars > indent_of(&lines, indent) && !line.ends_with(' '));
            if word.len() + gap <= room {
                if gap == 1 {
                    line.push(' ');
                }
                line.extend(word.iter());
                line_chars += word.len() + gap;
                break;
            }
            if line_chars > indent_of(&lines, indent) {
                lines.push(std::mem::take(&mut line));
            } else {
                // A word longer than a whole line: cut it.
                let take = room.min(word.len());
                line.extend(word.drain(..take));
                lines.push(std::mem::take(&mut line));
            }
            line = " ".repeat(indent);
            line_chars = indent;
            if word.is_empty() {
                break;
            }
        }
    }
    if line_chars > indent_of(&lines, indent) || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// How many leading characters of the line being built are indentation.
fn indent_of(lines: &[String], indent: usize) -> usize {
    if lines.is_empty() { 0 } else { indent }
}

fn draw_footer(frame: &mut Frame, area: Rect, s: &Screen) {
    let width = area.width as usize;
    let dim = Style::default().add_modifier(Modifier::DIM);
    let always = Span::styled("  ? help  q quit ", Style::default().add_modifier(Modifier::BOLD));
    let line = if let Some(prompt) = &s.app.prompt {
        prompt_line(prompt, width, s.app.status.as_deref())
    } else if s.app.confirm_quit {
        let ask = s.theme.highlight(Color::Red);
        Line::from(vec![Span::styled(" quit? q/y ", ask), Span::raw("  any other key goes on flying")])
    } else if let Some(left_s) = s.deploy_call_left_s.filter(|_| !s.app.help) {
        let ask = s.theme.highlight(Color::Magenta);
        Line::from(vec![
            Span::styled(" DEPLOY: go / no-go? ", ask),
            Span::raw(format!(
                "  g go   n no-go   ({left_s:.0} s left, then the flight flies on without a call)"
            )),
        ])
    } else {
        let mut fitted = Fitted::new();
        if let Some(count) = s.app.count {
            fitted.push(
                9,
                Span::styled(
                    format!(" {count}: b goes back {} s ", count * 10),
                    s.theme.highlight(Color::Cyan),
                ),
            );
        }
        match &s.app.status {
            Some(status) => {
                let room = width.saturating_sub(always.width() + 2);
                fitted.push(
                    8,
                    Span::styled(format!(" {}", shorten_middle(status, room)), s.theme.fg(Color::Yellow)),
                );
            }
            None => {
                let hints = [
                    (7, "Space pause"),
                    (5, ". step"),
                    (6, "+/- warp"),
                    (5, "b back"),
                    (4, "f method"),
                    (3, "[ ] step"),
                    (5, "c control"),
                    (4, "1-4 fire"),
                    (4, "j x k r jets"),
                    (3, ": set"),
                    (2, "m mark"),
                    (2, "z zoom"),
                ];
                let alarms = s.sim.alarms();
                if alarms.master(AlarmClass::Warning) || alarms.master(AlarmClass::Caution) {
                    // First on the line while a master alarm is lit: the one key that puts it out.
                    let style = s.theme.fg(Color::Yellow).add_modifier(Modifier::BOLD);
                    fitted.push(8, Span::styled(" a acknowledge ", style));
                }
                for (priority, hint) in hints {
                    fitted.push(priority, Span::styled(format!(" {hint} "), dim));
                }
            }
        }
        let always_width = always.width();
        let mut line = fitted.fit(width.saturating_sub(always_width));
        let used = line.width();
        line.spans.push(Span::raw(" ".repeat(width.saturating_sub(used + always_width))));
        line.spans.push(always);
        line
    };
    frame.render_widget(Paragraph::new(line), area);
}

/// The prompt's line with its cursor (reversed video on the character under it), and
/// after it the completions Tab found (`note`) or what the keys do.
fn prompt_line<'a>(prompt: &'a Prompt, width: usize, note: Option<&'a str>) -> Line<'a> {
    let (label, help) = match prompt.kind {
        PromptKind::Mark => (" mark note: ", "   Enter: drop the mark  Esc: cancel"),
        PromptKind::Search => (" find in the log: ", "   Enter: find (older first; empty: again)  Esc"),
        PromptKind::Set => (" set key=value, rewind S, goto T, step N: ", "   Tab  Up/Down  Enter  Esc"),
    };
    // A line longer than the field scrolls sideways to keep the cursor in sight.
    let field = width.saturating_sub(label.chars().count() + 1);
    let (start, end) = prompt.visible(field);
    let chars: Vec<char> = prompt.text.chars().collect();
    let before: String = chars[start..prompt.cursor].iter().collect();
    let under = chars.get(prompt.cursor).map_or(" ".to_string(), |c| c.to_string());
    let after: String = chars[(prompt.cursor + 1).min(end)..end].iter().collect();
    let cursor = Style::default().add_modifier(Modifier::REVERSED);
    let mut spans = vec![
        Span::styled(label, Style::default().add_modifier(Modifier::BOLD)),
        Span::raw(before),
        Span::styled(under, cursor),
        Span::raw(after),
    ];
    let used: usize = spans.iter().map(Span::width).sum();
    match note {
        Some(note) => {
            let room = width.saturating_sub(used + 3);
            spans.push(Span::styled(
                format!("   {}", shorten_middle(note, room)),
                Style::default().add_modifier(Modifier::BOLD),
            ));
        }
        None if used + help.len() <= width => {
            spans.push(Span::styled(help, Style::default().add_modifier(Modifier::DIM)));
        }
        None => {}
    }
    Line::from(spans)
}

fn centered(area: Rect, width: u16, height: u16) -> Rect {
    let width = width.min(area.width);
    let height = height.min(area.height);
    Rect { x: area.x + (area.width - width) / 2, y: area.y + (area.height - height) / 2, width, height }
}

/// The timeline overlay: what happened, a line at now, and what is scheduled; the window
/// keeps now in sight with the latest of the past above it.
fn draw_timeline(frame: &mut Frame, s: &Screen) {
    let entries = crate::tui::timeline::timeline(s.sim, s.flight, s.drill);
    let area = centered(frame.area(), 78, frame.area().height.saturating_sub(2));
    let rows = area.height.saturating_sub(2) as usize;
    let width = area.width.saturating_sub(2) as usize;
    let past = entries.iter().filter(|e| !e.ahead).count();
    let line_of = |e: &crate::tui::timeline::Entry| {
        let text = format!("{:>8.2}  {:<9} {}", e.time_s, e.kind, e.text);
        let style = if e.ahead { Style::default().add_modifier(Modifier::DIM) } else { Style::default() };
        Line::from(Span::styled(shorten_end(&text, width), style))
    };
    let mut lines: Vec<Line> = entries[..past].iter().map(line_of).collect();
    let now = format!("{:>8.2}  -- now --", s.sim.time_s());
    lines.push(Line::from(Span::styled(now, s.theme.fg(Color::Cyan).add_modifier(Modifier::BOLD))));
    let ahead: Vec<Line> = entries[past..].iter().map(line_of).collect();
    // Now and up to a third of the window of what is ahead, the rest the latest past.
    let shown_ahead = ahead.len().min(rows / 3);
    let keep_past = rows.saturating_sub(shown_ahead).min(lines.len());
    let start = lines.len() - keep_past;
    let mut shown: Vec<Line> = lines.split_off(start);
    shown.extend(ahead.into_iter().take(rows.saturating_sub(shown.len())));
    let title = format!("timeline: {past} so far, {} scheduled (any key closes)", entries.len() - past);
    frame.render_widget(Clear, area);
    frame.render_widget(Paragraph::new(shown).block(Block::bordered().title(title)), area);
}

fn draw_help(frame: &mut Frame, s: &Screen) {
    let area = centered(frame.area(), 78, KEY_TABLE.len() as u16 + 2);
    let lines: Vec<Line> = KEY_TABLE
        .iter()
        .map(|row| {
            Line::from(vec![
                Span::styled(format!(" {:<11}", row.keys), Style::default().add_modifier(Modifier::BOLD)),
                Span::raw(row.help),
            ])
        })
        .collect();
    frame.render_widget(Clear, area);
    let title =
        Line::from(vec![Span::raw("keys"), Span::styled(" (any key closes)", s.theme.fg(Color::DarkGray))]);
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
}

/// Why a quantity never settled, for the outcome panel.
fn never_settled(name: &str, settled: Option<f64>, end: f64, threshold: f64, unit: &str) -> Option<String> {
    settled.is_none().then(|| {
        format!(
            " {name} never settled: it ended at {:.4} {unit}, above its settle threshold {threshold}",
            end.abs()
        )
    })
}

/// The outcome panel's lines (without its key line).
fn outcome_lines<'a>(s: &Screen<'a>) -> Vec<Line<'a>> {
    let summary = s.sim.summary();
    let debrief = s.debrief.map(crate::session::Debrief::lines).unwrap_or_default();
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
    let criteria = &s.sim.config().criteria;
    let unsettled = [
        never_settled(
            "alpha",
            summary.alpha_settle_s,
            summary.alpha_end_rad,
            criteria.settle_alpha_rad,
            "rad",
        ),
        never_settled(
            "omega_x",
            summary.omega_x_settle_s,
            summary.omega_x_end_rad_s,
            criteria.settle_omega_x_rad_s,
            "rad/s",
        ),
    ];
    lines.extend(unsettled.into_iter().flatten().map(Line::from));
    let pulses: u64 = summary.pulses.values().sum();
    lines.push(Line::from(format!(
        " {pulses} pulses, propellant {:.4} kg, Mach {:.2}",
        summary.propellant_kg, summary.mach_end
    )));
    let warn = s.theme.fg(Color::Yellow);
    lines.extend(summary.warnings.iter().map(|w| Line::from(Span::styled(format!(" warning: {w}"), warn))));
    if let Some(error) = &summary.error {
        lines.push(Line::from(Span::styled(format!(" {error}"), s.theme.fg(Color::Red))));
    }
    lines.extend(debrief.into_iter().map(Line::from));
    lines
}

/// Where the outcome panel goes on a `screen`, the rows its lines take and how many of
/// them do not fit.
fn outcome_layout(lines: &[Line], screen: Rect) -> (Rect, u16, u16) {
    let width = 76.min(screen.width);
    // Rows the wrapped lines take, inside the border; the key line below them stays put.
    let inner = width.saturating_sub(2).max(1) as usize;
    let rows: usize = lines.iter().map(|l| l.width().div_ceil(inner).max(1)).sum();
    let rows = u16::try_from(rows).unwrap_or(u16::MAX);
    let area = centered(screen, width, rows.saturating_add(3).min(screen.height.saturating_sub(2)));
    let hidden_rows = rows.saturating_sub(area.height.saturating_sub(3));
    (area, rows, hidden_rows)
}

/// How many rows of the outcome panel do not fit `screen` (what PgDn can scroll by).
pub fn outcome_overflow_rows(s: &Screen, screen: Rect) -> u16 {
    outcome_layout(&outcome_lines(s), screen).2
}

fn draw_outcome(frame: &mut Frame, s: &Screen) {
    let lines = outcome_lines(s);
    let (area, rows, hidden_rows) = outcome_layout(&lines, frame.area());
    let shown_rows = area.height.saturating_sub(3);
    let scroll = s.app.outcome_scroll.min(hidden_rows);
    let (keys, title) = if hidden_rows > 0 {
        let below = hidden_rows - scroll;
        (
            " PgUp/PgDn scroll   Esc hides   q quit   R restart   b back 10 s",
            format!("outcome (rows {}-{} of {rows}; {below} more below)", scroll + 1, scroll + shown_rows),
        )
    } else {
        (" Esc hides   q quit   R restart   b back 10 s", "outcome".to_string())
    };
    frame.render_widget(Clear, area);
    let block = Block::bordered().title(title);
    let inside = block.inner(area);
    frame.render_widget(block, area);
    let [text, key_line] = Layout::vertical([Constraint::Min(1), Constraint::Length(1)]).areas(inside);
    frame.render_widget(
        Paragraph::new(lines).wrap(Wrap { trim: false }).alignment(Alignment::Left).scroll((scroll, 0)),
        text,
    );
    let dim = Style::default().add_modifier(Modifier::DIM);
    frame.render_widget(Paragraph::new(Line::from(Span::styled(keys, dim))), key_line);
}

#[cfg(test)]
mod strip_tests {
    use super::*;

    #[test]
    fn the_log_wraps_at_spaces_and_keeps_every_line() {
        let lines = wrap("  12.50 operator: set control.a_alpha = 8 and more words", 24, 8);
        assert_eq!(
            lines,
            vec!["  12.50 operator: set", "        control.a_alpha", "        = 8 and more", "        words"]
        );
        assert!(lines.iter().all(|l| l.chars().count() <= 24));
        let cut = wrap("x".repeat(30).as_str(), 20, 4);
        assert_eq!(cut.iter().map(|l| l.trim().len()).sum::<usize>(), 30, "{cut:?}");
    }

    #[test]
    fn long_text_is_shortened_in_the_middle() {
        assert_eq!(shorten_middle("recordings/bakry2022-20261213T101010Z.rrd", 20), "recordin...1010Z.rrd");
        assert_eq!(shorten_middle("short", 20), "short");
        assert_eq!(shorten_middle("recordings/x.rrd", 16).chars().count(), 16);
    }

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
