//! Every lesson: the claim its text makes, checked headless, and its golden screenshot. The
//! lessons of the docs/model.md I scenarios are checked in `tests/two_level_geso.rs`.

mod common;

use common::golden::{assert_golden, render};
use common::{icr_reach_after, peak, pose_error_norm, rms, run};
use skidpad::app::Shooter;
use skidpad::scenario::{self, BUILTIN};

/// The built-in scenarios with a lesson text.
fn lessons() -> Vec<&'static str> {
    BUILTIN
        .iter()
        .map(|(name, _)| *name)
        .filter(|name| !scenario::load(name, &[]).unwrap().lesson.is_empty())
        .collect()
}

#[test]
fn there_are_at_least_eight_lessons_and_each_has_a_golden() {
    let lessons = lessons();
    assert!(lessons.len() >= 8, "{lessons:?}");
    for name in lessons {
        let golden = golden_name(name);
        assert!(
            std::path::Path::new(&format!("tests/snapshots/{golden}.png")).exists(),
            "lesson {name} has no golden {golden}"
        );
    }
}

/// The golden of each lesson, and the time it shows.
fn golden_frame(name: &str) -> (&'static str, f64) {
    match name {
        "ellipse_ice" => ("ellipse_ice_5s", 5.0),
        "seed001_gamma40" => ("seed001_gamma40_10s", 10.0),
        "lesson_tracking" => ("lesson_tracking_10s", 10.0),
        "ellipse_ice_skid" => ("lesson_ellipse_ice_skid_6s", 6.0),
        "ellipse_ice_deep" => ("lesson_ellipse_ice_deep_6s", 6.0),
        "ellipse_model_error" => ("lesson_ellipse_model_error_10s", 10.0),
        "ellipse_ice_noisy" => ("lesson_ellipse_ice_noisy_6s", 6.0),
        "hillside" => ("lesson_hillside_10s", 10.0),
        "lesson_observer" => ("lesson_observer_10s", 10.0),
        "seed000_seed_gains" => ("lesson_seed_gains_5s", 5.0),
        "brake_test" => ("lesson_brake_2s", 2.0),
        "circle_test" => ("lesson_circle_40s", 40.0),
        "lesson_turn_in_place" => ("lesson_turn_in_place_4s", 4.0),
        "lesson_same_slip" => ("lesson_same_slip_5s", 5.0),
        "lesson_soft_tyre" => ("lesson_soft_tyre_8s", 8.0),
        "lesson_tune_worst_case" => ("lesson_tune_worst_case_6s", 6.0),
        "ssmr_track" => ("lesson_ssmr_track_8s", 8.0),
        "ssmr_track_ice" => ("lesson_ssmr_track_ice_8s", 8.0),
        "ssmr_track_model_error" => ("lesson_ssmr_track_model_error_8s", 8.0),
        "dd_park" => ("lesson_dd_park_4s", 4.0),
        "lesson_surfaces" => ("lesson_surfaces_0_2s", 0.2),
        "lesson_abs" => ("lesson_abs_0_2s", 0.2),
        "lesson_launch" => ("lesson_launch_0_3s", 0.3),
        other => panic!("lesson {other} has no golden frame listed"),
    }
}

fn golden_name(name: &str) -> &'static str {
    golden_frame(name).0
}

#[test]
fn lesson_goldens() {
    let mut shooter = Shooter::new().expect("a GPU adapter (apt-get install mesa-vulkan-drivers)");
    for name in lessons() {
        let (golden, t) = golden_frame(name);
        if matches!(name, "ellipse_ice" | "seed001_gamma40") {
            continue; // checked by tests/snapshots.rs
        }
        let image = render(&mut shooter, name, &[], t, true);
        assert_golden(&image, golden, &shooter.adapter_name());
    }
}

#[test]
fn tracking_with_no_slip_stays_at_millimetres_with_rolling_wheels() {
    let rows = run("lesson_tracking", &[]);
    let e = peak(&rows[2000..], |r| r.e_pos);
    assert!(e < 0.005, "peak error after 2 s: {e} m");
    let slip = peak(&rows[1000..], |r| {
        r.slips[0].unwrap().max(r.slips[1].unwrap())
    });
    assert!(slip < 0.05, "peak slip {slip} rad/s");
}

#[test]
fn when_traction_runs_out_the_geso_is_lost_and_the_baseline_recovers() {
    // 26 s: the last ice crossing ends near 18 s, and the baseline needs about 4 s to recover.
    let geso = run(
        "ellipse_ice_skid",
        &[
            "duration=26",
            "controller.kinematic_level=false",
            "controller.traction_rule=false",
        ],
    );
    let base = run(
        "ellipse_ice_skid",
        &["controller.kind=computed_torque", "duration=26"],
    );
    let lost = rms(&geso, 5.0, 26.0, |r| r.e_pos);
    assert!(lost > 1.0, "the seed GESO is lost: RMS error {lost} m");
    assert!(base.last().unwrap().e_pos < 0.01);
    let runaway = peak(&geso, |r| r.disturbance_estimate.unwrap()[0]);
    let truth = peak(&base, |r| r.disturbance.unwrap_or([0.0; 2])[0]);
    assert!(
        runaway > 2.0 * truth,
        "f̂ runs away: {runaway} against a true peak of {truth}"
    );
}

#[test]
fn the_observer_bandwidth_has_a_sweet_spot() {
    let late = |w: &str| {
        rms(
            &run("lesson_observer", &[&format!("controller.omega_o={w}")]),
            10.0,
            20.0,
            |r| r.e_pos,
        )
    };
    let (slow, good, fast) = (late("10"), late("100"), late("1000"));
    assert!(slow > 5.0 * good, "ω_o = 10: {slow} m vs 100: {good} m");
    assert!(fast > 5.0 * good, "ω_o = 1000: {fast} m vs 100: {good} m");
    // The lesson's figures: about 3 cm at the end, a millimetre, over a centimetre (measured
    // 30 mm, 0.65 mm RMS, 14 mm at the end).
    let end = |w: &str| {
        run("lesson_observer", &[&format!("controller.omega_o={w}")])
            .last()
            .unwrap()
            .e_pos
    };
    assert!(
        (0.02..0.04).contains(&end("10")),
        "ω_o = 10 ends {} m off",
        end("10")
    );
    assert!(good < 0.0015, "ω_o = 100: {good} m");
    assert!(end("1000") > 0.01, "ω_o = 1000 ends {} m off", end("1000"));
}

#[test]
fn the_seed_gains_saturate_the_wheels() {
    let share = |rows: &[skidpad::sim::Row]| {
        rows.iter()
            .filter(|r| r.torque.unwrap().iter().any(|t| t.abs() >= 250.0))
            .count() as f64
            / rows.len() as f64
    };
    let seed = share(&run("seed000_seed_gains", &[]));
    let recommended = share(&run("seed000_seed_gains", &["controller.k=[1,1,2]"]));
    assert!(
        seed > 3.0 * recommended,
        "saturated {seed} vs {recommended}"
    );
    // The lesson's second claim: sampled once per step with the command held, the seed gains
    // still track at dt = 5 ms (docs/model.md A.7 expected them to lose track there).
    let coarse = run("seed000_seed_gains", &["dt=0.005"]);
    let e = coarse.last().unwrap().e_pos;
    assert!(e < 0.02, "final error at dt = 5 ms: {e} m");
}

fn icr_inside(rows: &[skidpad::sim::Row]) -> f64 {
    let turning: Vec<f64> = rows
        .iter()
        .filter(|r| r.omega.abs() > 0.05)
        .map(|r| -r.v_lat / r.omega)
        .collect();
    turning.iter().filter(|x| x.abs() < 0.039 + 0.05).count() as f64 / turning.len() as f64
}

#[test]
fn gamma_40_takes_the_icr_off_the_axles() {
    let fast = run("seed001_gamma40", &[]);
    let slow = run("seed001_gamma40", &["controller.gamma=8"]);
    assert!(icr_inside(&fast) < 0.85 && icr_inside(&slow) >= 0.93);
    assert!(peak(&fast, |r| r.v_lat) > 5.0 * peak(&slow, |r| r.v_lat));
}

#[test]
fn braking_stops_after_v0_squared_over_two_mu_g() {
    let rows = run("brake_test", &[]);
    let expected = 5.0 * 5.0 / (2.0 * 0.5 * 9.81);
    let x = rows.last().unwrap().pose[0];
    assert!((x / expected - 1.0).abs() < 0.02, "{x} m vs {expected} m");
}

#[test]
fn cornering_loses_grip_near_the_yaw_balanced_limit() {
    let rows = run("circle_test", &[]);
    let onset = rows
        .iter()
        .find(|r| r.e_pos > 0.5)
        .expect("it loses the circle");
    let limit = 0.5 * 9.81 / (1.0 + (0.28125f64 / 0.15).powi(2)).sqrt();
    let a = onset.v * onset.v / 5.0;
    assert!((a / limit - 1.0).abs() < 0.10, "v²/R = {a} vs {limit}");
}

#[test]
fn turning_in_place_pivots_about_the_centroid() {
    let rows = run("lesson_turn_in_place", &[]);
    let icr = icr_reach_after(&rows, 1.0);
    assert!(icr < 0.01, "ICR {icr} m from the centroid");
    assert!(
        pose_error_norm(rows.last().unwrap()) > 10.0,
        "it did turn: θ grows"
    );
}

#[test]
fn lessons_that_quote_an_rms_score_it_as_their_tests_do() {
    // Their RMS figures are over t ≥ 5 s (`tests/two_level_geso.rs`): the scenario says so, so
    // that the window, `skidpad run` and a sweep give the figure the lesson quotes.
    for name in [
        "ellipse_ice",
        "ellipse_ice_deep",
        "ellipse_ice_skid",
        "ellipse_ice_noisy",
        "ellipse_model_error",
    ] {
        let s = scenario::load(name, &[]).unwrap();
        assert_eq!(s.metric_from, 5.0, "{name}");
        let rows = run(name, &[]);
        let mut summary = skidpad::sim::Summary::for_scenario(&s);
        rows.iter().for_each(|r| summary.add(r));
        let late = rms(&rows, 5.0, s.duration, |r| r.e_pos);
        let whole = rms(&rows, 0.0, s.duration, |r| r.e_pos);
        let scored = summary.rms_position_error();
        assert!(
            (scored / late - 1.0).abs() < 1e-9,
            "{name}: {scored} m against {late} m"
        );
        assert!(whole != late, "{name}: the window makes a difference");
    }
}

/// ω / ω_kin of lesson_same_slip's skid steer after its 10 s, ω_kin = r (w_R − w_L) / 2c.
fn share_of_the_kinematic_turn(overrides: &[&str]) -> f64 {
    let rows = run("lesson_same_slip", overrides);
    let s = scenario::load("lesson_same_slip", &strings(overrides)).unwrap();
    let scenario::RobotConfig::SkidSteer(robot) = &s.robot else {
        panic!("a skid steer")
    };
    let [right, left] = s.wheels.rates;
    let kinematic = robot.r * (right - left) / (2.0 * robot.c);
    rows.last().unwrap().omega / kinematic
}

fn strings(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

#[test]
fn same_slip_any_speed_under_the_slip_law_and_not_under_tanh() {
    let slow = ["wheels.rates=[0.4, 0.2]"];
    let slip = share_of_the_kinematic_turn(&[]);
    let slip_slow = share_of_the_kinematic_turn(&slow);
    assert!((slip - 0.439).abs() < 5e-4, "slip law: {slip}");
    assert!(
        (slip_slow - 0.439).abs() < 5e-4,
        "slip law, slow: {slip_slow}"
    );
    assert!((slip - slip_slow).abs() < 5e-4, "{slip} vs {slip_slow}");
    // Without the cause (the slip law), the same two turns differ by 9 %.
    let tanh = share_of_the_kinematic_turn(&["terrain.law=tanh"]);
    let tanh_slow = share_of_the_kinematic_turn(&["terrain.law=tanh", slow[0]]);
    assert!((tanh - 0.436).abs() < 5e-4, "tanh: {tanh}");
    assert!((tanh_slow - 0.398).abs() < 5e-4, "tanh, slow: {tanh_slow}");
    assert!(
        (tanh / tanh_slow - 1.09).abs() < 0.01,
        "{tanh} vs {tanh_slow}"
    );
}

/// lesson_soft_tyre with `overrides`: (ω / (v/R) at the end, when ω first passed 1 rad/s).
fn soft_tyre_turn(overrides: &[&str]) -> (f64, Option<f64>) {
    let rows = run("lesson_soft_tyre", overrides);
    let asked = rows[0].v / 100.0;
    let spun = rows.iter().find(|r| r.omega.abs() > 1.0).map(|r| r.t);
    (rows.last().unwrap().omega / asked, spun)
}

#[test]
fn a_soft_tyre_spins_the_robot_out_above_b_sqrt_g_c_over_l() {
    let (b, l, g) = (0.15f64, 0.3 * 30.0 / 32.0, 9.81);
    let v_div = |c: f64| b * (g * c / l).sqrt();
    assert!((v_div(10.0) - 2.80).abs() < 0.005 && (v_div(20.0) - 3.96).abs() < 0.005);
    // At 3 m/s > v_div it spins out after 7 s.
    let (_, spun) = soft_tyre_turn(&[]);
    let t = spun.expect("it spins out at 3 m/s");
    assert!((t - 7.1).abs() < 0.3, "spun out at {t} s");
    // At 1.5 m/s it holds a turn 1 / (1 − v²/v_div²) = 1.40 times the asked rate.
    let slow = [
        "wheels.rates=[10.015, 9.985]",
        "initial.v=1.5",
        "initial.omega=0.015",
    ];
    let (share, spun) = soft_tyre_turn(&slow);
    let expected = 1.0 / (1.0 - (1.5 / v_div(10.0)).powi(2));
    assert!(
        spun.is_none() && (share - expected).abs() < 0.005,
        "{share} vs {expected}"
    );
    assert!((share - 1.40).abs() < 0.005);
    // Without the cause: a stiffer tyre holds 3 m/s at 2.35×, and so does a centre of mass on
    // the axle, at exactly the asked rate.
    let (share, spun) = soft_tyre_turn(&["terrain.slip_stiffness=20"]);
    let expected = 1.0 / (1.0 - (3.0 / v_div(20.0)).powi(2));
    assert!(
        spun.is_none() && (share - expected).abs() < 0.01,
        "{share} vs {expected}"
    );
    assert!((share - 2.35).abs() < 0.01);
    let (share, spun) = soft_tyre_turn(&["robot.d=0"]);
    assert!(spun.is_none() && (share - 1.0).abs() < 1e-3, "{share}");
}

/// The tuned ω_o of lesson_tune_worst_case over `over` (none: one condition) with `aggregate`,
/// on the scenario with `set`, searching 5–300 rad/s (log) with 40 candidates.
fn tuned_omega_o(set: &[&str], over: Option<&str>, aggregate: skidpad::tune::Aggregate) -> f64 {
    use skidpad::tune::{Conditions, Knob, Objective, Optimiser, Outcome, Over, Space, search};
    let base = scenario::load("lesson_tune_worst_case", &strings(set)).unwrap();
    let space = Space::new(
        vec![Knob::parse("controller.omega_o=5:300:log").unwrap()],
        &base,
    )
    .unwrap();
    let axes = over
        .map(|o| vec![Over::parse(o).unwrap()])
        .unwrap_or_default();
    let conditions = Conditions::new(axes).unwrap().overrides();
    let metric = skidpad::sweep::Metric::RmsEPos;
    let objective = Objective::new(base, space, conditions, metric, aggregate).unwrap();
    let candidates = search(&objective, Optimiser::NelderMead, 40, 0, &|_| {}, &|| false);
    let outcome = Outcome::of(candidates).unwrap();
    objective.space.values(&outcome.tuned().y)[0]
}

/// RMS e_pos of lesson_tune_worst_case at ω_o under each of `seeds` (noise on), and clean.
fn noisy_and_clean(omega_o: f64, seeds: &[u32]) -> (Vec<f64>, f64) {
    let gain = format!("controller.omega_o={omega_o}");
    let noisy = seeds
        .iter()
        .map(|seed| {
            let seed = format!("sensors.seed={seed}");
            let rows = run("lesson_tune_worst_case", &[&gain, &seed]);
            rms(&rows, 5.0, 25.0, |r| r.e_pos)
        })
        .collect();
    let rows = run("lesson_tune_worst_case", &[&gain, "sensors.kind=ideal"]);
    (noisy, rms(&rows, 5.0, 25.0, |r| r.e_pos))
}

#[test]
fn tuning_across_the_noise_beats_tuning_on_clean_sensors_in_the_worst_case() {
    use skidpad::tune::Aggregate;
    let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    // On clean sensors the tuner picks 128.9 rad/s, 0.28 mm.
    let clean = tuned_omega_o(&["sensors.kind=ideal"], None, Aggregate::Max);
    assert!((clean - 128.9).abs() < 0.05, "clean: ω_o = {clean}");
    let (clean_noisy, clean_clean) = noisy_and_clean(clean, &[0, 1, 2]);
    assert!((clean_clean - 0.28e-3).abs() < 0.005e-3, "{clean_clean}");
    assert!(
        (worst(&clean_noisy) - 50.0e-3).abs() < 0.05e-3,
        "{clean_noisy:?}"
    );
    // Tuned for the worst noise seed: 73.5 rad/s, 41.2 mm at worst.
    let robust = tuned_omega_o(&[], Some("sensors.seed=0,1,2"), Aggregate::Max);
    assert!((robust - 73.5).abs() < 0.05, "worst case: ω_o = {robust}");
    let (robust_noisy, robust_clean) = noisy_and_clean(robust, &[0, 1, 2]);
    assert!(
        (worst(&robust_noisy) - 41.2e-3).abs() < 0.05e-3,
        "{robust_noisy:?}"
    );
    // The scenario's own 30 rad/s: 47.9 mm at worst.
    let (own, _) = noisy_and_clean(30.0, &[0, 1, 2]);
    assert!((worst(&own) - 47.9e-3).abs() < 0.05e-3, "{own:?}");
    // Without the cause, the noise, the robust gain loses: 0.33 against 0.28 mm, a hundredth of
    // what the noise costs either.
    assert!((robust_clean - 0.33e-3).abs() < 0.005e-3, "{robust_clean}");
    assert!(robust_clean > clean_clean);
}
