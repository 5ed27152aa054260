//! The one table of sample fields: each quantity a sample carries, with its CSV column and
//! its Rerun series, and how to read it. The CSV recorder writes the fields that have a
//! column, in table order; the Rerun recorder logs the fields that have an entity.

use descent_core::control::JetId;
use descent_core::motion::AttitudeModelKind;
use descent_core::sim::Sample;

/// How to read a field from a sample; None where the value does not exist (the averaged
/// prediction of a law without gains): an empty CSV cell, a gap in the Rerun series.
pub type Read = fn(&Sample) -> Option<f64>;

/// One quantity of a sample.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    /// The CSV column, if the CSV has one.
    pub column: Option<&'static str>,
    /// The Rerun entity path and the series' display name, if the recording has one.
    pub series: Option<(&'static str, &'static str)>,
    pub read: Read,
}

const fn both(column: &'static str, entity: &'static str, label: &'static str, read: Read) -> Field {
    Field { column: Some(column), series: Some((entity, label)), read }
}

const fn csv_only(column: &'static str, read: Read) -> Field {
    Field { column: Some(column), series: None, read }
}

const fn series_only(entity: &'static str, label: &'static str, read: Read) -> Field {
    Field { column: None, series: Some((entity, label)), read }
}

fn jet_on(sample: &Sample, jet: JetId) -> Option<f64> {
    Some(if sample.jets_on[jet.index()] { 1.0 } else { 0.0 })
}

/// Every field, in CSV column order (columns may only be added at the end).
pub const FIELDS: [Field; 25] = [
    csv_only("time_s", |s| Some(s.time_s())),
    both("altitude_m", "/trajectory/altitude_m", "altitude (m)", |s| Some(s.state.altitude_m)),
    both("velocity_m_s", "/trajectory/velocity_m_s", "speed (m/s)", |s| Some(s.state.velocity_m_s)),
    both("dynamic_pressure_pa", "/trajectory/dynamic_pressure_pa", "dynamic pressure (Pa)", |s| {
        Some(s.env.dynamic_pressure_pa)
    }),
    both("alpha_rad", "/attitude/alpha_rad", "alpha (rad)", |s| Some(s.state.alpha_rad)),
    both("omega_x_rad_s", "/attitude/omega_x_rad_s", "omega_x (rad/s)", |s| Some(s.state.roll_rate_rad_s)),
    both("theta_rad", "/attitude/theta_rad", "theta (rad)", |s| Some(s.state.phase_rad)),
    both("k_alpha", "/validity/k_alpha", "k_alpha", |s| Some(s.env.k_alpha)),
    both("k_omega", "/validity/k_omega", "k_omega", |s| Some(s.env.k_omega)),
    both("alpha_avg_rad", "/attitude/alpha_avg_rad", "alpha, averaged prediction (rad)", |s| s.alpha_avg_rad),
    both("omega_x_avg_rad_s", "/attitude/omega_x_avg_rad_s", "omega_x, averaged prediction (rad/s)", |s| {
        s.omega_x_avg_rad_s
    }),
    csv_only("roll+", |s| jet_on(s, JetId::RollPlus)),
    csv_only("roll-", |s| jet_on(s, JetId::RollMinus)),
    csv_only("transverse+", |s| jet_on(s, JetId::TransversePlus)),
    csv_only("transverse-", |s| jet_on(s, JetId::TransverseMinus)),
    both("flight_path_angle_rad", "/trajectory/flight_path_angle_rad", "flight-path angle (rad)", |s| {
        Some(s.state.flight_path_rad)
    }),
    both("torque_roll_cmd_n_m", "/control/torque/roll_cmd_n_m", "roll torque commanded (N*m)", |s| {
        Some(s.commanded.roll_n_m)
    }),
    both(
        "torque_transverse_cmd_n_m",
        "/control/torque/transverse_cmd_n_m",
        "transverse torque commanded (N*m)",
        |s| Some(s.commanded.transverse_n_m),
    ),
    both("torque_roll_n_m", "/control/torque/roll_n_m", "roll torque applied (N*m)", |s| {
        Some(s.applied.roll_n_m)
    }),
    both("torque_transverse_n_m", "/control/torque/transverse_n_m", "transverse torque applied (N*m)", |s| {
        Some(s.applied.transverse_n_m)
    }),
    both("propellant_kg", "/control/propellant_kg", "propellant used (kg)", |s| Some(s.propellant_kg)),
    series_only("/trajectory/mach", "Mach", |s| Some(s.mach)),
    series_only("/validity/k_alpha_bound", "k_alpha bound", |s| Some(s.k_alpha_bound)),
    series_only("/validity/phase_rate_rad_s", "|phase rate| (rad/s)", |s| Some(s.phase_rate_rad_s.abs())),
    series_only("/validity/decay_limit_rad_s", "eps*K (rad/s)", |s| s.decay_limit_rad_s),
];

/// The body angular velocity, written after every other field and only when the rigid body
/// flies (the paper model has no body rates; its outputs stay as they were).
pub const BODY_FIELDS: [Field; 3] = [
    both("body_rate_x_rad_s", "/attitude/body_rate_x_rad_s", "body rate x (rad/s)", |s| {
        s.body.map(|b| b.body_rates_rad_s[0])
    }),
    both("body_rate_y_rad_s", "/attitude/body_rate_y_rad_s", "body rate y (rad/s)", |s| {
        s.body.map(|b| b.body_rates_rad_s[1])
    }),
    both("body_rate_z_rad_s", "/attitude/body_rate_z_rad_s", "body rate z (rad/s)", |s| {
        s.body.map(|b| b.body_rates_rad_s[2])
    }),
];

/// The fields of a run on `model`, in CSV column order.
pub fn fields_for(model: AttitudeModelKind) -> impl Iterator<Item = &'static Field> {
    let extra: &'static [Field] = if model.has_body() { &BODY_FIELDS } else { &[] };
    FIELDS.iter().chain(extra)
}

/// The CSV columns of the paper model, in order.
pub fn columns() -> impl Iterator<Item = &'static str> {
    columns_for(AttitudeModelKind::Paper)
}

/// The CSV columns of a run on `model`, in order.
pub fn columns_for(model: AttitudeModelKind) -> impl Iterator<Item = &'static str> {
    fields_for(model).filter_map(|f| f.column)
}

/// The fields the recording of the paper model logs as series.
pub fn series() -> impl Iterator<Item = (&'static str, &'static str, Read)> {
    series_for(AttitudeModelKind::Paper)
}

/// The fields the recording of a run on `model` logs as series.
pub fn series_for(model: AttitudeModelKind) -> impl Iterator<Item = (&'static str, &'static str, Read)> {
    fields_for(model).filter_map(|f| f.series.map(|(entity, label)| (entity, label, f.read)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_columns_keep_their_documented_order() {
        let columns: Vec<&str> = columns().collect();
        assert_eq!(
            columns[..11],
            [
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
                "omega_x_avg_rad_s"
            ]
        );
        assert_eq!(columns[11..15], ["roll+", "roll-", "transverse+", "transverse-"]);
        assert_eq!(columns.len(), 21);
    }

    #[test]
    fn every_series_has_a_unique_entity() {
        let mut entities: Vec<&str> = series().map(|(e, _, _)| e).collect();
        let n = entities.len();
        entities.sort_unstable();
        entities.dedup();
        assert_eq!(entities.len(), n);
        assert_eq!(n, 20);
    }
}
