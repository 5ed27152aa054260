//! The headless front ends, one file per subcommand: `sim` and `replay` (headless),
//! `check`, `compare`, `debrief`, `mc` (campaign), `sweep`, `study truth`, and the text of `scenarios` (report).
//! Each takes a loaded scenario and option structs, flies through the session layer's
//! `Flight`, and returns an `Outcome`.

pub mod campaign;
pub mod campaign_report;
pub mod check;
pub mod compare;
pub mod compare_models;
pub mod debrief;
pub mod envelope;
pub mod headless;
pub mod law_check;
pub mod ordered;
pub mod report;
pub mod study_truth;
pub mod summarize;
pub mod sweep;
pub mod tables;
