//! `descent-core`: the deterministic engine of `descent`, a mission-rehearsal console for a
//! Mars lander's attitude-controlled descent (Bakry, Aerospace MAI Journal 29(2), 2022, as
//! restated in docs/model.md).
//!
//! Layers, each using only those above it: `integrate` and `analysis` (numerics), `model`
//! (the physics as pure functions), `control` (laws, jets, pulse modulation), `motion` (the
//! attitude models behind one trait, and what their right-hand side needs), `malfunction`
//! (what a fault does and what starts it), `config` (the checked values a flight is built
//! from), `sim` (the one step sequencer). No clock,
//! terminal or file I/O: drivers own those. `reference` builds the shipped scenarios in
//! Rust, so the engine's own tests fly them without reading a file.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod analysis;
pub mod config;
pub mod control;
pub mod integrate;
pub mod malfunction;
pub mod model;
pub mod motion;
pub mod procedure;
pub mod reference;
pub mod sim;
