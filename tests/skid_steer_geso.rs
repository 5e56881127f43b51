//! The two-level GESO on the skid steer (docs/model.md O): first on the ideal plant, where its
//! estimates must find the true disturbances exactly, then on rapier against Kanayama's law
//! through the velocity servo and against computed torque, the same model without the observer.

mod common;

use common::{rms, run};
use skidpad::robot::SkidSteerModel;
use skidpad::scenario::{self, RobotConfig};
use skidpad::sim::Row;

/// `ssmr_track` on the ideal plant, on a circle at constant speed: 0.5 m at 0.6 rad/s.
const IDEAL_CIRCLE: [&str; 7] = [
    "plant.kind=ideal",
    "reference.kind=circle",
    "reference.radius=0.5",
    "reference.rate=0.6",
    "initial.pose=[0.5, 0, 1.5707963267948966]",
    "initial.v=0.3",
    "initial.omega=0.6",
];

fn late(rows: &[Row], from: f64) -> impl Iterator<Item = &Row> {
    rows.iter().filter(move |r| r.t >= from)
}

fn late_rms(rows: &[Row]) -> f64 {
    rms(rows, 5.0, rows.last().unwrap().t, |r| r.e_pos)
}

#[test]
fn on_the_ideal_plant_the_estimates_converge_to_the_true_disturbances() {
    let rows = run("ssmr_track", &IDEAL_CIRCLE);
    // The truth is (O3): f = [(m/m̄) v_y ω, −M_r/Ī], with M_r of (B5) at the plant's v_y, ω.
    let s = scenario::load("ssmr_track", &IDEAL_CIRCLE.map(String::from)).unwrap();
    let RobotConfig::SkidSteer(robot) = &s.robot else {
        unreachable!()
    };
    let friction = SkidSteerModel::new(robot, &s.terrain);
    let nominal = skidpad::robot::DiffDriveModel::of_scenario(&s);
    for r in rows.iter().step_by(500).skip(1) {
        let f = r.disturbance.unwrap();
        let m_r = friction.turning_moment(r.v_lat, r.omega);
        assert!(
            (f[1] + m_r / nominal.ibar).abs() < 1e-9,
            "t = {}: f_ω = {}",
            r.t,
            f[1]
        );
        let coriolis = nominal.m * r.v_lat * r.omega / nominal.mbar;
        assert!(
            (f[0] - coriolis).abs() < 1e-9,
            "t = {}: f_v = {}",
            r.t,
            f[0]
        );
    }
    // On the circle f is constant once v_y settles: f̂ → f, d̂2 → −v_y, and the error → 0.
    let (mut f_error, mut d2_error) = (0.0f64, 0.0f64);
    for r in late(&rows, 8.0) {
        let (f, f_hat) = (r.disturbance.unwrap(), r.disturbance_estimate.unwrap());
        f_error = f_error.max((f[0] - f_hat[0]).abs().max((f[1] - f_hat[1]).abs()));
        d2_error = d2_error.max((r.kinematic_estimate.unwrap()[1] + r.v_lat).abs());
    }
    let f_omega = rows.last().unwrap().disturbance.unwrap()[1];
    assert!(f_omega < -50.0, "the turning resistance: f_ω = {f_omega}");
    // Measured 4.5e-7 rad/s² and 3.1e-8 m/s; the final error 3e-15 m.
    assert!(f_error < 2e-6, "max |f − f̂| over t ≥ 8 s: {f_error}");
    assert!(d2_error < 1e-7, "max |d̂2 + v_y| over t ≥ 8 s: {d2_error}");
    let end = rows.last().unwrap().e_pos;
    assert!(end < 1e-9, "final e_pos {end}");
}

#[test]
fn without_the_observer_the_same_model_cannot_hold_the_turn() {
    // Computed torque (A41) on (O2): ė_c = −Λ e_c + f leaves ω short by about f_ω/λ_ω.
    let mut overrides = IDEAL_CIRCLE.to_vec();
    overrides.push("controller.kind=computed_torque");
    let rows = run("ssmr_track", &overrides);
    let geso = run("ssmr_track", &IDEAL_CIRCLE);
    assert!(
        late_rms(&rows) > 100.0 * late_rms(&geso),
        "computed torque {} m against the GESO's {} m",
        late_rms(&rows),
        late_rms(&geso)
    );
    let shortfall: Vec<f64> = late(&rows, 5.0)
        .map(|r| r.velocity_command.unwrap()[1] - r.omega)
        .collect();
    let mean = shortfall.iter().sum::<f64>() / shortfall.len() as f64;
    let f_omega = rows.last().unwrap().disturbance.unwrap()[1];
    let predicted = -f_omega / 20.0;
    assert!(
        // Measured 4.214 against 4.225 rad/s.
        (mean - predicted).abs() < 0.02 * predicted,
        "ω_c − ω = {mean} rad/s, f_ω/λ_ω = {predicted}"
    );
}

#[test]
fn on_rapier_the_geso_tracks_four_times_closer_than_kanayama_and_the_icr_stays_between_the_axles() {
    let geso = run("ssmr_track", &[]);
    let kanayama = run("ssmr_track", &["controller.kind=kanayama"]);
    let baseline = run("ssmr_track", &["controller.kind=computed_torque"]);
    let (g, k, c) = (late_rms(&geso), late_rms(&kanayama), late_rms(&baseline));
    // Measured 0.23, 0.92 and 116 mm.
    assert!(g < k / 3.0, "GESO {g} m, Kanayama + servo {k} m");
    assert!(g < c / 100.0, "GESO {g} m, computed torque {c} m");
    assert!((1.5e-4..3.5e-4).contains(&g), "GESO {g} m");
    // |v_x ω| ≤ 0.26 m/s², far inside Γ_max = 8.83: the ICR stays in (−a, b) = ±0.039 m.
    let reach = late(&geso, 1.0)
        .filter_map(|r| r.icr)
        .map(|icr| icr[0].abs())
        .fold(0.0, f64::max);
    assert!(reach < 0.039, "max |x_ICR| {reach} m");
}

#[test]
fn on_the_ice_the_geso_follows_the_turning_resistance_and_keeps_ahead_of_kanayama() {
    let on_ice = |r: &Row| r.pose[0].abs() <= 0.5 && (0.3..=0.9).contains(&r.pose[1]);
    let geso = run("ssmr_track_ice", &[]);
    let kanayama = run("ssmr_track_ice", &["controller.kind=kanayama"]);
    let (g, k) = (late_rms(&geso), late_rms(&kanayama));
    // Measured 0.88 and 1.20 mm: the lesson's "about 1.4× worse".
    assert!(
        k > 1.25 * g && k < 1.6 * g,
        "GESO {g} m, Kanayama + servo {k} m"
    );
    // The cause is the ice: without it the GESO is back at its dry 0.23 mm, 4× better.
    let dry = late_rms(&run("ssmr_track_ice", &["terrain.patches=[]"]));
    assert!(dry < g / 3.0, "dry {dry} m, ice {g} m");
    // The true f_ω: about −60 rad/s² off the ice, −9 on it (medians over t ≥ 5 s).
    let median = |rows: Vec<f64>| {
        let mut v = rows;
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let f_on = median(
        late(&geso, 5.0)
            .filter(|r| on_ice(r))
            .map(|r| r.disturbance.unwrap()[1])
            .collect(),
    );
    let f_off = median(
        late(&geso, 5.0)
            .filter(|r| !on_ice(r))
            .map(|r| r.disturbance.unwrap()[1])
            .collect(),
    );
    assert!(
        (-65.0..-55.0).contains(&f_off) && (-11.0..-7.0).contains(&f_on),
        "{f_off}, {f_on}"
    );
    // f̂ is within 10 % of f 0.02 s after the robot reaches the ice (19 ms measured).
    let entry = geso
        .windows(2)
        .position(|w| w[0].t > 5.0 && !on_ice(&w[0]) && on_ice(&w[1]))
        .expect("the robot crosses the ice")
        + 1;
    let settled = geso[entry..]
        .iter()
        .skip(5)
        .find(|r| {
            let (f, f_hat) = (
                r.disturbance.unwrap()[1],
                r.disturbance_estimate.unwrap()[1],
            );
            (f - f_hat).abs() < 0.1 * f.abs()
        })
        .unwrap();
    let lag = settled.t - geso[entry].t;
    assert!(lag < 0.025, "f̂ within 10 % after {lag} s");
}

#[test]
fn keys_lists_what_the_geso_reads_on_each_robot_and_x_icr_is_the_skid_steer_s() {
    let keys = |robot: &str| {
        let out = common::skidpad(&["keys", "--robot", robot, "--controller", "geso"]);
        assert!(out.status.success());
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let (skid, diff) = (keys("skid_steer"), keys("diff_drive"));
    for key in [
        "controller.omega_o",
        "controller.lambda",
        "controller.kinematic_level",
    ] {
        assert!(skid.contains(key) && diff.contains(key), "{key}");
    }
    assert!(skid.contains("controller.x_icr") && !diff.contains("controller.x_icr"));
    let e = scenario::load("seed000_s1", &["controller.x_icr=0.01".into()]).unwrap_err();
    assert!(e.to_string().contains("skid_steer"), "{e}");
}

#[test]
fn a_model_error_costs_the_geso_nothing_and_the_baseline_a_third() {
    let error = |kind: &str, model_error: bool| {
        late_rms(&run(
            "ssmr_track_model_error",
            &[
                &format!("controller.kind={kind}"),
                &format!("disturbance.model_error={model_error}"),
            ],
        ))
    };
    let (geso, geso_exact) = (error("geso", true), error("geso", false));
    let (kanayama, baseline, baseline_exact) = (
        error("kanayama", true),
        error("computed_torque", true),
        error("computed_torque", false),
    );
    // Measured 0.21 mm (0.23 exact), Kanayama + servo 0.93 mm, computed torque 151 mm (116 exact).
    assert!(
        geso < kanayama / 3.0,
        "GESO {geso} m, Kanayama + servo {kanayama} m"
    );
    assert!(
        geso < 1.2 * geso_exact,
        "GESO {geso} m, exact model {geso_exact} m"
    );
    assert!(
        baseline > 1.2 * baseline_exact,
        "computed torque {baseline} m, exact model {baseline_exact} m"
    );
}

/// The RMS position error over t ≥ 5 s of `name` with `set` [m].
fn rms_of(name: &str, set: &[String]) -> f64 {
    let set: Vec<&str> = set.iter().map(String::as_str).collect();
    late_rms(&common::run(name, &set))
}

#[test]
fn with_the_tuners_gains_the_geso_tracks_three_times_closer_than_both_baselines() {
    // Issue 30's numbers, with the tuner's gains: the GESO's own ω_o, λ and ω_k tuned on the
    // ice, the kinematic gains k = (4, 64, 8) that all three laws share left as they are.
    // `skidpad tune ssmr_track_ice --param controller.omega_o=20:600:log --param
    // controller.lambda=5:400:log --param controller.omega_k=1:300:log --optimiser
    // particle-swarm --budget 80` measured 0.331 mm at (71.2, 358, 257) on 2026-12-22, from the
    // file's 0.878 mm; Kanayama + servo 1.197 mm, computed torque 111 mm (21.8 at the tuned λ).
    let dir = std::env::temp_dir().join(format!("skidpad-ssmr-tune-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("tuned.toml");
    let run = common::skidpad(&[
        "tune",
        "ssmr_track_ice",
        "--param",
        "controller.omega_o=20:600:log",
        "--param",
        "controller.lambda=5:400:log",
        "--param",
        "controller.omega_k=1:300:log",
        "--optimiser",
        "particle-swarm",
        "--budget",
        "80",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let tuned = scenario::load(out.to_str().unwrap(), &[]).unwrap();
    let c = &tuned.controller;
    let gains = vec![
        format!("controller.omega_o={}", c.omega_o),
        format!("controller.lambda=[{}, {}]", c.lambda[0], c.lambda[1]),
        format!("controller.omega_k={}", c.omega_k),
    ];
    std::fs::remove_dir_all(&dir).ok();
    for name in ["ssmr_track_ice", "ssmr_track_model_error", "ssmr_track"] {
        let geso = rms_of(name, &gains);
        let kanayama = rms_of(name, &["controller.kind=kanayama".to_string()]);
        // Computed torque at its own λ and at the GESO's tuned one, whichever is better.
        let mut ct_tuned = gains.clone();
        ct_tuned.push("controller.kind=computed_torque".to_string());
        let ct = rms_of(name, &["controller.kind=computed_torque".to_string()])
            .min(rms_of(name, &ct_tuned));
        if name == "ssmr_track" {
            // Dry: no worse than Kanayama + servo (measured 0.171 against 0.919 mm).
            assert!(
                geso <= kanayama,
                "{name}: GESO {geso} m, Kanayama {kanayama} m"
            );
        } else {
            // Measured 0.331 / 1.197 / 21.8 mm on the ice, 0.152 / 0.925 / 22.3 mm with the
            // model error.
            assert!(
                geso <= kanayama / 3.0,
                "{name}: GESO {geso} m, Kanayama {kanayama} m"
            );
            assert!(
                geso <= ct / 3.0,
                "{name}: GESO {geso} m, computed torque {ct} m"
            );
        }
    }
    // The tuner's gains are what wins: the file's own (ω_o, λ, ω_k) = (100, 20, 10) on the ice
    // are 1.36× Kanayama's, short of the third.
    let start = late_rms(&run_ice());
    let kanayama = rms_of("ssmr_track_ice", &["controller.kind=kanayama".to_string()]);
    assert!(
        start > kanayama / 2.0,
        "file's gains {start} m, Kanayama {kanayama} m"
    );
}

fn run_ice() -> Vec<Row> {
    common::run("ssmr_track_ice", &[])
}
