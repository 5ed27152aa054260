//! A recording read back with the Rerun SDK's own decoder: the entities, the timeline and
//! exact values against the samples the simulation reported.
#![cfg(feature = "rerun")]

use std::collections::BTreeMap;
use std::path::Path;

use descent::record::rerun::{RerunRecorder, RerunTarget, TIMELINE, jet_entity};
use descent::record::{MemoryRecorder, Recorder};
use descent::scenario::{Override, load};
use descent::sim::{Sim, Summary};
use rerun::external::re_log_encoding::DecoderApp;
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
    let target = RerunTarget { path: Some(path.to_path_buf()), connect_url: None, exclusive: false };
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
    assert_eq!(summary.end_reason, descent::sim::RunEnd::Parachute);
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
    let check = |entity: &str, value: &dyn Fn(&descent::sim::Sample) -> f64| {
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
    for jet in descent::control::JetId::ALL {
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
    let target = RerunTarget { path: Some("/proc/nope/run.rrd".into()), connect_url: None, exclusive: false };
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
