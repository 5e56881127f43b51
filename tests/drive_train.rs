//! The drive train of the rapier plant (docs/model.md H.1–H.3, H.5): the motor envelope and its lag,
//! rolling resistance, no creep below breakaway, slopes, f64 positions, the first step, and braking
//! to the exact law. Each test also runs without the mechanism it checks, where that can be
//! switched off, and shows the difference.

mod common;

use common::{peak, run};
use skidpad::sim::Row;

const G: f64 = 9.81;

/// The largest true spin rate of any wheel over a run [rad/s].
fn fastest_wheel(rows: &[Row]) -> f64 {
    peak(rows, |r| {
        r.wheel_rates
            .iter()
            .flatten()
            .fold(0.0, |m: f64, w| m.max(w.abs()))
    })
}

/// Distance the reference point travelled from its start [m].
fn travel(rows: &[Row]) -> f64 {
    let (a, b) = (rows.first().unwrap(), rows.last().unwrap());
    (b.pose[0] - a.pose[0]).hypot(b.pose[1] - a.pose[1])
}

#[test]
fn no_wheel_spins_past_its_free_speed_on_ice_or_against_a_wall() {
    // The seed GESO on ice loses traction and winds up (docs/model.md G.3): its wheels run up to
    // the motor's free speed of 120 rad/s and no further; without the envelope they spin far beyond it.
    let seed = [
        "controller.kinematic_level=false",
        "controller.traction_rule=false",
    ];
    let limited = fastest_wheel(&run("ellipse_ice_skid", &seed));
    assert!(limited <= 120.0 * (1.0 + 1e-9), "{limited} rad/s");
    // The peak the maintainers' notes give: 118.2 rad/s.
    assert!(
        (limited - 118.2).abs() < 0.1,
        "the GESO drives them near it: {limited} rad/s"
    );
    let unlimited = fastest_wheel(&run(
        "ellipse_ice_skid",
        &[seed[0], seed[1], "robot.free_speed=inf"],
    ));
    assert!(unlimited > 1000.0, "without (H1): {unlimited} rad/s");
    // Full stall torque into a wall: the wheels spin on the ground until the motor's torque
    // meets kinetic friction, 250 (1 − w / 120) = r μ N: w = 114.3 rad/s at μ = 0.5.
    let wall = [
        "wheels.mode=torque",
        "initial.v=0",
        "controller.value=[250, 250]",
        "obstacles=[{shape = \"box\", center = [1.0, 0.0], half_extents = [0.5, 5.0]}]",
        "duration=3",
    ];
    let pushing = run("brake_test", &wall);
    let fastest = fastest_wheel(&pushing);
    assert!(fastest <= 120.0 * (1.0 + 1e-9), "{fastest} rad/s");
    let balance = 120.0 * (1.0 - 0.15 * 0.5 * 32.0 * G / 2.0 / 250.0);
    assert!(
        (fastest / balance - 1.0).abs() < 2e-3,
        "{fastest} rad/s against {balance}"
    );
    let mut free: Vec<&str> = wall.to_vec();
    free.push("robot.free_speed=inf");
    assert!(fastest_wheel(&run("brake_test", &free)) > 1000.0);
}

#[test]
fn an_electrical_lag_delays_a_torque_step_by_its_time_constant() {
    // A 10 N m step at t = 0.1 s from rest: with T_e = 50 ms the applied torque reaches 63.2 %
    // of it 50 ms later; without a lag at once.
    let step = |lag: &str| {
        let rows = run(
            "brake_test",
            &[
                "wheels.mode=torque",
                "initial.v=0",
                "controller.schedule=[{t = 0.1, value = [10, 10]}]",
                &format!("robot.motor_lag={lag}"),
                "duration=0.5",
            ],
        );
        rows.iter()
            .find(|r| r.torque.unwrap()[0] >= 10.0 * (1.0 - (-1.0f64).exp()))
            .map(|r| r.t)
            .unwrap()
    };
    let lagged = step("0.05") - 0.1;
    assert!(
        (lagged - 0.05).abs() <= 1.5e-3,
        "63 % point {lagged} s after the step"
    );
    assert!(step("0") - 0.1 < 1e-9, "no lag: the torque acts at once");
}

#[test]
fn a_coasting_robot_stops_after_v0_squared_over_2_crr_g_times_its_rolling_mass() {
    // Rolling resistance C_rr m g stops the robot, but its wheels' spin inertia coasts too: the
    // rolling mass is m̄ = m + n I_w / r², and the robot stops after m̄ v0² / (2 m C_rr g).
    // m̄ / m is 1.0139 for the diff drive (2 I_w / r² = 0.44 kg on 32 kg) and 1.114 for the skid
    // steer (4 I_w / r² = 0.11 kg on 1 kg). Measured: within 0.02 % of it.
    let c_rr = 0.02;
    let diff_drive = 1.0 + 2.0 * 0.005 / (0.15 * 0.15) / 32.0;
    let skid_steer = 1.0 + 4.0 * 2e-5 / (0.0265 * 0.0265) / 1.0;
    let cases: [(&str, &[&str], f64); 2] = [
        ("brake_test", &["wheels.mode=torque"], diff_drive),
        (
            "ssmr_rapier_gamma8",
            &[
                "controller.kind=open_loop",
                "controller.signal=torque",
                "controller.value=[0, 0]",
                "initial.pose=[0, 0, 0]",
            ],
            skid_steer,
        ),
    ];
    for (name, set_up, rolling_mass) in cases {
        for v0 in [1.0, 2.0] {
            let expected = rolling_mass * v0 * v0 / (2.0 * c_rr * G);
            let mut overrides: Vec<String> = set_up.iter().map(|s| s.to_string()).collect();
            overrides.extend([
                format!("initial.v={v0}"),
                format!("robot.rolling_resistance={c_rr}"),
                format!("duration={}", 1.5 * rolling_mass * v0 / (c_rr * G)),
                "terrain.mu=1".to_string(),
            ]);
            let refs: Vec<&str> = overrides.iter().map(String::as_str).collect();
            let rows = run(name, &refs);
            let last = rows.last().unwrap();
            assert!(last.v.abs() < 1e-3, "{name}: at rest, v = {}", last.v);
            let distance = travel(&rows);
            assert!(
                (distance / expected - 1.0).abs() < 1e-3,
                "{name}, v0 = {v0}: {distance} m against {expected} m"
            );
            // Without m̄ / m the formula is short by the wheels' share.
            let rigid = expected / rolling_mass;
            assert!(
                distance / rigid - 1.0 > 0.9 * (rolling_mass - 1.0),
                "{name}"
            );
        }
    }
    let free = run(
        "brake_test",
        &[
            "wheels.mode=torque",
            "initial.v=2",
            "robot.rolling_resistance=0",
            "duration=5",
        ],
    );
    assert!(
        (free.last().unwrap().v - 2.0).abs() < 1e-6,
        "without (H3) it rolls on"
    );
}

/// Locked wheels on a slope of `alpha` with friction `mu`, backing down (the centre of mass
/// downhill of the axle, where the slide is stable).
fn on_slope(alpha: f64, mu: f64, extra: &[&str]) -> Vec<Row> {
    let mut overrides = vec![
        format!("terrain.slope_angle={alpha}"),
        "terrain.slope_direction=0".to_string(),
        format!("terrain.mu={mu}"),
        "initial.v=0".to_string(),
        "initial.pose=[0, 0, 3.141592653589793]".to_string(),
        "duration=10".to_string(),
    ];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = overrides.iter().map(String::as_str).collect();
    run("brake_test", &refs)
}

#[test]
fn on_a_slope_locked_wheels_slide_at_g_sin_minus_mu_cos_or_hold() {
    for (alpha, mu) in [(0.5f64, 0.3), (0.3f64, 0.2)] {
        let rows = on_slope(alpha, mu, &["duration=2"]);
        // Fit the downhill speed over 0.5–2 s.
        let sel: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.t >= 0.5)
            .map(|r| (r.t, r.v.hypot(r.v_lat)))
            .collect();
        let n = sel.len() as f64;
        let mt = sel.iter().map(|p| p.0).sum::<f64>() / n;
        let mv = sel.iter().map(|p| p.1).sum::<f64>() / n;
        let sxy: f64 = sel.iter().map(|(t, v)| (t - mt) * (v - mv)).sum();
        let sxx: f64 = sel.iter().map(|(t, _)| (t - mt).powi(2)).sum();
        let a = sxy / sxx;
        let expected = G * (alpha.sin() - mu * alpha.cos());
        assert!(
            (a / expected - 1.0).abs() < 0.03,
            "α = {alpha}, μ = {mu}: {a} m/s² against {expected}"
        );
        assert!(rows.last().unwrap().pose[0] > 0.5, "downhill is +x");
    }
    for (alpha, mu) in [(0.1f64, 0.5), (0.2f64, 0.45)] {
        assert!(alpha.tan() <= mu / 2.0);
        let held = travel(&on_slope(alpha, mu, &[]));
        assert!(held < 1e-3, "α = {alpha}, μ = {mu}: crept {held} m in 10 s");
        // Without the stiff law at rest (H3b), the regularised law creeps.
        let creep = travel(&on_slope(alpha, mu, &["terrain.k_rest=100"]));
        assert!(
            creep > 1e-2,
            "α = {alpha}, μ = {mu}: without (H3b) only {creep} m"
        );
    }
}

#[test]
fn side_torques_below_breakaway_do_not_turn_the_skid_steer_robot() {
    let turn = |extra: &[&str]| {
        let mut overrides = vec![
            "controller.kind=open_loop",
            "controller.signal=torque",
            "controller.value=[0.01, -0.01]",
            "reference.kind=point",
            "initial.v=0",
            "initial.omega=0",
            "duration=10",
        ];
        overrides.extend_from_slice(extra);
        let rows = run("ssmr_rapier_gamma8", &overrides);
        let (a, b) = (rows.first().unwrap(), rows.last().unwrap());
        // Travel at the wheels: the turn times the wheels' distance from the centre, plus the
        // centre's own travel.
        let reach = 0.039f64.hypot(0.034);
        (b.pose[2] - a.pose[2]).abs() * reach + travel(&rows)
    };
    let held = turn(&[]);
    assert!(held < 1e-3, "the wheels travelled {held} m in 10 s");
    let crept = turn(&["terrain.k_rest=100"]);
    assert!(crept > 5e-3, "without (H3b) they travel {crept} m");
}

#[test]
fn a_robot_far_from_the_origin_moves_as_one_at_the_origin() {
    // 1 cm/s on prescribed wheels for 10 s: 10 cm, at the origin and 5 km out.
    let at = |x: f64| {
        travel(&run(
            "brake_test",
            &[
                "wheels.mode=prescribed",
                "wheels.rates=[0.06666666666666667, 0.06666666666666667]",
                "initial.v=0.01",
                &format!("initial.pose=[{x}, {x}, 0]"),
                "duration=10",
            ],
        ))
    };
    let (near, far) = (at(0.0), at(3535.5));
    assert!((near - 0.1).abs() < 1e-3, "near the origin: {near} m");
    assert!(
        (far / near - 1.0).abs() < 1e-3,
        "5 km out: {far} m against {near} m"
    );
}

#[test]
fn the_first_step_sees_the_true_centre_of_mass() {
    // A robot that starts turning, with its centre of mass 0.28 m behind P0: the first row has no
    // lateral velocity at P0 (with the collider's centre as the centre of mass it showed
    // −ω (l − 0.15) = −0.109 m/s).
    let rows = run("ellipse_ice_skid", &["duration=0.01"]);
    assert!(rows[0].v_lat.abs() < 1e-9, "v_lat(0) = {}", rows[0].v_lat);
}

#[test]
fn braking_from_v0_stops_after_v0_squared_over_2_mu_g_to_a_tenth_of_a_percent() {
    for v0 in [2.0, 4.0] {
        let rows = run(
            "brake_test",
            &["terrain.mu=1", &format!("initial.v={v0}"), "duration=1"],
        );
        let distance = travel(&rows);
        let expected = v0 * v0 / (2.0 * G);
        assert!(
            (distance / expected - 1.0).abs() < 1e-3,
            "v0 = {v0}: {distance} m against {expected} m"
        );
    }
}

#[test]
fn with_a_placed_caster_locked_wheels_brake_at_the_wheels_share_of_mu_g() {
    // (H4): a caster 0.45 m behind P0 carries 0.625 m g and no braking force, only its rolling
    // drag C_rr 0.625 m g: locked wheels on μ = 0.5 decelerate the robot at
    // (0.375 μ + 0.625 C_rr) g and it stops after v0² / (2 (0.375 μ + 0.625 C_rr) g).
    // Measured within 0.01 %; the formula without the caster's drag is 3.2 % long.
    let c_rr = 0.01;
    let rows = run(
        "brake_test",
        &["robot.caster_x=0.45", "initial.v=2", "duration=2"],
    );
    let expected = 2.0 * 2.0 / (2.0 * (0.375 * 0.5 + 0.625 * c_rr) * G);
    let distance = travel(&rows);
    assert!(
        (distance / expected - 1.0).abs() < 1e-3,
        "{distance} m against {expected} m"
    );
    let without_drag = 2.0 * 2.0 / (2.0 * 0.375 * 0.5 * G);
    assert!(
        distance / without_drag - 1.0 < -0.03,
        "{distance} m against {without_drag} m"
    );
    // Without the caster the wheels carry the whole weight and brake at μ g.
    let plain = travel(&run("brake_test", &["initial.v=2", "duration=2"]));
    let at_mu_g = 2.0 * 2.0 / (2.0 * 0.5 * G);
    assert!(
        (plain / at_mu_g - 1.0).abs() < 1e-3,
        "{plain} m against {at_mu_g} m"
    );
}

#[test]
fn a_long_step_from_rest_does_not_carry_a_wheel_past_its_free_speed() {
    // Full stall torque from rest on ice at dt = 20 ms: one explicit step of 250 N m would spin
    // a wheel to about 950 rad/s. The guard lets it reach the free speed, 120 rad/s, and no
    // further, from rest and while reversing as well as while speeding up.
    let long_step = [
        "wheels.mode=torque",
        "initial.v=0",
        "controller.value=[250, -250]",
        "terrain.mu=0.02",
        "dt=0.02",
        "duration=0.4",
    ];
    let rows = run("brake_test", &long_step);
    let fastest = fastest_wheel(&rows);
    assert!(fastest <= 120.0 * (1.0 + 1e-9), "{fastest} rad/s");
    assert!(
        fastest > 100.0,
        "the motors do drive them near it: {fastest} rad/s"
    );
    // At dt = 1 ms the same command reaches the same ceiling, step by step.
    let mut short_step = long_step.to_vec();
    short_step[4] = "dt=0.001";
    let fine = fastest_wheel(&run("brake_test", &short_step));
    assert!(fine <= 120.0 * (1.0 + 1e-9) && fine > 100.0, "{fine} rad/s");
}
