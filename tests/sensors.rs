//! The robot's sensors (docs/model.md H.4) and the control timing (H11): reproducible noise of the stated
//! size, whole encoder counts, the pose fix's latency, the actuation latency and rate, and a
//! controller that reads nothing but its measurement.

mod common;

use std::sync::{Arc, Mutex};

use common::run;
use skidpad::control::{Command, ControlOutput, Controller, Measurement, ReferenceSample};
use skidpad::robot::{Sensors, TrueState};
use skidpad::scenario::{self, RobotConfig, Scenario, SensorKind, SensorsConfig};
use skidpad::sim::{CsvWriter, Row, Sim};

/// The noise profile of docs/model.md H.4.
const NOISY: [&str; 4] = [
    "sensors.encoder_cpr=4096",
    "sensors.gyro_noise=0.005",
    "sensors.pose_noise_xy=0.005",
    "sensors.pose_noise_theta=0.005",
];

fn csv_of(name: &str, overrides: &[&str]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut writer = CsvWriter::new(&mut out).unwrap();
    for row in run(name, overrides) {
        writer.write(&row).unwrap();
    }
    writer.flush().unwrap();
    drop(writer);
    out
}

fn std_dev(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt()
}

#[test]
fn one_seed_gives_the_same_bytes_and_another_seed_another_draw() {
    let mut seeded = NOISY.to_vec();
    seeded.extend(["sensors.seed=7", "duration=3"]);
    let a = csv_of("ellipse_ice", &seeded);
    assert_eq!(a, csv_of("ellipse_ice", &seeded), "same seed, same bytes");
    seeded[4] = "sensors.seed=8";
    assert_ne!(
        a,
        csv_of("ellipse_ice", &seeded),
        "another seed, another draw"
    );
}

#[test]
fn measurement_noise_has_the_stated_size() {
    let mut overrides = NOISY.to_vec();
    overrides.push("duration=10");
    let rows = run("ellipse_ice", &overrides);
    let gyro = std_dev(
        rows.iter()
            .skip(1)
            .map(|r| r.measured_velocity[1] - r.omega),
    );
    let fix = std_dev(rows.iter().skip(1).map(|r| r.measured_pose[0] - r.pose[0]));
    assert!((gyro / 0.005 - 1.0).abs() < 0.1, "gyro σ = {gyro} rad/s");
    assert!((fix / 0.005 - 1.0).abs() < 0.1, "pose σ = {fix} m");
    // Without the noise the controller sees the truth.
    let exact = run("ellipse_ice", &["duration=2"]);
    let worst = exact
        .iter()
        .map(|r| (r.measured_pose[0] - r.pose[0]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "exact fixes: {worst} m");
}

#[test]
fn encoder_rates_are_whole_counts_per_window() {
    let counts = |cpr: f64| -> Vec<f64> {
        let rows = run(
            "ellipse_ice",
            &[&format!("sensors.encoder_cpr={cpr}"), "duration=2"],
        );
        // (H10): v_m = r (w_R + w_L) / 2 with w = n 2π / (CPR T): v_m 2 CPR T / (2π r) counts.
        let (r, period) = (0.15, 1e-3);
        let per_count = std::f64::consts::TAU * r / (2.0 * 1024.0 * period);
        rows.iter()
            .skip(1)
            .map(|row| row.measured_velocity[0] / per_count)
            .collect()
    };
    for n in counts(1024.0) {
        assert!((n - n.round()).abs() < 1e-6, "{n} counts");
    }
    let exact = counts(0.0);
    assert!(
        exact.iter().any(|n| (n - n.round()).abs() > 0.01),
        "exact angles are not whole counts"
    );
}

#[test]
fn a_pose_fix_lags_the_truth_by_its_latency() {
    // A robot sliding along x at 1 m/s on wheels that do not turn: the encoders see nothing, so
    // dead reckoning adds nothing to the fix, which is the pose of L = 40 ms ago.
    let config = SensorsConfig {
        kind: SensorKind::Onboard,
        pose_latency: 0.04,
        ..SensorsConfig::default()
    };
    let dt = 1e-3;
    let at = |t: f64| TrueState {
        pose: [t, 0.0, 0.0],
        v: 1.0,
        ..TrueState::default()
    };
    let mut sensors = Sensors::new(&config, &RobotConfig::default(), dt, &at(0.0));
    assert_eq!(sensors.measure(0.0, &at(0.0)).pose[0], 0.0);
    for k in 1..=200 {
        let t = f64::from(k) * dt;
        sensors.advance(&at(t), dt);
        let m = sensors.measure(t, &at(t));
        let expected = (t - 0.04).max(0.0);
        assert!(
            (m.pose[0] - expected).abs() < 1e-12,
            "t = {t}: x = {}",
            m.pose[0]
        );
    }
}

/// Time of the first row whose applied right torque is at least `tau`.
fn first_torque(rows: &[Row], tau: f64) -> f64 {
    rows.iter()
        .find(|r| r.torque.unwrap()[0] >= tau)
        .map(|r| r.t)
        .unwrap()
}

#[test]
fn the_actuation_latency_delays_an_open_loop_step_by_exactly_that_time() {
    let step = |latency: &str| {
        run(
            "brake_test",
            &[
                "wheels.mode=torque",
                "initial.v=0",
                "controller.schedule=[{t = 0.2, value = [10, 10]}]",
                &format!("controller.latency={latency}"),
                "duration=0.5",
            ],
        )
    };
    assert_eq!(first_torque(&step("0"), 10.0), 0.2);
    assert_eq!(first_torque(&step("0.035"), 10.0), 0.235);
}

#[test]
fn a_slower_control_rate_holds_the_command_between_samples() {
    let rows = run("ellipse_ice", &["controller.rate=100", "duration=2"]);
    for block in rows.chunks(10) {
        let first = block[0].velocity_command;
        assert!(
            block.iter().all(|r| r.velocity_command == first),
            "held from t = {}",
            block[0].t
        );
    }
    assert_ne!(rows[0].velocity_command, rows[10].velocity_command);
    let tracked = rows.last().unwrap().e_pos;
    assert!(tracked < 0.05, "100 Hz still tracks: {tracked} m");
}

/// A controller that records what it is given and asks for nothing.
struct Spy(Arc<Mutex<Vec<Measurement>>>);

impl Controller for Spy {
    fn control(&mut self, m: &Measurement, _r: &ReferenceSample, _dt: f64) -> ControlOutput {
        self.0.lock().unwrap().push(*m);
        ControlOutput::command(Command::Torque([5.0, 4.0]))
    }
    fn retune(&mut self, _s: &Scenario) {}
}

#[test]
fn the_controller_receives_the_measurement_not_the_truth() {
    let mut overrides: Vec<String> = NOISY.iter().map(|s| s.to_string()).collect();
    overrides.push("duration=2".into());
    let s = scenario::load("ellipse_ice", &overrides).unwrap();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let spy = seen.clone();
    let mut rows = Vec::new();
    Sim::with_controller(&s, |_| Box::new(Spy(spy)))
        .run(|r| rows.push(*r))
        .unwrap();
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), rows.len());
    let mut differs = 0;
    for (m, row) in seen.iter().zip(&rows) {
        assert_eq!(m.pose, row.measured_pose, "t = {}", row.t);
        assert_eq!([m.v, m.omega], row.measured_velocity);
        if m.pose != row.pose || m.v != row.v {
            differs += 1;
        }
    }
    assert!(
        differs > rows.len() / 2,
        "the truth differs from what it saw"
    );
}
