//! The shipped scenarios and atmosphere tables, embedded in the binary so that a scenario
//! name works from any folder.

/// A shipped scenario.
pub struct Builtin {
    pub name: &'static str,
    pub text: &'static str,
}

/// The default scenario of `descent` and `descent run`.
pub const DEFAULT: &str = "bakry2022";

pub const SCENARIOS: &[Builtin] = &[
    Builtin { name: "bakry2022", text: include_str!("../../../scenarios/bakry2022.toml") },
    Builtin { name: "bakry2022-blunt", text: include_str!("../../../scenarios/bakry2022-blunt.toml") },
    Builtin {
        name: "bakry2022-jet-failure",
        text: include_str!("../../../scenarios/bakry2022-jet-failure.toml"),
    },
    Builtin {
        name: "bakry2022-averaging",
        text: include_str!("../../../scenarios/bakry2022-averaging.toml"),
    },
    Builtin {
        name: "bakry2022-dispersed",
        text: include_str!("../../../scenarios/bakry2022-dispersed.toml"),
    },
];

/// The malfunction library every built-in scenario offers (one of [`TABLES`]).
pub const MALFUNCTIONS: &str = "malfunctions/mars-edl.toml";

/// The files the shipped scenarios name (atmosphere tables, the malfunction library) by
/// their path relative to `scenarios/`.
pub const TABLES: &[(&str, &str)] = &[
    (
        "atmospheres/mars_gram_2010_nominal.csv",
        include_str!("../../../scenarios/atmospheres/mars_gram_2010_nominal.csv"),
    ),
    ("malfunctions/mars-edl.toml", include_str!("../../../scenarios/malfunctions/mars-edl.toml")),
];

pub fn scenario(name: &str) -> Option<&'static Builtin> {
    SCENARIOS.iter().find(|b| b.name == name)
}

/// The embedded table a built-in scenario names (`./` and `a/../` are normalised).
pub fn table(relative: &str) -> Option<&'static str> {
    let mut parts: Vec<&str> = Vec::new();
    for part in relative.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            p => parts.push(p),
        }
    }
    let normalised = parts.join("/");
    TABLES.iter().find(|(path, _)| *path == normalised).map(|(_, text)| *text)
}

pub fn names() -> Vec<String> {
    SCENARIOS.iter().map(|b| b.name.to_string()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_file_is_embedded_under_its_own_name() {
        let folder = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
        let mut on_disk: Vec<String> = std::fs::read_dir(folder)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter_map(|n| n.strip_suffix(".toml").map(str::to_string))
            .collect();
        on_disk.sort();
        let mut embedded = names();
        embedded.sort();
        assert_eq!(on_disk, embedded);
        for b in SCENARIOS {
            let file = std::fs::read_to_string(format!("{folder}/{}.toml", b.name)).unwrap();
            assert_eq!(file, b.text);
        }
    }

    /// The engine's own tests fly `descent_core::reference`: it must be what the shipped files
    /// load to, value for value (the table included).
    #[test]
    fn the_engine_reference_is_what_the_shipped_files_load_to() {
        for name in descent_core::reference::NAMES {
            let loaded = crate::load(name, &[]).unwrap();
            let reference = descent_core::reference::named(name).unwrap();
            // The reference is the flight; the shipped files add the library's procedures.
            assert_eq!(loaded.config.procedures.len(), 5, "{name}");
            let flight =
                descent_core::config::Config { procedures: reference.procedures.clone(), ..loaded.config };
            assert_eq!(flight, reference, "{name}");
        }
        let dispersed = crate::load("bakry2022-dispersed", &[]).unwrap();
        let base = descent_core::reference::bakry2022();
        assert_eq!(
            dispersed.config,
            descent_core::config::Config {
                name: dispersed.config.name.clone(),
                procedures: dispersed.config.procedures.clone(),
                ..base
            }
        );
    }

    #[test]
    fn tables_resolve_with_normalised_paths() {
        assert!(table("atmospheres/mars_gram_2010_nominal.csv").is_some());
        assert!(table("./atmospheres/../atmospheres/mars_gram_2010_nominal.csv").is_some());
        assert!(table("nope.csv").is_none());
    }
}

#[cfg(test)]
mod settable_tests {
    #[test]
    fn the_settable_keys_have_defaults_and_law_parameters_but_no_frozen_section() {
        let scenario = crate::load("bakry2022", &[]).unwrap();
        let keys = scenario.settable_keys();
        for key in [
            "control.law",
            "control.period_s",
            "integrator.rtol",
            "control.a_alpha",
            "control.deadband.alpha_outer_rad",
        ] {
            assert!(keys.iter().any(|k| k == key), "{key} missing from {keys:?}");
        }
        assert!(keys.iter().all(|k| !k.starts_with("entry.") && !k.starts_with("atmosphere.")), "{keys:?}");
        for key in &keys {
            let path = crate::KeyPath::parse(key).unwrap();
            if let Some(value) = crate::raw_value(&scenario, &path) {
                assert!(scenario.with_value(&path, value).is_ok(), "{key} is offered but refused");
            }
        }
    }
}
