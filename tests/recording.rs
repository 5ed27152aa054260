//! A recording read back with the Rerun SDK's own decoder: the entities, the timeline and
//! exact values against the samples the simulation reported, the deploy criteria's limit
//! lines, every operator command in the event log, the layout (blueprint) showing every
//! time series over the whole flight, and a console rewind: the flight's entities hold the
//! final flight, the abandoned branch is kept under `/rewind/<n>`.
#![cfg(feature = "rerun")]

#[cfg(feature = "rerun")]
use descent_record::rerun_sdk as rerun;
use std::collections::BTreeMap;
use std::path::Path;

use descent::session::Sim;
use descent_core::control::{ControlMode, JetFault, JetId};
use descent_core::integrate::ticks;
use descent_core::sim::{Command, Summary};
use descent_record::rerun::{
    ALPHA_LIMIT, MARKS, OMEGA_X_LIMIT, REWIND_ROOT, REWINDS, RerunRecorder, RerunTarget, STEP_TIMELINE,
    TIMELINE, jet_entity,
};
use descent_record::{MemoryRecorder, Recorder};
use descent_scenario::{KeyPath, Override, load};
use rerun::blueprint::components::{QueryExpression, TimeRange, ViewClass, VisibleTimeRange};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::external::re_sdk_types::blueprint::archetypes::{
    TimeAxis, ViewBlueprint, ViewContents, VisibleTimeRanges,
};
use rerun::log::{Chunk, LogMsg};

/// Entity path → rows of (time in ns, values) from every temporal chunk of the file.
type Rows = BTreeMap<String, Vec<(i64, Vec<f64>)>>;

fn read_scalars(path: &Path) -> (Rows, Vec<String>) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let mut rows = Rows::new();
    let mut statics = Vec::new();
    for message in DecoderApp::decode_lazy(file) {
        let LogMsg::ArrowMsg(store, arrow) = message.unwrap() else { continue };
        if store.kind() != rerun::StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
        let entity = chunk.entity_path().to_string();
        if chunk.is_static() {
            statics.push(entity);
            continue;
        }
        let Some(times) = chunk.timelines().get(&rerun::TimelineName::from(TIMELINE)) else { continue };
        let values: Vec<Vec<f64>> = chunk.iter_slices::<f64>(scalars).map(<[f64]>::to_vec).collect();
        if values.is_empty() {
            continue;
        }
        rows.entry(entity).or_default().extend(times.times_raw().iter().copied().zip(values));
    }
    for series in rows.values_mut() {
        series.sort_by_key(|(t, _)| *t);
    }
    (rows, statics)
}

fn record(sets: &[&str], path: &Path) -> (MemoryRecorder, Summary) {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let scenario = load("bakry2022", &overrides).unwrap();
    let target =
        RerunTarget { path: Some(path.to_path_buf()), connect_url: None, exclusive: false, rewindable: true };
    let mut recorder = RerunRecorder::start(&scenario, &target).unwrap();
    let mut memory = MemoryRecorder::default();
    let mut sim = Sim::new(scenario);
    sim.run(&mut (&mut memory, &mut recorder));
    let summary = sim.summary();
    recorder.finish(&summary).unwrap();
    (memory, summary)
}

#[test]
fn a_recording_reads_back_with_the_sdk_decoder_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    // A missing folder is created.
    let path = dir.path().join("new/folder/run.rrd");
    // More than one batch of samples (2048) so several chunks per entity are read back.
    let (memory, summary) = record(&["end.max_time_s=300", "output.sample_every_s=0.05"], &path);
    assert_eq!(summary.end_reason, descent_core::sim::RunEnd::PARACHUTE);
    let (rows, statics) = read_scalars(&path);

    for entity in ["/scenario", "/summary", "/world/capsule/body"] {
        assert!(statics.iter().any(|s| s == entity), "static {entity} missing: {statics:?}");
    }
    for entity in [
        "/trajectory/altitude_m",
        "/trajectory/dynamic_pressure_pa",
        "/attitude/alpha_rad",
        "/attitude/alpha_avg_rad",
        "/attitude/omega_x_rad_s",
        "/validity/k_alpha",
        "/validity/k_alpha_bound",
        "/control/propellant_kg",
    ] {
        let series = &rows[entity];
        assert_eq!(series.len(), memory.samples.len(), "{entity}: one row per sample");
    }
    let check = |entity: &str, value: &dyn Fn(&descent_core::sim::Sample) -> f64| {
        for (sample, (t_ns, values)) in memory.samples.iter().zip(&rows[entity]) {
            assert_eq!(*t_ns, sample.t_ns, "{entity}: time");
            assert_eq!(values.as_slice(), &[value(sample)], "{entity} at {t_ns} ns");
        }
    };
    check("/attitude/alpha_rad", &|s| s.state.alpha_rad);
    check("/attitude/omega_x_rad_s", &|s| s.state.roll_rate_rad_s);
    check("/trajectory/altitude_m", &|s| s.state.altitude_m);
    check("/attitude/alpha_avg_rad", &|s| s.alpha_avg_rad.expect("the Bellman law has gains"));

    // Every jet edge, at its exact tick; one firing row per commanded firing.
    for jet in descent_core::control::JetId::ALL {
        let edges: Vec<(i64, Vec<f64>)> = memory
            .edges
            .iter()
            .filter(|e| e.jet == jet)
            .map(|e| (e.t_ns, vec![if e.on { 1.0 } else { 0.0 }]))
            .collect();
        let recorded = rows.get(&format!("/jets/{}/on", jet_entity(jet))).cloned().unwrap_or_default();
        assert_eq!(recorded, edges, "{jet} edges");
        let firings = memory.firings.iter().filter(|f| f.jet == jet && f.duration_ns.is_some()).count();
        let recorded = rows.get(&format!("/jets/{}/firing_duration_s", jet_entity(jet))).map_or(0, Vec::len);
        assert_eq!(recorded, firings, "{jet} firings");
        assert_eq!(firings as u64, summary.pulses[jet.name()], "{jet} pulses");
    }
}

#[test]
fn an_unwritable_recording_path_is_an_error_before_the_run() {
    let scenario = load("bakry2022", &[]).unwrap();
    let target = RerunTarget {
        path: Some("/proc/nope/run.rrd".into()),
        connect_url: None,
        exclusive: false,
        rewindable: true,
    };
    let error = RerunRecorder::start(&scenario, &target).err().expect("must fail");
    assert!(error.to_string().contains("/proc/nope"), "{error}");
}

/// On the rigid body the recording logs the body rates, exactly as sampled; the paper
/// model's recording has no such series.
#[test]
fn a_rigid_body_recording_logs_the_body_rates() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rigid.rrd");
    let (memory, _) = record(&["attitude.model=rigid_body", "end.max_time_s=20"], &path);
    let (rows, _) = read_scalars(&path);
    for (axis, entity) in
        ["/attitude/body_rate_x_rad_s", "/attitude/body_rate_y_rad_s", "/attitude/body_rate_z_rad_s"]
            .into_iter()
            .enumerate()
    {
        let series = &rows[entity];
        assert_eq!(series.len(), memory.samples.len(), "{entity}: one row per sample");
        for (sample, (t_ns, values)) in memory.samples.iter().zip(series) {
            assert_eq!(*t_ns, sample.t_ns);
            let body = sample.body.expect("a rigid-body sample carries the body rates");
            assert_eq!(values.as_slice(), &[body.body_rates_rad_s[axis]], "{entity} at {t_ns} ns");
        }
    }
    let paper = dir.path().join("paper.rrd");
    record(&["end.max_time_s=5"], &paper);
    let (rows, _) = read_scalars(&paper);
    assert!(!rows.contains_key("/attitude/body_rate_x_rad_s"));
}

/// Every chunk of the file's blueprint store.
fn blueprint_chunks(path: &Path) -> Vec<Chunk> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut chunks = Vec::new();
    for message in DecoderApp::decode_lazy(file) {
        let LogMsg::ArrowMsg(store, arrow) = message.unwrap() else { continue };
        if store.kind() == rerun::StoreKind::Blueprint {
            chunks.push(Chunk::from_arrow_msg(&arrow).unwrap());
        }
    }
    chunks
}

/// The values of one component logged at `entity` in `chunks`.
fn values_at<C: rerun::Component + Clone>(
    chunks: &[Chunk],
    entity: &str,
    component: rerun::ComponentIdentifier,
) -> Vec<C> {
    chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == entity)
        .flat_map(|c| c.iter_component::<C>(component).flat_map(|row| row.to_vec()).collect::<Vec<_>>())
        .collect()
}

/// The blueprint paths of the time series views and the queries of their contents.
fn time_series_views(chunks: &[Chunk]) -> BTreeMap<String, Vec<String>> {
    let class = ViewBlueprint::descriptor_class_identifier().component;
    let mut views = BTreeMap::new();
    for chunk in chunks {
        let entity = chunk.entity_path().to_string();
        let classes: Vec<ViewClass> = values_at(std::slice::from_ref(chunk), &entity, class);
        if classes.iter().any(|c| c.as_str() == "TimeSeries") {
            let query = ViewContents::descriptor_query().component;
            let contents: Vec<QueryExpression> = values_at(chunks, &format!("{entity}/ViewContents"), query);
            views.insert(entity, contents.iter().map(|q| q.0.to_string()).collect());
        }
    }
    views
}

/// The layout's time series views show the whole flight: each has a time axis from the
/// start of the data to its end and queries all of it, on both timelines (the viewer's own
/// default, for a flight over a minute, is the cursor ± 30 s). α's and ω_x's views hold the
/// deploy criteria.
#[test]
fn every_time_series_view_shows_the_whole_flight() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.rrd");
    record(&["end.max_time_s=5"], &path);
    let chunks = blueprint_chunks(&path);
    let views = time_series_views(&chunks);
    // Trajectory 5, attitude 2, jets 1, validity 4, control 4.
    assert_eq!(views.len(), 16, "{views:?}");
    assert_whole_flight(&chunks, &views);
    for limit in [ALPHA_LIMIT, OMEGA_X_LIMIT] {
        let holding: Vec<&String> = views
            .iter()
            .filter(|(_, q)| q.iter().any(|q| q == &format!("+ {limit}")))
            .map(|(v, _)| v)
            .collect();
        assert_eq!(holding.len(), 1, "{limit} is in one view: {views:?}");
    }
}

/// Each of `views` has a time axis over the whole recording and queries all of it, on both
/// timelines.
fn assert_whole_flight(chunks: &[Chunk], views: &BTreeMap<String, Vec<String>>) {
    let everything = TimeRange(rerun::datatypes::TimeRange::EVERYTHING);
    for view in views.keys() {
        let axis: Vec<TimeRange> =
            values_at(chunks, &format!("{view}/TimeAxis"), TimeAxis::descriptor_view_range().component);
        assert_eq!(axis, [everything], "{view}: the time axis");
        let ranges: Vec<VisibleTimeRange> = values_at(
            chunks,
            &format!("{view}/VisibleTimeRanges"),
            VisibleTimeRanges::descriptor_ranges().component,
        );
        let timelines: Vec<String> = ranges.iter().map(|r| r.0.timeline.to_string()).collect();
        assert_eq!(timelines, [TIMELINE, STEP_TIMELINE], "{view}: the visible time ranges");
        assert!(ranges.iter().all(|r| TimeRange(r.0.range) == everything), "{view}: {ranges:?}");
    }
}

/// The deploy criteria are series on the sample times, at the scenario's values (given here
/// away from the defaults): one line for α, two (±) for the magnitude of ω_x.
#[test]
fn the_deploy_criteria_are_recorded_as_limit_lines() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.rrd");
    let sets = ["end.max_time_s=8", "criteria.alpha_max_rad=0.07", "criteria.omega_x_max_rad_s=0.2"];
    let (memory, _) = record(&sets, &path);
    let (rows, statics) = read_scalars(&path);
    for (entity, row) in [(ALPHA_LIMIT, vec![0.07]), (OMEGA_X_LIMIT, vec![0.2, -0.2])] {
        assert!(statics.iter().any(|s| s == entity), "the style of {entity}");
        let series = &rows[entity];
        assert_eq!(series.len(), memory.samples.len(), "{entity}: one row per sample");
        for (sample, (t_ns, values)) in memory.samples.iter().zip(series) {
            assert_eq!(*t_ns, sample.t_ns, "{entity}: time");
            assert_eq!(values, &row, "{entity} at {t_ns} ns");
        }
    }
}

/// Entity path → (time in ns, text) of every text log line on the timeline.
fn read_text_logs(path: &Path) -> BTreeMap<String, Vec<(i64, String)>> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let text = rerun::TextLog::descriptor_text().component;
    let mut logs: BTreeMap<String, Vec<(i64, String)>> = BTreeMap::new();
    for message in DecoderApp::decode_lazy(file) {
        let LogMsg::ArrowMsg(store, arrow) = message.unwrap() else { continue };
        if store.kind() != rerun::StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
        let Some(times) = chunk.timelines().get(&rerun::TimelineName::from(TIMELINE)) else { continue };
        let lines: Vec<String> = chunk.iter_slices::<String>(text).flatten().map(|s| s.to_string()).collect();
        if lines.is_empty() {
            continue;
        }
        let entity = chunk.entity_path().to_string();
        logs.entry(entity).or_default().extend(times.times_raw().iter().copied().zip(lines));
    }
    for lines in logs.values_mut() {
        lines.sort();
    }
    logs
}

/// Each kind of operator command — a jet fault and its repair, a control mode, `set`, a
/// manual pulse, a mark — is in the recording's event log at the sim time it took effect
/// (the journal's), and a mark is logged apart, under its own entity.
#[test]
fn every_operator_command_is_in_the_event_log_at_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("commands.rrd");
    let scenario = load("bakry2022", &[Override::parse("end.max_time_s=12").unwrap()]).unwrap();
    let target =
        RerunTarget { path: Some(path.clone()), connect_url: None, exclusive: false, rewindable: true };
    let mut recorder = RerunRecorder::start(&scenario, &target).unwrap();
    let mut sim = Sim::new(scenario);
    let set = Command::Set {
        key: KeyPath::parse("control.a_alpha").unwrap(),
        value: descent_core::config::SetValue::new("8.0"),
    };
    let commands = [
        (1.0, Command::SetJetFault { jet: JetId::RollMinus, fault: JetFault::FailedOff }),
        (2.0, Command::SetControl(ControlMode::Manual)),
        (3.0, Command::Fire { jet: JetId::RollPlus, duration_ns: 50_000_000 }),
        (4.0, set),
        (5.0, Command::Mark { note: "entry interface".into() }),
        (6.5, Command::SetJetFault { jet: JetId::RollMinus, fault: JetFault::Nominal }),
        (7.0, Command::SetControl(ControlMode::BELLMAN)),
    ];
    for (at_s, command) in commands {
        sim.advance_to(ticks(at_s), &mut recorder);
        sim.apply(command, &mut recorder).unwrap();
    }
    sim.run(&mut recorder);
    recorder.finish(&sim.summary()).unwrap();

    let logs = read_text_logs(&path);
    let journal = sim.journal();
    assert_eq!(journal.len(), 7);
    for entry in journal {
        let line = (entry.t_ns, format!("operator: {}", entry.command.describe()));
        let (entity, elsewhere) =
            if matches!(entry.command, Command::Mark { .. }) { (MARKS, "/log") } else { ("/log", MARKS) };
        assert!(logs[entity].contains(&line), "{line:?} in {entity}: {logs:?}");
        assert!(!logs.get(elsewhere).is_some_and(|l| l.contains(&line)), "{line:?} also in {elsewhere}");
    }
    let marks = &logs[MARKS];
    assert_eq!(marks.len(), 1, "{marks:?}");
    assert!(marks[0].0 >= ticks(5.0) && marks[0].1.ends_with("mark: entry interface"), "{marks:?}");
}

/// One command of a flight: at which time (s) the operator gives it.
type Script = [(f64, Command)];

/// A flight through `session::Flight` recording to `path` (and to memory): `script`'s
/// commands, then on to `until_s`. Returns the flight (not finished) and the memory.
fn fly_script(path: &Path, script: &Script, until_s: f64) -> descent::session::Flight {
    let scenario = load("bakry2022", &[]).unwrap();
    let target =
        RerunTarget { path: Some(path.to_path_buf()), connect_url: None, exclusive: false, rewindable: true };
    let recorder: Box<dyn Recorder> = Box::new(RerunRecorder::start(&scenario, &target).unwrap());
    let mut flight = descent::session::Flight::new(scenario, (), vec![recorder]);
    fly_on(&mut flight, script, until_s);
    flight
}

fn fly_on(flight: &mut descent::session::Flight, script: &Script, until_s: f64) {
    let never = descent::session::Interrupt::never();
    for (at_s, command) in script {
        flight.advance_to(ticks(*at_s), &never).unwrap();
        flight.apply(command.clone()).unwrap();
    }
    flight.advance_to(ticks(until_s), &never).unwrap();
}

fn mark(note: &str) -> Command {
    Command::Mark { note: note.into() }
}

/// A console rewind: flown to 40 s (manual control from 30 s, a mark at 32 s), back to
/// 25 s, flown on with another command (control off) to 50 s. The recording's own entities
/// hold exactly the final flight — bit for bit the recording of a straight flight of the
/// final commands — and `/rewind/1/…` holds what was abandoned after 25 s (its series, jet
/// edges, firings, log lines and mark), with the rewind in the event log at 25 s and the
/// layout keeping the branch out of the flight's views.
#[test]
fn a_rewound_flight_keeps_the_final_flight_and_sets_the_abandoned_branch_apart() {
    let dir = tempfile::tempdir().unwrap();
    let (rewound, straight, abandoned) =
        (dir.path().join("rewound.rrd"), dir.path().join("straight.rrd"), dir.path().join("abandoned.rrd"));
    let before = [(20.0, mark("before"))];
    let dropped = [(30.0, Command::SetControl(ControlMode::Manual)), (32.0, mark("abandoned"))];
    let after = [(25.0, Command::SetControl(ControlMode::Off))];

    let mut flight = fly_script(&rewound, &before, 20.0);
    fly_on(&mut flight, &dropped, 40.0);
    let back = flight.rewind(ticks(25.0), ()).unwrap();
    assert_eq!((back.number, back.to_ns), (1, ticks(25.0)));
    // Back at 25 s: the final command is given where the flight stands.
    fly_on(&mut flight, &after, 50.0);
    let flown = flight.finish();
    assert!(flown.output_error.is_none(), "{:?}", flown.output_error);

    let final_script: Vec<(f64, Command)> = before.iter().chain(&after).cloned().collect();
    let mut reference = fly_script(&straight, &final_script, 50.0);
    let reference_summary = reference.finish().summary;
    assert_eq!(flown.summary, reference_summary, "the rewound flight is the straight flight");
    let abandoned_script: Vec<(f64, Command)> = before.iter().chain(&dropped).cloned().collect();
    fly_script(&abandoned, &abandoned_script, 40.0).finish();

    let (rows, _) = read_scalars(&rewound);
    let (reference_rows, _) = read_scalars(&straight);
    let (abandoned_rows, _) = read_scalars(&abandoned);
    let after_25 = |series: &[(i64, Vec<f64>)]| -> Vec<(i64, Vec<f64>)> {
        series.iter().filter(|(t, _)| *t > ticks(25.0)).cloned().collect()
    };

    // (a) The flight's α: strictly increasing times, the straight flight's rows exactly.
    let alpha = &rows["/attitude/alpha_rad"];
    assert!(alpha.windows(2).all(|w| w[0].0 < w[1].0), "α's times go back: two flights on one path");
    assert_eq!(alpha.last().map(|(t, _)| *t), Some(ticks(50.0)));
    // Every series of the flight, jets and limit lines included, not only α.
    let flight_rows: Rows = rows
        .iter()
        .filter(|(e, _)| !e.starts_with(REWIND_ROOT))
        .map(|(e, r)| (e.clone(), r.clone()))
        .collect();
    assert_eq!(flight_rows.len(), reference_rows.len(), "the same entities");
    for (entity, expected) in &reference_rows {
        let got = &flight_rows[entity];
        assert_eq!(got.len(), expected.len(), "{entity}: rows");
        for (g, e) in got.iter().zip(expected) {
            let bits = |row: &(i64, Vec<f64>)| (row.0, row.1.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            assert_eq!(bits(g), bits(e), "{entity}: bit for bit");
        }
    }

    // (b) The branch: every series the abandoned flight had after 25 s, under /rewind/1.
    for (entity, series) in &abandoned_rows {
        let later = after_25(series);
        if entity.starts_with("/criteria") || later.is_empty() {
            continue;
        }
        let branch = rows.get(&format!("{REWIND_ROOT}/1{entity}")).cloned().unwrap_or_default();
        assert_eq!(branch, later, "{entity} after 25 s is kept under /rewind/1");
    }
    assert!(
        after_25(&abandoned_rows["/attitude/alpha_rad"]) != after_25(&reference_rows["/attitude/alpha_rad"]),
        "the two commands fly differently (else this test proves nothing)"
    );
    assert!(!rows.keys().any(|e| e.starts_with("/rewind/2")));

    // (c) The event log: the rewind at 25 s; the abandoned command and mark under the branch.
    let logs = read_text_logs(&rewound);
    let rewinds = &logs[REWINDS];
    assert_eq!(rewinds.len(), 1, "{rewinds:?}");
    assert_eq!(rewinds[0].0, ticks(25.0));
    assert!(
        rewinds[0].1.starts_with("rewind 1: back from 40.00 s to 25.00 s")
            && rewinds[0].1.contains("/rewind/1")
    );
    let logged =
        |entity: &str, text: &str| logs.get(entity).is_some_and(|l| l.iter().any(|(_, t)| t.contains(text)));
    assert!(logged("/rewind/1/log", "operator: control manual"), "{logs:?}");
    assert!(!logged("/log", "control manual"), "the abandoned command is not in the flight's log");
    assert!(logged("/rewind/1/events/marks", "mark: abandoned") && !logged(MARKS, "abandoned"));
    assert!(logged(MARKS, "mark: before"));
    assert!(logged("/log", "operator: control off"), "{:?}", logs["/log"]);

    // The layout: the flight's views query no branch; the rewinds' views set it beside the flight.
    let chunks = blueprint_chunks(&rewound);
    let views = time_series_views(&chunks);
    assert_whole_flight(&chunks, &views);
    let with_branch: Vec<&Vec<String>> =
        views.values().filter(|q| q.iter().any(|q| q.contains(REWIND_ROOT))).collect();
    assert_eq!(with_branch.len(), 2, "α and ω_x across rewinds: {views:?}");
    for queries in with_branch {
        assert!(
            queries.iter().any(|q| q == "+ /attitude/alpha_rad" || q == "+ /attitude/omega_x_rad_s"),
            "{queries:?}"
        );
    }
    assert_eq!(views.len(), 18, "the 16 views of the flight and the two of the rewinds");
}

/// A rewind that cannot write the recording again (here its folder has become a file) is a
/// recorder error, which stops the flight as failed, as a full disk does.
#[test]
fn a_rewind_that_cannot_rewrite_the_recording_fails_the_flight() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("out");
    let mut flight = fly_script(&folder.join("run.rrd"), &[], 10.0);
    std::fs::remove_dir_all(&folder).unwrap();
    std::fs::write(&folder, "not a folder").unwrap();
    flight.rewind(ticks(5.0), ()).unwrap();
    fly_on(&mut flight, &[], 8.0);
    let finished = flight.finish();
    assert_eq!(finished.summary.end_reason, descent_core::sim::RunEnd::Failed);
    let error = finished.summary.error.unwrap_or_default();
    assert!(error.contains(&folder.display().to_string()) && error.contains("File exists"), "{error}");
    assert!(flight.sim().time_s() < 5.1, "stopped where the error was seen: {}", flight.sim().time_s());
}

/// `mc --record-envelope` writes the campaign's bands and its worst runs into one
/// recording: p5 ≤ p50 ≤ p95 at every time, the median at the end within a histogram
/// bucket (3.2 %) of the exact median of the runs' end values in the CSV, each worst run's
/// |α| equal to its own recording's at the same times, and both views naming their lines.
#[test]
fn a_campaign_envelope_holds_the_bands_and_the_worst_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = assert_cmd::Command::cargo_bin("descent")
        .unwrap()
        .current_dir(dir.path())
        .env_remove("RERUN")
        .args(["mc", "bakry2022-dispersed", "--runs", "30", "--seed", "2", "--set", "end.max_time_s=40"])
        .args(["--csv", "rows.csv", "--record-envelope", "env/envelope.rrd", "--record-worst", "2"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("recorded the envelope of 30 runs to env/envelope.rrd"), "{stderr}");
    let (rows, _) = read_scalars(&dir.path().join("env/envelope.rrd"));
    let band = |leaf: &str, p: &str| rows[&format!("/envelope/{leaf}/p{p}")].clone();
    for leaf in ["alpha_rad", "omega_x_rad_s"] {
        let (p5, p50, p95) = (band(leaf, "5"), band(leaf, "50"), band(leaf, "95"));
        assert!(p5.len() > 300 && p5.len() == p50.len() && p50.len() == p95.len(), "{leaf}: {}", p5.len());
        for ((a, b), c) in p5.iter().zip(&p50).zip(&p95) {
            assert!(a.0 == b.0 && b.0 == c.0 && a.1[0] <= b.1[0] && b.1[0] <= c.1[0], "{leaf} at {}", a.0);
        }
    }
    // Every run ends at 40 s: the last band time holds the end values.
    let text = std::fs::read_to_string(dir.path().join("rows.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let at = reader.headers().unwrap().iter().position(|h| h == "alpha_end_rad").unwrap();
    let mut ends: Vec<f64> = reader.records().map(|r| r.unwrap()[at].parse::<f64>().unwrap().abs()).collect();
    ends.sort_by(f64::total_cmp);
    let (t_end, median) = band("alpha_rad", "50").last().map(|(t, v)| (*t, v[0])).unwrap();
    assert_eq!(t_end, 40_000_000_000);
    let exact = ends[14];
    assert!((median / exact - 1.0).abs() < 0.033, "median {median} against {exact}");
    // The worst runs, overlaid: each one's |α| is its own recording's at the same times.
    let recorded: Vec<(u64, String)> = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("descent: recorded run "))
        .filter_map(|l| l.split_once(" to "))
        .map(|(k, path)| (k.parse().unwrap(), path.to_string()))
        .collect();
    assert_eq!(recorded.len(), 2, "{stderr}");
    for (index, path) in recorded {
        let overlaid = &rows[&format!("/runs/{index}/alpha_rad")];
        let (own, _) = read_scalars(&dir.path().join(path));
        let own: BTreeMap<i64, f64> = own["/attitude/alpha_rad"].iter().map(|(t, v)| (*t, v[0])).collect();
        assert!(overlaid.len() > 300);
        for (t, v) in overlaid {
            assert_eq!(v[0].to_bits(), own[t].abs().to_bits(), "run {index} at {t}");
        }
        assert!(rows.contains_key(&format!("/runs/{index}/omega_x_rad_s")));
    }
    let views = time_series_views(&blueprint_chunks(&dir.path().join("env/envelope.rrd")));
    assert_eq!(views.len(), 2, "{views:?}");
    let all: Vec<&String> = views.values().flatten().collect();
    for entity in ["/envelope/alpha_rad/p50", "/envelope/omega_x_rad_s/p95", "/criteria/alpha_max_rad"] {
        assert!(all.iter().any(|q| q.contains(entity)), "{entity} in {all:?}");
    }
}

/// An envelope path that cannot be written is refused before any run flies (exit 2).
#[test]
fn an_unwritable_envelope_path_is_refused_before_the_campaign() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("a-folder")).unwrap();
    let out = assert_cmd::Command::cargo_bin("descent")
        .unwrap()
        .current_dir(dir.path())
        .args(["mc", "bakry2022-dispersed", "--runs", "100000", "--record-envelope", "a-folder"])
        .timeout(std::time::Duration::from_secs(20))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write the envelope to a-folder"));
}
