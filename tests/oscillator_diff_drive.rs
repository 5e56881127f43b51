//! The seed-001 oscillator on the seed-000 diff drive (docs/model.md B.9, `dd_park`): exactly on
//! the ideal plant, whose velocities are the commands, then through the velocity servo on rapier.

mod common;

use common::{peak, run};
use skidpad::sim::Row;

const IDEAL: &[&str] = &["plant.kind=ideal"];
const GAMMA_8: &str = "controller.gamma=8";

fn end(rows: &[Row]) -> (f64, f64) {
    let last = rows.last().unwrap();
    (last.e_pos, last.error[2].abs())
}

/// The share of steps at which a motor was at its limit.
fn saturated_share(rows: &[Row]) -> f64 {
    let limited = rows
        .iter()
        .filter(|r| r.torque_limited == Some(true))
        .count();
    limited as f64 / rows.len() as f64
}

#[test]
fn on_the_ideal_plant_the_oscillator_parks_the_diff_drive_to_micrometres() {
    let rows = run("dd_park", IDEAL);
    let (position, heading) = end(&rows);
    // Measured 5.6 µm and 0.20 mrad; the issue asks for 1 mm and 1 mrad.
    assert!(position < 2e-5, "final position error {position} m");
    assert!(heading < 5e-4, "final heading error {heading} rad");
    // The plant's own lateral acceleration never passes Γ = 1 m/s² (B34).
    let lateral = peak(&rows, |r| r.v * r.omega);
    assert!(lateral <= 1.0 + 1e-9, "max |v ω| {lateral} m/s²");
    assert!(
        lateral > 0.99,
        "the cap is reached: max |v ω| {lateral} m/s²"
    );
}

#[test]
fn on_rapier_it_parks_through_the_servo_to_a_fraction_of_a_millimetre() {
    let rows = run("dd_park", &[]);
    let (position, heading) = end(&rows);
    // Measured 0.14 mm and 0.15 mrad.
    assert!(position < 5e-4, "final position error {position} m");
    assert!(heading < 5e-4, "final heading error {heading} rad");
    // The servo overshoots the capped commands: the plant reaches about 2 Γ.
    let lateral = peak(&rows, |r| r.v * r.omega);
    assert!(lateral < 2.5, "max |v ω| {lateral} m/s²");
}

#[test]
fn a_lateral_acceleration_cap_above_the_grip_loses_the_robot_on_rapier_only() {
    // The lesson: with Γ = 8 the motors saturate, the wheels spin and the robot ends metres away.
    let rapier = run("dd_park", &[GAMMA_8]);
    let (position, _) = end(&rapier);
    // Measured 5.9 m, the motors at their limit in 94 % of the steps.
    assert!(position > 2.0, "final position error {position} m");
    assert!(
        saturated_share(&rapier) > 0.8,
        "{}",
        saturated_share(&rapier)
    );
    let capped = run("dd_park", &[]);
    assert!(
        saturated_share(&capped) < 0.05,
        "{}",
        saturated_share(&capped)
    );
    // The cause is the drive: with exact velocities, Γ = 8 parks as well as Γ = 1.
    let ideal = run("dd_park", &[IDEAL[0], GAMMA_8]);
    let (position, heading) = end(&ideal);
    assert!(
        position < 2e-5 && heading < 5e-4,
        "{position} m, {heading} rad"
    );
    assert!(
        peak(&ideal, |r| r.v * r.omega) > 2.0,
        "Γ = 8 lets the commands past 1 m/s²"
    );
}

#[test]
fn keys_lists_the_oscillator_on_the_diff_drive_with_the_diff_drive_s_servo() {
    let out = common::skidpad(&[
        "keys",
        "--robot",
        "diff_drive",
        "--plant",
        "rapier",
        "--controller",
        "oscillator",
    ]);
    assert!(out.status.success());
    let listing = String::from_utf8_lossy(&out.stdout);
    for key in [
        "controller.gamma",
        "controller.k1",
        "servo.lambda",
        "servo.a_max",
    ] {
        assert!(listing.contains(key), "{key} missing");
    }
    // The skid steer's cascade servo is not the diff drive's.
    assert!(!listing.contains("servo.outer_kp"), "{listing}");
}
