//! `descent law-check CMD` and `descent replay JOURNAL --verify-law CMD`: a law checked
//! against the protocol (the handshake, a reset, the steps of a bakry2022 flight, each
//! reply checked for form, `seq`, finiteness and time, with the round trips measured), and
//! a law checked against a journal's tape, period by period.

use std::path::PathBuf;
use std::time::Duration;

use super::headless::{self, Launch};
use crate::session::law::{LawAddress, LawConnection, LawHandle, LawSettings};
use crate::session::options::OutputOptions;
use crate::session::{Failure, Interrupt, Outcome, print, say};
use descent_core::control::external::{LawFault, LawPort, LawReply, LawRequest};
use descent_core::control::{BellmanLaw, Demand, Law, LawKind};
use descent_core::sim::Replayer;
use descent_scenario::Scenario;

/// The law `command`, started in the current folder, past its hello.
fn start(
    command: &str,
    scenario: &Scenario,
    timeout_s: Option<f64>,
    start_timeout_s: Option<f64>,
) -> Result<LawHandle, Failure> {
    let settings = LawSettings {
        address: LawAddress::Exec { command: command.to_string(), folder: PathBuf::from(".") },
        start_timeout: Duration::from_secs_f64(start_timeout_s.unwrap_or(scenario.external.start_timeout_s)),
        timeout: Duration::from_secs_f64(timeout_s.unwrap_or(scenario.external.timeout_s)),
        stderr: None,
    };
    let connection =
        LawConnection::open(&settings, scenario, Interrupt::signals()).map_err(Failure::setup)?;
    Ok(LawHandle::new(connection))
}

/// `replay --verify-law`: the journal's flight with `command` asked every period.
pub fn verify(
    scenario: Scenario,
    replayer: Replayer,
    output: &OutputOptions,
    command: &str,
) -> Result<Outcome, Failure> {
    if replayer.law_tape.is_empty() {
        return Err(Failure::setup(anyhow::anyhow!(
            "--verify-law: the journal's flight had no external law (its journal has no [[law]] tape)"
        )));
    }
    let law = start(command, &scenario, None, None)?;
    headless::fly(scenario, output, Launch::Replay(replayer, Some(law)))
}

/// Records the questions of a flight without answering from outside: the built-in Bellman
/// law answers them, so the flight (and its questions) are the same whatever law is checked.
struct Recorder {
    law: BellmanLaw,
    requests: Vec<LawRequest>,
}

impl LawPort for Recorder {
    fn step(&mut self, request: &LawRequest) -> Result<LawReply, LawFault> {
        self.requests.push(*request);
        Ok(LawReply { demand: Demand::Signals(self.law.signals(&request.state)), log: Vec::new() })
    }
}

/// The control-period questions of a bakry2022 flight.
fn recorded_flight(scenario: &Scenario) -> Result<Vec<LawRequest>, Failure> {
    let Law::Bellman(law) = LawKind::Bellman.build(&scenario.config.control.law_values) else {
        return Err(Failure::running(anyhow::anyhow!("the Bellman kind builds another law")));
    };
    let mut external = scenario.clone();
    external.config.control.mode = descent_core::control::ControlMode::External;
    let mut sim = crate::session::Sim::new(external);
    let recorder = std::sync::Arc::new(std::sync::Mutex::new(Recorder { law, requests: Vec::new() }));
    struct Shared(std::sync::Arc<std::sync::Mutex<Recorder>>);
    impl LawPort for Shared {
        fn step(&mut self, request: &LawRequest) -> Result<LawReply, LawFault> {
            self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner).step(request)
        }
    }
    sim.connect_law(Box::new(Shared(recorder.clone())));
    sim.run(&mut ());
    let requests = recorder.lock().unwrap_or_else(std::sync::PoisonError::into_inner).requests.clone();
    Ok(requests)
}

/// `descent law-check CMD`.
pub fn run(command: &str, timeout_s: Option<f64>, start_timeout_s: Option<f64>) -> Result<Outcome, Failure> {
    let scenario = descent_scenario::load("bakry2022", &[]).map_err(Failure::setup)?;
    let requests = recorded_flight(&scenario)?;
    say(&format!("law-check: {} control periods of a bakry2022 flight", requests.len()));
    let law = start(command, &scenario, timeout_s, start_timeout_s)?;
    let (name, version) = law.with(|c| (c.name.clone(), c.version.clone()));
    print(&format!("hello: {name} {version} (descent-law/1)\n"))?;
    if let Err(e) = law.with(|c| c.reset(0, 0)) {
        print(&format!("violation: {e}\n"))?;
        return Ok(Outcome::Criteria { met: false });
    }
    print("reset: ready\n")?;
    let mut port = law.clone();
    for request in &requests {
        if let Err(fault) = port.step(request) {
            if fault == LawFault::Interrupted {
                return Ok(Outcome::Interrupted);
            }
            print(&format!(
                "violation at period {} (t = {} s): {fault}\n",
                request.seq,
                descent_core::integrate::seconds(request.t_ns)
            ))?;
            return Ok(Outcome::Criteria { met: false });
        }
    }
    let stats = law.with(|c| c.round_trip_stats());
    if let Some((median, p99, max)) = stats {
        let micros = |d: Duration| d.as_secs_f64() * 1e6;
        print(&format!(
            "steps: {} answered; round trip median {:.1} us, p99 {:.1} us, max {:.1} us\n",
            requests.len(),
            micros(median),
            micros(p99),
            micros(max)
        ))?;
    }
    print("the law conforms to descent-law/1\n")?;
    Ok(Outcome::Done)
}
