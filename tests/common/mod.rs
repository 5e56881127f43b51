//! Helpers shared by the integration tests: run a scenario, then measure its rows.

#![allow(dead_code)] // each test binary uses its own subset of these helpers

pub mod golden;

use skidpad::scenario;
use skidpad::sim::{Row, Sim};

/// Runs the `skidpad` binary with `args` to its end.
pub fn skidpad(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs a built-in scenario with overrides and returns every row; panics on divergence.
pub fn run(name: &str, overrides: &[&str]) -> Vec<Row> {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scenario = scenario::load(name, &overrides).expect("the scenario is valid");
    let mut rows = Vec::new();
    Sim::new(&scenario)
        .run(|row| rows.push(*row))
        .unwrap_or_else(|d| panic!("{name} {overrides:?}: {d}"));
    rows
}

/// RMS of `f(row)` over rows with `t` in [from, to].
pub fn rms(rows: &[Row], from: f64, to: f64, f: impl Fn(&Row) -> f64) -> f64 {
    let values: Vec<f64> = rows
        .iter()
        .filter(|r| r.t >= from - 1e-9 && r.t <= to + 1e-9)
        .map(f)
        .collect();
    assert!(!values.is_empty(), "no rows in [{from}, {to}]");
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

/// Largest |f(row)| over all rows.
pub fn peak(rows: &[Row], f: impl Fn(&Row) -> f64) -> f64 {
    rows.iter().map(|r| f(r).abs()).fold(0.0, f64::max)
}

/// ‖q̃‖ = |(x − x_r, y − y_r, θ − θ_r)| of a row.
pub fn pose_error_norm(row: &Row) -> f64 {
    row.error.iter().map(|e| e * e).sum::<f64>().sqrt()
}

/// Largest distance of the ICR (B2) from the reference point over rows after `t` [m].
pub fn icr_reach_after(rows: &[Row], t: f64) -> f64 {
    rows.iter()
        .filter(|r| r.t > t)
        .filter_map(|r| r.icr)
        .map(|[x, y]| x.hypot(y))
        .fold(0.0, f64::max)
}

/// Pearson correlation of two series.
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

/// Least-squares slope of v(t) over the rows where 0.2 v0 < v < 0.9 v0.
pub fn deceleration(rows: &[Row], v0: f64) -> f64 {
    let sel: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.v > 0.2 * v0 && r.v < 0.9 * v0)
        .map(|r| (r.t, r.v))
        .collect();
    let n = sel.len() as f64;
    let (mt, mv) = (
        sel.iter().map(|p| p.0).sum::<f64>() / n,
        sel.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = sel.iter().map(|(t, v)| (t - mt) * (v - mv)).sum();
    let sxx: f64 = sel.iter().map(|(t, _)| (t - mt).powi(2)).sum();
    -sxy / sxx
}
