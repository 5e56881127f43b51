//! The controllers on the rapier plant: the seed GESO against the baseline under the S1 model
//! error, its known failure when traction runs out (docs/model.md G.3), and seed-001 regulation through the
//! servo (docs/model.md E). The two-level GESO of docs/model.md I has its own file, `tests/two_level_geso.rs`.

mod common;

use common::{correlation, peak, pose_error_norm, rms, run};
use skidpad::control::{Geso, KanayamaGains};
use skidpad::robot::DiffDriveModel;
use skidpad::scenario::{self, RobotConfig};
use skidpad::sim::{Row, Sim};

/// The claims of `ellipse_model_error` about a seed-GESO run against the baseline run: RMS error
/// over t ≥ 5 s at most 2 mm (1.4 mm measured) against the baseline's at least 50 mm (102 mm
/// measured), and f̂ correlated with the true f (D8) at ≥ 0.75 per channel over t > 1 s.
fn model_error_claims(geso: &[Row], baseline: &[Row]) -> Result<(), String> {
    let e_geso = rms(geso, 5.0, 25.0, |r| r.e_pos);
    let e_base = rms(baseline, 5.0, 25.0, |r| r.e_pos);
    if e_geso > 0.002 {
        return Err(format!("GESO RMS error {e_geso} m"));
    }
    if e_base < 0.05 {
        return Err(format!("baseline {e_base} m is under 5 cm"));
    }
    let late: Vec<&Row> = geso.iter().filter(|r| r.t > 1.0).collect();
    for channel in 0..2 {
        let truth: Vec<f64> = late
            .iter()
            .map(|r| r.disturbance.unwrap()[channel])
            .collect();
        let estimate: Vec<f64> = late
            .iter()
            .map(|r| r.disturbance_estimate.unwrap()[channel])
            .collect();
        let c = correlation(&truth, &estimate);
        if c.is_nan() || c < 0.75 {
            return Err(format!("channel {channel}: correlation {c}"));
        }
    }
    Ok(())
}

/// `ellipse_model_error` with a seed GESO of the caller's making.
fn run_geso_variant(mutate: impl FnOnce(Geso) -> Geso) -> Vec<Row> {
    let s = scenario::load("ellipse_model_error", &[]).unwrap();
    let RobotConfig::DiffDrive(robot) = &s.robot else {
        unreachable!("ellipse_ice drives the diff-drive robot")
    };
    let model = DiffDriveModel::nominal(robot);
    let mut rows = Vec::new();
    Sim::with_controller(&s, |measured| {
        let geso = Geso::new(
            model,
            KanayamaGains([1.0, 1.0, 2.0]),
            [20.0, 20.0],
            100.0,
            measured,
        );
        Box::new(mutate(geso))
    })
    .run(|r| rows.push(*r))
    .ok();
    rows
}

#[test]
fn with_a_model_error_the_seed_geso_beats_the_baseline_and_estimates_it() {
    let geso = run("ellipse_model_error", &SEED_GESO);
    let baseline = run("ellipse_model_error", &["controller.kind=computed_torque"]);
    model_error_claims(&geso, &baseline).unwrap();
    // The cause is the model error: without it the baseline is within millimetres too.
    let exact = run(
        "ellipse_model_error",
        &[
            "controller.kind=computed_torque",
            "disturbance.model_error=false",
        ],
    );
    let e = rms(&exact, 5.0, 25.0, |r| r.e_pos);
    assert!(e < 0.01, "baseline without the model error: {e} m");
}

/// The seed's GESO: the dynamic level only (docs/model.md A.8).
const SEED_GESO: [&str; 2] = [
    "controller.kinematic_level=false",
    "controller.traction_rule=false",
];

/// A test of the test: the same claims fail for a GESO with K_d's sign flipped, or with f̂ held
/// at 0 (L2 = 0).
#[test]
fn the_model_error_claims_catch_a_broken_geso() {
    let baseline = run("ellipse_model_error", &["controller.kind=computed_torque"]);
    let flipped = run_geso_variant(|g| {
        let kd = g.kd();
        g.with_kd(-kd)
    });
    assert!(
        model_error_claims(&flipped, &baseline).is_err(),
        "a flipped K_d must lose"
    );
    let blind = run_geso_variant(|g| g.with_observer_gains(200.0, 0.0));
    assert!(
        blind
            .iter()
            .all(|r| r.disturbance_estimate.unwrap() == [0.0, 0.0])
    );
    assert!(
        model_error_claims(&blind, &baseline).is_err(),
        "f̂ held at 0 must lose"
    );
    // And the unmutated variant built the same way passes, so the harness is not the cause.
    let intact = run_geso_variant(|g| g);
    model_error_claims(&intact, &baseline).unwrap();
}

/// Times at which the reference point leaves the ice rectangle (−3, 4.5)–(3, 7.5).
fn ice_exits(rows: &[Row]) -> Vec<f64> {
    let on_ice = |r: &Row| r.pose[0].abs() <= 3.0 && (4.5..=7.5).contains(&r.pose[1]);
    rows.windows(2)
        .filter(|w| on_ice(&w[0]) && !on_ice(&w[1]))
        .map(|w| w[1].t)
        .collect()
}

#[test]
fn when_traction_runs_out_the_baseline_recovers_and_the_geso_winds_up() {
    // 26 s: the last ice crossing ends near 18 s, and recovery takes about 4 s.
    let baseline = run(
        "ellipse_ice_skid",
        &["controller.kind=computed_torque", "duration=26"],
    );
    let exits = ice_exits(&baseline);
    assert!(!exits.is_empty(), "the path crosses the ice");
    for exit in exits {
        let recovered = baseline
            .iter()
            .find(|r| r.t > exit && r.e_pos < 0.01)
            .map(|r| r.t - exit);
        assert!(
            recovered.is_some_and(|dt| dt <= 6.0),
            "baseline not back below 1 cm within 6 s of leaving the ice at {exit} s: {recovered:?}"
        );
    }
    // docs/model.md G.3: the seed GESO cannot tell a spinning wheel from a disturbance.
    let geso = run("ellipse_ice_skid", &SEED_GESO);
    let lost = rms(&geso, 5.0, 25.0, |r| r.e_pos);
    assert!(lost > 1.0, "the GESO is lost: RMS error {lost} m");
    let spin = peak(&geso, |r| r.slips[0].unwrap().max(r.slips[1].unwrap()));
    assert!(spin > 60.0, "its wheels spin: peak slip {spin} rad/s");
}

/// Last time ‖q̃‖ exceeds `radius`.
fn last_outside(rows: &[Row], radius: f64) -> f64 {
    rows.iter()
        .rev()
        .find(|r| pose_error_norm(r) > radius)
        .map_or(0.0, |r| r.t)
}

#[test]
fn ssmr_on_rapier_with_gamma_8() {
    let rows = run("ssmr_rapier_gamma8", &[]);
    let last = rows.last().unwrap();
    assert!((last.t - 25.0).abs() < 1e-9);
    assert!(
        pose_error_norm(last) <= 0.03,
        "‖q̃(25 s)‖ = {}",
        pose_error_norm(last)
    );
    let settled = last_outside(&rows, 0.1);
    assert!(settled <= 11.0, "inside 0.1 for good only from {settled} s");
    let lateral = peak(&rows, |r| r.v_lat);
    assert!(lateral <= 0.6, "peak |v_lat| = {lateral}");
    // What the plant reached, not what the scaling commanded: inside the 8.83 m/s² of (B10)
    // (8.2 measured) with the exact sensing this scenario keeps; with the encoders' rim speed the
    // cascade overshoots it (10.0 measured), which is why it keeps exact sensing.
    let reached = peak(&rows, |r| r.v * r.omega);
    assert!(reached <= 8.83, "reached |v_x ω| = {reached}");
    let onboard = run("ssmr_rapier_gamma8", &["sensors.kind=onboard"]);
    let reached = peak(&onboard, |r| r.v * r.omega);
    assert!(
        reached > 8.83,
        "with onboard sensing the reached |v_x ω| = {reached}"
    );
    let torque = peak(&rows, |r| {
        r.torque.unwrap()[0].abs().max(r.torque.unwrap()[1].abs())
    });
    assert!(
        torque < 0.5,
        "a side torque reached the limit: {torque} N m"
    );
}

#[test]
fn ssmr_on_rapier_with_gamma_40_skids_more() {
    let slow = run("ssmr_rapier_gamma8", &[]);
    let fast = run("ssmr_rapier_gamma40", &[]);
    let last = fast.last().unwrap();
    assert!(
        pose_error_norm(last) <= 0.03,
        "‖q̃(25 s)‖ = {}",
        pose_error_norm(last)
    );
    let lateral = peak(&fast, |r| r.v_lat);
    assert!(lateral >= 0.7, "peak |v_lat| = {lateral}");
    let reached = peak(&fast, |r| r.v * r.omega);
    assert!(
        reached >= 11.0,
        "reached |v_x ω| = {reached}, above B10's 8.83"
    );
    let ratio = lateral / peak(&slow, |r| r.v_lat);
    assert!(ratio >= 1.6, "peak |v_lat| ratio Γ = 40 / Γ = 8: {ratio}");
}

/// Negative control: without the rate limiter of (E2), Γ = 8 does not converge.
#[test]
fn without_the_rate_limiter_gamma_8_does_not_converge() {
    let rows = run("ssmr_rapier_gamma8", &["servo.rate_limiter=false"]);
    let e = pose_error_norm(rows.last().unwrap());
    assert!(e > 1.0, "‖q̃(25 s)‖ = {e}");
}

/// The servo lets the velocity-level Kanayama law drive the diff-drive robot on this plant.
#[test]
fn kanayama_drives_the_diff_drive_robot_through_the_servo() {
    let rows = run(
        "ellipse_ice",
        &[
            "controller.kind=kanayama",
            "terrain.patches=[]",
            "disturbance.model_error=false",
        ],
    );
    let e = rms(&rows, 10.0, 20.0, |r| r.e_pos);
    assert!(e < 0.015, "RMS error {e} m (4.9 mm measured)");
}

/// The side torques of the skid-steer robot on this plant count towards saturation: none with
/// the rate limiter, plenty without it.
#[test]
fn skid_steer_saturation_is_reported_on_the_torque_plant() {
    let saturation = |overrides: &[&str]| {
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let s = scenario::load("ssmr_rapier_gamma8", &overrides).unwrap();
        let mut summary = skidpad::sim::Summary::for_scenario(&s);
        Sim::new(&s).run(|r| summary.add(r)).unwrap();
        summary
            .saturation_percent()
            .expect("torques drive this plant")
    };
    assert_eq!(saturation(&[]), 0.0);
    assert!(saturation(&["servo.rate_limiter=false"]) > 5.0);
    let ideal = scenario::load("seed001_gamma8", &[]).unwrap();
    assert_eq!(
        skidpad::sim::Summary::for_scenario(&ideal).saturation_percent(),
        None
    );
}
