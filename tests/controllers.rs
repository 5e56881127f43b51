//! Closed-loop behaviour beyond docs/model.md C: the velocity-level Kanayama law and open-loop physics.

mod common;

use common::{peak, rms};
use skidpad::scenario;
use skidpad::sim::{Row, Sim};

fn run_text(text: &str) -> Vec<Row> {
    let scenario = scenario::parse("test", text, &[]).expect("valid scenario");
    let mut rows = Vec::new();
    Sim::new(&scenario)
        .run(|r| rows.push(*r))
        .expect("no divergence");
    rows
}

/// Kanayama on the skid-steering robot: a slow circle (|v ω| = 0.25 m/s², well inside the
/// friction limit) is tracked from a 0.2 m offset to millimetres.
#[test]
fn kanayama_tracks_a_slow_circle_on_the_skid_steer_robot() {
    let rows = run_text(
        r#"
        duration = 20.0
        [robot]
        kind = "skid_steer"
        [reference]
        kind = "circle"
        radius = 1.0
        rate = 0.5
        [controller]
        kind = "kanayama"
        k = [2.0, 4.0, 4.0]
        [initial]
        pose = [1.2, 0.0, 1.5707963]
        "#,
    );
    assert!(rows[0].e_pos > 0.19);
    let e = rms(&rows, 10.0, 20.0, |r| r.e_pos);
    assert!(e < 0.01, "RMS error {e} m");
}

/// Open loop on the exact diff-drive model: equal torques give a straight line with
/// x = τ t² / (r m̄) (A12).
#[test]
fn open_loop_torques_follow_newton() {
    let rows = run_text(
        r#"
        duration = 2.0
        [reference]
        kind = "line"
        [controller]
        kind = "open_loop"
        value = [5.0, 5.0]
        "#,
    );
    let last = rows.last().unwrap();
    let mbar = 32.0 + 2.0 * 0.005 / 0.15f64.powi(2);
    let expected = 5.0 * 4.0 / (0.15 * mbar);
    assert!(
        (last.pose[0] - expected).abs() < 1e-9,
        "{} vs {expected}",
        last.pose[0]
    );
    assert_eq!(peak(&rows, |r| r.pose[1]), 0.0);
    assert_eq!(peak(&rows, |r| r.v_lat), 0.0, "no skid without injection");
}
