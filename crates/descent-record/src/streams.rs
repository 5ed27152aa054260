//! The Rerun recording's streams: where a recording goes ([`RerunTarget`]), one stream per
//! place (the `.rrd` file, a live viewer) so that flushing the file never waits on a viewer
//! and a rewind can replace each its own way, all of one recording ([`Identity`]); opening
//! them, and the file a rewritten recording is written to before it replaces the target.

use std::path::{Path, PathBuf};

use rerun::components::Timestamp;
use rerun::{RecordingStream, RecordingStreamBuilder};

use super::columns::Columns;
use super::entities::APPLICATION_ID;
use super::rrd_file::{RrdFileSink, SinkHealth};

/// How long the end of a run waits for a live viewer to take the data.
const VIEWER_FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(10);

/// Where a recording goes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RerunTarget {
    /// An .rrd file.
    pub path: Option<PathBuf>,
    /// A running viewer (`rerun+http://…/proxy`).
    pub connect_url: Option<String>,
    /// Create the file only if it does not exist yet (default names: two runs started in
    /// the same second must not write one file); otherwise an existing file is replaced.
    pub exclusive: bool,
    /// The flight may be rewound (the console): the recorder keeps what it logged so a
    /// rewind can set the abandoned branch apart. Other runs keep nothing once it is sent.
    pub rewindable: bool,
}

/// Why a recording could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum RerunError {
    #[error("cannot create the folder {}: {source}", path.display())]
    Folder { path: PathBuf, source: std::io::Error },
    #[error("cannot write the recording {}: {message}", path.display())]
    File { path: PathBuf, message: String },
    #[error("the recording {} exists already", path.display())]
    Exists { path: PathBuf },
    #[error(
        "`{url}` is not a viewer address (expected HOST:PORT or rerun+http://HOST:PORT/proxy): {message}"
    )]
    Address { url: String, message: String },
    #[error("the Rerun SDK is disabled by the environment (RERUN={0}): no recording is written")]
    Disabled(String),
    #[error("no Rerun viewer is listening at {address} ({message}); start one first, e.g. `rerun`")]
    NoViewer { address: String, message: String },
    #[error("recording: {0}")]
    Sdk(String),
}

impl RerunError {
    pub fn sdk(error: impl std::fmt::Display) -> Self {
        Self::Sdk(error.to_string())
    }
}

/// Turns `--connect [ADDR]` into the viewer's proxy URL.
pub fn connect_url(address: Option<&str>) -> String {
    match address {
        None | Some("") => format!("rerun+http://127.0.0.1:{}/proxy", rerun::DEFAULT_SERVER_PORT),
        Some(a) if a.contains("://") => a.to_string(),
        Some(a) => format!("rerun+http://{a}/proxy"),
    }
}

/// Checks that something accepts connections at the viewer URL's host and port, so a
/// missing viewer is an error before the run rather than a flush that never ends.
fn check_viewer(url: &str) -> Result<(), RerunError> {
    let authority = url.split("://").nth(1).unwrap_or(url).split('/').next().unwrap_or_default();
    let no_viewer = |message: String| RerunError::NoViewer { address: authority.to_string(), message };
    let address = std::net::ToSocketAddrs::to_socket_addrs(authority)
        .map_err(|e| no_viewer(e.to_string()))?
        .next()
        .ok_or_else(|| no_viewer("the address does not resolve".into()))?;
    std::net::TcpStream::connect_timeout(&address, std::time::Duration::from_secs(2))
        .map(drop)
        .map_err(|e| no_viewer(e.to_string()))
}

/// Where one stream of the recording goes.
pub enum Place {
    File { path: PathBuf, health: SinkHealth },
    Live { url: String },
}

/// One stream of the recording.
pub struct Output {
    pub rec: RecordingStream,
    pub place: Place,
}

impl Output {
    pub fn send(&self, columns: &[Columns]) -> rerun::RecordingStreamResult<()> {
        for c in columns {
            self.rec.send_columns(c.path.as_str(), c.times.iter().cloned(), c.components.iter().cloned())?;
        }
        Ok(())
    }

    pub fn is_live(&self) -> bool {
        matches!(self.place, Place::Live { .. })
    }

    /// The file's first write error.
    pub fn file_error(&self) -> Option<String> {
        match &self.place {
            Place::File { health, .. } => health.error(),
            Place::Live { .. } => None,
        }
    }

    /// Waits until the stream has handed everything to its sink (a viewer: for a while).
    pub fn flush(&self) -> Result<(), rerun::sink::SinkFlushError> {
        match self.place {
            Place::Live { .. } => self.rec.flush_with_timeout(VIEWER_FLUSH_TIMEOUT),
            Place::File { .. } => self.rec.flush_blocking(),
        }
    }
}

/// Which recording the streams make: every stream of one recording shares its id; a
/// rewind starts a new one.
#[derive(Clone)]
pub struct Identity {
    id: String,
    name: String,
    started: Timestamp,
}

impl Identity {
    /// A recording of a new id, named `name` in the viewer's list.
    pub fn new(name: String) -> Self {
        Self { id: new_id(), name, started: Timestamp::now() }
    }

    /// The next recording after this one (a rewind's), started when this one was.
    pub fn next(&self, name: String) -> Self {
        Self { id: new_id(), name, started: self.started }
    }

    fn stream(&self) -> Result<RecordingStream, RerunError> {
        let rec = RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_id(self.id.clone())
            .recording_name(self.name.clone())
            .recording_started(self.started)
            // An explicit id turns the recording's properties off; they name it in the viewer.
            .send_properties(true)
            .buffered()
            .map_err(RerunError::sdk)?;
        rec.set_log_time_enabled(false);
        Ok(rec)
    }

    /// A stream of this recording to a viewer (whose address was checked at the start).
    pub fn live(&self, url: &str) -> Result<Output, RerunError> {
        let rec = self.stream()?;
        rec.set_sink(Box::new(grpc_sink(url)?));
        Ok(Output { rec, place: Place::Live { url: url.to_string() } })
    }

    /// A stream of this recording to `temporary`, a file that will replace `target` (its
    /// errors name the target: that is where its file will be), and the file's health.
    pub fn file_beside(&self, temporary: &Path, target: &Path) -> Result<(Output, SinkHealth), RerunError> {
        let failed = |message: String| RerunError::File { path: target.to_path_buf(), message };
        create_folder(temporary)?;
        let file = std::fs::File::create(temporary).map_err(|e| failed(e.to_string()))?;
        let sink = RrdFileSink::new(file, target).map_err(|e| failed(e.0))?;
        let health = sink.health();
        Ok((self.file_output(sink, target)?, health))
    }

    fn file_output(&self, sink: RrdFileSink, path: &Path) -> Result<Output, RerunError> {
        let health = sink.health();
        let rec = self.stream()?;
        rec.set_sink(Box::new(sink));
        Ok(Output { rec, place: Place::File { path: path.to_path_buf(), health } })
    }
}

fn new_id() -> String {
    rerun::external::re_log_types::RecordingId::random().to_string()
}

/// The recording's streams, one per place of `target`, all of one recording (`identity`).
pub fn open_outputs(target: &RerunTarget, identity: &Identity) -> Result<Vec<Output>, RerunError> {
    if let Some(url) = &target.connect_url {
        check_viewer(url)?;
    }
    let mut outputs = Vec::new();
    if let Some(path) = &target.path {
        remove_stale_rewinds(path);
        let sink = file_sink(path, target.exclusive)?;
        outputs.push(identity.file_output(sink, path)?);
    }
    if let Some(url) = &target.connect_url {
        outputs.push(identity.live(url)?);
    }
    Ok(outputs)
}

fn grpc_sink(url: &str) -> Result<rerun::sink::GrpcSink, RerunError> {
    let uri = url.parse().map_err(|e: rerun::external::re_uri::Error| RerunError::Address {
        url: url.to_string(),
        message: e.to_string(),
    })?;
    Ok(rerun::sink::GrpcSink::new(uri))
}

/// Creates the recording file (and its folder) with the stream header written.
fn file_sink(path: &Path, exclusive: bool) -> Result<RrdFileSink, RerunError> {
    create_folder(path)?;
    let mut options = std::fs::OpenOptions::new();
    options.write(true);
    if exclusive {
        options.create_new(true);
    } else {
        options.create(true).truncate(true);
    }
    let file = options.open(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::AlreadyExists => RerunError::Exists { path: path.to_path_buf() },
        _ => RerunError::File { path: path.to_path_buf(), message: e.to_string() },
    })?;
    RrdFileSink::new(file, path).map_err(|e| RerunError::File { path: path.to_path_buf(), message: e.0 })
}

/// The temporary file rewind `number` writes: beside the target, so the rename that puts it
/// in place stays on one file system (and is atomic); numbered, since a rewind may begin
/// before the previous one's file is in place. Hidden, marked `.partial` and named after
/// this process, so it is not mistaken for a recording and one left by a killed process is
/// known as stale (see [`remove_stale_rewinds`]).
pub fn beside(path: &Path, number: usize) -> PathBuf {
    path.with_file_name(rewind_name(path, std::process::id(), number))
}

fn rewind_name(path: &Path, pid: u32, number: usize) -> std::ffi::OsString {
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(format!("{REWIND_MARK}{pid}-{number}.partial"));
    name
}

const REWIND_MARK: &str = ".descent-rewind-";

/// Removes the rewind files beside `path` that a process no longer running left (a console
/// killed during a rewind's rewrite); those of a live process are its own business.
pub fn remove_stale_rewinds(path: &Path) {
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let Ok(entries) = std::fs::read_dir(folder) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = stale_rewind_pid(path, &name.to_string_lossy()) else { continue };
        if !process_runs(pid) {
            let _gone = std::fs::remove_file(entry.path());
        }
    }
}

/// The process that wrote `name`, if `name` is a rewind file of `path`.
fn stale_rewind_pid(path: &Path, name: &str) -> Option<u32> {
    let prefix = format!(".{}{REWIND_MARK}", path.file_name()?.to_string_lossy());
    let rest = name.strip_prefix(&prefix)?.strip_suffix(".partial")?;
    let (pid, number) = rest.split_once('-')?;
    number.parse::<usize>().ok()?;
    pid.parse().ok()
}

/// Whether process `pid` runs (where that cannot be known, it is taken to run).
fn process_runs(pid: u32) -> bool {
    if cfg!(target_os = "linux") { Path::new(&format!("/proc/{pid}")).exists() } else { true }
}

fn create_folder(path: &Path) -> Result<(), RerunError> {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(folder) => std::fs::create_dir_all(folder)
            .map_err(|source| RerunError::Folder { path: folder.to_path_buf(), source }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn connect_addresses_become_proxy_urls() {
        assert_eq!(connect_url(Some("10.0.0.2:9876")), "rerun+http://10.0.0.2:9876/proxy");
        assert_eq!(connect_url(Some("rerun+http://h:1/proxy")), "rerun+http://h:1/proxy");
        assert!(connect_url(None).ends_with("/proxy"));
    }

    #[test]
    fn a_rewrite_writes_beside_its_target_under_a_name_that_says_what_it_is() {
        let pid = std::process::id();
        let temporary = beside(Path::new("out/run.rrd"), 2);
        assert_eq!(temporary, Path::new(&format!("out/.run.rrd.descent-rewind-{pid}-2.partial")));
        let name = temporary.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(stale_rewind_pid(Path::new("out/run.rrd"), &name), Some(pid));
        assert_eq!(stale_rewind_pid(Path::new("out/other.rrd"), &name), None);
        assert_eq!(stale_rewind_pid(Path::new("out/run.rrd"), ".run.rrd.descent-rewind-x-2.partial"), None);
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn stale_rewind_files_of_dead_processes_are_removed_and_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("run.rrd");
        // A pid above the kernel's maximum (4 194 304) never runs.
        let dead = dir.path().join(rewind_name(&target, 4_999_999, 1));
        let live = beside(&target, 1);
        let unrelated = dir.path().join(".run.rrd.descent-rewind-notes.txt");
        for file in [&dead, &live, &unrelated] {
            std::fs::write(file, b"x").unwrap();
        }
        remove_stale_rewinds(&target);
        assert!(!dead.exists() && live.exists() && unrelated.exists());
    }
}
