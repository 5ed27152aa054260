//! Starting the Rerun viewer for `--spawn`: the `rerun` on PATH, its version compared with
//! the SDK's, started in a process group of its own (a Ctrl-C meant for the flight leaves it
//! open) and waited for, within a bound, until it accepts the recording.

use std::net::{Ipv4Addr, SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The viewer's executable, looked up on PATH.
pub const EXECUTABLE: &str = "rerun";
/// How long `rerun --version` may take (the pip launcher starts a Python first).
const VERSION_TIMEOUT: Duration = Duration::from_secs(10);
/// How long a started viewer may take to listen (a first, software-rendered start is slow).
const START_TIMEOUT: Duration = Duration::from_secs(30);
/// Between two looks at a child process or a port.
const POLL: Duration = Duration::from_millis(100);

/// The Rerun SDK's version, which the viewer should have.
pub fn sdk_version() -> String {
    rerun::build_info().version.to_string()
}

/// How to install the viewer matching this build.
pub fn install_hint() -> String {
    let version = sdk_version();
    format!("`pip install rerun-sdk=={version}` or `cargo install rerun-cli --version {version} --locked`")
}

/// Why no viewer could be started.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    #[error(
        "--spawn needs the Rerun viewer `{EXECUTABLE}` on PATH and there is none; install it with {}",
        install_hint()
    )]
    NotFound,
    #[error("cannot start the Rerun viewer {}: {source}", path.display())]
    Start { path: PathBuf, source: std::io::Error },
    #[error("the Rerun viewer {} exited ({status}) before it listened on {address}", path.display())]
    Exited { path: PathBuf, status: ExitStatus, address: SocketAddr },
    #[error(
        "the Rerun viewer {} did not listen on {address} within {} s (run `{EXECUTABLE}` yourself to see why)",
        path.display(),
        START_TIMEOUT.as_secs()
    )]
    Silent { path: PathBuf, address: SocketAddr },
}

/// A viewer executable found on PATH.
#[derive(Clone, Debug)]
pub struct Executable {
    pub path: PathBuf,
    /// What `--version` said (None: it said nothing readable in time).
    pub version: Option<String>,
}

impl Executable {
    /// The first `rerun` on PATH, with its version.
    pub fn find() -> Result<Self, ViewerError> {
        let path = find_on_path(EXECUTABLE).ok_or(ViewerError::NotFound)?;
        let version = version_of(&path);
        Ok(Self { path, version })
    }

    /// A warning when the viewer is not of the SDK's version (the recording may then not
    /// open, or show subtly wrong).
    pub fn version_warning(&self) -> Option<String> {
        let expected = sdk_version();
        let found = match &self.version {
            Some(version) if *version == expected => return None,
            Some(version) => format!("is version {version}"),
            None => "did not tell its version".to_string(),
        };
        Some(format!(
            "the Rerun viewer {} {found}, this build records with the SDK {expected}; using it anyway (install the matching one with {})",
            self.path.display(),
            install_hint()
        ))
    }
}

/// A viewer that accepts the recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Viewer {
    /// Its proxy URL, for the gRPC sink.
    pub url: String,
    pub address: SocketAddr,
    /// The process started (the leader of its process group); None when a viewer was
    /// listening there already and is used instead.
    pub pid: Option<u32>,
}

/// The port the Rerun viewer listens on unless told otherwise.
pub const DEFAULT_PORT: u16 = rerun::DEFAULT_SERVER_PORT;

/// Starts `executable` listening on `port` of this machine and waits until it does; a
/// viewer (or anything) already listening there is used as it is, as the SDK's own spawn does.
pub fn start(executable: &Executable, port: u16) -> Result<Viewer, ViewerError> {
    let address = SocketAddr::from((Ipv4Addr::LOCALHOST, port));
    let url = format!("rerun+http://{address}/proxy");
    if listening(address) {
        return Ok(Viewer { url, address, pid: None });
    }
    let path = executable.path.clone();
    let mut child =
        launch(&path, port).map_err(|source| ViewerError::Start { path: path.clone(), source })?;
    let pid = child.id();
    let started = Instant::now();
    loop {
        if listening(address) {
            return Ok(Viewer { url, address, pid: Some(pid) });
        }
        if let Ok(Some(status)) = child.try_wait() {
            return Err(ViewerError::Exited { path, status, address });
        }
        if started.elapsed() >= START_TIMEOUT {
            // Ours, and of no use: it must not linger, nor what it started (a wrapper
            // script's real viewer).
            kill_group(&mut child);
            return Err(ViewerError::Silent { path, address });
        }
        std::thread::sleep(POLL);
    }
}

/// The viewer process, silent (its messages would garble the console) and in a process
/// group of its own, so the terminal's Ctrl-C stops the flight but not the viewer.
fn launch(path: &Path, port: u16) -> std::io::Result<Child> {
    let mut command = Command::new(path);
    command
        .arg(format!("--port={port}"))
        .arg("--expect-data-soon")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    #[cfg(unix)]
    std::os::unix::process::CommandExt::process_group(&mut command, 0);
    command.spawn()
}

/// Kills `child` and every process of its group (it leads one), then reaps it.
fn kill_group(child: &mut Child) {
    #[cfg(unix)]
    if let Ok(pid) = i32::try_from(child.id()) {
        // SAFETY: signals the process group `child` leads; no memory is involved.
        unsafe { libc::killpg(pid, libc::SIGKILL) };
    }
    let _ = child.kill();
    let _ = child.wait();
}

fn listening(address: SocketAddr) -> bool {
    TcpStream::connect_timeout(&address, POLL).is_ok()
}

/// The first executable file called `name` in the folders of PATH.
fn find_on_path(name: &str) -> Option<PathBuf> {
    let folders = std::env::var_os("PATH")?;
    std::env::split_paths(&folders).map(|folder| folder.join(name)).find(|path| is_executable(path))
}

#[cfg(unix)]
fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

#[cfg(not(unix))]
fn is_executable(path: &Path) -> bool {
    path.is_file()
}

/// The version `path --version` prints (`rerun-cli 0.36.3 (…)`), waited for at most
/// `VERSION_TIMEOUT`.
fn version_of(path: &Path) -> Option<String> {
    let mut command = Command::new(path);
    command.arg("--version").stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::null());
    #[cfg(unix)]
    std::os::unix::process::CommandExt::process_group(&mut command, 0);
    let mut child = command.spawn().ok()?;
    let started = Instant::now();
    while child.try_wait().ok()?.is_none() {
        if started.elapsed() >= VERSION_TIMEOUT {
            kill_group(&mut child);
            return None;
        }
        std::thread::sleep(POLL);
    }
    let output = child.wait_with_output().ok()?;
    parse_version(&String::from_utf8_lossy(&output.stdout))
}

/// `rerun-cli 0.36.3 (features…)` → `0.36.3`.
fn parse_version(text: &str) -> Option<String> {
    let word = text.split_whitespace().nth(1)?;
    word.chars().next().filter(char::is_ascii_digit).map(|_| word.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_version_is_the_second_word() {
        let line = "rerun-cli 0.36.3 (base lance map_view) [rustc 1.95.0] x86_64-unknown-linux-gnu";
        assert_eq!(parse_version(line).as_deref(), Some("0.36.3"));
        assert_eq!(parse_version("usage: rerun [OPTIONS]"), None);
        assert_eq!(parse_version(""), None);
    }

    #[test]
    fn a_viewer_of_another_version_is_warned_about_but_one_of_the_sdk_is_not() {
        let path = PathBuf::from("/opt/rerun");
        let matching = Executable { path: path.clone(), version: Some(sdk_version()) };
        assert_eq!(matching.version_warning(), None);
        let other = Executable { path: path.clone(), version: Some("0.20.0".into()) };
        let warning = other.version_warning().expect("a warning");
        assert!(warning.contains("0.20.0") && warning.contains(&install_hint()), "{warning}");
        assert!(Executable { path, version: None }.version_warning().is_some());
    }

    #[test]
    fn the_install_hint_names_the_pinned_version() {
        assert_eq!(sdk_version(), "0.36.3");
        assert!(install_hint().contains("rerun-sdk==0.36.3"));
    }
}
