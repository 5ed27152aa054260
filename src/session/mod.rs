//! Services shared by every front end (headless runs, campaigns, sweeps, the console),
//! below all of them: the flight driver [`Flight`], loading scenarios, journals and
//! campaign cases, the debrief against the law alone, opening outputs, outcomes and exit
//! codes, the interrupt flag, the option structs the front ends take, and writing to the
//! user.

pub mod debrief;
pub mod flight;
pub mod interrupt;
pub mod law;
pub mod load;
pub mod options;
pub mod outcome;
pub mod outputs;
pub mod say;
pub mod scheduler;
pub mod wire;

pub use debrief::Debrief;
pub use flight::{Finished, Flight};
pub use interrupt::Interrupt;
pub use load::{campaign_case, journal_scenario, load_journal, load_scenario};
pub use outcome::{EXIT_CODES, Failure, Outcome};
pub use say::{print, say, shown};

/// A flight of a scenario file, of whichever attitude model it names.
pub type Sim = descent_core::sim::AnySim<descent_scenario::Scenario>;
