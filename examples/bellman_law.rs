//! The paper's Bellman law as an external law of descent (protocol descent-law/1), in Rust
//! with serde_json only: the same arithmetic in the same order as the built-in law, so the
//! flight is the built-in law's to the bit.
//!
//! cargo build --release --example bellman_law
//! descent sim bakry2022 --law-exec target/release/examples/bellman_law

use std::io::{BufRead, Write};

use serde_json::{Value, json};

fn number(message: &Value, path: &[&str]) -> f64 {
    path.iter().fold(message, |value, key| &value[*key]).as_f64().unwrap_or(f64::NAN)
}

fn main() -> std::io::Result<()> {
    let stdin = std::io::stdin();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let (mut k_alpha, mut k_omega) = (f64::NAN, f64::NAN);
    for line in stdin.lock().lines() {
        let message: Value = serde_json::from_str(&line?).unwrap_or(Value::Null);
        let reply = match message["type"].as_str() {
            Some("hello") => {
                k_alpha = (number(&message, &["parameters", "a_alpha"])
                    / number(&message, &["parameters", "b_alpha"]))
                .sqrt();
                k_omega = (number(&message, &["parameters", "a_omega"])
                    / number(&message, &["parameters", "b_omega"]))
                .sqrt();
                json!({"type": "hello", "name": "bellman_law.rs", "version": env!("CARGO_PKG_VERSION")})
            }
            Some("reset") => json!({"type": "ready"}),
            Some("step") => json!({
                "type": "demand",
                "seq": message["seq"],
                "u_omega": -k_omega * number(&message, &["state", "omega_x_rad_s"]),
                "u_alpha": -k_alpha * number(&message, &["state", "alpha_rad"]),
            }),
            Some("end") => json!({"type": "bye"}),
            _ => json!({"type": "error", "message": "a message descent-law/1 does not have"}),
        };
        writeln!(out, "{reply}")?;
        out.flush()?;
    }
    Ok(())
}
