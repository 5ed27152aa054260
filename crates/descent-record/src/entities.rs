//! The Rerun recording's names: its timelines and the entity paths more than one part of
//! the recorder (logging, the layout, the tests) must agree on, the abandoned branches'
//! place under `/rewind/<n>` included. The sample fields' own paths are in
//! [`super::fields`].

use descent_core::control::JetId;

/// The application id the viewer groups recordings under.
pub const APPLICATION_ID: &str = "descent";
/// The timeline all data is logged on (durations since entry).
pub const TIMELINE: &str = "sim_time";
/// The sequence timeline: the step count at each sample.
pub const STEP_TIMELINE: &str = "step";
/// The deploy criterion on α, drawn as a line in α's view.
pub const ALPHA_LIMIT: &str = "/criteria/alpha_max_rad";
/// The deploy criterion on |ω_x|, drawn as two lines (±) in ω_x's view.
pub const OMEGA_X_LIMIT: &str = "/criteria/omega_x_max_rad_s";
/// The event log's lines (simulation, events, operator commands).
pub const LOG: &str = "/log";
/// Operator marks: text log entries of their own, so the event log shows them apart.
pub const MARKS: &str = "/events/marks";
/// The console's rewinds, one line each at the time the flight went back to.
pub const REWINDS: &str = "/events/rewinds";
/// Where the abandoned branches go: `/rewind/<n>` holds what rewind n abandoned, under
/// the same sub-paths as the flight's own (`/rewind/1/attitude/alpha_rad`, `/rewind/1/log`).
pub const REWIND_ROOT: &str = "/rewind";
/// α and ω_x, the series a rehearsal compares across rewinds.
pub const ALPHA: &str = "/attitude/alpha_rad";
pub const OMEGA_X: &str = "/attitude/omega_x_rad_s";

/// The prefix of abandoned branch `number` (rewinds count from 1).
pub fn branch(number: usize) -> String {
    format!("{REWIND_ROOT}/{number}")
}

/// A jet's entity name: `+`/`-` would need escaping in entity paths.
pub fn jet_entity(jet: JetId) -> &'static str {
    match jet {
        JetId::RollPlus => "roll_plus",
        JetId::RollMinus => "roll_minus",
        JetId::TransversePlus => "transverse_plus",
        JetId::TransverseMinus => "transverse_minus",
    }
}

/// `/jets/<jet>/<leaf>`: a jet's series (`on`, `firing_duration_s`, `firing_impulse_n_s`).
pub fn jet_series(jet: JetId, leaf: &str) -> String {
    format!("/jets/{}/{leaf}", jet_entity(jet))
}
