//! `descent`: a mission-rehearsal console for a Mars lander's attitude-controlled descent.
//!
//! The physics and the control law follow Bakry (Aerospace MAI Journal 29(2), 2022) as
//! restated in docs/model.md. The engine is the `descent-core` crate, the files (scenarios,
//! journals) are `descent-scenario`'s and the recorders `descent-record`'s. This crate holds
//! the front ends: `session` (the one flight driver and the services every front end
//! shares), `run` (the headless subcommands), `tui` (the console), `cli` (the command line)
//! and `app`, which dispatches the command line to them. docs/architecture.md has the layers.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod app;
pub mod cli;
pub mod run;
pub mod session;
pub mod tui;
