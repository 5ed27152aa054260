//! The command line (clap derive): subcommands and their flags, and their conversion to
//! the front ends' option structs; no logic.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use descent_scenario::Briefing;

use crate::session::EXIT_CODES;
use crate::session::law::{BadLawAddress, LawAddress, LawOptions};
use crate::session::options::{
    CampaignOptions, ConsoleOptions, OutputOptions, Range, RecordOptions, RunIndices, Shard, SweepOptions,
    TablePaths,
};
use crate::session::scheduler::ShardSpec;
use descent_core::control::external::FaultPolicy;

#[derive(Debug, Parser)]
#[command(
    name = "descent",
    version,
    about = "Mission-rehearsal console for a Mars lander's attitude-controlled descent (Bakry 2022)",
    long_about = "Flies a capsule's entry from 100 km to parachute deploy: spatial angle of attack and roll \
rate under aerodynamic and mass asymmetry, controlled by an approximately optimal discrete law through \
small pulsed jets. Without a subcommand, opens the console on the built-in `bakry2022` scenario.",
    after_help = EXIT_CODES
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fly a scenario in the interactive console (headless when stdout is not a terminal)
    #[command(after_help = format!("{RUN_HELP}\n\n{EXIT_CODES}"))]
    Run(RunArgs),
    /// Run a scenario headless as fast as possible and print its summary
    #[command(after_help = EXIT_CODES)]
    Sim(SimArgs),
    /// Validate a scenario and print its resolved parameters
    #[command(after_help = EXIT_CODES)]
    Check(CheckArgs),
    /// Compare fixed- and variable-step Euler against a reference solution, or (--models) every attitude model side by side
    #[command(after_help = EXIT_CODES)]
    Compare(CompareArgs),
    /// Re-run a console flight's journal headless, to a bit-identical result
    #[command(after_help = EXIT_CODES)]
    Replay(ReplayArgs),
    /// The scored debrief of a console flight's journal (flown again headless), checked against the one the console saved
    #[command(after_help = DEBRIEF_HELP)]
    Debrief(DebriefArgs),
    /// Monte Carlo campaign over the scenario's [dispersions]
    #[command(after_help = MC_HELP)]
    Mc(McArgs),
    /// Summarize a whole campaign from the CSV or Parquet files of its shards (or their concatenation)
    #[command(after_help = SUMMARIZE_HELP)]
    Summarize(SummarizeArgs),
    /// Fly a grid over one or two scenario keys
    #[command(after_help = EXIT_CODES)]
    Sweep(SweepArgs),
    /// Studies of the law beyond one flight (`study truth`: its verdict against the models' assumptions)
    #[command(subcommand)]
    Study(StudyCommand),
    /// List the built-in scenarios
    Scenarios,
    /// Check that a command speaks descent-law/1: handshake, reset, the steps of a bakry2022 flight
    #[command(name = "law-check", after_help = LAW_CHECK_HELP)]
    LawCheck(LawCheckArgs),
}

/// An external control law (docs/protocols.md): how to reach it and what its faults do.
#[derive(Debug, Args, Clone, Default)]
pub struct LawArgs {
    /// Fly an external control law: start CMD (split into words as a shell would; no shell runs it) and speak descent-law/1 with it on its stdin and stdout
    #[arg(long, value_name = "CMD", conflicts_with = "law_connect")]
    pub law_exec: Option<String>,
    /// Fly an external law already running at unix:PATH or tcp:127.0.0.1:PORT (loopback only)
    #[arg(long, value_name = "ADDR")]
    pub law_connect: Option<String>,
    /// What a fault of the external law does: abort (the run ends as law_fault, exit 3), hold (its last demand stays), fallback (the Bellman law takes over)
    #[arg(long, value_name = "POLICY", value_parser = ["abort", "hold", "fallback"])]
    pub law_fault: Option<String>,
    /// Seconds to wait for each demand of the external law (default 2)
    #[arg(long, value_name = "SECONDS")]
    pub law_timeout: Option<f64>,
    /// Seconds to wait for the external law's hello (default 10)
    #[arg(long, value_name = "SECONDS")]
    pub law_start_timeout: Option<f64>,
}

pub const LAW_CHECK_HELP: &str = "\
Exit codes: 0 the law conforms; 1 it does not (the first violation is printed); 2 bad usage or the
law could not be started.";

#[derive(Debug, Args)]
pub struct LawCheckArgs {
    /// The law's command (split into words as a shell would)
    #[arg(value_name = "CMD")]
    pub command: String,
    /// Seconds to wait for each answer (default 2)
    #[arg(long, value_name = "SECONDS")]
    pub law_timeout: Option<f64>,
    /// Seconds to wait for the hello (default 10)
    #[arg(long, value_name = "SECONDS")]
    pub law_start_timeout: Option<f64>,
}

/// A scenario and its overrides.
#[derive(Debug, Args, Clone)]
pub struct ScenarioArgs {
    /// A scenario file (an existing path or a name ending in .toml) or a built-in scenario's name
    #[arg(value_name = "SCENARIO")]
    pub scenario: String,
    /// Override any scenario key, e.g. --set integrator.method=variable (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Where a run's Rerun recording goes.
#[derive(Debug, Args, Clone, Default)]
pub struct RecordArgs {
    /// Write the Rerun recording to PATH (default: recordings/<scenario>-<UTC time>.rrd)
    #[arg(long, value_name = "PATH", conflicts_with = "no_record")]
    pub record: Option<PathBuf>,
    /// Do not write a recording file (--connect and --spawn still stream to the viewer)
    #[arg(long)]
    pub no_record: bool,
    /// Stream live to a running Rerun viewer (default 127.0.0.1:9876) instead of the file; with --record, to both
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
    pub connect: Option<String>,
    /// Start the Rerun viewer (`rerun` on PATH, of the SDK's version) and stream to it live; the recording file is still written unless --no-record
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
}

/// Output of a headless run.
#[derive(Debug, Args, Clone, Default)]
pub struct OutputArgs {
    /// Print the summary as one JSON object
    #[arg(long)]
    pub json: bool,
    /// Write the time series as CSV to PATH
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub recording: RecordArgs,
}

#[derive(Debug, Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    #[command(flatten)]
    pub law: LawArgs,
    /// Write the flight's journal to PATH (what `descent replay` flies again; with an external law, its tape)
    #[arg(long, value_name = "PATH")]
    pub journal: Option<PathBuf>,
    /// Fly run K of a campaign (`descent mc`) alone, with its dispersed values
    #[arg(long, value_name = "K")]
    pub run_index: Option<u64>,
    /// The campaign's master seed, with --run-index
    #[arg(long, value_name = "S", default_value_t = 0, requires = "run_index")]
    pub seed: u64,
    /// Fly these malfunctions of the scenario's library (`descent check` lists them), armed from the start
    #[arg(long, value_name = "ID[,ID...]", value_delimiter = ',')]
    pub malfunction: Vec<String>,
}

pub const MC_HELP: &str = "\
Each run's seed is derived from the master seed and the run index only, so results do not depend
on --jobs; --shard I/N runs the I-th contiguous block of the indices, and the shards' CSVs
(without their repeated headers) concatenate into the whole campaign's. Reproduce one run with
`descent sim SCENARIO --seed S --run-index K`, or fly it in the console with `descent run SCENARIO
--seed S --run-index K` (printed under each worst run; add --drill to keep its jet faults hidden).

Exit codes: 0 campaign completed (1 with --min-pass-rate when the pass rate is below it);
2 bad usage or scenario; 3 I/O failure; 130 interrupted (Ctrl-C, SIGTERM, SIGHUP, SIGQUIT; the finished
runs are kept: those whose flight had ended, in index order, so the kept indices may have gaps).";

#[derive(Debug, Args)]
pub struct McArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub law: LawArgs,
    /// Number of runs in the campaign
    #[arg(long, value_name = "N")]
    pub runs: u64,
    /// Master seed
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (default: all cores)
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// Write one row per run (sorted by run index) with every dispersed value and outcome
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Write the same rows as a Parquet file (typed columns; written to PATH.partial and
    /// renamed when the campaign ends)
    #[arg(long, value_name = "PATH")]
    pub parquet: Option<PathBuf>,
    /// Run only the I-th of N contiguous blocks of the run indices (1-based); `auto` reads it
    /// from a Slurm, Kubernetes or AWS Batch array job (`auto/N` where the count is not exported)
    #[arg(long, value_name = "I/N|auto")]
    pub shard: Option<ShardSpec>,
    /// Fly only these runs of the campaign, e.g. the missing ones `summarize --missing` names
    #[arg(long, value_name = "A-B,C,…", conflicts_with = "shard")]
    pub run_indices: Option<RunIndices>,
    /// Record the K worst runs as .rrd files in recordings/
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub record_worst: usize,
    /// Record the campaign's envelope as one .rrd: p5/p50/p95 of |alpha|(t) and omega_x(t)
    /// over all runs, with the --record-worst runs overlaid
    #[arg(long, value_name = "PATH")]
    pub record_envelope: Option<PathBuf>,
    /// Exit 1 when the pass rate (in %) is below this
    #[arg(long, value_name = "PERCENT")]
    pub min_pass_rate: Option<f64>,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
}

pub const SUMMARIZE_HELP: &str = "\
Prints every line `descent mc` prints for the whole campaign but the jobs and wall-time line:
the pass rate with its Wilson interval, the end reasons, the percentiles and the worst runs
with the command that reproduces them. The rows must share their campaign_* columns (the
scenario's content hash included), and no run index may repeat; nothing but the rows is read.
With --missing, a line of its own gives the `descent mc … --run-indices …` command that flies
exactly the missing runs into a new CSV, which summarizes together with the rest.

With --parquet PATH, every column of every row is also written as one Parquet file, the files
joined in run order.

Exit codes: 0 every run of the campaign is there; 1 some run indices are missing (they are
listed); 2 the files cannot be read (an unfinished `.partial` Parquet file among them), or mix
campaigns, or repeat a run, or hold a row no campaign writes; 3 the joined Parquet file cannot
be written.";

#[derive(Debug, Args)]
pub struct SummarizeArgs {
    /// Campaign files written by `descent mc --csv` or `--parquet` (shards in any order; CSV
    /// and Parquet may be mixed, told apart by their content)
    #[arg(value_name = "FILE", required = true)]
    pub files: Vec<PathBuf>,
    /// Write the joined campaign (every column of every row, in run order) as one Parquet file
    #[arg(long, value_name = "PATH")]
    pub parquet: Option<PathBuf>,
    /// Print the summary as one JSON object
    #[arg(long)]
    pub json: bool,
    /// Print the command that flies exactly the missing runs (into a new CSV here)
    #[arg(long)]
    pub missing: bool,
}

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub law: LawArgs,
    /// KEY=START:STOP:COUNT, KEY=log:START:STOP:COUNT or KEY=a,b,c (once or twice)
    #[arg(long = "set-range", value_name = "KEY=SPEC", required = true)]
    pub set_range: Vec<Range>,
    /// Write the outcome table as CSV
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Write the outcome table as a Parquet file (typed columns)
    #[arg(long, value_name = "PATH")]
    pub parquet: Option<PathBuf>,
    /// Worker threads (default: all cores)
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
}

#[derive(Debug, Subcommand)]
pub enum StudyCommand {
    /// The law's effect on alpha's envelope at deploy over {paper, documented offsets} x {precession, nutation entry} x {no damping, C_mq = -0.2} x {rigid_body, six_dof}: with the law, without it, each channel alone
    #[command(after_help = STUDY_TRUTH_HELP)]
    Truth(StudyTruthArgs),
}

pub const STUDY_TRUTH_HELP: &str = "\
Each of the 64 flights is the scenario with --set overrides (the CSV's `sets` column names them for
the flight with the law; add --set control.law=off or --set control.channels=roll|transverse for the
others), flown with the scenario's integrator: a fixed Euler step that inflates a body's coning is
warned about before the flights (use --set integrator.method=rk4). docs/results.md reads the table.

Exit codes: 0 done; 2 bad usage or scenario; 3 an output could not be written; 130 interrupted.";

#[derive(Debug, Args)]
pub struct StudyTruthArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub law: LawArgs,
    /// Write one row per combination as CSV
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Worker threads (default: all cores)
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
}

#[derive(Debug, Args, Default)]
pub struct RunArgs {
    /// A scenario file or built-in name (default: bakry2022)
    #[arg(value_name = "SCENARIO", conflicts_with = "replay")]
    pub scenario: Option<String>,
    /// Override any scenario key (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "replay")]
    pub set: Vec<String>,
    /// Play a journal back in the console (the operator can take over with `t`)
    #[arg(long, value_name = "JOURNAL")]
    pub replay: Option<PathBuf>,
    /// Fly run K of a campaign (`descent mc`) with its drawn values and jet faults
    #[arg(long, value_name = "K", conflicts_with = "replay")]
    pub run_index: Option<u64>,
    /// The campaign's master seed, with --run-index
    #[arg(long, value_name = "S", default_value_t = 0, requires = "run_index")]
    pub seed: u64,
    /// A drill: the scheduled jet faults stay hidden until they happen, and the flight ends with a debrief against the law alone (needs --run-index or a scenario with jet-fault events)
    #[arg(long)]
    pub drill: bool,
    /// Fly these malfunctions of the scenario's library (`descent check` lists them), armed from the start; with --drill they stay hidden until they happen
    #[arg(long, value_name = "ID[,ID...]", value_delimiter = ',', conflicts_with = "replay")]
    pub malfunction: Vec<String>,
    /// Pause the console at each new warning or caution
    #[arg(long)]
    pub pause_on_alarm: bool,
    /// Output flags (used as `descent sim` uses them; the CSV/JSON ones when there is no terminal)
    #[command(flatten)]
    pub output: OutputArgs,
    #[command(flatten)]
    pub law: LawArgs,
}

/// `descent run --help`: how its flags go together (the exit codes follow).
pub const RUN_HELP: &str = "\
Without a terminal on stdout the same flight runs headless and prints what `descent sim` with the
same flags prints. `--seed S --run-index K` flies the case `descent mc --seed S` flew as run K (the
command `descent mc` prints for its worst runs); its journal replays it. `--drill` hides the scheduled
jet faults (in the console's log of scheduled events and in the recorded scenario) until they
happen; after a drill, or any console flight of a campaign case, a debrief compares the flight
with the same case flown by the law alone.";

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// A journal written by the console or by `descent sim --journal` (*.journal.toml)
    #[arg(value_name = "JOURNAL")]
    pub journal: PathBuf,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Fly it again with the external law CMD in the loop and report the first period whose demand differs from the journal's, bit for bit (exit 0 when every demand matched, 1 when one differs)
    #[arg(long, value_name = "CMD")]
    pub verify_law: Option<String>,
}

const DEBRIEF_HELP: &str = "\
For each malfunction the flight flew: its cue (the first caution or warning at or after its start), the
acknowledgement and the first corrective command with their latencies, and whether the response the
library expects was met; the go/no-go call against the truth at deploy; the flight against the same
flight flown by the law alone; a score out of 100 with the rule behind every deduction (docs/rehearsal.md).

Exit codes:
  0    the debrief was made (and matches the one the journal saved, if it saved one)
  2    the journal cannot be read or its scenario does not load
  3    the journal does not replay, or the debrief differs from the one it saved
  130  interrupted";

#[derive(Debug, Args)]
pub struct DebriefArgs {
    /// A journal written by the console (*.journal.toml)
    #[arg(value_name = "JOURNAL")]
    pub journal: PathBuf,
    /// Print the debrief as a JSON object
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print the rows as a JSON array (with --models: the report as a JSON object)
    #[arg(long)]
    pub json: bool,
    /// Compare the attitude models (paper, rigid_body) instead of the integrators
    #[arg(long)]
    pub models: bool,
    /// With --models: write both alpha and omega_x histories on one time grid to this CSV file
    #[arg(long, value_name = "PATH", requires = "models")]
    pub csv: Option<std::path::PathBuf>,
}

impl From<&RecordArgs> for RecordOptions {
    fn from(args: &RecordArgs) -> Self {
        Self {
            record: args.record.clone(),
            no_record: args.no_record,
            connect: args.connect.clone(),
            spawn: args.spawn,
            // Only the console rewinds; it says so itself.
            rewindable: false,
        }
    }
}

impl From<&OutputArgs> for OutputOptions {
    fn from(args: &OutputArgs) -> Self {
        Self {
            json: args.json,
            csv: args.csv.clone(),
            quiet: args.quiet,
            recording: RecordOptions::from(&args.recording),
        }
    }
}

impl LawArgs {
    /// The external law the flags ask for; a bad address is refused here (exit 2).
    pub fn options(&self) -> Result<LawOptions, BadLawAddress> {
        let address = match (&self.law_exec, &self.law_connect) {
            (Some(command), _) => {
                Some(LawAddress::Exec { command: command.clone(), folder: PathBuf::from(".") })
            }
            (None, Some(text)) => Some(LawAddress::connect(text)?),
            (None, None) => None,
        };
        Ok(LawOptions {
            address,
            fault: self.law_fault.as_deref().and_then(FaultPolicy::from_name),
            timeout_s: self.law_timeout,
            start_timeout_s: self.law_start_timeout,
        })
    }
}

impl From<&RunArgs> for ConsoleOptions {
    fn from(args: &RunArgs) -> Self {
        let briefing = if args.drill { Briefing::Drill } else { Briefing::Full };
        Self { briefing, pause_on_alarm: args.pause_on_alarm }
    }
}

impl McArgs {
    /// The campaign these arguments ask for, with the shard `--shard` resolved to.
    pub fn campaign_options(&self, shard: Option<Shard>) -> CampaignOptions {
        let args = self;
        CampaignOptions {
            runs: args.runs,
            seed: args.seed,
            jobs: args.jobs,
            shard,
            run_indices: self.run_indices.clone(),
            tables: TablePaths { csv: args.csv.clone(), parquet: args.parquet.clone() },
            record_worst: args.record_worst,
            record_envelope: args.record_envelope.clone(),
            min_pass_rate: args.min_pass_rate,
            quiet: args.quiet,
        }
    }
}

impl From<&SweepArgs> for SweepOptions {
    fn from(args: &SweepArgs) -> Self {
        let tables = TablePaths { csv: args.csv.clone(), parquet: args.parquet.clone() };
        Self { ranges: args.set_range.clone(), tables, jobs: args.jobs }
    }
}
