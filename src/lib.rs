//! `descent`: a mission-rehearsal console for a Mars lander's attitude-controlled descent.
//!
//! The physics and the control law follow Bakry (Aerospace MAI Journal 29(2), 2022) as
//! restated in docs/model.md. The core (`model`, `control`, `integrate`, `analysis`,
//! `sim`) is pure and deterministic; `record` writes what it reports, `session` holds the
//! one flight driver and the services every front end shares, `run` and `tui` are the
//! front ends, and `app` dispatches the command line (`cli`) to them. The layers and their
//! dependency rule are in docs/architecture.md.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod analysis;
pub mod app;
pub mod cli;
pub mod control;
pub mod integrate;
pub mod model;
pub mod record;
pub mod run;
pub mod scenario;
pub mod session;
pub mod sim;
pub mod tui;
