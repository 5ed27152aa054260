//! The hand-written tight loop of the `bakry2022` descent (ideal jets, fixed-step Euler, no
//! framework, no allocation) that the engine's speed is measured against: shared by the
//! `engine` bench and the `tight_loop` example.

use descent_scenario::table::read_table;

/// The baseline: docs/model.md sections 2–6 written out inline, ending at 10 km.
pub struct TightLoop {
    altitudes_m0: f64,
    spacing_m: f64,
    ln_density: Vec<f64>,
    slope: Vec<f64>,
}

impl TightLoop {
    pub fn new() -> Self {
        let text = include_str!("../../scenarios/atmospheres/mars_gram_2010_nominal.csv");
        let mut h = Vec::new();
        let mut ln = Vec::new();
        for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
            let mut f = line.split(',');
            h.push(f.next().unwrap().parse::<f64>().unwrap());
            ln.push(f.next().unwrap().parse::<f64>().unwrap().ln());
        }
        let slope = (0..h.len() - 1).map(|i| (ln[i + 1] - ln[i]) / (h[i + 1] - h[i])).collect();
        // Sanity: the same table the engine reads.
        assert!(read_table(text).is_ok());
        Self { altitudes_m0: h[0], spacing_m: h[1] - h[0], ln_density: ln, slope }
    }

    /// Returns (steps, α at the end).
    pub fn run(&self) -> (u64, f64) {
        self.run_with_step(1e-3)
    }

    /// Returns (steps, α at the end) with Euler step `h` (s).
    pub fn run_with_step(&self, h: f64) -> (u64, f64) {
        let (r0, g0, m, s, l, ix, i) =
            (3_390_000.0, 3.86, 576.0, std::f64::consts::PI * 1.25 * 1.25, 2.0, 270.0, 221.4);
        let (cx1, mz10, eps) = (0.4, -0.0005, 4e-4);
        // m̄_A = 40·√2, θ1 = −3π/4, m̄_xA = 60·√2, θ2 = −π/4 for the paper's coefficients.
        let (m_a, theta1, m_xa, theta2) = (
            40.0 * std::f64::consts::SQRT_2,
            -3.0 * std::f64::consts::FRAC_PI_4,
            60.0 * std::f64::consts::SQRT_2,
            -std::f64::consts::FRAC_PI_4,
        );
        let (k_alpha, k_omega) = (200.0, 223.60679774997897);
        let ix_bar = ix / i;
        let (mut v, mut gamma, mut alt, mut wx, mut alpha, mut theta) =
            (3500.0_f64, -0.17_f64, 100_000.0_f64, 0.24_f64, 0.32_f64, 0.2 * std::f64::consts::PI);
        let mut steps = 0;
        let last = self.ln_density.len() - 2;
        while alt > 10_000.0 {
            let k = (((alt - self.altitudes_m0) / self.spacing_m).floor() as usize).min(last);
            let rho = (self.ln_density[k]
                + self.slope[k] * (alt - (self.altitudes_m0 + k as f64 * self.spacing_m)))
                .exp();
            let q = 0.5 * rho * v * v;
            let ratio = r0 / (r0 + alt);
            let g = g0 * ratio * ratio;
            let omega = (-mz10 * q * s * l / i).sqrt();
            let ka = 0.5 * m_a * omega;
            let kw = m_xa * omega * omega;
            let (sg, cg) = gamma.sin_cos();
            let dv = -q * s * cx1 / m - g * sg;
            let dgamma = (v / (r0 + alt) - g / v) * cg;
            let dh = v * sg;
            let dwx = -eps * kw / ix_bar * (theta + theta2).sin() - eps * k_omega * wx;
            let dalpha = -eps * ka * (theta + theta1).cos() - eps * k_alpha * alpha;
            let dtheta = (1.0 - ix_bar) * wx;
            v += h * dv;
            gamma += h * dgamma;
            alt += h * dh;
            wx += h * dwx;
            alpha += h * dalpha;
            theta += h * dtheta;
            steps += 1;
        }
        (steps, alpha)
    }
}
