//! What the front ends can be asked for, as plain option structs built once from the
//! command line (drivers never see clap types), and the option values that parse from
//! text: campaign shards and sweep ranges.

use std::path::{Path, PathBuf};

use descent_scenario::{KeyPath, doc};

/// Where a run's Rerun recording goes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecordOptions {
    /// Write the recording here (default: `recordings/<scenario>-<UTC time>.rrd`).
    pub record: Option<PathBuf>,
    pub no_record: bool,
    /// Stream to a live viewer at this address (empty: the default address).
    pub connect: Option<String>,
    /// Start the Rerun viewer (`rerun` on PATH) and stream to it live; the file is still
    /// written unless `no_record`.
    pub spawn: bool,
    /// The console's flights can be rewound: their recording keeps what it logged.
    pub rewindable: bool,
}

/// The outputs of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OutputOptions {
    /// Print the summary as JSON.
    pub json: bool,
    pub csv: Option<PathBuf>,
    /// Print nothing but errors.
    pub quiet: bool,
    pub recording: RecordOptions,
}

/// What the console is asked for beyond a run's outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ConsoleOptions {
    /// What the operator is told of the jet faults to come; a drill hides them until they
    /// happen, and the flight ends with a debrief against the law alone.
    pub briefing: descent_scenario::Briefing,
    /// Pause the flight at each new warning or caution (`--pause-on-alarm`).
    pub pause_on_alarm: bool,
}

/// What a campaign asks for.
#[derive(Clone, Debug)]
pub struct CampaignOptions {
    pub runs: u64,
    pub seed: u64,
    pub jobs: Option<usize>,
    pub shard: Option<Shard>,
    /// Fly only these runs of the campaign (`--run-indices`).
    pub run_indices: Option<RunIndices>,
    /// Where the rows go (`--csv`, `--parquet`).
    pub tables: TablePaths,
    pub record_worst: usize,
    /// Record the campaign's envelope (percentile bands, the worst runs overlaid) here.
    pub record_envelope: Option<PathBuf>,
    /// Exit 1 when the pass rate (%) is below this.
    pub min_pass_rate: Option<f64>,
    pub quiet: bool,
}

/// The files a table of rows is written to.
#[derive(Clone, Debug, Default)]
pub struct TablePaths {
    pub csv: Option<PathBuf>,
    pub parquet: Option<PathBuf>,
}

impl TablePaths {
    pub fn is_empty(&self) -> bool {
        self.csv.is_none() && self.parquet.is_none()
    }

    /// The first file asked for (the external law's log goes beside it).
    pub fn first(&self) -> Option<PathBuf> {
        self.csv.clone().or_else(|| self.parquet.clone())
    }

    /// The outputs with the flag that names each, for the checks made before a run.
    pub fn flagged(&self) -> Vec<(&'static str, &Path)> {
        let csv = self.csv.as_deref().map(|p| ("--csv", p));
        let parquet = self.parquet.as_deref().map(|p| ("--parquet", p));
        csv.into_iter().chain(parquet).collect()
    }
}

/// What a sweep asks for.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    pub ranges: Vec<Range>,
    /// Where the points go (`--csv`, `--parquet`).
    pub tables: TablePaths,
    pub jobs: Option<usize>,
}

/// How many worker threads `--jobs` may ask for, at most, per core.
pub const JOBS_PER_CORE: usize = 4;

/// The worker threads for `--jobs` (all cores when not given), refused outside
/// 1 … `JOBS_PER_CORE` × the cores (thousands of threads only cost time and memory).
pub fn worker_threads(jobs: Option<usize>) -> Result<usize, OptionError> {
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let most = JOBS_PER_CORE * cores;
    match jobs {
        None => Ok(cores),
        Some(j) if (1..=most).contains(&j) => Ok(j),
        Some(j) => Err(OptionError::new(
            &format!("--jobs {j}"),
            &format!("must be 1 to {most} ({JOBS_PER_CORE} per core, {cores} cores here)"),
        )),
    }
}

/// A pass-rate threshold in percent: a finite number in [0, 100].
pub fn check_pass_rate(percent: Option<f64>) -> Result<Option<f64>, OptionError> {
    match percent {
        Some(p) if !(0.0..=100.0).contains(&p) => {
            Err(OptionError::new(&format!("--min-pass-rate {p}"), "must be a percentage from 0 to 100"))
        }
        other => Ok(other),
    }
}

/// An option value that does not parse.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{text}`: {why}")]
pub struct OptionError {
    pub text: String,
    pub why: String,
}

impl OptionError {
    fn new(text: &str, why: &str) -> Self {
        Self { text: text.to_string(), why: why.to_string() }
    }
}

/// `--shard I/N`: the I-th (1-based) of N contiguous blocks of run indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = OptionError;
    fn from_str(text: &str) -> Result<Self, OptionError> {
        let bad = |why: &str| OptionError::new(text, why);
        let (i, n) = text.split_once('/').ok_or_else(|| bad("expected I/N, e.g. 2/8"))?;
        let parse = |s: &str| s.trim().parse::<u64>().map_err(|_| bad("expected I/N with whole numbers"));
        let shard = Shard { index: parse(i)?, count: parse(n)? };
        if shard.count == 0 || shard.index == 0 || shard.index > shard.count {
            return Err(bad("need 1 <= I <= N"));
        }
        Ok(shard)
    }
}

impl Shard {
    /// The run indices of this shard out of `runs`.
    pub fn range(&self, runs: u64) -> std::ops::Range<u64> {
        let bound = |k: u64| ((k as u128 * runs as u128) / self.count as u128) as u64;
        bound(self.index - 1)..bound(self.index)
    }
}

/// `--run-indices A-B,C,…`: the runs of a campaign to fly, as inclusive ranges or single
/// indices (in any order, not overlapping); kept sorted as half-open ranges.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunIndices {
    ranges: Vec<std::ops::Range<u64>>,
    /// How many indices come before each range.
    before: Vec<u64>,
}

impl RunIndices {
    fn new(mut ranges: Vec<std::ops::Range<u64>>) -> Self {
        ranges.retain(|r| !r.is_empty());
        ranges.sort_by_key(|r| r.start);
        let before = ranges
            .iter()
            .scan(0u64, |count, r| {
                let start = *count;
                *count += r.end - r.start;
                Some(start)
            })
            .collect();
        Self { ranges, before }
    }

    /// Every index of `range`.
    pub fn all(range: std::ops::Range<u64>) -> Self {
        Self::new(vec![range])
    }

    /// How many runs.
    pub fn count(&self) -> u64 {
        self.ranges.last().zip(self.before.last()).map_or(0, |(r, before)| before + (r.end - r.start))
    }

    /// The `k`-th index, in increasing order (`k < count()`).
    pub fn nth(&self, k: u64) -> u64 {
        let at = self.before.partition_point(|&before| before <= k).saturating_sub(1);
        self.ranges[at].start + (k - self.before[at])
    }

    /// One past the largest index.
    pub fn end(&self) -> u64 {
        self.ranges.last().map_or(0, |r| r.end)
    }

    /// `3-7,12`, as `--run-indices` takes it.
    pub fn text(&self) -> String {
        let one = |r: &std::ops::Range<u64>| {
            if r.end - r.start == 1 { r.start.to_string() } else { format!("{}-{}", r.start, r.end - 1) }
        };
        self.ranges.iter().map(one).collect::<Vec<_>>().join(",")
    }
}

impl std::str::FromStr for RunIndices {
    type Err = OptionError;
    fn from_str(text: &str) -> Result<Self, OptionError> {
        let bad = |why: &str| OptionError::new(text, why);
        let index = |s: &str| s.trim().parse::<u64>().map_err(|_| bad("expected indices like 3-7,12"));
        let mut ranges = Vec::new();
        for part in text.split(',') {
            let (first, last) = match part.split_once('-') {
                Some((a, b)) => (index(a)?, index(b)?),
                None => (index(part)?, index(part)?),
            };
            if first > last || last == u64::MAX {
                return Err(bad("a range A-B needs A <= B"));
            }
            ranges.push(first..last + 1);
        }
        let indices = Self::new(ranges);
        if indices.ranges.windows(2).any(|w| w[1].start < w[0].end) {
            return Err(bad("the ranges overlap"));
        }
        Ok(indices)
    }
}

/// One swept key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Range {
    pub key: KeyPath,
    pub values: Vec<toml::Value>,
}

impl std::str::FromStr for Range {
    type Err = OptionError;
    /// `KEY=START:STOP:COUNT`, `KEY=log:START:STOP:COUNT` or `KEY=a,b,c`.
    fn from_str(text: &str) -> Result<Self, OptionError> {
        let bad = |why: String| OptionError::new(text, &why);
        let (key, spec) = text.split_once('=').ok_or_else(|| bad("expected KEY=START:STOP:COUNT".into()))?;
        let key = KeyPath::parse(key.trim()).map_err(|e| bad(e.to_string()))?;
        let spec = spec.trim();
        let (log, grid) = match spec.strip_prefix("log:") {
            Some(rest) => (true, rest),
            None => (false, spec),
        };
        let parts: Vec<&str> = grid.split(':').collect();
        let values = if parts.len() == 3 {
            let number = |s: &str| s.trim().parse::<f64>().map_err(|_| bad(format!("`{s}` is not a number")));
            let (start, stop) = (number(parts[0])?, number(parts[1])?);
            let count: usize =
                parts[2].trim().parse().map_err(|_| bad("COUNT must be a whole number".into()))?;
            if count == 0 || count > 10_000 {
                return Err(bad("COUNT must be 1 to 10000".into()));
            }
            if !start.is_finite() || !stop.is_finite() {
                return Err(bad("START and STOP must be finite numbers".into()));
            }
            if log && (start <= 0.0 || stop <= 0.0) {
                return Err(bad("a logarithmic range needs START, STOP > 0".into()));
            }
            let values: Vec<f64> = (0..count)
                .map(|i| {
                    let f = if count == 1 { 0.0 } else { i as f64 / (count - 1) as f64 };
                    match (i, log) {
                        // The ends exactly as given (exp(ln x) need not be x).
                        (0, _) => start,
                        (i, _) if i + 1 == count => stop,
                        // In logarithms only where the ratio overflows (many hundred decades),
                        // so the usual ranges keep their values to the bit.
                        (_, true) => match start * (stop / start).powf(f) {
                            v if v.is_finite() => v,
                            _ => (start.ln() + f * (stop.ln() - start.ln())).exp(),
                        },
                        (_, false) => start + f * (stop - start),
                    }
                })
                .collect();
            // What a user never typed (an overflow to inf) is never swept.
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(bad(format!("the range gives {v}: give ends whose span is a finite number")));
            }
            values.into_iter().map(toml::Value::Float).collect()
        } else if !log && parts.len() == 1 {
            spec.split(',').map(|v| doc::parse_value(v.trim())).collect()
        } else {
            return Err(bad("expected START:STOP:COUNT, log:START:STOP:COUNT or a list a,b,c".into()));
        };
        Ok(Range { key, values })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_indices_are_ranges_in_order() {
        let indices: RunIndices = "12,3-7,9-9".parse().unwrap();
        assert_eq!(indices.count(), 7);
        assert_eq!((0..7).map(|k| indices.nth(k)).collect::<Vec<_>>(), [3, 4, 5, 6, 7, 9, 12]);
        assert_eq!(indices.text(), "3-7,9,12");
        assert_eq!(indices.end(), 13);
        for bad in ["", "3-1", "1-5,4", "x", "1-"] {
            assert!(bad.parse::<RunIndices>().is_err(), "{bad}");
        }
        assert_eq!(RunIndices::all(5..8).text(), "5-7");
    }

    #[test]
    fn shards_cover_the_runs_in_contiguous_blocks() {
        for runs in [0_u64, 1, 7, 10, 1000] {
            for count in [1_u64, 2, 3, 8] {
                let mut next = 0;
                for index in 1..=count {
                    let range = Shard { index, count }.range(runs);
                    assert_eq!(range.start, next);
                    next = range.end;
                }
                assert_eq!(next, runs);
            }
        }
    }

    #[test]
    fn shard_specs_are_checked() {
        assert_eq!("2/8".parse::<Shard>(), Ok(Shard { index: 2, count: 8 }));
        for bad in ["0/8", "9/8", "2", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn ranges_parse_linear_log_and_lists() {
        let r: Range = "control.a_alpha=1:4:4".parse().unwrap();
        assert_eq!(r.values, [1.0, 2.0, 3.0, 4.0].map(toml::Value::Float).to_vec());
        let r: Range = "integrator.step_s=log:1e-4:1e-2:3".parse().unwrap();
        let v: Vec<f64> = r.values.iter().map(|v| v.as_float().unwrap()).collect();
        assert!((v[1] - 1e-3).abs() < 1e-15 && (v[0] - 1e-4).abs() < 1e-18);
        let r: Range = "integrator.method=fixed,variable".parse().unwrap();
        assert_eq!(r.values, vec![toml::Value::from("fixed"), toml::Value::from("variable")]);
        for bad in ["x", "a.b=1:2", "a.b=1:2:0", "a.b=log:0:1:3", "a.b=1:x:3"] {
            assert!(bad.parse::<Range>().is_err(), "{bad}");
        }
    }
}
