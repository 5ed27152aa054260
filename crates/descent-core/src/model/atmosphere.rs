//! Density and temperature of the Martian atmosphere (docs/model.md section 3): a tabulated
//! profile interpolated in ln ρ, an exponential model, and NASA Glenn's simple model.

use std::sync::Arc;

/// Altitude above which the Glenn model is refused: its temperature reaches 0 K at 112.5 km
/// and it is far too dense well before (docs/model.md section 3).
pub const GLENN_CEILING_M: f64 = 40_000.0;

/// One atmosphere model of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum Atmosphere {
    /// Altitude/density(/temperature) pairs, log-linear in density.
    Table(Arc<AtmosphereTable>),
    /// ρ = ρ0·exp(−H/H_s), with a constant temperature for the speed of sound.
    Exponential { surface_density_kg_m3: f64, scale_height_m: f64, temperature_k: f64 },
    /// NASA Glenn's curve fit to Mars Global Surveyor data, valid up to [`GLENN_CEILING_M`].
    Glenn,
}

impl Atmosphere {
    /// Density at `altitude_m` (kg/m³). Outside a table's range the end segment is
    /// extended; the simulation checks the range after every step and stops with an error
    /// instead of using such a value.
    #[inline(always)]
    pub fn density_kg_m3(&self, altitude_m: f64) -> f64 {
        match self {
            Atmosphere::Table(table) => table.density_kg_m3(altitude_m),
            Atmosphere::Exponential { surface_density_kg_m3, scale_height_m, .. } => {
                surface_density_kg_m3 * (-altitude_m / scale_height_m).exp()
            }
            Atmosphere::Glenn => glenn_density_kg_m3(altitude_m),
        }
    }

    /// Temperature at `altitude_m` (K), for the Mach number.
    pub fn temperature_k(&self, altitude_m: f64) -> f64 {
        match self {
            Atmosphere::Table(table) => table.temperature_k(altitude_m),
            Atmosphere::Exponential { temperature_k, .. } => *temperature_k,
            Atmosphere::Glenn => glenn_temperature_c(altitude_m) + 273.1,
        }
    }

    /// The altitudes over which the model may be used (m).
    pub fn valid_range_m(&self) -> (f64, f64) {
        match self {
            Atmosphere::Table(table) => table.range_m(),
            Atmosphere::Exponential { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Atmosphere::Glenn => (f64::NEG_INFINITY, GLENN_CEILING_M),
        }
    }

    /// A short name for summaries and logs.
    pub fn label(&self) -> &'static str {
        match self {
            Atmosphere::Table(_) => "table",
            Atmosphere::Exponential { .. } => "exponential",
            Atmosphere::Glenn => "glenn",
        }
    }
}

fn glenn_temperature_c(altitude_m: f64) -> f64 {
    if altitude_m < 7000.0 { -31.0 - 0.000998 * altitude_m } else { -23.4 - 0.00222 * altitude_m }
}

fn glenn_density_kg_m3(altitude_m: f64) -> f64 {
    let pressure_kpa = 0.699 * (-0.00009 * altitude_m).exp();
    pressure_kpa / (0.1921 * (glenn_temperature_c(altitude_m) + 273.1))
}

/// A problem with an atmosphere table, with the 1-based line of the CSV where known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct TableError {
    pub line: Option<u64>,
    pub message: String,
}

/// One row of a tabulated atmosphere, with the line it was read from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableRow {
    pub line: Option<u64>,
    pub altitude_m: f64,
    pub density_kg_m3: f64,
    pub temperature_k: Option<f64>,
}

impl TableError {
    pub fn at(line: Option<u64>, message: impl Into<String>) -> Self {
        Self { line, message: message.into() }
    }
}

/// A tabulated profile: strictly increasing altitudes, positive densities, optional
/// temperatures. Interpolation is linear in ln ρ (and linear in T).
#[derive(Clone, Debug, PartialEq)]
pub struct AtmosphereTable {
    altitudes_m: Vec<f64>,
    /// Each segment's start with what a density lookup needs there, side by side (one bounds
    /// check, one cache line).
    segments: Vec<Segment>,
    temperatures_k: Option<Vec<f64>>,
    /// Set (to 1/spacing) when the altitudes are evenly spaced, so a lookup needs no search.
    inverse_uniform_spacing_per_m: Option<f64>,
}

/// One segment of the table: ln ρ at its lower altitude and d(ln ρ)/dH over it, so a lookup
/// costs one multiply-add and one exp.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    altitude_m: f64,
    ln_density: f64,
    ln_density_slope: f64,
}

impl AtmosphereTable {
    /// A table from its rows, in file order: altitudes strictly increasing, densities and
    /// temperatures positive (the temperature column is taken when the first row has one),
    /// at least two rows. Errors name the row's line.
    pub fn from_rows(rows: &[TableRow]) -> Result<Self, TableError> {
        let with_temperature = rows.first().is_some_and(|r| r.temperature_k.is_some());
        let mut altitudes_m = Vec::with_capacity(rows.len());
        let mut densities = Vec::with_capacity(rows.len());
        let mut temperatures_k = Vec::new();
        for row in rows {
            let line = row.line;
            if row.density_kg_m3 <= 0.0 {
                return Err(TableError::at(line, format!("density {} must be > 0", row.density_kg_m3)));
            }
            if let Some(&previous) = altitudes_m.last()
                && row.altitude_m <= previous
            {
                return Err(TableError::at(
                    line,
                    format!("altitudes must increase strictly: {} follows {previous}", row.altitude_m),
                ));
            }
            if with_temperature {
                let temperature = row.temperature_k.unwrap_or(f64::NAN);
                if temperature.is_nan() || temperature <= 0.0 {
                    return Err(TableError::at(line, format!("temperature {temperature} K must be > 0")));
                }
                temperatures_k.push(temperature);
            }
            altitudes_m.push(row.altitude_m);
            densities.push(row.density_kg_m3);
        }
        if altitudes_m.len() < 2 {
            return Err(TableError::at(None, "a table needs at least two rows"));
        }
        Ok(Self::from_columns(altitudes_m, &densities, with_temperature.then_some(temperatures_k)))
    }

    fn from_columns(altitudes_m: Vec<f64>, densities: &[f64], temperatures_k: Option<Vec<f64>>) -> Self {
        let ln_density: Vec<f64> = densities.iter().map(|d| d.ln()).collect();
        let segments = altitudes_m
            .windows(2)
            .zip(ln_density.windows(2))
            .map(|(h, l)| Segment {
                altitude_m: h[0],
                ln_density: l[0],
                ln_density_slope: (l[1] - l[0]) / (h[1] - h[0]),
            })
            .collect();
        let first_spacing = altitudes_m[1] - altitudes_m[0];
        let uniform =
            altitudes_m.windows(2).all(|h| ((h[1] - h[0]) - first_spacing).abs() <= 1e-9 * first_spacing);
        Self {
            altitudes_m,
            segments,
            temperatures_k,
            inverse_uniform_spacing_per_m: uniform.then_some(1.0 / first_spacing),
        }
    }

    /// Lowest and highest tabulated altitude (m).
    pub fn range_m(&self) -> (f64, f64) {
        (self.altitudes_m[0], self.altitudes_m[self.altitudes_m.len() - 1])
    }

    /// Whether the table has a temperature column.
    pub fn has_temperature(&self) -> bool {
        self.temperatures_k.is_some()
    }

    /// Index of the segment holding `altitude_m`, clamped to the end segments.
    #[inline(always)]
    fn segment(&self, altitude_m: f64) -> usize {
        let last_segment = self.segments.len() - 1;
        match self.inverse_uniform_spacing_per_m {
            Some(inverse_spacing) => {
                // `as usize` truncates, which is floor for the non-negative offsets inside
                // the table, and saturates: below the table and NaN go to segment 0.
                let index = (altitude_m - self.segments[0].altitude_m) * inverse_spacing;
                (index as usize).min(last_segment)
            }
            None => {
                self.altitudes_m.partition_point(|&h| h <= altitude_m).saturating_sub(1).min(last_segment)
            }
        }
    }

    #[inline(always)]
    pub fn density_kg_m3(&self, altitude_m: f64) -> f64 {
        let s = self.segments[self.segment(altitude_m)];
        (s.ln_density + s.ln_density_slope * (altitude_m - s.altitude_m)).exp()
    }

    /// Temperature (K), linear between rows; tables without that column give
    /// [`DEFAULT_TEMPERATURE_K`].
    pub fn temperature_k(&self, altitude_m: f64) -> f64 {
        let Some(temperatures) = &self.temperatures_k else { return DEFAULT_TEMPERATURE_K };
        let i = self.segment(altitude_m);
        let fraction = (altitude_m - self.altitudes_m[i]) / (self.altitudes_m[i + 1] - self.altitudes_m[i]);
        temperatures[i] + fraction * (temperatures[i + 1] - temperatures[i])
    }
}

/// Temperature used for the speed of sound when a model has none (K): a mid-atmosphere
/// Martian value, stated in the README.
pub const DEFAULT_TEMPERATURE_K: f64 = 210.0;

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(points: &[(f64, f64)]) -> Vec<TableRow> {
        points
            .iter()
            .enumerate()
            .map(|(i, &(altitude_m, density_kg_m3))| TableRow {
                line: Some(i as u64 + 2),
                altitude_m,
                density_kg_m3,
                temperature_k: None,
            })
            .collect()
    }

    #[test]
    fn gram_table_matches_model_md_scale_values() {
        let table = crate::reference::mars_gram_table();
        assert_eq!(table.range_m(), (0.0, 200_000.0));
        let rel = |h: f64, expected: f64| (table.density_kg_m3(h) / expected - 1.0).abs();
        assert!(rel(100_000.0, 6.3e-8) < 0.05);
        assert!(rel(50_000.0, 6.8e-5) < 0.05);
        assert!(rel(10_000.0, 6.0e-3) < 0.05);
    }

    #[test]
    fn interpolation_is_log_linear_and_exact_at_rows() {
        let table = AtmosphereTable::from_rows(&rows(&[(0.0, 1.0), (100.0, 0.01)])).unwrap();
        assert!((table.density_kg_m3(0.0) - 1.0).abs() < 1e-15);
        assert!((table.density_kg_m3(50.0) - 0.1).abs() < 1e-15);
        assert!((table.density_kg_m3(100.0) - 0.01).abs() < 1e-16);
    }

    #[test]
    fn uniform_and_searched_lookups_agree() {
        let uniform = (*crate::reference::mars_gram_table()).clone();
        let mut searched = uniform.clone();
        searched.inverse_uniform_spacing_per_m = None;
        for k in 0..4000 {
            let h = k as f64 * 50.0 + 0.37;
            assert_eq!(uniform.density_kg_m3(h), searched.density_kg_m3(h), "at {h}");
        }
    }

    #[test]
    fn bad_rows_are_refused_with_their_line() {
        let unsorted = AtmosphereTable::from_rows(&rows(&[(0.0, 1.0), (10.0, 0.5), (5.0, 0.6)])).unwrap_err();
        assert_eq!(unsorted.line, Some(4));
        assert!(unsorted.message.contains("increase"));
        let negative = AtmosphereTable::from_rows(&rows(&[(0.0, 1.0), (10.0, -0.5)])).unwrap_err();
        assert!(negative.message.contains("must be > 0"));
        assert_eq!(negative.line, Some(3));
        let short = AtmosphereTable::from_rows(&rows(&[(0.0, 1.0)])).unwrap_err();
        assert!(short.message.contains("two rows"));
    }

    #[test]
    fn glenn_model_matches_its_formula_and_ceiling() {
        let atmosphere = Atmosphere::Glenn;
        let h: f64 = 10_000.0;
        let t = -23.4 - 0.00222 * h;
        let expected = 0.699 * (-0.00009 * h).exp() / (0.1921 * (t + 273.1));
        assert_eq!(atmosphere.density_kg_m3(h), expected);
        assert_eq!(atmosphere.valid_range_m().1, GLENN_CEILING_M);
    }
}
