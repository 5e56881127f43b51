//! Physics truths of the rapier plant (docs/model.md D): braking, creep, cornering limits, turning in
//! place, agreement with the ideal model, walls and stability.

mod common;

use common::{deceleration, icr_reach_after, peak, run};
use skidpad::control::Command;
use skidpad::plant::Plant;
use skidpad::plant::rapier::RapierPlant;
use skidpad::scenario;

const G: f64 = 9.81;

#[test]
fn locked_wheels_brake_at_mu_g_and_stop_after_v0_squared_over_2_mu_g() {
    for mu in [0.2, 0.5, 1.0] {
        for v0 in [2.0, 6.0] {
            let duration = v0 / (mu * G) + 0.5;
            let rows = run(
                "brake_test",
                &[
                    &format!("terrain.mu={mu}"),
                    &format!("initial.v={v0}"),
                    &format!("duration={duration}"),
                ],
            );
            let a = deceleration(&rows, v0);
            assert!(
                (a / (mu * G) - 1.0).abs() < 0.02,
                "μ = {mu}, v0 = {v0}: a = {a}"
            );
            let last = rows.last().unwrap();
            assert!(last.v.abs() < 1e-3, "at rest at the end: v = {}", last.v);
            let distance = last.pose[0];
            let expected = v0 * v0 / (2.0 * mu * G);
            assert!(
                (distance / expected - 1.0).abs() < 0.02,
                "μ = {mu}, v0 = {v0}: {distance} m vs {expected} m"
            );
        }
    }
}

#[test]
fn a_robot_at_rest_with_zero_torque_does_not_creep() {
    for name in ["brake_test", "ssmr_rapier_gamma8"] {
        let rows = run(
            name,
            &[
                "wheels.mode=torque",
                "initial.v=0",
                "controller.kind=open_loop",
                "controller.signal=torque",
                "controller.value=[0, 0]",
                "duration=10",
            ],
        );
        let first = rows[0].pose;
        let creep = peak(&rows, |r| {
            (r.pose[0] - first[0]).hypot(r.pose[1] - first[1])
        });
        assert!(creep < 1e-3, "{name}: crept {creep} m in 10 s");
    }
}

/// v²/R at the first row where the robot has lost its circle, e_pos > 0.5 m.
fn skid_onset(overrides: &[&str]) -> f64 {
    let rows = run("circle_test", overrides);
    let onset = rows
        .iter()
        .find(|r| r.e_pos > 0.5)
        .expect("the ramp reaches the limit");
    assert!(onset.t > 10.0, "the ramp is slow: onset at {} s", onset.t);
    onset.v * onset.v / 5.0
}

#[test]
fn cornering_without_offset_skids_at_mu_g() {
    let a = skid_onset(&["robot.d=0"]);
    let limit = 0.5 * G;
    assert!((a / limit - 1.0).abs() < 0.05, "v²/R = {a} vs μg = {limit}");
}

#[test]
fn cornering_with_the_seed_offset_skids_at_the_yaw_balanced_limit() {
    let a = skid_onset(&[]);
    let (l, b): (f64, f64) = (30.0 * 0.3 / 32.0, 0.15);
    let limit = 0.5 * G / (1.0 + (l / b) * (l / b)).sqrt();
    assert!(
        (a / limit - 1.0).abs() < 0.10,
        "v²/R = {a} vs μg/√(1+(l/b)²) = {limit}"
    );
}

/// Largest distance of the ICR from the centroid after the start-up, and the COM's drift over
/// the last full turn.
fn turn_in_place(mu_wheel: &str) -> (f64, f64) {
    let rows = run(
        "ssmr_rapier_gamma8",
        &[
            "controller.kind=open_loop",
            "controller.signal=velocity",
            "controller.value=[0, 2]",
            &format!("robot.mu_wheel={mu_wheel}"),
            "duration=8",
        ],
    );
    let icr = icr_reach_after(&rows, 1.0);
    let last = rows.last().unwrap();
    let turn_start = rows
        .iter()
        .rev()
        .find(|r| r.pose[2] <= last.pose[2] - std::f64::consts::TAU)
        .expect("more than one full turn");
    let drift = (last.pose[0] - turn_start.pose[0]).hypot(last.pose[1] - turn_start.pose[1]);
    (icr, drift)
}

#[test]
fn a_skid_steer_robot_turns_in_place_about_its_centroid() {
    let (icr, drift) = turn_in_place("[1, 1, 1, 1]");
    assert!(icr < 1e-3, "equal μ: ICR {icr} m from the centroid");
    assert!(drift < 0.01, "equal μ: COM moved {drift} m in a turn");
    let (icr, drift) = turn_in_place("[1.0, 0.8, 0.8, 1.0]");
    assert!(icr < 0.01, "default μ: ICR {icr} m from the centroid");
    assert!(drift < 0.01, "default μ: COM moved {drift} m in a turn");
    assert!(icr > 1e-4, "unequal μ does move the ICR: {icr} m");
}

#[test]
fn rapier_and_ideal_plants_agree_on_high_friction() {
    let rapier = [
        "terrain.patches=[]",
        "disturbance.model_error=false",
        "terrain.mu=1.5",
        "terrain.k_f=1000",
        "duration=20",
        "controller.kinematic_level=false",
        "controller.traction_rule=false",
        // The seed papers' set-up: exact sensing, no rolling resistance, no back-EMF.
        "sensors.kind=ideal",
        "robot.rolling_resistance=0",
        "robot.free_speed=inf",
    ];
    // The same robot, reference and start on the seed's ODE plant, which has no terrain keys.
    let ideal = [
        "disturbance.enabled=false",
        "reference.rate=0.3",
        "initial.pose=[10, 0, 1.5707963267948966]",
        "initial.v=1.8",
        "initial.omega=0.5",
    ];
    let (a, b) = (run("ellipse_ice", &rapier), run("seed000_s0", &ideal));
    assert_eq!(a.len(), b.len());
    let gap = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p.pose[0] - q.pose[0]).hypot(p.pose[1] - q.pose[1]))
        .fold(0.0, f64::max);
    assert!(gap < 0.02, "the plants drift {gap} m apart");
}

#[test]
fn walls_stop_the_chassis() {
    // Full torque straight at a wall whose face is at x = 3 m.
    let rows = run(
        "brake_test",
        &[
            "wheels.mode=torque",
            "initial.v=0",
            "controller.value=[60, 60]",
            "obstacles=[{shape = \"box\", center = [3.5, 0.0], half_extents = [0.5, 5.0]}]",
            "duration=4",
        ],
    );
    let front = peak(&rows, |r| r.pose[0]) + 0.15; // the chassis reaches r = 0.15 m ahead of P0
    assert!(front < 3.02, "the chassis front went to x = {front} m");
    let last = rows.last().unwrap();
    assert!(
        last.pose[0] > 2.5,
        "it did reach the wall: x = {}",
        last.pose[0]
    );
    assert!(last.v.abs() < 0.05, "and is held there: v = {}", last.v);
}

#[test]
fn a_mu_schedule_changes_the_braking() {
    // Ice (μ = 0.1) until 1 s, then asphalt (μ = 0.8).
    let rows = run(
        "brake_test",
        &[
            "terrain.mu=0.1",
            "terrain.mu_schedule=[{t = 1.0, mu = 0.8}]",
            "initial.v=5",
            "duration=2.5",
        ],
    );
    let speed_at = |t: f64| rows.iter().find(|r| r.t >= t).unwrap().v;
    let ice = (speed_at(0.2) - speed_at(0.8)) / 0.6;
    let asphalt = (speed_at(1.1) - speed_at(1.4)) / 0.3;
    assert!((ice / (0.1 * G) - 1.0).abs() < 0.02, "ice: {ice} m/s²");
    assert!(
        (asphalt / (0.8 * G) - 1.0).abs() < 0.02,
        "asphalt: {asphalt} m/s²"
    );
}

/// Bang-bang torques at the limit, for μ from 0.05 to 1.5 and k_f up to 1000 at dt = 1 ms:
/// nothing blows up, and every wheel force stays inside its friction circle.
#[test]
fn stability_sweep_under_bang_bang_torques() {
    for robot in ["brake_test", "ssmr_rapier_gamma8"] {
        for mu in [0.05, 0.3, 1.0, 1.5] {
            for k_f in [10.0, 100.0, 1000.0] {
                let overrides: Vec<String> = vec![
                    format!("terrain.mu={mu}"),
                    format!("terrain.k_f={k_f}"),
                    "wheels.mode=torque".into(),
                ];
                let s = scenario::load(robot, &overrides).unwrap();
                let mut plant = RapierPlant::new(&s);
                let tau = plant.layout().drive.tau_stall;
                let dt = s.dt;
                for n in 0..3000u32 {
                    let t = f64::from(n) * dt;
                    // Switch every 50 ms, with the sides out of phase every other period.
                    let phase = (n / 50) % 4;
                    let cmd = match phase {
                        0 => [tau, tau],
                        1 => [-tau, tau],
                        2 => [-tau, -tau],
                        _ => [tau, -tau],
                    };
                    let before = plant.momentum();
                    plant.step(t, dt, &Command::Torque(cmd));
                    // What the plant did: no wall, no slope, so the chassis momentum changes by
                    // the friction impulses alone, at most Σ μ_i N_i dt.
                    let budget: f64 = plant.wheel_forces().iter().map(|f| f.capacity).sum();
                    let change = (plant.momentum() - before).length();
                    assert!(
                        change <= budget * dt * (1.0 + 1e-9),
                        "{robot} μ = {mu} k_f = {k_f}: |Δp| = {change} > Σ μN dt = {}",
                        budget * dt
                    );
                    if let Some((name, value, _)) = plant.beyond_bounds() {
                        panic!("{name} = {value}");
                    }
                }
                let m = plant.state(3.0);
                assert!(
                    m.v.abs() < 50.0,
                    "{robot} μ = {mu} k_f = {k_f}: v = {}",
                    m.v
                );
            }
        }
    }
}

#[test]
fn prescribed_wheel_rates_roll_the_robot_at_r_times_w() {
    // Both wheels held at 10 rad/s on good ground: the robot is dragged up to r w = 1.5 m/s.
    let rows = run(
        "brake_test",
        &[
            "wheels.mode=prescribed",
            "wheels.rates=[10, 10]",
            "initial.v=0",
            "terrain.mu=1",
        ],
    );
    let last = rows.last().unwrap();
    assert!((last.v - 1.5).abs() < 1e-3, "v = {}", last.v);
    // It gets there no faster than μ g allows.
    let at = |t: f64| rows.iter().find(|r| r.t >= t).unwrap().v;
    assert!(at(0.1) <= G * 0.1 * 1.001, "v(0.1 s) = {}", at(0.1));
    assert!(last.slips[0].unwrap().abs() < 1e-3, "rolling at the end");
}

/// x_ICR [m] of the computed-torque circle at t = 4 s, with a step of `dt`.
fn circle_x_icr(dt: f64) -> f64 {
    let rows = run("circle_test", &[&format!("dt={dt}"), "duration=4"]);
    rows.last().unwrap().icr.expect("the robot turns")[0]
}

#[test]
fn the_icr_converges_as_the_step_shrinks() {
    // On the steady circle at v = 0.9 m/s, x_ICR is 1.77 mm. Read in the frame of the step's
    // end instead of the frame its velocity was solved in, it carried a bias of +v·dt: 3.57,
    // 2.67 and 2.22 mm at dt = 2, 1 and 0.5 ms. Now the three agree to under a micrometre.
    let [coarse, fine, finest] = [0.002, 0.001, 0.0005].map(circle_x_icr);
    let v_dt = 0.9 * 0.002;
    assert!(
        (coarse - finest).abs() <= 3e-6,
        "{coarse} m at 2 ms against {finest} m at 0.5 ms; the old bias was v·dt = {v_dt} m"
    );
    assert!(
        (fine - finest).abs() <= (coarse - finest).abs() + 1e-9,
        "{fine} {coarse} {finest}"
    );
    assert!((finest - 1.77e-3).abs() <= 0.02e-3, "{finest} m");
}
