//! A campaign's envelope: the p5, p50 and p95 of |α|(t) and ω_x(t) over every run, on a
//! grid of times. Each run is traced on the grid as it flies (the first sample at or after
//! each grid time), and the traces are folded in, in run order, into a histogram per grid
//! time as the runs finish: memory is the grid times the histogram, whatever the number of
//! runs.

use std::sync::{Arc, Mutex};

use descent_core::sim::{Observer, Sample, Summary};
use descent_record::Recorder;

/// The most grid times: a 600 s flight is traced every 0.3 s at the least.
pub const MAX_GRID_POINTS: usize = 2000;

/// Histogram buckets per decade of magnitude (a bucket is 3.2 % wide: the bands' accuracy).
const BUCKETS_PER_DECADE: usize = 72;
/// Magnitudes below this are counted as zero; above the largest bucket, in it.
const SMALLEST: f64 = 1e-7;
const DECADES: usize = 9;
const MAGNITUDE_BUCKETS: usize = BUCKETS_PER_DECADE * DECADES;

/// The percentiles the envelope draws.
pub const PERCENTILES: [f64; 3] = [5.0, 50.0, 95.0];

/// The times runs are traced at: every `step_ns` from entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub step_ns: i64,
    pub points: usize,
}

impl Grid {
    /// The scenario's sample times, coarsened so that the longest flight (`max_time_ns`)
    /// has at most [`MAX_GRID_POINTS`].
    pub fn new(sample_every_ns: i64, max_time_ns: i64) -> Self {
        let sample = sample_every_ns.max(1);
        let finest_samples = max_time_ns.max(0) / sample + 1;
        let every = (finest_samples as usize).div_ceil(MAX_GRID_POINTS).max(1) as i64;
        let step_ns = sample.saturating_mul(every);
        let points = (max_time_ns.max(0) / step_ns + 1).min(MAX_GRID_POINTS as i64) as usize;
        Self { step_ns, points }
    }

    pub fn time_ns(&self, point: usize) -> i64 {
        point as i64 * self.step_ns
    }
}

/// One run's |α| and ω_x at the grid times it reached.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    pub alpha_rad: Vec<f64>,
    pub omega_x_rad_s: Vec<f64>,
}

/// Traces a run on the grid as it flies: an observer the flight owns, whose trace the
/// campaign takes back when the run is over.
pub struct Tracer {
    grid: Grid,
    trace: Arc<Mutex<Trace>>,
}

impl Tracer {
    /// The tracer and where its trace will be.
    pub fn new(grid: Grid) -> (Self, Arc<Mutex<Trace>>) {
        let trace = Arc::new(Mutex::new(Trace::default()));
        (Self { grid, trace: trace.clone() }, trace)
    }
}

impl Observer for Tracer {
    fn sample(&mut self, sample: &Sample) {
        let Ok(mut trace) = self.trace.lock() else { return };
        let next = trace.alpha_rad.len();
        if next < self.grid.points && sample.t_ns >= self.grid.time_ns(next) {
            trace.alpha_rad.push(sample.state.alpha_rad.abs());
            trace.omega_x_rad_s.push(sample.state.roll_rate_rad_s);
        }
    }
}

impl Recorder for Tracer {
    fn finish(&mut self, _summary: &Summary) -> std::io::Result<()> {
        Ok(())
    }
}

/// Takes the trace out of its shared place once the flight is over.
pub fn take(trace: &Arc<Mutex<Trace>>) -> Trace {
    trace.lock().map(|mut t| std::mem::take(&mut *t)).unwrap_or_default()
}

/// Counts of values by magnitude: bucket 0 holds |v| < SMALLEST, then BUCKETS_PER_DECADE
/// log-spaced buckets per decade.
fn magnitude_bucket(value: f64) -> usize {
    let magnitude = value.abs();
    // NaN goes to the zero bucket too (it never reaches here: NaNs are not counted).
    if magnitude.is_nan() || magnitude < SMALLEST {
        return 0;
    }
    let at = ((magnitude / SMALLEST).log10() * BUCKETS_PER_DECADE as f64) as usize;
    1 + at.min(MAGNITUDE_BUCKETS - 1)
}

/// The value a magnitude bucket stands for: its geometric middle (0 for the zero bucket).
fn magnitude_of(bucket: usize) -> f64 {
    if bucket == 0 {
        return 0.0;
    }
    SMALLEST * 10f64.powf((bucket as f64 - 0.5) / BUCKETS_PER_DECADE as f64)
}

/// A histogram of signed values: negative magnitudes mirrored below zero's bucket.
#[derive(Clone, Debug)]
struct Histogram {
    /// [most negative … −SMALLEST), zero, [SMALLEST … largest].
    counts: Vec<u32>,
    total: u64,
}

impl Histogram {
    fn new() -> Self {
        Self { counts: vec![0; 2 * MAGNITUDE_BUCKETS + 1], total: 0 }
    }

    fn slot(value: f64) -> usize {
        let bucket = magnitude_bucket(value);
        if bucket == 0 {
            MAGNITUDE_BUCKETS
        } else if value < 0.0 {
            MAGNITUDE_BUCKETS - bucket
        } else {
            MAGNITUDE_BUCKETS + bucket
        }
    }

    fn value_of(slot: usize) -> f64 {
        match slot.cmp(&MAGNITUDE_BUCKETS) {
            std::cmp::Ordering::Less => -magnitude_of(MAGNITUDE_BUCKETS - slot),
            std::cmp::Ordering::Equal => 0.0,
            std::cmp::Ordering::Greater => magnitude_of(slot - MAGNITUDE_BUCKETS),
        }
    }

    fn add(&mut self, value: f64) {
        if value.is_nan() {
            return;
        }
        self.counts[Self::slot(value)] += 1;
        self.total += 1;
    }

    /// The value below which `percent` of the values lie (nearest rank), to a bucket's width.
    fn percentile(&self, percent: f64) -> Option<f64> {
        if self.total == 0 {
            return None;
        }
        let rank = ((percent / 100.0 * self.total as f64).ceil() as u64).clamp(1, self.total);
        let mut seen = 0u64;
        for (slot, &count) in self.counts.iter().enumerate() {
            seen += u64::from(count);
            if seen >= rank {
                return Some(Self::value_of(slot));
            }
        }
        None
    }
}

/// The envelope so far: a histogram of |α| and one of ω_x at every grid time.
pub struct Envelope {
    pub grid: Grid,
    alpha: Vec<Histogram>,
    omega_x: Vec<Histogram>,
    runs: u64,
}

/// One band: a percentile's values at the grid times where some run was still flying.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    pub percent: f64,
    pub times_ns: Vec<i64>,
    pub values: Vec<f64>,
}

impl Envelope {
    pub fn new(grid: Grid) -> Self {
        Self {
            grid,
            alpha: vec![Histogram::new(); grid.points],
            omega_x: vec![Histogram::new(); grid.points],
            runs: 0,
        }
    }

    /// Folds one run's trace in.
    pub fn add(&mut self, trace: &Trace) {
        for (histogram, value) in self.alpha.iter_mut().zip(&trace.alpha_rad) {
            histogram.add(*value);
        }
        for (histogram, value) in self.omega_x.iter_mut().zip(&trace.omega_x_rad_s) {
            histogram.add(*value);
        }
        self.runs += 1;
    }

    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// The bands of |α|, one per percentile of [`PERCENTILES`].
    pub fn alpha_bands(&self) -> Vec<Band> {
        self.bands(&self.alpha)
    }

    /// The bands of ω_x.
    pub fn omega_x_bands(&self) -> Vec<Band> {
        self.bands(&self.omega_x)
    }

    fn bands(&self, histograms: &[Histogram]) -> Vec<Band> {
        PERCENTILES
            .iter()
            .map(|&percent| {
                let (times_ns, values) = histograms
                    .iter()
                    .enumerate()
                    .filter_map(|(point, h)| Some((self.grid.time_ns(point), h.percentile(percent)?)))
                    .unzip();
                Band { percent, times_ns, values }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact nearest-rank percentile of `values`.
    fn exact(values: &[f64], percent: f64) -> f64 {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let rank = ((percent / 100.0 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
        sorted[rank - 1]
    }

    #[test]
    fn percentiles_are_within_a_bucket_of_the_exact_ones() {
        // Values over seven decades, both signs, and exact zeros.
        let values: Vec<f64> = (0..10_000)
            .map(|i| {
                let x = ((i * 7919) % 10_000) as f64 / 10_000.0;
                let magnitude = 10f64.powf(-6.0 + 7.0 * x);
                match i % 5 {
                    0 => 0.0,
                    1 | 2 => -magnitude,
                    _ => magnitude,
                }
            })
            .collect();
        let mut histogram = Histogram::new();
        values.iter().for_each(|&v| histogram.add(v));
        let bucket = 10f64.powf(1.0 / BUCKETS_PER_DECADE as f64);
        for percent in [1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0] {
            let (want, got) = (exact(&values, percent), histogram.percentile(percent).unwrap());
            if want == 0.0 {
                assert_eq!(got, 0.0, "p{percent}");
            } else {
                assert_eq!(want.signum(), got.signum(), "p{percent}: {want} against {got}");
                let ratio = (got / want).abs();
                assert!(ratio < bucket && ratio > 1.0 / bucket, "p{percent}: {want} against {got}");
            }
        }
        assert_eq!(Histogram::new().percentile(50.0), None);
    }

    #[test]
    fn the_grid_keeps_the_sample_times_and_at_most_its_points() {
        let fine = Grid::new(100_000_000, 60_000_000_000);
        assert_eq!((fine.step_ns, fine.points), (100_000_000, 601));
        let coarse = Grid::new(1_000_000, 600_000_000_000);
        assert!(coarse.points <= MAX_GRID_POINTS, "{coarse:?}");
        assert_eq!(coarse.step_ns % 1_000_000, 0, "a multiple of the sample interval");
        assert!(coarse.time_ns(coarse.points - 1) <= 600_000_000_000);
        assert!(coarse.time_ns(coarse.points - 1) + coarse.step_ns > 600_000_000_000 - coarse.step_ns);
    }

    #[test]
    fn bands_cover_the_times_some_run_reached_in_order() {
        let grid = Grid { step_ns: 10, points: 4 };
        let mut envelope = Envelope::new(grid);
        envelope.add(&Trace { alpha_rad: vec![0.1, 0.2, 0.3], omega_x_rad_s: vec![-1.0, -1.0, -1.0] });
        envelope.add(&Trace { alpha_rad: vec![0.3, 0.4], omega_x_rad_s: vec![1.0, 1.0] });
        let bands = envelope.alpha_bands();
        assert_eq!(bands.len(), 3);
        assert_eq!(bands[0].times_ns, [0, 10, 20], "the fourth time no run reached");
        let (p5, p95) = (&bands[0].values, &bands[2].values);
        assert!((p5[0] / 0.1 - 1.0).abs() < 0.04 && (p95[0] / 0.3 - 1.0).abs() < 0.04, "{p5:?} {p95:?}");
        assert!(p5.iter().zip(p95).all(|(a, b)| a <= b));
        let omega = envelope.omega_x_bands();
        assert!(omega[0].values[0] < 0.0 && omega[2].values[0] > 0.0);
        assert_eq!(envelope.runs(), 2);
    }
}
