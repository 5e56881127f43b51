//! docs/model.md C: the expected behaviour of the ideal plants, on the built-in scenarios.

mod common;

use common::{peak, pose_error_norm, rms, run};

/// C.1: with the S1 model error, the GESO tracks to under 1 cm RMS over [5, 20] s, at least 20×
/// better than the computed-torque baseline.
#[test]
fn c1_geso_beats_the_baseline_under_model_error() {
    let geso = run("seed000_s1", &[]);
    let baseline = run("seed000_s1", &["controller.kind=computed_torque"]);
    let e_geso = rms(&geso, 5.0, 20.0, |r| r.e_pos);
    let e_base = rms(&baseline, 5.0, 20.0, |r| r.e_pos);
    assert!(e_geso < 0.01, "GESO RMS error {e_geso} m");
    assert!(
        e_base > 20.0 * e_geso,
        "baseline {e_base} m vs GESO {e_geso} m"
    );
}

/// C.1: f̂ follows the true lumped disturbance f: over t ≥ 0.5 s its RMS error is under 15 % of
/// the RMS of f over [0, 3] s, per channel.
#[test]
fn c1_disturbance_estimate_follows_the_truth() {
    let rows = run("seed000_s1", &[]);
    for channel in 0..2 {
        let f = |r: &skidpad::sim::Row| r.disturbance.unwrap()[channel];
        let f_hat = |r: &skidpad::sim::Row| r.disturbance_estimate.unwrap()[channel];
        let scale = rms(&rows, 0.0, 3.0, f);
        let error = rms(&rows, 0.5, 20.0, |r| f_hat(r) - f(r));
        assert!(scale > 0.1, "the injection must excite channel {channel}");
        assert!(
            error < 0.15 * scale,
            "channel {channel}: {error} vs 0.15 × {scale}"
        );
    }
}

/// C.2: with the exact model (S0) both controllers converge to under 5 mm RMS over [5, 20] s.
#[test]
fn c2_both_controllers_converge_without_model_error() {
    for kind in ["geso", "computed_torque"] {
        let rows = run("seed000_s0", &[&format!("controller.kind={kind}")]);
        let e = rms(&rows, 5.0, 20.0, |r| r.e_pos);
        assert!(e < 0.005, "{kind}: RMS error {e} m");
    }
}

/// C.2: the seed gains (1, 100, 10) still converge at dt = 1 ms. Their fast (e2, e3) loop
/// asks for more than |τ| ≤ 250 N m gives, so they saturate far more often than the recommended
/// gains (docs/model.md A.7), and the error needs longer to settle.
#[test]
fn c2_seed_gains_converge_at_one_millisecond() {
    let seed = run("seed000_seed_gains", &[]);
    let e_late = rms(&seed, 10.0, 20.0, |r| r.e_pos);
    let e_early = rms(&seed, 5.0, 10.0, |r| r.e_pos);
    assert!(e_late < 0.005, "RMS error over [10, 20] s: {e_late} m");
    assert!(
        e_late < e_early / 5.0,
        "the error keeps shrinking: {e_early} → {e_late}"
    );
    let saturated = |rows: &[skidpad::sim::Row]| {
        let n = rows
            .iter()
            .filter(|r| r.torque.unwrap().iter().any(|t| t.abs() >= 250.0))
            .count();
        n as f64 / rows.len() as f64
    };
    let recommended = run("seed000_s0", &[]);
    assert!(
        saturated(&seed) > 3.0 * saturated(&recommended),
        "saturation: seed {} vs recommended {}",
        saturated(&seed),
        saturated(&recommended)
    );
}

/// Fraction of rows with |ω| > 0.05 rad/s whose x_ICR lies in (−a − 0.05, b + 0.05).
fn icr_inside_fraction(rows: &[skidpad::sim::Row], a: f64, b: f64) -> f64 {
    let turning: Vec<f64> = rows
        .iter()
        .filter(|r| r.omega.abs() > 0.05)
        .map(|r| -r.v_lat / r.omega)
        .collect();
    let inside = turning
        .iter()
        .filter(|&&x| x > -a - 0.05 && x < b + 0.05)
        .count();
    inside as f64 / turning.len() as f64
}

/// C.3: both Γ regulate to ‖q̃(10 s)‖ < 0.05. Γ = 8 respects |v_x ω| ≤ Γ and keeps the ICR
/// between the axles ≥ 93 % of the time; Γ = 40 does so < 85 % of the time, with a peak lateral
/// velocity at least 5× larger.
#[test]
fn c3_gamma_controls_the_icr() {
    let (a, b) = (0.039, 0.039);
    let slow = run("seed001_gamma8", &[]);
    let fast = run("seed001_gamma40", &[]);
    for (name, rows) in [("Γ = 8", &slow), ("Γ = 40", &fast)] {
        let last = rows.last().unwrap();
        assert!((last.t - 10.0).abs() < 1e-9);
        let e = pose_error_norm(last);
        assert!(e < 0.05, "{name}: ‖q̃(10 s)‖ = {e}");
    }
    let product = peak(&slow, |r| r.v * r.omega);
    assert!(product <= 8.0 * 1.01, "Γ = 8: max |v_x ω| = {product}");
    let inside_slow = icr_inside_fraction(&slow, a, b);
    let inside_fast = icr_inside_fraction(&fast, a, b);
    assert!(inside_slow >= 0.93, "Γ = 8: ICR inside {inside_slow}");
    assert!(inside_fast < 0.85, "Γ = 40: ICR inside {inside_fast}");
    let (lat_slow, lat_fast) = (peak(&slow, |r| r.v_lat), peak(&fast, |r| r.v_lat));
    assert!(
        lat_fast >= 5.0 * lat_slow,
        "peak |v_y|: {lat_fast} vs {lat_slow}"
    );
}
