//! The external law over `descent-law/1` (docs/protocols.md): starting it as a child in a
//! process group of its own (or connecting to one already running on loopback), the hello,
//! a reset before each flight, one step and its demand at each control-period start, the end
//! and its bye, and reaping the child on every way out. [`LawHandle`] is the engine's
//! `LawPort`; the driver keeps another handle for the resets and the end.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::os::fd::AsRawFd;
use std::os::unix::net::UnixStream;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::{Map, Value, json};

use super::interrupt::Interrupt;
use super::outcome::Failure;
use super::say::shown;
use super::wire::{LineReader, WireError, parse_message, write_line};
use descent_core::control::external::{
    FaultPolicy, LawFault, LawPort, LawReply, LawRequest, TapeEntry, jet_status,
};
use descent_core::control::{ControlMode, Demand, JetId, Signals, Torque};
use descent_core::integrate::seconds;
use descent_core::sim::Summary;
use descent_scenario::{Origin, Scenario};

/// The protocol's name and version, in both hellos.
pub const PROTOCOL: &str = "descent-law/1";

/// How long a law has to say `bye` and exit after the end before it is killed.
const EXIT_GRACE: Duration = Duration::from_secs(2);

/// Where the law is: a command to start, or an address to connect to.
#[derive(Clone, Debug, PartialEq)]
pub enum LawAddress {
    /// Split into words as a shell would (no shell runs it); run in `folder`.
    Exec {
        command: String,
        folder: PathBuf,
    },
    Unix(PathBuf),
    Tcp(SocketAddr),
}

/// An external law's address descent cannot reach (not unix:PATH, or not on loopback).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct BadLawAddress(String);

impl LawAddress {
    /// `unix:PATH` or `tcp:127.0.0.1:PORT` (loopback only).
    pub fn connect(text: &str) -> Result<Self, BadLawAddress> {
        if let Some(path) = text.strip_prefix("unix:") {
            return Ok(LawAddress::Unix(PathBuf::from(path)));
        }
        let bad = |why: &str| BadLawAddress(format!("`{}`: {why}", shown(text)));
        let Some(address) = text.strip_prefix("tcp:") else {
            return Err(bad("expected unix:PATH or tcp:127.0.0.1:PORT"));
        };
        let address: SocketAddr = address.parse().map_err(|_| bad("expected tcp:127.0.0.1:PORT"))?;
        if !address.ip().is_loopback() {
            return Err(bad("an external law is reached on loopback only (127.0.0.1 or ::1)"));
        }
        Ok(LawAddress::Tcp(address))
    }
}

/// What the command line asks of an external law.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LawOptions {
    pub address: Option<LawAddress>,
    pub fault: Option<FaultPolicy>,
    pub timeout_s: Option<f64>,
    pub start_timeout_s: Option<f64>,
}

impl LawOptions {
    /// The `--set`s the flags stand for (an address puts the external law in command), so the
    /// scenario, its checks and its journal carry them.
    pub fn overrides(&self) -> Vec<String> {
        let mut sets = Vec::new();
        if self.address.is_some() {
            sets.push("control.law=external".to_string());
        }
        if let Some(fault) = self.fault {
            sets.push(format!("control.external.fault={}", fault.name()));
        }
        if let Some(t) = self.timeout_s {
            sets.push(format!("control.external.timeout_s={t:?}"));
        }
        if let Some(t) = self.start_timeout_s {
            sets.push(format!("control.external.start_timeout_s={t:?}"));
        }
        sets
    }
}

/// The external law a flight of `scenario` asks, started or connected and past its hello:
/// None when the scenario has none in command. The address is the command line's, else the
/// scenario's (its `exec` runs in the scenario file's folder).
pub fn open(
    scenario: &Scenario,
    options: &LawOptions,
    stderr: Option<PathBuf>,
    interrupt: Interrupt,
) -> Result<Option<LawHandle>, Failure> {
    if scenario.config.control.mode != ControlMode::External {
        return Ok(None);
    }
    let keys = &scenario.external;
    let folder = match &scenario.source.origin {
        Origin::File(path) => path.parent().map(Path::to_path_buf).unwrap_or_default(),
        Origin::Builtin(_) => PathBuf::from("."),
    };
    let folder = if folder.as_os_str().is_empty() { PathBuf::from(".") } else { folder };
    let address = match (&options.address, &keys.exec, &keys.connect) {
        (Some(address), _, _) => address.clone(),
        (None, Some(command), _) => LawAddress::Exec { command: command.clone(), folder },
        (None, None, Some(text)) => {
            LawAddress::connect(text).map_err(|e| Failure::setup(anyhow::Error::new(e)))?
        }
        (None, None, None) => {
            return Err(Failure::setup(anyhow::anyhow!(
                "control.law = \"external\" needs a law: --law-exec CMD, --law-connect ADDR, or [control.external] exec or connect"
            )));
        }
    };
    let settings = LawSettings {
        address,
        start_timeout: Duration::from_secs_f64(keys.start_timeout_s),
        timeout: Duration::from_secs_f64(keys.timeout_s),
        stderr,
    };
    let connection = LawConnection::open(&settings, scenario, interrupt).map_err(Failure::setup)?;
    Ok(Some(LawHandle::new(connection)))
}

/// One external law per worker thread of a campaign, started when the worker first needs
/// it and reset before each of its runs, so results do not depend on how the runs are
/// spread over the workers.
pub struct WorkerLaws<'a> {
    scenario: &'a Scenario,
    options: &'a LawOptions,
    /// Each worker's law writes its stderr beside this output (`<stem>.law-<worker>.log`).
    beside: Option<PathBuf>,
    slots: Vec<Mutex<Option<LawHandle>>>,
}

impl<'a> WorkerLaws<'a> {
    pub fn new(
        scenario: &'a Scenario,
        options: &'a LawOptions,
        beside: Option<PathBuf>,
        workers: usize,
    ) -> Self {
        Self { scenario, options, beside, slots: (0..workers.max(1)).map(|_| Mutex::new(None)).collect() }
    }

    /// This worker's law (None when the scenario flies none).
    pub fn get(&self) -> Result<Option<LawHandle>, LawUnavailable> {
        if self.scenario.config.control.mode != ControlMode::External {
            return Ok(None);
        }
        let worker = rayon::current_thread_index().unwrap_or(0);
        let slot = self
            .slots
            .get(worker % self.slots.len())
            .ok_or_else(|| LawUnavailable("no worker slot".into()))?;
        let mut slot = slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(law) = slot.as_ref() {
            return Ok(Some(law.clone()));
        }
        let stderr = self.beside.as_deref().map(|path| {
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("campaign");
            path.with_file_name(format!("{stem}.law-{worker}.log"))
        });
        let law = open(self.scenario, self.options, stderr, Interrupt::signals())
            .map_err(|f| LawUnavailable(format!("{:#}", f.error)))?;
        *slot = law.clone();
        Ok(law)
    }

    /// The law's name and version, once a worker has started one.
    pub fn identity(&self) -> Option<(String, String)> {
        self.slots.iter().find_map(|slot| {
            let slot = slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            slot.as_ref().map(|law| law.with(|c| (c.name.clone(), c.version.clone())))
        })
    }
}

/// Where a started law's stderr goes for an output at `beside`: `<output stem>.law.log`.
pub fn log_path(beside: &Path) -> PathBuf {
    let stem = beside.file_stem().and_then(|s| s.to_str()).unwrap_or("flight");
    let stem = stem.strip_suffix(".journal").unwrap_or(stem);
    beside.with_file_name(format!("{stem}.law.log"))
}

/// How to reach the law and how long to wait for it.
#[derive(Clone, Debug)]
pub struct LawSettings {
    pub address: LawAddress,
    pub start_timeout: Duration,
    pub timeout: Duration,
    /// Where a started law's stderr goes: a file, or descent's own stderr.
    pub stderr: Option<PathBuf>,
}

/// Why a campaign's worker has no external law to fly with (it could not be started).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct LawUnavailable(String);

/// Why the law could not be started or spoken to outside a flight's periods.
#[derive(Debug, thiserror::Error)]
pub enum LawError {
    #[error("cannot start the external law `{command}`: {reason}")]
    Start { command: String, reason: String },
    #[error("cannot reach the external law at {address}: {reason}")]
    Connect { address: String, reason: String },
    #[error("the external law's {stage}: {reason}")]
    Protocol { stage: &'static str, reason: String },
}

/// A stream the law speaks on: readable, pollable.
trait Stream: Read + AsRawFd + Send {}
impl<T: Read + AsRawFd + Send> Stream for T {}

/// Whichever stream it is (a pipe, a socket).
struct AnyStream(Box<dyn Stream>);

impl Read for AnyStream {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        self.0.read(buffer)
    }
}

impl AsRawFd for AnyStream {
    fn as_raw_fd(&self) -> std::os::fd::RawFd {
        self.0.as_raw_fd()
    }
}

/// A law being spoken to.
pub struct LawConnection {
    pub name: String,
    pub version: String,
    /// The `log` values it said it sends, in the order the CSV gives them columns.
    pub log_names: Vec<String>,
    reader: LineReader<AnyStream>,
    writer: Option<Box<dyn Write + Send>>,
    child: Option<Child>,
    timeout: Duration,
    interrupt: Interrupt,
    /// Round trips of this flight's steps.
    pub round_trips: Vec<Duration>,
    /// The law has failed (late, closed, malformed): it is not waited for again.
    faulted: bool,
}

impl LawConnection {
    /// Starts or connects to the law and exchanges hellos.
    pub fn open(settings: &LawSettings, scenario: &Scenario, interrupt: Interrupt) -> Result<Self, LawError> {
        let (reader, writer, child): (Box<dyn Stream>, Box<dyn Write + Send>, Option<Child>) =
            match &settings.address {
                LawAddress::Exec { command, folder } => {
                    let mut child = spawn(command, folder, settings.stderr.as_deref())?;
                    let (Some(stdout), Some(stdin)) = (child.stdout.take(), child.stdin.take()) else {
                        return Err(LawError::Start { command: command.clone(), reason: "no pipes".into() });
                    };
                    (Box::new(stdout), Box::new(stdin), Some(child))
                }
                LawAddress::Unix(path) => {
                    let stream = UnixStream::connect(path).map_err(|e| LawError::Connect {
                        address: format!("unix:{}", path.display()),
                        reason: e.to_string(),
                    })?;
                    let writer = stream.try_clone().map_err(|e| LawError::Connect {
                        address: format!("unix:{}", path.display()),
                        reason: e.to_string(),
                    })?;
                    (Box::new(stream), Box::new(writer), None)
                }
                LawAddress::Tcp(address) => {
                    let fail = |e: std::io::Error| LawError::Connect {
                        address: format!("tcp:{address}"),
                        reason: e.to_string(),
                    };
                    let stream = TcpStream::connect_timeout(address, settings.start_timeout).map_err(fail)?;
                    stream.set_nodelay(true).map_err(fail)?;
                    let writer = stream.try_clone().map_err(fail)?;
                    (Box::new(stream), Box::new(writer), None)
                }
            };
        let mut connection = LawConnection {
            name: String::new(),
            version: String::new(),
            log_names: Vec::new(),
            reader: LineReader::new(AnyStream(reader)),
            writer: Some(writer),
            child,
            timeout: settings.timeout,
            interrupt,
            round_trips: Vec::new(),
            faulted: false,
        };
        connection.hello(scenario, settings.start_timeout)?;
        Ok(connection)
    }

    fn send(&mut self, message: &Value) -> Result<(), WireError> {
        let writer = self.writer.as_mut().ok_or(WireError::Closed)?;
        write_line(writer, message).map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => WireError::Closed,
            _ => WireError::Io(e),
        })
    }

    /// The next message, within `wait`.
    fn receive(&mut self, wait: Duration) -> Result<(String, Map<String, Value>), WireError> {
        let line = self.reader.next_line(Instant::now() + wait, &self.interrupt).map_err(|e| match e {
            WireError::Timeout(_) => WireError::Timeout(wait.as_secs_f64()),
            other => other,
        })?;
        parse_message(&line)
    }

    fn hello(&mut self, scenario: &Scenario, wait: Duration) -> Result<(), LawError> {
        let fail = |reason: String| LawError::Protocol { stage: "hello", reason };
        self.send(&hello_message(scenario)).map_err(|e| fail(e.to_string()))?;
        let (kind, hello) = self.receive(wait).map_err(|e| fail(e.to_string()))?;
        if kind == "error" {
            return Err(fail(format!("it said: {}", shown(&text_of(&hello, "message")))));
        }
        if kind != "hello" {
            return Err(fail(format!("expected a hello, got a `{}`", shown(&kind))));
        }
        if let Some(protocol) = hello.get("protocol").and_then(Value::as_str)
            && protocol != PROTOCOL
        {
            return Err(fail(format!("it speaks `{}`, descent speaks `{PROTOCOL}`", shown(protocol))));
        }
        self.name = shown(&text_of(&hello, "name"));
        self.version = shown(&text_of(&hello, "version"));
        if self.name.is_empty() {
            return Err(fail("its hello has no `name`".into()));
        }
        self.log_names = match hello.get("log") {
            None => Vec::new(),
            Some(Value::Array(names)) => names.iter().filter_map(Value::as_str).map(shown).collect(),
            Some(_) => return Err(fail("`log` must be an array of names".into())),
        };
        Ok(())
    }

    /// Before each flight: the law forgets everything.
    pub fn reset(&mut self, seed: u64, run_index: u64) -> Result<(), LawError> {
        let fail = |reason: String| LawError::Protocol { stage: "reset", reason };
        self.round_trips.clear();
        self.send(&json!({"type": "reset", "seed": seed, "run_index": run_index}))
            .map_err(|e| fail(e.to_string()))?;
        let (kind, message) = self.receive(self.timeout).map_err(|e| fail(e.to_string()))?;
        match kind.as_str() {
            "ready" => Ok(()),
            "error" => Err(fail(format!("it said: {}", shown(&text_of(&message, "message"))))),
            other => Err(fail(format!("expected `ready`, got a `{}`", shown(other)))),
        }
    }

    /// One period: the request, and the law's demand.
    pub fn step(&mut self, request: &LawRequest) -> Result<LawReply, LawFault> {
        let answer = self.ask(request);
        // A law that failed, or that was cut off mid-question, is not spoken to again.
        if answer.is_err() {
            self.faulted = true;
        }
        answer
    }

    fn ask(&mut self, request: &LawRequest) -> Result<LawReply, LawFault> {
        let started = Instant::now();
        let message = step_message(request);
        self.send(&message).map_err(|e| fault(&e))?;
        let (kind, answer) = self.receive(self.timeout).map_err(|e| fault(&e))?;
        self.round_trips.push(started.elapsed());
        match kind.as_str() {
            "demand" => parse_demand(&answer, request.seq),
            "error" => {
                Err(LawFault::Failed(format!("the law said: {}", shown(&text_of(&answer, "message")))))
            }
            other => Err(LawFault::Failed(format!("expected a demand, got a `{}`", shown(other)))),
        }
    }

    /// After a flight: its end and summary, and the law's bye (a law that does not say it
    /// is not waited for longer than the grace).
    pub fn end(&mut self, summary: &Summary) {
        if self.faulted {
            return;
        }
        let message = json!({
            "type": "end",
            "end_reason": summary.end_reason.name(),
            "summary": serde_json::to_value(summary).unwrap_or(Value::Null),
        });
        if self.send(&message).is_ok() {
            let _bye = self.receive(EXIT_GRACE);
        }
    }

    /// The round trips of this flight: median, 99th percentile, largest.
    pub fn round_trip_stats(&self) -> Option<(Duration, Duration, Duration)> {
        let mut sorted = self.round_trips.clone();
        sorted.sort();
        let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
        (!sorted.is_empty()).then(|| (at(0.5), at(0.99), at(1.0)))
    }

    /// Closes the law's input and reaps the child: it has the grace to exit, then its
    /// process group is killed.
    fn close(&mut self) {
        self.writer = None;
        let Some(mut child) = self.child.take() else { return };
        // A law that failed is not waited for: it may be hanging.
        let grace = if self.faulted { Duration::ZERO } else { EXIT_GRACE };
        let deadline = Instant::now() + grace;
        // A law exits within a fraction of a millisecond of its input closing: look often
        // at first (a 10 ms nap cost a short flight a sixth of its time), then less.
        let mut nap = Duration::from_micros(100);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = child.try_wait() {
                return;
            }
            std::thread::sleep(nap);
            nap = (nap * 2).min(Duration::from_millis(10));
        }
        if let Ok(pid) = i32::try_from(child.id()) {
            // SAFETY: signals the child's own process group (it leads it).
            unsafe { libc::killpg(pid, libc::SIGKILL) };
        }
        let _reaped = child.wait();
    }
}

impl Drop for LawConnection {
    fn drop(&mut self) {
        self.close();
    }
}

fn fault(e: &WireError) -> LawFault {
    match e {
        WireError::Interrupted => LawFault::Interrupted,
        WireError::Closed => LawFault::Failed("the law closed its output (did it exit?)".into()),
        other => LawFault::Failed(other.to_string()),
    }
}

fn text_of(message: &Map<String, Value>, key: &str) -> String {
    message.get(key).and_then(Value::as_str).unwrap_or_default().to_string()
}

/// Starts `command` as the leader of its own process group, with piped stdin and stdout; it
/// is killed when descent dies, however it dies.
fn spawn(command: &str, folder: &Path, stderr: Option<&Path>) -> Result<Child, LawError> {
    let fail = |reason: String| LawError::Start { command: shown(command), reason };
    let words = shlex::split(command).ok_or_else(|| fail("unbalanced quotes".into()))?;
    let Some((program, args)) = words.split_first() else { return Err(fail("the command is empty".into())) };
    let stderr = match stderr {
        Some(path) => {
            Stdio::from(std::fs::File::create(path).map_err(|e| fail(format!("{}: {e}", path.display())))?)
        }
        None => Stdio::inherit(),
    };
    let mut process = Command::new(program);
    process.args(args).current_dir(folder).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(stderr);
    process.process_group(0);
    // SAFETY: prctl only, which is async-signal-safe, between fork and exec.
    unsafe {
        process.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            Ok(())
        });
    }
    process.spawn().map_err(|e| fail(e.to_string()))
}

fn hello_message(scenario: &Scenario) -> Value {
    let config = &scenario.config;
    let mut parameters = Map::new();
    parameters.insert("period_s".into(), json!(seconds(config.control.period_ns)));
    for kind in descent_core::control::LawKind::ALL {
        for parameter in kind.parameters() {
            let name = parameter.key.strip_prefix("control.").unwrap_or(parameter.key);
            parameters.insert(name.into(), json!(config.control.law_values.get(parameter.key)));
        }
    }
    let vehicle = &config.model.vehicle;
    json!({
        "type": "hello",
        "protocol": PROTOCOL,
        "scenario": config.name,
        "period_s": seconds(config.control.period_ns),
        "jets": JetId::ALL.map(JetId::name),
        "parameters": parameters,
        "vehicle": {
            "epsilon": config.model.epsilon,
            "inertia_axial_kg_m2": vehicle.inertia_axial_kg_m2,
            "inertia_transverse_kg_m2": vehicle.inertia_transverse_kg_m2,
            "roll_authority_n_m": config.thrusters.roll.authority_n_m(),
            "transverse_authority_n_m": config.thrusters.transverse.authority_n_m(),
        },
    })
}

/// The step message of a request (numbers in shortest round-trip form).
pub fn step_message(request: &LawRequest) -> Value {
    let (x, env) = (&request.state, &request.env);
    let jets: Map<String, Value> = JetId::ALL
        .iter()
        .zip(request.jets)
        .map(|(jet, fault)| (jet.name().to_string(), json!(jet_status(fault))))
        .collect();
    json!({
        "type": "step",
        "seq": request.seq,
        "t_s": seconds(request.t_ns),
        "state": {"alpha_rad": x.alpha_rad, "omega_x_rad_s": x.roll_rate_rad_s, "theta_rad": x.phase_rad},
        "environment": {
            "altitude_m": x.altitude_m,
            "velocity_m_s": x.velocity_m_s,
            "flight_path_rad": x.flight_path_rad,
            "dynamic_pressure_pa": env.dynamic_pressure_pa,
            "mach": request.mach,
            "precession_rad_s": env.precession_rad_s,
            "k_alpha": env.k_alpha,
            "k_omega": env.k_omega,
        },
        "jets": jets,
    })
}

/// A demand message: its `seq` must be the request's, its numbers finite.
pub fn parse_demand(message: &Map<String, Value>, seq: u64) -> Result<LawReply, LawFault> {
    match message.get("seq").and_then(Value::as_u64) {
        Some(got) if got == seq => {}
        Some(got) => {
            return Err(LawFault::Failed(format!("a demand for period {got} where period {seq} was asked")));
        }
        None => return Err(LawFault::Failed("a demand without an integer `seq`".into())),
    }
    let number = |key: &str| -> Result<Option<f64>, LawFault> {
        match message.get(key) {
            None => Ok(None),
            Some(value) => match value.as_f64() {
                Some(v) if v.is_finite() => Ok(Some(v)),
                _ => Err(LawFault::Failed(format!("`{key}` is not a finite number"))),
            },
        }
    };
    let demand = match (
        number("u_omega")?,
        number("u_alpha")?,
        number("torque_roll_n_m")?,
        number("torque_transverse_n_m")?,
    ) {
        (Some(u_omega), Some(u_alpha), None, None) => Demand::Signals(Signals { u_omega, u_alpha }),
        (None, None, Some(roll_n_m), Some(transverse_n_m)) => {
            Demand::Torque(Torque { roll_n_m, transverse_n_m })
        }
        _ => {
            return Err(LawFault::Failed(
                "a demand needs `u_omega` and `u_alpha`, or `torque_roll_n_m` and `torque_transverse_n_m`"
                    .into(),
            ));
        }
    };
    let log = match message.get("log") {
        None => Vec::new(),
        Some(Value::Object(values)) => values
            .iter()
            .map(|(name, value)| match value.as_f64() {
                Some(v) if v.is_finite() => Ok((shown(name), v)),
                _ => Err(LawFault::Failed(format!("log value `{}` is not a finite number", shown(name)))),
            })
            .collect::<Result<_, _>>()?,
        Some(_) => return Err(LawFault::Failed("`log` must be an object of numbers".into())),
    };
    Ok(LawReply { demand, log })
}

/// The law as the engine asks it and as the driver resets and ends it.
#[derive(Clone)]
pub struct LawHandle(Arc<Mutex<LawConnection>>);

impl LawHandle {
    pub fn new(connection: LawConnection) -> Self {
        Self(Arc::new(Mutex::new(connection)))
    }

    /// Runs `f` on the connection (a poisoned lock is a panic elsewhere: the connection is
    /// still usable, as its state is only lines sent and read).
    pub fn with<T>(&self, f: impl FnOnce(&mut LawConnection) -> T) -> T {
        let mut guard = self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        f(&mut guard)
    }
}

impl LawPort for LawHandle {
    fn step(&mut self, request: &LawRequest) -> Result<LawReply, LawFault> {
        self.with(|connection| connection.step(request))
    }
}

/// What `replay --verify-law` found: how many periods were compared, and the first whose
/// demand differed from the journal's, bit for bit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verification {
    pub periods: u64,
    pub first_difference: Option<String>,
}

/// A port that asks the live law and answers from the journal's tape: the flight is the
/// journal's, and the law is checked against it period by period.
pub struct VerifyPort {
    live: LawHandle,
    tape: std::collections::VecDeque<TapeEntry>,
    verdict: Arc<Mutex<Verification>>,
}

impl VerifyPort {
    pub fn new(live: LawHandle, tape: Vec<TapeEntry>, verdict: Arc<Mutex<Verification>>) -> Self {
        Self { live, tape: tape.into(), verdict }
    }
}

/// A demand's numbers, to compare bit for bit.
fn demand_bits(demand: &Demand) -> (u8, u64, u64) {
    match demand {
        Demand::Signals(u) => (0, u.u_omega.to_bits(), u.u_alpha.to_bits()),
        Demand::Torque(m) => (1, m.roll_n_m.to_bits(), m.transverse_n_m.to_bits()),
    }
}

/// An answer as the verification reports it: the demand's numbers, or the fault.
fn describe_answer(answer: Result<&LawReply, &dyn std::fmt::Display>) -> String {
    match answer {
        Ok(reply) => match reply.demand {
            Demand::Signals(u) => format!("u_omega {:e}, u_alpha {:e}", u.u_omega, u.u_alpha),
            Demand::Torque(m) => {
                format!("torque_roll {:e} N*m, torque_transverse {:e} N*m", m.roll_n_m, m.transverse_n_m)
            }
        },
        Err(fault) => format!("a fault ({})", shown(&fault.to_string())),
    }
}

impl LawPort for VerifyPort {
    fn step(&mut self, request: &LawRequest) -> Result<LawReply, LawFault> {
        let Some(recorded) = self.tape.pop_front().filter(|e| (e.seq, e.t_ns) == (request.seq, request.t_ns))
        else {
            return Err(LawFault::Failed(format!("the journal's law tape has no period {}", request.seq)));
        };
        let live = self.live.step(request);
        if let Err(LawFault::Interrupted) = live {
            return Err(LawFault::Interrupted);
        }
        let same = match (&live, &recorded.answer) {
            (Ok(a), Ok(b)) => demand_bits(&a.demand) == demand_bits(&b.demand),
            (Err(_), Err(_)) => true,
            _ => false,
        };
        let mut verdict = self.verdict.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        verdict.periods += 1;
        if !same && verdict.first_difference.is_none() {
            verdict.first_difference = Some(format!(
                "period {} (t = {} s) differs: the journal has {}, the law answers {}",
                request.seq,
                seconds(request.t_ns),
                describe_answer(recorded.answer.as_ref().map_err(|e| e as &dyn std::fmt::Display)),
                describe_answer(live.as_ref().map_err(|e| e as &dyn std::fmt::Display))
            ));
        }
        recorded.answer.map_err(LawFault::Failed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_addresses_are_accepted() {
        assert!(LawAddress::connect("tcp:127.0.0.1:7000").is_ok());
        assert!(LawAddress::connect("tcp:[::1]:7000").is_ok());
        let refused = LawAddress::connect("tcp:10.0.0.1:7000").unwrap_err();
        assert!(refused.to_string().contains("loopback"), "{refused}");
        assert!(LawAddress::connect("udp:1").is_err());
        assert_eq!(LawAddress::connect("unix:/tmp/x").unwrap(), LawAddress::Unix("/tmp/x".into()));
    }

    #[test]
    fn demands_are_checked_for_seq_numbers_and_form() {
        let parse = |text: &str| parse_demand(parse_message(text).unwrap().1.as_object_map(), 3);
        assert!(parse(r#"{"type":"demand","seq":3,"u_omega":-1.5,"u_alpha":2}"#).is_ok());
        assert!(parse(r#"{"type":"demand","seq":3,"torque_roll_n_m":1,"torque_transverse_n_m":0}"#).is_ok());
        assert!(
            parse(r#"{"type":"demand","seq":2,"u_omega":1,"u_alpha":2}"#)
                .unwrap_err()
                .to_string()
                .contains("period 2")
        );
        assert!(
            parse(r#"{"type":"demand","seq":3,"u_omega":null,"u_alpha":2}"#)
                .unwrap_err()
                .to_string()
                .contains("finite")
        );
        assert!(parse(r#"{"type":"demand","seq":3,"u_omega":1}"#).is_err());
        let logged = parse(r#"{"type":"demand","seq":3,"u_omega":1,"u_alpha":2,"log":{"k":4}}"#).unwrap();
        assert_eq!(logged.log, vec![("k".to_string(), 4.0)]);
    }

    trait AsMap {
        fn as_object_map(&self) -> &Map<String, Value>;
    }
    impl AsMap for Map<String, Value> {
        fn as_object_map(&self) -> &Map<String, Value> {
            self
        }
    }
}
