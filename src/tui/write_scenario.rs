//! `W` in the console: the flight's current parameters written as a scenario file that
//! loads on its own (checked by loading it).

use std::path::{Path, PathBuf};

use crate::session::Sim;
use crate::session::outputs;
use descent_scenario::{Scenario, ScenarioError};

/// Why the scenario could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("cannot format the scenario: {0}")]
    Format(#[from] toml::ser::Error),
    #[error("the written file does not load: {0}")]
    DoesNotLoad(ScenarioError),
    #[error("the embedded table `{0}` is missing")]
    MissingTable(String),
}

impl WriteError {
    fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io { path: path.to_path_buf(), source }
    }
}

/// Writes the current parameters (every value set during the flight, the jets' faults as
/// events at t = 0) as a scenario file that loads on its own, and checks that it does.
pub fn write_scenario(sim: &Sim) -> Result<PathBuf, WriteError> {
    let scenario = sim.scenario();
    let folder = Path::new(outputs::RECORDINGS_FOLDER);
    std::fs::create_dir_all(folder).map_err(|e| WriteError::io(folder, e))?;
    let path = outputs::default_recording_path(&format!("{}-edited", scenario.config.name), folder)
        .with_extension("toml");
    let mut doc = scenario.document();
    pin_table(&mut doc, scenario, folder)?;
    // The law as it stands: off is a scenario value; manual control exists only here.
    let law = match sim.control_mode() {
        descent_core::control::ControlMode::Manual => None,
        mode => Some(mode.name()),
    };
    if let (Some(law), Some(toml::Value::Table(control))) = (law, doc.get_mut("control")) {
        control.insert("law".into(), law.into());
    }
    let faults: Vec<toml::Value> = descent_core::control::JetId::ALL
        .iter()
        .filter_map(|&jet| {
            let action = match sim.jets().get(jet).fault {
                descent_core::control::JetFault::Nominal => return None,
                descent_core::control::JetFault::FailedOff => "fail_off",
                descent_core::control::JetFault::StuckOn => "stuck_on",
            };
            let mut event = toml::Table::new();
            event.insert("time_s".into(), toml::Value::Float(0.0));
            event.insert("action".into(), action.into());
            event.insert("jet".into(), jet.name().into());
            Some(toml::Value::Table(event))
        })
        .collect();
    if !faults.is_empty() {
        let events = doc.entry("events").or_insert_with(|| toml::Value::Array(Vec::new()));
        if let toml::Value::Array(list) = events {
            list.extend(faults);
        }
    }
    let body = toml::to_string(&doc)?;
    let header = format!(
        "# Written by the descent console at t = {:.3} s of a `{}` flight: the scenario with every\n# value changed during the flight, the control law in command (manual control is kept as\n# the scenario's law), and the jets' faults at that time as events at t = 0.\n",
        sim.time_s(),
        scenario.config.name
    );
    std::fs::write(&path, header + &body).map_err(|e| WriteError::io(&path, e))?;
    let path_text = path.display().to_string();
    descent_scenario::load(&path_text, &[]).map_err(WriteError::DoesNotLoad)?;
    Ok(path)
}

/// Points the written scenario's atmosphere table at a file that exists beside it: the
/// embedded table of a built-in scenario is written out, a file's table is referred to by
/// its absolute path.
fn pin_table(doc: &mut toml::Table, scenario: &Scenario, folder: &Path) -> Result<(), WriteError> {
    let Some(toml::Value::Table(atmosphere)) = doc.get_mut("atmosphere") else { return Ok(()) };
    let Some(relative) = atmosphere.get("table").and_then(|v| v.as_str()).map(str::to_string) else {
        return Ok(());
    };
    let pinned = match &scenario.source.origin {
        descent_scenario::Origin::Builtin(_) => {
            let text = descent_scenario::builtin::table(&relative)
                .ok_or_else(|| WriteError::MissingTable(relative.clone()))?;
            let target = folder.join(&relative);
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent).map_err(|e| WriteError::io(parent, e))?;
            }
            if !target.exists() {
                std::fs::write(&target, text).map_err(|e| WriteError::io(&target, e))?;
            }
            relative
        }
        descent_scenario::Origin::File(path) => {
            let original = path.parent().unwrap_or(Path::new(".")).join(&relative);
            let absolute = std::fs::canonicalize(&original).map_err(|e| WriteError::io(&original, e))?;
            absolute.display().to_string()
        }
    };
    atmosphere.insert("table".into(), pinned.into());
    Ok(())
}
