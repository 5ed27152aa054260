//! `[dispersions]`: uncertainties on any numeric key of a scenario (normal, optionally
//! truncated, or uniform) and jet failure probabilities, and drawing one run's values from
//! them with a seed derived from the campaign's master seed and the run index only.

use std::collections::BTreeMap;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::doc;
use super::{CampaignCase, Override, Scenario, ScenarioError};
use descent_core::analysis::normal;
use descent_core::config::KeyPath;
use descent_core::config::{Event, EventAction};
use descent_core::control::JetId;
use descent_core::integrate::ticks;

/// How many draws a truncated normal may take before the truncation is declared empty.
const MAX_TRUNCATION_DRAWS: usize = 10_000;

/// The distribution of one dispersed key.
#[derive(Clone, Debug, PartialEq)]
pub enum Spread {
    Normal { mean: f64, sigma: f64, min: Option<f64>, max: Option<f64> },
    Uniform { min: f64, max: f64 },
}

/// Failure chances of one jet in a run, with the time window the failure falls in.
#[derive(Clone, Debug, PartialEq)]
pub struct JetRisk {
    pub fail_off: f64,
    pub stuck_on: f64,
    pub from_s: f64,
    pub to_s: f64,
}

/// A scenario's checked dispersions, keys in a fixed (sorted) order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dispersions {
    pub keys: BTreeMap<String, Spread>,
    pub jets: BTreeMap<JetId, JetRisk>,
}

/// One run's draw: a value per dispersed key, and the jet failures.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    pub run_index: u64,
    /// The campaign's master seed the run was drawn from.
    pub master_seed: u64,
    /// The run's own seed, `run_seed(master_seed, run_index)`.
    pub seed: u64,
    pub values: Vec<(String, f64)>,
    pub failures: Vec<(JetId, descent_core::control::JetFault, f64)>,
}

/// SplitMix64: a well-mixed 64-bit function, used to derive run seeds.
fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The seed of run `index` of a campaign with master seed `master`: a function of both
/// only (never of which worker runs it), so results do not depend on `--jobs` or shards.
pub fn run_seed(master: u64, index: u64) -> u64 {
    splitmix64(master ^ splitmix64(index.wrapping_add(1)))
}

/// A dispersion that cannot be read or drawn.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DispersionError(pub String);

impl From<String> for DispersionError {
    fn from(message: String) -> Self {
        Self(message)
    }
}

impl From<&str> for DispersionError {
    fn from(message: &str) -> Self {
        Self(message.to_string())
    }
}

impl From<super::KeyError> for DispersionError {
    fn from(e: super::KeyError) -> Self {
        Self(e.to_string())
    }
}

fn problem(key: &str, message: impl Into<String>) -> (String, String) {
    (key.to_string(), message.into())
}

impl Dispersions {
    /// Reads `[dispersions]` of `scenario` (nested or dotted keys), checking that every key
    /// names a numeric value of the scenario and every spec is well formed.
    pub fn parse(scenario: &Scenario) -> Result<Self, ScenarioError> {
        Self::parse_within(scenario, None)
    }

    /// [`Dispersions::parse`], also checking every spread against its key's own rule with
    /// `accepts` (whether the scenario accepts a value at a key, and why not): what loading a
    /// scenario does, so a draw never fails later.
    pub fn parse_within(scenario: &Scenario, accepts: Option<Accepts<'_>>) -> Result<Self, ScenarioError> {
        let mut problems = Vec::new();
        let mut out = Dispersions::default();
        if let Some(table) = &scenario.dispersions {
            collect(table, "", scenario, accepts, &mut out, &mut problems);
        }
        if problems.is_empty() {
            Ok(out)
        } else {
            Err(ScenarioError::Invalid {
                origin: scenario.source.label(),
                problems: problems
                    .into_iter()
                    .map(|(key, message)| super::Problem {
                        location: match KeyPath::parse(&format!("dispersions.{key}"))
                            .ok()
                            .and_then(|p| doc::locate(&scenario.source.text, &p))
                        {
                            Some((line, column)) => super::Location::File { line, column },
                            None => super::Location::Unknown,
                        },
                        key: format!("dispersions.{key}"),
                        message,
                    })
                    .collect(),
            })
        }
    }

    pub fn is_empty(&self) -> bool {
        self.keys.is_empty() && self.jets.is_empty()
    }

    /// Draws run `run_index`'s values with the seed `run_seed(master, run_index)`.
    pub fn draw(&self, master: u64, run_index: u64) -> Result<Draw, DispersionError> {
        let seed = run_seed(master, run_index);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut values = Vec::with_capacity(self.keys.len());
        for (key, spread) in &self.keys {
            values.push((
                key.clone(),
                sample(spread, &mut rng).map_err(|e| DispersionError(format!("dispersions.{key}: {e}")))?,
            ));
        }
        let mut failures = Vec::new();
        for (jet, risk) in &self.jets {
            // Always the same number of draws per jet, so one jet's risk does not shift
            // the others' random streams.
            let (roll, when) = (rng.random::<f64>(), rng.random::<f64>());
            let at_s = risk.from_s + when * (risk.to_s - risk.from_s);
            if roll < risk.fail_off {
                failures.push((*jet, descent_core::control::JetFault::FailedOff, at_s));
            } else if roll < risk.fail_off + risk.stuck_on {
                failures.push((*jet, descent_core::control::JetFault::StuckOn, at_s));
            }
        }
        Ok(Draw { run_index, master_seed: master, seed, values, failures })
    }
}

impl Draw {
    /// The scenario of this run: the base with the drawn values set, the jet failures added
    /// as events, and the case it is.
    pub fn apply(&self, base: &Scenario) -> Result<Scenario, ScenarioError> {
        let overrides: Vec<Override> = self
            .values
            .iter()
            .filter_map(|(key, value)| {
                let path = KeyPath::parse(key).ok()?;
                Some(Override {
                    path,
                    value: toml::Value::Float(*value),
                    text: format!("{key}={value} (dispersed)"),
                })
            })
            .collect();
        let mut scenario = base.with_overrides(&overrides)?;
        for (jet, fault, at_s) in &self.failures {
            let action = match fault {
                descent_core::control::JetFault::StuckOn => EventAction::StuckOn(*jet),
                _ => EventAction::FailOff(*jet),
            };
            Arc::make_mut(&mut scenario.config.events).push(Event {
                at_ns: ticks(*at_s),
                action,
                file_index: Event::DRAWN,
            });
        }
        Arc::make_mut(&mut scenario.config.events).sort_by_key(|e| e.at_ns);
        scenario.case = Some(CampaignCase {
            seed: self.master_seed,
            run_index: self.run_index,
            base_overrides: base.overrides.len(),
        });
        Ok(scenario)
    }
}

/// The probability a truncation [min, max] of N(mean, σ²) must keep, at the least.
pub const MIN_TRUNCATED_PROBABILITY: f64 = 1e-6;

/// Φ at the truncation's ends (0 and 1 where there is no bound).
fn truncation_cdf(mean: f64, sigma: f64, min: Option<f64>, max: Option<f64>) -> (f64, f64) {
    let at = |x: f64| normal::cdf((x - mean) / sigma);
    (min.map_or(0.0, at), max.map_or(1.0, at))
}

fn sample(spread: &Spread, rng: &mut ChaCha8Rng) -> Result<f64, DispersionError> {
    match *spread {
        Spread::Uniform { min, max } => Ok(rng.random_range(min..max)),
        Spread::Normal { mean, sigma, min, max } => {
            if sigma == 0.0 {
                return Ok(mean);
            }
            let normal = Normal::new(mean, sigma).map_err(|e| e.to_string())?;
            for _ in 0..MAX_TRUNCATION_DRAWS {
                let x = normal.sample(rng);
                if min.is_none_or(|lo| x >= lo) && max.is_none_or(|hi| x <= hi) {
                    return Ok(x);
                }
            }
            // A narrow truncation (checked at load to keep at least MIN_TRUNCATED_PROBABILITY):
            // draw from its inverse CDF instead.
            let (lo, hi) = truncation_cdf(mean, sigma, min, max);
            let u: f64 = rng.random();
            Ok((mean + sigma * normal::inverse_cdf(lo + u * (hi - lo)))
                .clamp(min.unwrap_or(f64::NEG_INFINITY), max.unwrap_or(f64::INFINITY)))
        }
    }
}

/// Walks the `[dispersions]` table: a leaf is a table with exactly one of `normal` or
/// `uniform`; `jets` holds the failure chances.
fn collect(
    table: &toml::Table,
    prefix: &str,
    scenario: &Scenario,
    accepts: Option<Accepts<'_>>,
    out: &mut Dispersions,
    problems: &mut Vec<(String, String)>,
) {
    for (name, value) in table {
        let key = if prefix.is_empty() { name.clone() } else { format!("{prefix}.{name}") };
        if prefix.is_empty() && name == "jets" {
            match value.as_table() {
                Some(jets) => collect_jets(jets, scenario, out, problems),
                None => problems.push(problem(&key, "must be a table of jets")),
            }
            continue;
        }
        let Some(inner) = value.as_table() else {
            problems.push(problem(
                &key,
                "must be a distribution: { normal = { sigma = … } } or { uniform = { min = …, max = … } }",
            ));
            continue;
        };
        if inner.is_empty() {
            problems.push(problem(
                &key,
                "is empty: give { normal = { sigma = … } } or { uniform = { min = …, max = … } }",
            ));
            continue;
        }
        let is_leaf = inner.contains_key("normal") || inner.contains_key("uniform");
        if !is_leaf {
            collect(inner, &key, scenario, accepts, out, problems);
            continue;
        }
        let checked = leaf(&key, inner, scenario).and_then(|spread| {
            accepts.map_or(Ok(spread.clone()), |accepts| within_rule(&key, spread, accepts))
        });
        match checked {
            Ok(spread) => {
                out.keys.insert(key, spread);
            }
            Err(message) => problems.push(problem(&key, message.0)),
        }
    }
}

/// The most probability a normal spread may put outside what its key accepts.
pub const MAX_PROBABILITY_OUTSIDE_RULE: f64 = 1e-6;

/// Below this, a tail's probability is not looked at more closely.
const NEGLIGIBLE_TAIL: f64 = 1e-9;

/// The spread, if every value it can draw is one its key accepts (the key's own rule, with
/// the other keys at their nominal values): a uniform's whole range, a normal but for at most
/// [`MAX_PROBABILITY_OUTSIDE_RULE`]. What a key accepts is taken to be an interval around its
/// nominal value, so the ends (and, for a normal, where its tails leave the rule) decide.
fn within_rule(key: &str, spread: Spread, accepts: Accepts<'_>) -> Result<Spread, DispersionError> {
    let path = KeyPath::parse(key)?;
    let refusal = |x: f64| accepts(&path, x).err();
    match spread {
        Spread::Uniform { min, max } => {
            // The rule's message starts with the value it refused.
            if let Some(why) = [min, max].into_iter().find_map(refusal) {
                return Err(DispersionError(format!(
                    "the range [{min}, {max}] goes outside what the key accepts: {why}"
                )));
            }
        }
        Spread::Normal { mean, sigma, min, max } if sigma > 0.0 => {
            if let Some(why) = refusal(mean) {
                return Err(DispersionError(format!(
                    "the mean {mean} is not a value the key accepts: {why}"
                )));
            }
            let (lo, hi) = truncation_cdf(mean, sigma, min, max);
            let quantile = |p: f64| {
                (mean + sigma * normal::inverse_cdf((lo + p * (hi - lo)).clamp(1e-300, 1.0 - 1e-16)))
                    .clamp(min.unwrap_or(f64::NEG_INFINITY), max.unwrap_or(f64::INFINITY))
            };
            let kept = |x: f64| (normal::cdf((x - mean) / sigma) - lo) / (hi - lo);
            let mut outside = 0.0;
            let mut first_refused = None;
            for far in [quantile(NEGLIGIBLE_TAIL), quantile(1.0 - NEGLIGIBLE_TAIL)] {
                let Some(why) = refusal(far) else { continue };
                let edge = rule_edge(|x| refusal(x).is_none(), mean, far);
                outside += if far < mean { kept(edge) } else { 1.0 - kept(edge) };
                first_refused.get_or_insert(why);
            }
            if outside > MAX_PROBABILITY_OUTSIDE_RULE
                && let Some(why) = first_refused
            {
                return Err(DispersionError(format!(
                    "{outside:.1e} of the normal's probability falls outside what the key accepts \
                     (at most {MAX_PROBABILITY_OUTSIDE_RULE:e}), e.g. {why}; truncate it with \
                     `min` and `max`"
                )));
            }
        }
        Spread::Normal { .. } => {}
    }
    Ok(spread)
}

/// Whether the scenario accepts `value` at `key` (why not, if it does not).
pub type Accepts<'a> = &'a dyn Fn(&KeyPath, f64) -> Result<(), String>;

/// Where, between `inside` (accepted) and `outside` (refused), the rule's edge lies.
fn rule_edge(accepted: impl Fn(f64) -> bool, mut inside: f64, mut outside: f64) -> f64 {
    for _ in 0..60 {
        let middle = 0.5 * (inside + outside);
        if middle == inside || middle == outside {
            break;
        }
        if accepted(middle) {
            inside = middle;
        } else {
            outside = middle;
        }
    }
    inside
}

fn number(table: &toml::Table, name: &str) -> Result<Option<f64>, DispersionError> {
    match table.get(name) {
        None => Ok(None),
        Some(toml::Value::Float(f)) => Ok(Some(*f)),
        Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
        Some(other) => Err(DispersionError(format!("`{name}` must be a number, not {}", other.type_str()))),
    }
}

fn only(table: &toml::Table, allowed: &[&str]) -> Result<(), DispersionError> {
    match table.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(DispersionError(format!("unknown field `{k}` (allowed: {})", allowed.join(", ")))),
        None => Ok(()),
    }
}

/// The nominal value of `key` in the scenario (after its overrides), which must be a number.
fn nominal(key: &str, scenario: &Scenario) -> Result<f64, DispersionError> {
    let path = KeyPath::parse(key)?;
    if matches!(path.section(), Some("scenario" | "events" | "dispersions")) {
        return Err("this section cannot be dispersed".into());
    }
    let raw = crate::raw_value(scenario, &path)
        .ok_or_else(|| DispersionError(format!("`{key}` is not a key of the scenario")))?;
    match raw {
        toml::Value::Float(f) => Ok(f),
        toml::Value::Integer(i) => Ok(i as f64),
        other => Err(DispersionError(format!("`{key}` is a {}, not a number", other.type_str()))),
    }
}

fn leaf(key: &str, spec: &toml::Table, scenario: &Scenario) -> Result<Spread, DispersionError> {
    let nominal = nominal(key, scenario)?;
    if spec.len() != 1 {
        return Err("give exactly one of `normal` or `uniform`".into());
    }
    if let Some(normal) = spec.get("normal") {
        let t = normal.as_table().ok_or("`normal` must be a table { mean, sigma, min, max }")?;
        only(t, &["mean", "sigma", "min", "max"])?;
        let sigma = number(t, "sigma")?.ok_or("`normal` needs `sigma`")?;
        if !(sigma >= 0.0 && sigma.is_finite()) {
            return Err(DispersionError(format!("sigma = {sigma}: must be a finite number >= 0")));
        }
        let mean = number(t, "mean")?.unwrap_or(nominal);
        let (min, max) = (number(t, "min")?, number(t, "max")?);
        for (name, value) in [("mean", Some(mean)), ("min", min), ("max", max)] {
            if let Some(v) = value.filter(|v| !v.is_finite()) {
                return Err(DispersionError(format!("{name} = {v}: must be a finite number")));
            }
        }
        if let (Some(lo), Some(hi)) = (min, max)
            && lo >= hi
        {
            return Err(DispersionError(format!("min = {lo} must be below max = {hi}")));
        }
        if sigma > 0.0 {
            let (lo, hi) = truncation_cdf(mean, sigma, min, max);
            if hi - lo < MIN_TRUNCATED_PROBABILITY {
                return Err(DispersionError(format!(
                    "the truncation [{}, {}] keeps {:.1e} of the distribution's probability (at least {MIN_TRUNCATED_PROBABILITY:e} is needed)",
                    min.map_or("-inf".into(), |v| v.to_string()),
                    max.map_or("inf".into(), |v| v.to_string()),
                    hi - lo
                )));
            }
        }
        return Ok(Spread::Normal { mean, sigma, min, max });
    }
    let uniform =
        spec.get("uniform").and_then(|u| u.as_table()).ok_or("`uniform` must be a table { min, max }")?;
    only(uniform, &["min", "max"])?;
    let min = number(uniform, "min")?.ok_or("`uniform` needs `min`")?;
    let max = number(uniform, "max")?.ok_or("`uniform` needs `max`")?;
    if min >= max || !min.is_finite() || !max.is_finite() {
        return Err(DispersionError(format!("min = {min} must be below max = {max}")));
    }
    if !(max - min).is_finite() {
        return Err(DispersionError(format!("the width max - min = {} is not a finite number", max - min)));
    }
    Ok(Spread::Uniform { min, max })
}

fn collect_jets(
    jets: &toml::Table,
    scenario: &Scenario,
    out: &mut Dispersions,
    problems: &mut Vec<(String, String)>,
) {
    let max_time_s = descent_core::integrate::seconds(scenario.config.end.max_time_ns);
    for (name, value) in jets {
        let key = format!("jets.{name}");
        let result = (|| -> Result<(JetId, JetRisk), DispersionError> {
            let jet = JetId::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = JetId::ALL.iter().map(|j| j.name()).collect();
                format!("unknown jet `{name}` (jets: {})", names.join(", "))
            })?;
            let t = value.as_table().ok_or("must be a table { fail_off, stuck_on, from_s, to_s }")?;
            only(t, &["fail_off", "stuck_on", "from_s", "to_s"])?;
            let risk = JetRisk {
                fail_off: number(t, "fail_off")?.unwrap_or(0.0),
                stuck_on: number(t, "stuck_on")?.unwrap_or(0.0),
                from_s: number(t, "from_s")?.unwrap_or(0.0),
                to_s: number(t, "to_s")?.unwrap_or(max_time_s),
            };
            let probability = |p: f64| (0.0..=1.0).contains(&p);
            if !probability(risk.fail_off)
                || !probability(risk.stuck_on)
                || risk.fail_off + risk.stuck_on > 1.0
            {
                return Err("fail_off and stuck_on are probabilities in [0, 1] with a sum <= 1".into());
            }
            // A window past the time limit is allowed: a failure after the flight ends does nothing.
            if !(0.0 <= risk.from_s && risk.from_s <= risk.to_s && risk.to_s.is_finite()) {
                return Err("the window needs 0 <= from_s <= to_s".into());
            }
            Ok((jet, risk))
        })();
        match result {
            Ok((jet, risk)) => {
                out.jets.insert(jet, risk);
            }
            Err(message) => problems.push(problem(&key, message.0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario_with(dispersions: &str) -> Result<Scenario, ScenarioError> {
        let text = format!(
            "{}\n[dispersions]\n{dispersions}\n",
            crate::builtin::scenario("bakry2022").unwrap().text
        );
        let source = super::super::Source { origin: super::super::Origin::Builtin("bakry2022"), text };
        crate::from_source(source, &[])
    }

    fn parse(dispersions: &str) -> Result<Dispersions, DispersionError> {
        let scenario = scenario_with(dispersions).map_err(|e| e.to_string())?;
        Dispersions::parse(&scenario).map_err(|e| DispersionError(e.to_string()))
    }

    /// A key with a default that the file leaves out still has a nominal value to spread
    /// around; the entry's mode keys are dispersible where the mode reads them.
    #[test]
    fn keys_left_at_their_default_can_be_dispersed() {
        let spec = "entry.nutation_fraction = { uniform = { min = 0.0, max = 1.0 } }\n\
                    entry.mode_phase_rad = { normal = { sigma = 0.5 } }";
        let text = crate::builtin::scenario("bakry2022")
            .unwrap()
            .text
            .replace("[entry]\n", "[entry]\nattitude_mode = \"mixed\"\n");
        assert!(text.contains("attitude_mode = \"mixed\""));
        let text = format!("{text}\n[dispersions]\n{spec}\n");
        let source = super::super::Source { origin: super::super::Origin::Builtin("bakry2022"), text };
        let d = Dispersions::parse(&crate::from_source(source, &[]).unwrap()).unwrap();
        assert_eq!(d.keys["entry.nutation_fraction"], Spread::Uniform { min: 0.0, max: 1.0 });
        assert_eq!(
            d.keys["entry.mode_phase_rad"],
            Spread::Normal { mean: 0.0, sigma: 0.5, min: None, max: None }
        );
        // Where the mode does not read them, a draw of theirs is refused at load.
        let refused = scenario_with(spec).expect_err("the precession entry reads no fraction");
        assert!(refused.to_string().contains("attitude_mode = \"mixed\""), "{refused}");
    }

    #[test]
    fn nested_and_dotted_keys_are_read() {
        let d = parse(
            "asymmetry.dy = { normal = { sigma = 0.01 } }\n\"entry.velocity_m_s\" = { uniform = { min = 3400, max = 3600 } }\njets.\"roll-\" = { fail_off = 0.5, from_s = 10, to_s = 20 }",
        )
        .unwrap();
        assert_eq!(d.keys["asymmetry.dy"], Spread::Normal { mean: 0.05, sigma: 0.01, min: None, max: None });
        assert_eq!(d.keys["entry.velocity_m_s"], Spread::Uniform { min: 3400.0, max: 3600.0 });
        assert_eq!(d.jets[&JetId::RollMinus].fail_off, 0.5);
    }

    #[test]
    fn bad_specs_are_refused_naming_the_key() {
        for (spec, expected) in [
            ("asymmetry.dq = { normal = { sigma = 0.01 } }", "dispersions.asymmetry.dq"),
            ("asymmetry.dy = { normal = { sigma = -1 } }", "sigma = -1"),
            ("asymmetry.dy = { normal = { sigma = 1 }, uniform = { min = 0, max = 1 } }", "exactly one"),
            ("asymmetry.dy = { uniform = { min = 1, max = 0 } }", "below max"),
            ("integrator.method = { uniform = { min = 1, max = 2 } }", "not a number"),
            ("asymmetry.dy = { normal = { sigma = 0.1, spread = 2 } }", "unknown field `spread`"),
            ("jets.roll = { fail_off = 0.1 }", "unknown jet `roll`"),
            ("jets.\"roll+\" = { fail_off = 1.5 }", "probabilities"),
            ("asymmetry.dy = 0.3", "must be a distribution"),
        ] {
            let error = parse(spec).unwrap_err();
            assert!(error.0.contains(expected), "{spec}: {error}");
        }
    }

    #[test]
    fn spreads_that_draw_values_their_key_refuses_are_refused_at_load() {
        for (spec, expected) in [
            ("end.max_time_s = { uniform = { min = -1, max = 0 } }", "goes outside what the key accepts: -1"),
            ("vehicle.mass_kg = { uniform = { min = -10, max = 10 } }", "-10: must be > 0"),
            ("integrator.step_s = { uniform = { min = 0, max = 1e-9 } }", "0: must be >= 1e-9"),
            ("entry.alpha_rad = { uniform = { min = 3, max = 4 } }", "4: must be within [0, π]"),
            ("vehicle.mass_kg = { normal = { sigma = 2000.0 } }", "truncate it"),
            ("vehicle.mass_kg = { normal = { mean = -5.0, sigma = 1.0, min = -6.0 } }", "the mean -5"),
        ] {
            let error = parse(spec).unwrap_err();
            assert!(error.0.contains(expected), "{spec}: {error}");
        }
        // Inside the rule, or outside it with less than 1e-6 of the probability: accepted.
        let mass = nominal("vehicle.mass_kg", &scenario_with("").unwrap()).unwrap();
        for spec in [
            "entry.velocity_m_s = { normal = { sigma = 20.0 } }".to_string(),
            "vehicle.mass_kg = { normal = { sigma = 2000.0, min = 1.0 } }".to_string(),
            "entry.alpha_rad = { uniform = { min = 0, max = 3.14 } }".to_string(),
            // 4.9 σ from zero: 4.8e-7 of the probability is at masses <= 0.
            format!("vehicle.mass_kg = {{ normal = {{ sigma = {} }} }}", mass / 4.9),
        ] {
            assert!(parse(&spec).is_ok(), "{spec}: {:?}", parse(&spec).err());
        }
        // 4.7 σ: 1.3e-6 falls outside.
        let spec = format!("vehicle.mass_kg = {{ normal = {{ sigma = {} }} }}", mass / 4.7);
        assert!(parse(&spec).unwrap_err().0.contains("1.3e-6"), "{spec}");
    }

    #[test]
    fn draws_depend_on_the_master_seed_and_index_only() {
        let d = parse(
            "asymmetry.dy = { normal = { sigma = 0.01 } }\nasymmetry.dz = { uniform = { min = 0, max = 1 } }",
        )
        .unwrap();
        assert_eq!(d.draw(7, 3).unwrap(), d.draw(7, 3).unwrap());
        assert_ne!(d.draw(7, 3).unwrap().values, d.draw(7, 4).unwrap().values);
        assert_ne!(d.draw(7, 3).unwrap().values, d.draw(8, 3).unwrap().values);
        let mean: f64 = (0..2000).map(|i| d.draw(1, i).unwrap().values[0].1).sum::<f64>() / 2000.0;
        assert!((mean - 0.05).abs() < 0.001, "{mean}");
    }

    #[test]
    fn truncation_holds_and_an_empty_one_is_an_error() {
        let d = parse("asymmetry.dy = { normal = { sigma = 0.01, min = 0.05, max = 0.052 } }").unwrap();
        for i in 0..200 {
            let value = d.draw(1, i).unwrap().values[0].1;
            assert!((0.05..=0.052).contains(&value));
        }
        let empty = parse("asymmetry.dy = { normal = { mean = 0, sigma = 0.001, min = 1, max = 2 } }");
        assert!(empty.unwrap_err().0.contains("keeps"), "a truncation with no probability is a load error");
        // 3.4e-6 of the probability: too little for rejection, drawn from the inverse CDF.
        let narrow =
            parse("asymmetry.dy = { normal = { mean = 0, sigma = 1, min = 4.5, max = 5 } }").unwrap();
        for i in 0..50 {
            let value = narrow.draw(3, i).unwrap().values[0].1;
            assert!((4.5..=5.0).contains(&value), "{value}");
        }
    }

    #[test]
    fn dispersed_values_reach_the_simulation() {
        let scenario = scenario_with(
            "asymmetry.dy = { normal = { sigma = 0.01 } }\nentry.alpha_rad = { uniform = { min = 0.2, max = 0.4 } }\njets.\"transverse+\" = { stuck_on = 1.0, from_s = 5, to_s = 6 }",
        )
        .unwrap();
        let d = Dispersions::parse(&scenario).unwrap();
        let draw = d.draw(42, 17).unwrap();
        let run = draw.apply(&scenario).unwrap();
        let value = |key: &str| draw.values.iter().find(|(k, _)| k == key).unwrap().1;
        let sim = descent_core::sim::AnySim::new(run);
        assert_eq!(sim.physics().model.aero.dy, value("asymmetry.dy"));
        assert_eq!(sim.state().alpha_rad, value("entry.alpha_rad"));
        let stuck =
            sim.config().events.iter().find(|e| e.action == EventAction::StuckOn(JetId::TransversePlus));
        let at_s = descent_core::integrate::seconds(stuck.expect("the failure is an event").at_ns);
        assert!((5.0..=6.0).contains(&at_s));
    }
}
