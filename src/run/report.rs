//! Human-readable text: the list of built-in scenarios.

use std::fmt::Write;

use descent_scenario::builtin;

/// `descent scenarios`.
pub fn scenario_list() -> String {
    let mut out = String::from("built-in scenarios (also in scenarios/*.toml):\n");
    for b in builtin::SCENARIOS {
        let description = toml::from_str::<toml::Table>(b.text)
            .ok()
            .and_then(|t| t.get("scenario")?.get("description")?.as_str().map(str::to_string))
            .unwrap_or_default();
        let marker = if b.name == builtin::DEFAULT { " (default)" } else { "" };
        let _ = writeln!(out, "  {:<24} {description}{marker}", b.name);
    }
    out
}
