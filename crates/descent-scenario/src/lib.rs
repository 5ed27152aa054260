//! `descent-scenario`: the files of `descent`. A scenario's TOML (raw serde structs) becomes a
//! checked [`Scenario`]: the engine's [`Config`] with every value range-checked, plus the
//! document it came from, so `--set` overrides and `set` commands during a flight are checked
//! by the same rules. Also: atmosphere tables, dispersions, the built-in scenarios embedded in
//! the binary, and flight journals.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod builtin;
mod checker;
pub mod dispersion;
pub mod doc;
mod error;
mod events;
pub mod journal;
pub mod laws;
pub mod library;
mod load;
pub mod malfunctions;
pub mod raw;
mod scenario;
pub mod table;
mod validate;

pub use descent_core::config::{KeyError, KeyPath, Segment};
pub use doc::key_path_of;
pub use error::{Location, NotAllowed, Problem, ScenarioError, TableReadError};
pub use events::{Briefing, HIDDEN_DRAWN_FAULTS, HIDDEN_FAULT, HIDDEN_FAULTS};
pub use load::{INPUT_LIMIT_BYTES, from_source, load, read_input, resolve_argument};

pub use scenario::{CampaignCase, ExternalLawKeys, Origin, Override, Scenario, Source, raw_value, set_value};
