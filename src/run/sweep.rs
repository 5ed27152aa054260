//! `descent sweep`: a grid over one or two scenario keys (`--set-range KEY=START:STOP:COUNT`,
//! `log:START:STOP:COUNT`, or a list `a,b,c`), flown in parallel, with an outcome table.

use std::fmt::Write as _;
use std::io::Write as _;

use anyhow::Context;
use rayon::prelude::*;

use super::{Failure, Outcome, interrupt, say};
use crate::record::shortest;
use crate::scenario::{KeyPath, Override, Scenario, doc};
use crate::sim::Summary;

/// One swept key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Range {
    pub key: KeyPath,
    pub values: Vec<toml::Value>,
}

impl std::str::FromStr for Range {
    type Err = String;
    /// `KEY=START:STOP:COUNT`, `KEY=log:START:STOP:COUNT` or `KEY=a,b,c`.
    fn from_str(text: &str) -> Result<Self, String> {
        let (key, spec) =
            text.split_once('=').ok_or_else(|| format!("`{text}`: expected KEY=START:STOP:COUNT"))?;
        let key = KeyPath::parse(key.trim())?;
        let spec = spec.trim();
        let (log, grid) = match spec.strip_prefix("log:") {
            Some(rest) => (true, rest),
            None => (false, spec),
        };
        let parts: Vec<&str> = grid.split(':').collect();
        let values = if parts.len() == 3 {
            let number =
                |s: &str| s.trim().parse::<f64>().map_err(|_| format!("`{text}`: `{s}` is not a number"));
            let (start, stop) = (number(parts[0])?, number(parts[1])?);
            let count: usize =
                parts[2].trim().parse().map_err(|_| format!("`{text}`: COUNT must be a whole number"))?;
            if count == 0 || count > 10_000 {
                return Err(format!("`{text}`: COUNT must be 1 to 10000"));
            }
            if log && (start <= 0.0 || stop <= 0.0) {
                return Err(format!("`{text}`: a logarithmic range needs START, STOP > 0"));
            }
            (0..count)
                .map(|i| {
                    let f = if count == 1 { 0.0 } else { i as f64 / (count - 1) as f64 };
                    let v = match (i, log) {
                        // The ends exactly as given (exp(ln x) need not be x).
                        (0, _) => start,
                        (i, _) if i + 1 == count => stop,
                        (_, true) => start * (stop / start).powf(f),
                        (_, false) => start + f * (stop - start),
                    };
                    toml::Value::Float(v)
                })
                .collect()
        } else if !log && parts.len() == 1 {
            spec.split(',').map(|v| doc::parse_value(v.trim())).collect()
        } else {
            return Err(format!("`{text}`: expected START:STOP:COUNT, log:START:STOP:COUNT or a list a,b,c"));
        };
        Ok(Range { key, values })
    }
}

struct Point {
    values: Vec<toml::Value>,
    outcome: Result<Summary, String>,
}

pub fn run(
    base: Scenario,
    ranges: &[Range],
    csv: Option<&std::path::Path>,
    jobs: Option<usize>,
) -> Result<Outcome, Failure> {
    if ranges.is_empty() || ranges.len() > 2 {
        return Err(Failure::setup(anyhow::anyhow!("give one or two --set-range KEY=SPEC")));
    }
    // Every grid point must make a valid scenario: check them all before flying any.
    let grid: Vec<Vec<toml::Value>> = match ranges {
        [a] => a.values.iter().map(|v| vec![v.clone()]).collect(),
        [a, b] => {
            a.values.iter().flat_map(|x| b.values.iter().map(move |y| vec![x.clone(), y.clone()])).collect()
        }
        _ => Vec::new(),
    };
    let scenarios: Vec<Scenario> = grid
        .iter()
        .map(|values| {
            let overrides: Vec<Override> = ranges
                .iter()
                .zip(values)
                .map(|(r, v)| Override {
                    path: r.key.clone(),
                    value: v.clone(),
                    text: format!("{}={v}", r.key),
                })
                .collect();
            base.with_overrides(&overrides).map_err(Failure::setup)
        })
        .collect::<Result<_, _>>()?;
    let mut out = match csv {
        Some(path) => Some(open_csv(path, ranges).map_err(Failure::setup)?),
        None => None,
    };
    interrupt::install();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| Failure::setup(anyhow::anyhow!("cannot start the worker threads: {e}")))?;
    let points: Vec<Point> = pool.install(|| {
        grid.par_iter()
            .zip(scenarios)
            .filter_map(|(values, scenario)| {
                if interrupt::requested() {
                    return None;
                }
                let summary = super::campaign::fly(scenario, &mut ());
                if summary.end_reason == "interrupted" {
                    return None;
                }
                let outcome = match &summary.error {
                    Some(e) => Err(e.clone()),
                    None => Ok(summary),
                };
                Some(Point { values: values.clone(), outcome })
            })
            .collect()
    });
    if let Some(out) = &mut out {
        for p in &points {
            write_row(out, p).map_err(Failure::running)?;
        }
        out.flush().context("writing the CSV").map_err(Failure::running)?;
    }
    super::print(&table(&base, ranges, &points))?;
    if interrupt::requested() {
        say(&format!("interrupted: {} of {} grid points flown", points.len(), grid.len()));
        return Ok(Outcome::Interrupted);
    }
    Ok(Outcome::Done)
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => shortest(*f),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

const COLUMNS: [&str; 9] = [
    "end_reason",
    "criteria_met",
    "alpha_end_rad",
    "omega_x_end_rad_s",
    "alpha_settle_s",
    "omega_x_settle_s",
    "propellant_kg",
    "steps",
    "rhs_evaluations",
];

fn open_csv(path: &std::path::Path, ranges: &[Range]) -> anyhow::Result<std::io::BufWriter<std::fs::File>> {
    let mut out = crate::record::create_file(path)
        .with_context(|| format!("cannot write CSV to {}", path.display()))?;
    let mut header: Vec<String> = ranges.iter().map(|r| r.key.to_string()).collect();
    header.extend(COLUMNS.iter().map(|s| s.to_string()));
    header.push("error".into());
    writeln!(out, "{}", header.join(","))?;
    Ok(out)
}

fn write_row(out: &mut impl std::io::Write, p: &Point) -> anyhow::Result<()> {
    let opt = |v: Option<f64>| v.map_or(String::new(), shortest);
    let mut fields: Vec<String> = p.values.iter().map(value_text).collect();
    match &p.outcome {
        Ok(s) => fields.extend([
            s.end_reason.clone(),
            s.criteria_met.to_string(),
            shortest(s.alpha_end_rad),
            shortest(s.omega_x_end_rad_s),
            opt(s.alpha_settle_s),
            opt(s.omega_x_settle_s),
            shortest(s.propellant_kg),
            s.steps.to_string(),
            s.rhs_evaluations.to_string(),
            String::new(),
        ]),
        Err(e) => {
            fields.push("failed".into());
            fields.push("false".into());
            fields.extend(std::iter::repeat_n(String::new(), COLUMNS.len() - 2));
            fields.push(format!("\"{}\"", e.replace('"', "'")));
        }
    }
    writeln!(out, "{}", fields.join(","))?;
    Ok(())
}

fn table(base: &Scenario, ranges: &[Range], points: &[Point]) -> String {
    let mut out = String::new();
    let keys: Vec<String> = ranges.iter().map(|r| r.key.to_string()).collect();
    let _ = writeln!(out, "sweep of {} over {}: {} points", base.name, keys.join(" x "), points.len());
    let mut header = keys.iter().map(|k| format!("{k:>22}")).collect::<Vec<_>>().join(" ");
    header += &format!(
        " {:>11} {:>5} {:>11} {:>11} {:>9} {:>9} {:>10} {:>10}",
        "end", "met", "|alpha|", "|omega_x|", "a settle", "w settle", "prop kg", "rhs evals"
    );
    let _ = writeln!(out, "{header}");
    for p in points {
        let mut line =
            p.values.iter().map(|v| format!("{:>22}", value_text(v))).collect::<Vec<_>>().join(" ");
        match &p.outcome {
            Ok(s) => {
                let t = |v: Option<f64>| v.map_or("-".to_string(), |t| format!("{t:.2}"));
                line += &format!(
                    " {:>11} {:>5} {:>11.4e} {:>11.4e} {:>9} {:>9} {:>10.5} {:>10}",
                    s.end_reason,
                    if s.criteria_met { "yes" } else { "no" },
                    s.alpha_end_rad.abs(),
                    s.omega_x_end_rad_s.abs(),
                    t(s.alpha_settle_s),
                    t(s.omega_x_settle_s),
                    s.propellant_kg,
                    s.rhs_evaluations
                );
            }
            Err(e) => line += &format!(" FAILED: {e}"),
        }
        let _ = writeln!(out, "{line}");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_linear_log_and_lists() {
        let r: Range = "control.a_alpha=1:4:4".parse().unwrap();
        assert_eq!(r.values, [1.0, 2.0, 3.0, 4.0].map(toml::Value::Float).to_vec());
        let r: Range = "integrator.step_s=log:1e-4:1e-2:3".parse().unwrap();
        let v: Vec<f64> = r.values.iter().map(|v| v.as_float().unwrap()).collect();
        assert!((v[1] - 1e-3).abs() < 1e-15 && (v[0] - 1e-4).abs() < 1e-18);
        let r: Range = "integrator.method=fixed,variable".parse().unwrap();
        assert_eq!(r.values, vec![toml::Value::from("fixed"), toml::Value::from("variable")]);
        for bad in ["x", "a.b=1:2", "a.b=1:2:0", "a.b=log:0:1:3", "a.b=1:x:3"] {
            assert!(bad.parse::<Range>().is_err(), "{bad}");
        }
    }
}
