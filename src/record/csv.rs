//! The time series as CSV, one row per sample, numbers in shortest round-trip form.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use super::{Recorder, shortest};
use crate::control::JetId;
use crate::sim::{Observer, Sample, Summary};

/// The columns, in order (the jet columns are named after the jets).
pub const COLUMNS: [&str; 11] = [
    "time_s",
    "altitude_m",
    "velocity_m_s",
    "dynamic_pressure_pa",
    "alpha_rad",
    "omega_x_rad_s",
    "theta_rad",
    "k_alpha",
    "k_omega",
    "alpha_avg_rad",
    "omega_x_avg_rad_s",
];

/// Columns after the jets.
pub const EXTRA_COLUMNS: [&str; 6] = [
    "flight_path_angle_rad",
    "torque_roll_cmd_n_m",
    "torque_transverse_cmd_n_m",
    "torque_roll_n_m",
    "torque_transverse_n_m",
    "propellant_kg",
];

pub fn header() -> String {
    let mut names: Vec<&str> = COLUMNS.to_vec();
    names.extend(JetId::ALL.iter().map(|j| j.name()));
    names.extend(EXTRA_COLUMNS);
    names.join(",")
}

/// Writes samples to a file; the first write error is kept and reported by `finish`.
pub struct CsvRecorder {
    out: BufWriter<File>,
    error: Option<std::io::Error>,
    line: String,
}

impl CsvRecorder {
    /// Creates the file (and its folder) and writes the header, so an unwritable path is
    /// reported before the run starts.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut out = super::create_file(path)?;
        writeln!(out, "{}", header())?;
        Ok(Self { out, error: None, line: String::with_capacity(256) })
    }

    fn format_row(&mut self, s: &Sample) {
        let x = &s.state;
        let numbers = [
            s.time_s(),
            x.altitude_m,
            x.velocity_m_s,
            s.env.dynamic_pressure_pa,
            x.alpha_rad,
            x.roll_rate_rad_s,
            x.phase_rad,
            s.env.k_alpha,
            s.env.k_omega,
            s.alpha_avg_rad,
            s.omega_x_avg_rad_s,
        ];
        let extra = [
            x.flight_path_rad,
            s.commanded.roll_n_m,
            s.commanded.transverse_n_m,
            s.applied.roll_n_m,
            s.applied.transverse_n_m,
            s.propellant_kg,
        ];
        self.line.clear();
        let fields = numbers
            .iter()
            .map(|v| shortest(*v))
            .chain(s.jets_on.iter().map(|on| if *on { "1".to_string() } else { "0".to_string() }))
            .chain(extra.iter().map(|v| shortest(*v)));
        for (i, field) in fields.enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            self.line.push_str(&field);
        }
        self.line.push('\n');
    }
}

impl Observer for CsvRecorder {
    fn sample(&mut self, sample: &Sample) {
        if self.error.is_some() {
            return;
        }
        self.format_row(sample);
        if let Err(e) = self.out.write_all(self.line.as_bytes()) {
            self.error = Some(e);
        }
    }
}

impl Recorder for CsvRecorder {
    fn finish(&mut self, _summary: &Summary) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()
    }
}
