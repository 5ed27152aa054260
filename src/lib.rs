//! `descent`: a mission-rehearsal console for a Mars lander's attitude-controlled descent.
//!
//! The physics and the control law follow Bakry (Aerospace MAI Journal 29(2), 2022) as
//! restated in MODEL.md. The core (`model`, `control`, `integrate`, `analysis`, `sim`) is
//! pure and deterministic; `record`, `run` and `tui` are the drivers around it.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod analysis;
pub mod cli;
pub mod control;
pub mod integrate;
pub mod model;
pub mod record;
pub mod run;
pub mod scenario;
pub mod sim;
pub mod tui;
