//! The shipped Slurm job array run by a real Slurm. The test starts a single-node cluster of
//! its own (Debian's `slurm-wlm` and `munge`: `munged`, `slurmctld -D` and `slurmd -D` as its
//! children, on a private munge socket, private ports and a temporary folder, so a munged or
//! slurmd that the packages started plays no part), submits `deploy/slurm/campaign.sbatch`
//! as an array of 4 shards over 400 runs and checks that:
//!
//! - each task's `--shard auto` read its shard from the variables Slurm itself set;
//! - `descent summarize` of the four shards' CSVs prints the same lines as one `descent mc`
//!   of the whole campaign (all of them but the jobs and wall-time line);
//! - the one dependent job the script queues after the array wrote those same lines to
//!   `campaign-summary.txt`.
//!
//! Every wait is bounded (the array 300 s; the test takes about a minute on 2 cores) and every
//! daemon is stopped by its PID on every path, a failed assertion included; a failure prints
//! the daemons' logs and the jobs' output files.
//!
//! It needs Slurm, munge and root (the daemons run as root), so plain `cargo test` reports it
//! as ignored; run it with `cargo test --release --locked --test slurm -- --ignored` (CI does,
//! after installing `slurm-wlm` and `munge`). Without those programs it fails, naming them.
#![cfg(unix)]

use std::cell::RefCell;
use std::fs;
use std::io::Read;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::thread::sleep;
use std::time::{Duration, Instant};

const SCENARIO: &str = "bakry2022-dispersed";
const RUNS: u32 = 400;
const SEED: u32 = 7;
const SHARDS: u32 = 4;

/// The array's four shards run one after another (each asks for 2 CPUs), and `sbatch --wait`
/// polls at growing intervals: about 45 s in all on 2 cores.
const CAMPAIGN_BOUND: Duration = Duration::from_secs(300);
/// The dependent summary job is usually over before `sbatch --wait` returns.
const SUMMARY_BOUND: Duration = Duration::from_secs(60);
const STARTUP_BOUND: Duration = Duration::from_secs(60);
/// For one call of a Slurm client (`sinfo`, `scontrol`, ...).
const CLIENT_BOUND: Duration = Duration::from_secs(20);
const POLL: Duration = Duration::from_millis(500);

/// The node's name in slurm.conf; `slurmd -N` makes the daemon that node whatever the
/// machine's hostname is.
const NODE: &str = "localhost";

/// Where the Slurm and munge programs are.
struct Programs {
    munged: PathBuf,
    slurmctld: PathBuf,
    slurmd: PathBuf,
    sbatch: PathBuf,
    sinfo: PathBuf,
    scontrol: PathBuf,
    scancel: PathBuf,
}

/// A program on PATH, or in /usr/sbin, where Debian puts the daemons (a PATH without the
/// sbin folders still finds them).
fn find_program(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain([PathBuf::from("/usr/sbin")])
        .map(|dir| dir.join(name))
        .find(|candidate| candidate.is_file())
}

/// Fails, naming what is missing and how to install it, rather than passing without Slurm.
fn require_prerequisites() -> Programs {
    let names = ["munged", "slurmctld", "slurmd", "sbatch", "sinfo", "scontrol", "scancel"];
    let found: Vec<Option<PathBuf>> = names.iter().map(|name| find_program(name)).collect();
    let missing: Vec<&str> =
        names.iter().zip(&found).filter(|(_, path)| path.is_none()).map(|(name, _)| *name).collect();
    assert!(
        missing.is_empty(),
        "this test runs a real Slurm and needs {} (not on PATH nor in /usr/sbin): \
         `apt-get install slurm-wlm munge` installs them (.ci/run does)",
        missing.join(", ")
    );
    let uid = Command::new("id").arg("-u").output().expect("runs id -u");
    assert_eq!(
        String::from_utf8_lossy(&uid.stdout).trim(),
        "0",
        "this test runs the Slurm daemons as root (SlurmUser=root): run it as root"
    );
    let mut found = found.into_iter().map(Option::unwrap);
    let mut next = || found.next().unwrap();
    Programs {
        munged: next(),
        slurmctld: next(),
        slurmd: next(),
        sbatch: next(),
        sinfo: next(),
        scontrol: next(),
        scancel: next(),
    }
}

/// A finished command's exit status and output.
struct Finished {
    status: ExitStatus,
    stdout: String,
    stderr: String,
}

/// Runs `command` to its end, or kills it after `bound`. Its output goes to files, so a full
/// pipe cannot stall it while it is waited for. It never panics (the cluster's drop runs it
/// while a failing test unwinds); the error says why there is no output.
fn run_bounded(
    mut command: Command,
    bound: Duration,
    scratch: &Path,
    name: &str,
) -> Result<Finished, String> {
    let stdout_path = scratch.join(format!("{name}.stdout"));
    let stderr_path = scratch.join(format!("{name}.stderr"));
    let create = |path: &Path| fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()));
    command.stdin(Stdio::null()).stdout(create(&stdout_path)?).stderr(create(&stderr_path)?);
    let mut child = command.spawn().map_err(|e| format!("cannot start {name}: {e}"))?;
    let Some(status) = wait_bounded(&mut child, bound) else {
        let _ = child.kill();
        let _ = child.wait();
        return Err(format!("{name} did not end within {} s", bound.as_secs()));
    };
    let read = |path: &Path| String::from_utf8_lossy(&fs::read(path).unwrap_or_default()).into_owned();
    Ok(Finished { status, stdout: read(&stdout_path), stderr: read(&stderr_path) })
}

fn wait_bounded(child: &mut Child, bound: Duration) -> Option<ExitStatus> {
    let deadline = Instant::now() + bound;
    loop {
        if let Ok(Some(status)) = child.try_wait() {
            return Some(status);
        }
        if Instant::now() >= deadline {
            return None;
        }
        sleep(Duration::from_millis(100));
    }
}

/// Two ports no one listens on: the ones the kernel hands out for port 0, released just
/// before the daemons bind them (fixed ports could meet a daemon an earlier, killed run left).
fn free_ports() -> (u16, u16) {
    let first = TcpListener::bind("127.0.0.1:0").unwrap();
    let second = TcpListener::bind("127.0.0.1:0").unwrap();
    (first.local_addr().unwrap().port(), second.local_addr().unwrap().port())
}

/// A daemon the test started in the foreground, so that it is the test's child.
struct Daemon {
    name: &'static str,
    child: Child,
    log: PathBuf,
}

impl Daemon {
    /// SIGTERM first, so it shuts down as under its service manager; SIGKILL if it has not
    /// within 10 s. By its PID alone: a munged or slurmd of the packages is left running.
    fn stop(&mut self) {
        if matches!(self.child.try_wait(), Ok(None)) {
            let pid = self.child.id().to_string();
            let _ = Command::new("sh").args(["-c", "kill -TERM \"$1\"", "sh", &pid]).status();
            if wait_bounded(&mut self.child, Duration::from_secs(10)).is_none() {
                let _ = self.child.kill();
            }
        }
        let _ = self.child.wait();
    }
}

/// A single-node Slurm in a temporary folder. Dropping it cancels its jobs and stops its
/// daemons (after printing their logs when a test is failing).
struct Cluster {
    programs: Programs,
    /// In a RefCell so that the waits, which borrow the cluster, can see a daemon exit.
    daemons: RefCell<Vec<Daemon>>,
    dir: tempfile::TempDir,
}

impl Cluster {
    fn start(programs: Programs) -> Cluster {
        // A short path: the munge socket's must fit in a sockaddr_un (108 bytes).
        let dir = tempfile::Builder::new().prefix("descent-slurm").tempdir_in("/tmp").unwrap();
        for sub in ["munge", "state", "spool", "commands", "work"] {
            fs::create_dir(dir.path().join(sub)).unwrap();
        }
        let mut cluster = Cluster { programs, daemons: RefCell::new(Vec::new()), dir };
        cluster.start_munged();
        let cpus = cluster.node_cpus();
        cluster.write_slurm_conf(cpus);
        let conf = cluster.conf();
        let mut slurmctld = Command::new(&cluster.programs.slurmctld);
        slurmctld.arg("-D").env("SLURM_CONF", &conf);
        cluster.spawn_daemon("slurmctld", slurmctld);
        let mut slurmd = Command::new(&cluster.programs.slurmd);
        slurmd.args(["-D", "-N", NODE]).env("SLURM_CONF", &conf);
        cluster.spawn_daemon("slurmd", slurmd);
        cluster.wait_until_node_is_idle();
        cluster
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn conf(&self) -> PathBuf {
        self.path("slurm.conf")
    }

    fn munge_socket(&self) -> PathBuf {
        self.path("munge/socket")
    }

    /// Starts `command` with its stdout and stderr in `NAME.log`, where `-D` and
    /// `--foreground` daemons log.
    fn spawn_daemon(&mut self, name: &'static str, mut command: Command) {
        let log = self.path(&format!("{name}.log"));
        let file = fs::File::create(&log).unwrap();
        command.stdin(Stdio::null()).stdout(file.try_clone().unwrap()).stderr(file);
        let child = command.spawn().unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        self.daemons.get_mut().push(Daemon { name, child, log });
    }

    /// munged with its own key, socket, pid and seed files; `--force` because the folders
    /// are not the ones its packaging prepared.
    fn start_munged(&mut self) {
        let key = self.path("munge/key");
        let mut random = Vec::new();
        fs::File::open("/dev/urandom").unwrap().take(1024).read_to_end(&mut random).unwrap();
        fs::write(&key, random).unwrap();
        set_mode(&key, 0o400);
        // munged warns about a socket folder others cannot enter; the jobs run as root anyway.
        set_mode(&self.path("munge"), 0o755);
        let mut munged = Command::new(&self.programs.munged);
        munged
            .args(["--foreground", "--force"])
            .arg(format!("--socket={}", self.munge_socket().display()))
            .arg(format!("--key-file={}", key.display()))
            .arg(format!("--pid-file={}", self.path("munge/munged.pid").display()))
            .arg(format!("--seed-file={}", self.path("munge/munged.seed").display()));
        self.spawn_daemon("munged", munged);
        self.wait_until("munged creates its socket", || self.munge_socket().exists());
    }

    /// The CPUs `slurmd -C` finds (a node configured with more than it has would be drained).
    fn node_cpus(&self) -> u32 {
        let mut detect = Command::new(&self.programs.slurmd);
        detect.arg("-C");
        let out = run_bounded(detect, CLIENT_BOUND, &self.path("commands"), "slurmd-C")
            .unwrap_or_else(|e| panic!("{e}"));
        out.stdout
            .split_whitespace()
            .find_map(|field| field.strip_prefix("CPUs="))
            .and_then(|cpus| cpus.parse().ok())
            .unwrap_or_else(|| panic!("slurmd -C names no CPUs: {}{}", out.stdout, out.stderr))
    }

    /// The least slurm.conf that runs batch jobs on this machine without cgroups: every path
    /// in the temporary folder, authentication through the private munge socket.
    fn write_slurm_conf(&self, cpus: u32) {
        let (slurmctld_port, slurmd_port) = free_ports();
        let path = |name: &str| self.path(name).display().to_string();
        let conf = format!(
            "ClusterName=descent-test
SlurmctldHost={NODE}(127.0.0.1)
SlurmctldPort={slurmctld_port}
SlurmdPort={slurmd_port}
CommunicationParameters=NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={munge_socket}
StateSaveLocation={state}
SlurmdSpoolDir={spool}
SlurmctldPidFile={slurmctld_pid}
SlurmdPidFile={slurmd_pid}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
NodeName={NODE} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes={NODE} Default=YES MaxTime=INFINITE State=UP
",
            munge_socket = self.munge_socket().display(),
            state = path("state"),
            spool = path("spool"),
            slurmctld_pid = path("slurmctld.pid"),
            slurmd_pid = path("slurmd.pid"),
        );
        fs::write(self.conf(), conf).unwrap();
    }

    /// A Slurm client of this cluster only: its slurm.conf, and none of the SLURM_ or SBATCH_
    /// variables of a job this test might itself run in.
    fn client(&self, program: &Path) -> Command {
        let mut command = Command::new(program);
        for (name, _) in std::env::vars_os() {
            let name_text = name.to_string_lossy();
            if name_text.starts_with("SLURM_") || name_text.starts_with("SBATCH_") {
                command.env_remove(&name);
            }
        }
        command.env("SLURM_CONF", self.conf());
        command
    }

    /// Runs a client with the usual bound.
    fn run_client(&self, program: &Path, args: &[&str], name: &str) -> Result<Finished, String> {
        let mut command = self.client(program);
        command.args(args);
        run_bounded(command, CLIENT_BOUND, &self.path("commands"), name)
    }

    fn node_state(&self) -> String {
        self.run_client(&self.programs.sinfo, &["-h", "-N", "-n", NODE, "-o", "%T"], "sinfo")
            .map(|out| out.stdout.trim().to_string())
            .unwrap_or_default()
    }

    /// Until `sinfo` shows the node idle; a node that registers DOWN (as after an unclean
    /// stop) is resumed.
    fn wait_until_node_is_idle(&self) {
        self.wait_until("the node is idle", || {
            let state = self.node_state();
            if state.starts_with("down") || state.starts_with("drain") {
                let node = format!("nodename={NODE}");
                let _ =
                    self.run_client(&self.programs.scontrol, &["update", &node, "state=resume"], "resume");
            }
            state == "idle"
        });
    }

    /// Polls `done` for `STARTUP_BOUND` at most, failing at once when a daemon has exited.
    fn wait_until(&self, what: &str, mut done: impl FnMut() -> bool) {
        let deadline = Instant::now() + STARTUP_BOUND;
        while !done() {
            self.assert_daemons_run();
            assert!(Instant::now() < deadline, "{what}: not within {} s", STARTUP_BOUND.as_secs());
            sleep(POLL);
        }
    }

    fn assert_daemons_run(&self) {
        for daemon in self.daemons.borrow_mut().iter_mut() {
            if let Ok(Some(status)) = daemon.child.try_wait() {
                panic!("{} exited early ({status}); its log is below", daemon.name);
            }
        }
    }

    /// The state of a job (the first line's, for an array), once it is no longer pending or
    /// running.
    fn wait_for_job_end(&self, job: &str) -> String {
        let deadline = Instant::now() + SUMMARY_BOUND;
        loop {
            let show = self.run_client(&self.programs.scontrol, &["-o", "show", "job", job], "show-job");
            let state = show.ok().and_then(|out| {
                out.stdout.split_whitespace().find_map(|f| f.strip_prefix("JobState=")).map(str::to_string)
            });
            if let Some(state) = state.filter(|s| !matches!(s.as_str(), "PENDING" | "RUNNING" | "COMPLETING"))
            {
                return state;
            }
            assert!(Instant::now() < deadline, "job {job} did not end within {} s", SUMMARY_BOUND.as_secs());
            sleep(POLL);
        }
    }

    /// The daemons' logs, the queue and every job output file, for a failure to be read.
    fn diagnostics(&self) -> String {
        let mut text = String::from("\n==== Slurm test diagnostics ====\n");
        for daemon in self.daemons.borrow().iter() {
            text += &file_tail(&daemon.log, 80);
        }
        for (program, args, name) in [
            (&self.programs.sinfo, &["-N", "-l"][..], "diag-sinfo"),
            (&self.programs.scontrol, &["-o", "show", "job"][..], "diag-jobs"),
        ] {
            text += &format!("---- {} {}\n", program.display(), args.join(" "));
            match self.run_client(program, args, name) {
                Ok(out) => text += &format!("{}{}", out.stdout, out.stderr),
                Err(e) => text += &format!("({e})\n"),
            }
        }
        let work = self.path("work");
        for dir in [work.clone(), work.join("campaign")] {
            for entry in fs::read_dir(&dir).into_iter().flatten().flatten() {
                let path = entry.path();
                if path.extension().is_some_and(|ext| ext == "out" || ext == "txt") {
                    text += &file_tail(&path, 40);
                }
            }
        }
        text
    }

    /// Cancels what may still run (a campaign cut short by a failure), so no job outlives
    /// the daemons, and waits a little for it to go. Without a controller there is nothing
    /// to cancel (and the clients would only retry).
    fn cancel_jobs(&self) {
        if !self.daemons.borrow().iter().any(|daemon| daemon.name == "slurmctld") {
            return;
        }
        let _ = self.run_client(&self.programs.scancel, &["--partition=debug"], "scancel");
        let deadline = Instant::now() + Duration::from_secs(15);
        while Instant::now() < deadline {
            let queue = self.run_client(&self.programs.scontrol, &["-o", "show", "job"], "cancel-wait");
            let running = queue.is_ok_and(|out| out.stdout.contains("JobState=RUNNING"));
            if !running {
                break;
            }
            sleep(POLL);
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("{}", self.diagnostics());
        }
        self.cancel_jobs();
        // slurmd first, munged last: the others authenticate through it to the end.
        for daemon in self.daemons.get_mut().iter_mut().rev() {
            daemon.stop();
        }
    }
}

fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(path, fs::Permissions::from_mode(mode)).unwrap();
}

fn file_tail(path: &Path, lines: usize) -> String {
    let text = fs::read_to_string(path).unwrap_or_else(|e| format!("(unreadable: {e})\n"));
    let all: Vec<&str> = text.lines().collect();
    let tail = all[all.len().saturating_sub(lines)..].join("\n");
    format!("---- {} (last {lines} lines)\n{tail}\n", path.display())
}

fn descent() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_descent"));
    command.env_remove("RERUN");
    command
}

/// What `descent summarize` must print: one `mc` of the whole campaign without its jobs and
/// wall-time line (the only line that differs from run to run).
fn whole_campaign_summary(scratch: &Path) -> String {
    let mut mc = descent();
    mc.args(["mc", SCENARIO, "--runs", &RUNS.to_string(), "--seed", &SEED.to_string()]);
    let out = run_bounded(mc, CAMPAIGN_BOUND, scratch, "mc-whole").unwrap_or_else(|e| panic!("{e}"));
    assert!(out.status.success(), "descent mc failed: {}", out.stderr);
    out.stdout.lines().filter(|line| !line.contains(" s wall, ")).map(|line| format!("{line}\n")).collect()
}

/// Submits the shipped script as an array of `SHARDS` tasks and waits for the array to end;
/// returns the array's job ID.
fn run_campaign(cluster: &Cluster, work: &Path, out: &Path) -> String {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy/slurm/campaign.sbatch");
    let mut sbatch = cluster.client(&cluster.programs.sbatch);
    sbatch
        .current_dir(work)
        .args(["--wait", &format!("--array=1-{SHARDS}")])
        .arg(&script)
        .env("SCENARIO", SCENARIO)
        .env("RUNS", RUNS.to_string())
        .env("SEED", SEED.to_string())
        .env("OUT", out)
        .env("DESCENT", env!("CARGO_BIN_EXE_descent"))
        .env_remove("RERUN");
    let done = run_bounded(sbatch, CAMPAIGN_BOUND, &cluster.path("commands"), "sbatch")
        .unwrap_or_else(|e| panic!("sbatch --wait, the whole array: {e}"));
    assert!(done.status.success(), "sbatch --wait: {}\n{}{}", done.status, done.stdout, done.stderr);
    submitted_job(&done.stdout).unwrap_or_else(|| panic!("sbatch named no job: {}", done.stdout))
}

/// The ID in sbatch's "Submitted batch job N".
fn submitted_job(text: &str) -> Option<String> {
    text.lines().find_map(|line| line.strip_prefix("Submitted batch job ")).map(|id| id.trim().to_string())
}

fn read(path: &Path) -> String {
    fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
#[ignore = "runs a real Slurm: needs slurm-wlm, munge and root (`-- --ignored`, as CI does)"]
fn the_sbatch_array_summarizes_to_the_lines_of_one_mc_of_the_whole_campaign() {
    let cluster = Cluster::start(require_prerequisites());
    let work = cluster.path("work");
    let out = work.join("campaign");

    let started = Instant::now();
    let array = run_campaign(&cluster, &work, &out);
    eprintln!("the array {array} ended after {:.0} s", started.elapsed().as_secs_f64());

    // Each task read its shard from Slurm's own SLURM_ARRAY_TASK_* variables.
    for task in 1..=SHARDS {
        let log = read(&work.join(format!("descent-{array}_{task}.out")));
        let said =
            format!("shard {task}/{SHARDS} from SLURM_ARRAY_TASK_ID={task} (MIN 1, STEP 1, COUNT {SHARDS})");
        assert!(log.contains(&said), "task {task}: {log}");
    }

    let expected = whole_campaign_summary(&cluster.path("commands"));

    let shards: Vec<PathBuf> = (1..=SHARDS).map(|task| out.join(format!("shard-{task}.csv"))).collect();
    let mut summarize = descent();
    summarize.arg("summarize").args(&shards);
    let summarized = run_bounded(summarize, CLIENT_BOUND, &cluster.path("commands"), "summarize")
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(summarized.status.success(), "summarize: {}", summarized.stderr);
    assert_eq!(
        summarized.stdout, expected,
        "summarize of the {SHARDS} shards = one mc of the whole campaign"
    );

    // The highest task queued one summary job after the array; it may still be running.
    let last_task = read(&work.join(format!("descent-{array}_{SHARDS}.out")));
    let summary_job =
        submitted_job(&last_task).unwrap_or_else(|| panic!("no summary job queued: {last_task}"));
    assert_eq!(cluster.wait_for_job_end(&summary_job), "COMPLETED", "summary job {summary_job}");
    let summary_outputs: Vec<_> = fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|entry| entry.file_name().to_string_lossy().starts_with("summary-"))
        .collect();
    assert_eq!(summary_outputs.len(), 1, "one summary job, not an array of them");
    assert_eq!(read(&out.join("campaign-summary.txt")), expected, "the dependent job's summary");
    eprintln!("campaign and summary over after {:.0} s", started.elapsed().as_secs_f64());
}
