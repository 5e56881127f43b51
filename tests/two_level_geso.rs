//! The two-level GESO with the traction rule (docs/model.md I) on the scenarios where the ice decides.
//! Every claim is checked against the same run without its cause: without the ice, without the
//! kinematic level, without the rule, without the skid term. RMS of e_pos over t ≥ 5 s unless
//! stated; "baseline" is computed torque on the same sensors.

mod common;

use common::{correlation, peak, rms, run};
use skidpad::sim::Row;

/// The seed's GESO: the dynamic level only (docs/model.md A.8).
const SEED: [&str; 2] = [
    "controller.kinematic_level=false",
    "controller.traction_rule=false",
];
const BASELINE: &str = "controller.kind=computed_torque";

fn late_rms(rows: &[Row]) -> f64 {
    rms(rows, 5.0, rows.last().unwrap().t, |r| r.e_pos)
}

/// The reference point is on the ice rectangle (−3, 4.5)–(3, 7.5), or left it under 2 s ago.
fn crossing_plus_2s(rows: &[Row]) -> Vec<&Row> {
    let on_ice = |r: &Row| r.pose[0].abs() <= 3.0 && (4.5..=7.5).contains(&r.pose[1]);
    let mut last_on = f64::NEG_INFINITY;
    rows.iter()
        .filter(|r| {
            if on_ice(r) {
                last_on = r.t;
            }
            r.t - last_on <= 2.0
        })
        .collect()
}

fn rms_of(rows: &[&Row]) -> f64 {
    (rows.iter().map(|r| r.e_pos * r.e_pos).sum::<f64>() / rows.len() as f64).sqrt()
}

#[test]
fn on_ice_the_two_level_geso_tracks_to_a_fraction_of_a_millimetre() {
    let two_level = late_rms(&run("ellipse_ice", &[]));
    let seed = late_rms(&run("ellipse_ice", &SEED));
    let baseline = late_rms(&run("ellipse_ice", &[BASELINE]));
    // Measured: 0.33 mm, 1.73 mm, 5.07 mm.
    assert!(two_level <= 6e-4, "two-level {two_level} m");
    assert!(
        seed >= 3.0 * two_level,
        "seed GESO {seed} m against {two_level} m"
    );
    assert!(
        baseline >= 3.0 * two_level,
        "baseline {baseline} m against {two_level} m"
    );
    // The kinematic level is the cause: with the rule alone the gain is gone.
    let rule_only = late_rms(&run("ellipse_ice", &["controller.kinematic_level=false"]));
    assert!(seed < 3.0 * rule_only, "rule only {rule_only} m");
}

#[test]
fn the_ice_costs_the_geso_and_hardly_the_baseline() {
    // Over the crossing plus 2 s, removing the ice patch lowers the RMS by at least half for
    // both GESOs; the baseline's error there is mostly the rolling resistance it does not
    // compensate, which the ice does not change.
    let without_ice = |extra: &[&str]| {
        let mut with: Vec<&str> = extra.to_vec();
        let iced = run("ellipse_ice", &with);
        with.push("terrain.patches=[]");
        let dry = run("ellipse_ice", &with);
        // The same time windows in both runs: those of the iced run.
        let window: Vec<f64> = crossing_plus_2s(&iced).iter().map(|r| r.t).collect();
        let dry_rows: Vec<&Row> = dry.iter().filter(|r| window.contains(&r.t)).collect();
        (rms_of(&crossing_plus_2s(&iced)), rms_of(&dry_rows))
    };
    for (name, extra) in [("two-level", &[][..]), ("seed", &SEED[..])] {
        let (iced, dry) = without_ice(extra);
        assert!(
            dry <= 0.5 * iced,
            "{name}: {dry} m dry against {iced} m on ice"
        );
    }
    let (iced, dry) = without_ice(&[BASELINE]);
    assert!(
        dry > 0.5 * iced,
        "baseline: {dry} m dry against {iced} m on ice"
    );
    // Most of the baseline's error is the rolling resistance: 5.1 mm with it, 1.7 mm without.
    let baseline = late_rms(&run("ellipse_ice", &[BASELINE]));
    let rolling_free = late_rms(&run(
        "ellipse_ice",
        &[BASELINE, "robot.rolling_resistance=0"],
    ));
    assert!(
        rolling_free < 0.5 * baseline,
        "{rolling_free} m without C_rr, {baseline} m with"
    );
    // The GESO estimates the rolling resistance: without it its error is the same (1.7 mm).
    let seed = late_rms(&run("ellipse_ice", &SEED));
    let mut no_rolling = SEED.to_vec();
    no_rolling.push("robot.rolling_resistance=0");
    let seed_rolling_free = late_rms(&run("ellipse_ice", &no_rolling));
    assert!(
        (seed / seed_rolling_free - 1.0).abs() < 0.2,
        "seed GESO: {seed} m with C_rr, {seed_rolling_free} m without"
    );
}

#[test]
fn the_kinematic_estimate_follows_the_true_skid_on_the_ice() {
    let rows = run("ellipse_ice", &[]);
    let window = crossing_plus_2s(&rows);
    let d2: Vec<f64> = window
        .iter()
        .map(|r| r.kinematic_estimate.unwrap()[1])
        .collect();
    let truth: Vec<f64> = window.iter().map(|r| -r.v_lat).collect();
    let c = correlation(&d2, &truth);
    assert!(c >= 0.7, "d̂2 against −v_lat: correlation {c}");
}

/// The traction-loss claims of `ellipse_ice_deep` and `ellipse_ice_skid`.
fn traction_claims(name: &str) {
    let wound_up = run(name, &SEED);
    let fastest = |rows: &[Row]| {
        peak(rows, |r| {
            r.wheel_rates[0]
                .unwrap()
                .abs()
                .max(r.wheel_rates[1].unwrap().abs())
        })
    };
    assert!(
        late_rms(&wound_up) >= 0.5,
        "{name}: seed GESO {} m",
        late_rms(&wound_up)
    );
    // The ice is the cause: on the same path without it the seed GESO tracks (1.3, 2.5 mm).
    let mut dry = SEED.to_vec();
    dry.push("terrain.patches=[]");
    let dry = late_rms(&run(name, &dry));
    assert!(dry < 0.01, "{name} without the ice: seed GESO {dry} m");
    assert!(
        fastest(&wound_up) >= 0.9 * 120.0,
        "{name}: wheels at {}",
        fastest(&wound_up)
    );
    let ruled = run(name, &[]);
    let baseline = late_rms(&run(name, &[BASELINE]));
    let e = late_rms(&ruled);
    assert!(
        e <= 1.2 * baseline,
        "{name}: {e} m against the baseline's {baseline} m"
    );
    let last = ruled.last().unwrap().e_pos;
    assert!(last <= 5e-3, "{name}: final error {last} m");
    // Far from the free speed: 36.6 and 65.006 rad/s measured (docs/guide/tuning.md's "at most 65.0").
    assert!(
        fastest(&ruled) <= 65.1,
        "{name}: wheels at {}",
        fastest(&ruled)
    );
    assert!(
        ruled.iter().any(|r| r.traction_flag == Some(true)),
        "{name}: the flag goes up"
    );
    // Without the rule the two-level GESO winds up as well.
    let unruled = run(name, &["controller.traction_rule=false"]);
    let e = late_rms(&unruled);
    assert!(e > 1.2 * baseline, "{name} without the rule: {e} m");
}

#[test]
fn where_traction_runs_out_the_rule_keeps_the_geso_as_good_as_the_baseline() {
    traction_claims("ellipse_ice_deep");
    traction_claims("ellipse_ice_skid");
}

#[test]
fn a_model_error_is_what_the_dynamic_level_compensates() {
    let seed = late_rms(&run("ellipse_model_error", &SEED));
    let baseline = late_rms(&run("ellipse_model_error", &[BASELINE]));
    let two_level = late_rms(&run("ellipse_model_error", &[]));
    // Measured: 1.4 mm, 102 mm, 0.1 mm.
    assert!(seed <= 2e-3, "seed GESO {seed} m");
    assert!(baseline >= 0.05, "baseline {baseline} m");
    assert!(two_level <= 5e-4, "two-level {two_level} m");
}

#[test]
fn with_sensor_noise_the_observer_bandwidth_must_come_down() {
    let fast = late_rms(&run(
        "ellipse_ice_noisy",
        &[SEED[0], SEED[1], "controller.omega_o=100"],
    ));
    let slow = late_rms(&run("ellipse_ice_noisy", &SEED));
    // Measured: 0.71 m and 16 mm.
    assert!(fast >= 0.3, "ω_o = 100: {fast} m");
    assert!(slow <= 0.03, "ω_o = 30: {slow} m");
    let two_level = late_rms(&run("ellipse_ice_noisy", &[]));
    let baseline = late_rms(&run("ellipse_ice_noisy", &[BASELINE]));
    assert!(
        two_level <= 1.1 * baseline,
        "{two_level} m against {baseline} m"
    );
    // At ω_o = 100 it is the rule that saves the two-level GESO: the chattering wheels slip,
    // the flag goes up and the estimates decay (15 mm); without the rule it is lost (1.1 m).
    let ruled = late_rms(&run("ellipse_ice_noisy", &["controller.omega_o=100"]));
    let unruled = late_rms(&run(
        "ellipse_ice_noisy",
        &["controller.omega_o=100", "controller.traction_rule=false"],
    ));
    assert!(ruled <= 0.03, "ω_o = 100 with the rule: {ruled} m");
    assert!(unruled >= 0.3, "ω_o = 100 without the rule: {unruled} m");
    let other = late_rms(&run("ellipse_ice_noisy", &["sensors.seed=2"]));
    assert!(
        (other / two_level - 1.0).abs() <= 0.2,
        "two noise draws: {two_level} m and {other} m"
    );
}

/// The torque chatter of the right wheel over t ≥ 5 s: the RMS of its deviation from a 0.1 s
/// moving mean [N m].
fn torque_chatter(rows: &[Row]) -> f64 {
    let tau: Vec<f64> = rows
        .iter()
        .filter(|r| r.t >= 5.0)
        .map(|r| r.torque.unwrap()[0])
        .collect();
    let k = 50;
    let deviation: Vec<f64> = (0..tau.len())
        .map(|i| {
            let window = &tau[i.saturating_sub(k)..(i + k).min(tau.len())];
            tau[i] - window.iter().sum::<f64>() / window.len() as f64
        })
        .collect();
    (deviation.iter().map(|d| d * d).sum::<f64>() / deviation.len() as f64).sqrt()
}

#[test]
fn noise_loses_the_fast_geso_only_where_the_ice_cannot_carry_its_chatter() {
    let fast = [SEED[0], SEED[1], "controller.omega_o=100"];
    let with = |extra: &[&str]| -> Vec<String> {
        fast.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let runs = |extra: &[&str]| {
        let overrides = with(extra);
        let refs: Vec<&str> = overrides.iter().map(String::as_str).collect();
        run("ellipse_ice_noisy", &refs)
    };
    // The same noise on dry ground, or with the patch at μ = 0.5: ω_o = 100 tracks (1.3 mm
    // measured in both). The ice at μ = 0.15 is what loses it (0.71 m).
    let dry = runs(&["terrain.patches=[]"]);
    let grippy = late_rms(&runs(&["terrain.patches.0.mu=0.5"]));
    assert!(late_rms(&dry) <= 3e-3, "dry: {} m", late_rms(&dry));
    assert!(grippy <= 3e-3, "patch at μ = 0.5: {grippy} m");
    assert!(late_rms(&runs(&[])) >= 0.3, "on the ice it is lost");
    // The two-level GESO without the rule, dry: 0.47 mm measured (1.1 m on the ice).
    let two_level = late_rms(&run(
        "ellipse_ice_noisy",
        &[
            "controller.omega_o=100",
            "controller.traction_rule=false",
            "terrain.patches=[]",
        ],
    ));
    assert!(two_level <= 1.5e-3, "two-level, dry: {two_level} m");
    // The cause: the noise makes the torques chatter (4.9 N m measured) by more than the grip
    // a wheel has on the ice, r μ N = 0.15 · 0.15 · 32 g / 2 = 3.5 N m; without noise they do not.
    let grip = 0.15 * 0.15 * 32.0 * 9.81 / 2.0;
    let chatter = torque_chatter(&dry);
    assert!(
        chatter > grip && chatter < 2.0 * grip,
        "{chatter} N m against {grip} N m"
    );
    let quiet = runs(&[
        "terrain.patches=[]",
        "sensors.encoder_cpr=0",
        "sensors.gyro_noise=0",
        "sensors.pose_noise_xy=0",
        "sensors.pose_noise_theta=0",
    ]);
    assert!(
        torque_chatter(&quiet) < 0.01,
        "without noise: {} N m",
        torque_chatter(&quiet)
    );
    // At ω_o = 30 the 16 mm on the ice is the same interplay: dry, the same noise costs 1.3 mm.
    let slow_dry = late_rms(&run(
        "ellipse_ice_noisy",
        &[SEED[0], SEED[1], "terrain.patches=[]"],
    ));
    let slow_ice = late_rms(&run("ellipse_ice_noisy", &SEED));
    assert!(
        slow_dry <= 3e-3 && slow_ice >= 4.0 * slow_dry,
        "{slow_dry} m dry, {slow_ice} m"
    );
    // The lesson's figures, for the two-level GESO it opens on: about 1.5 cm on the ice at
    // ω_o = 30 against half a millimetre dry (15.4 and 0.46 mm measured).
    let lesson_ice = late_rms(&run("ellipse_ice_noisy", &[]));
    let lesson_dry = late_rms(&run("ellipse_ice_noisy", &["terrain.patches=[]"]));
    assert!(
        (0.01..=0.02).contains(&lesson_ice),
        "{lesson_ice} m on the ice"
    );
    assert!(lesson_dry <= 1e-3, "{lesson_dry} m dry");
}

/// Mean lateral error e2 of (A27) over [10, 15] s and the mean skid d2 = −v_lat there.
fn hillside(extra: &[&str]) -> (f64, f64) {
    let rows = run("hillside", extra);
    let window: Vec<&Row> = rows.iter().filter(|r| r.t >= 10.0).collect();
    let n = window.len() as f64;
    let e2 = window
        .iter()
        .map(|r| {
            let (s, c) = r.pose[2].sin_cos();
            s * r.error[0] - c * r.error[1]
        })
        .sum::<f64>()
        / n;
    let d2 = window.iter().map(|r| -r.v_lat).sum::<f64>() / n;
    (e2, d2)
}

#[test]
fn on_a_hillside_the_skid_term_makes_the_robot_crab_into_the_slope() {
    let (e2, d2) = hillside(&[]);
    assert!(e2.abs() <= 1e-3, "with the skid term: e2 = {e2} m");
    assert!(d2.abs() > 0.01, "the slope makes it skid: d2 = {d2} m/s");
    let (e2, d2) = hillside(&["controller.skid_compensation=false"]);
    // (I3) without the term: e2 = k3 d2 / (k2 v_r) with k2 = 1, k3 = 2, v_r = 2 m/s.
    let expected = 2.0 * d2 / (1.0 * 2.0);
    assert!(
        (e2 / expected - 1.0).abs() <= 0.2,
        "without it: e2 = {e2} m against {expected} m"
    );
}

#[test]
fn the_guide_table_gives_what_these_runs_measure() {
    // docs/guide/tuning.md's table "The two-level GESO and the traction rule", row by row: scenario, extra
    // overrides, then RMS of e_pos over t ≥ 5 s [m] for the baseline, the seed GESO and the
    // two-level GESO with the rule, as printed there. Each is checked to 3 %.
    let table: [(&str, &[&str], [f64; 3]); 6] = [
        (
            "ellipse_ice",
            &["terrain.patches=[]"],
            [4.9e-3, 1.31e-3, 0.15e-3],
        ),
        ("ellipse_ice", &[], [5.05e-3, 1.69e-3, 0.30e-3]),
        ("ellipse_ice_deep", &[], [59.2e-3, 0.745, 62.2e-3]),
        ("ellipse_ice_skid", &[], [137.7e-3, 2.39, 138.2e-3]),
        ("ellipse_model_error", &[], [102.3e-3, 1.37e-3, 0.134e-3]),
        ("ellipse_ice_noisy", &[], [16.9e-3, 16.3e-3, 15.4e-3]),
    ];
    for (name, extra, printed) in table {
        for (column, controller) in [&[BASELINE][..], &SEED[..], &[][..]].iter().enumerate() {
            let overrides: Vec<&str> = extra.iter().chain(controller.iter()).copied().collect();
            let measured = late_rms(&run(name, &overrides));
            assert!(
                (measured / printed[column] - 1.0).abs() <= 0.03,
                "{name} {extra:?} column {column}: measured {measured} m, printed {} m",
                printed[column]
            );
        }
    }
}
