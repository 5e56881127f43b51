//! The peak law (docs/model.md N) on the seed diff drive of the rapier plant: stops on locked
//! wheels at the sliding coefficient, a launch that spins its wheels, static friction at the
//! peak, and the slip law as its special case, bit for bit. The expected numbers are those of
//! docs/model.md N.4, from a numerical replica of the plant.

mod common;

use common::run;
use skidpad::sim::Row;

/// Where the robot came to rest (|v| ≤ 0.1 mm/s), or where it is at the end [m].
fn stopping_distance(rows: &[Row]) -> f64 {
    rows.iter()
        .find(|r| r.t > 0.0 && r.v.abs() <= 1e-4)
        .unwrap_or_else(|| rows.last().unwrap())
        .pose[0]
}

/// `brake_test` from 2.5 m/s under the peak law on `surface` at time step `dt`.
fn locked_stop(surface: &str, dt: f64) -> Vec<Row> {
    run(
        "brake_test",
        &[
            "terrain.law=peak",
            &format!("terrain.surface={surface}"),
            "initial.v=2.5",
            &format!("dt={dt}"),
            "duration=8",
        ],
    )
}

#[test]
fn locked_wheels_stop_at_the_sliding_coefficient_on_every_surface() {
    // N-T2: v0² / (2 μ_slide g), the replica's distances; the plant gives them to 1e-4.
    let expected = [
        ("dry_asphalt", 0.4191),
        ("wet_asphalt", 0.6246),
        ("cobblestone", 0.4564),
        ("snow", 2.4503),
        ("ice", 6.3711),
    ];
    for (surface, distance) in expected {
        for dt in [0.0005, 0.001, 0.002, 0.004] {
            let d = stopping_distance(&locked_stop(surface, dt));
            // Measured within 1e-4 of each at every dt; the held-rate rule is what holds dry
            // asphalt at 4 ms (0.987 without it).
            assert!(
                (d / distance - 1.0).abs() < 1e-3,
                "{surface} at dt = {dt}: {d} m against {distance} m"
            );
        }
    }
}

#[test]
fn a_launch_past_the_peak_spins_the_wheels_and_pulls_at_the_sliding_value() {
    // N-T5: 250 N m on both wheels from rest on wet asphalt.
    let rows = run(
        "brake_test",
        &[
            "terrain.law=peak",
            "terrain.surface=wet_asphalt",
            "initial.v=0",
            "wheels.mode=torque",
            "controller.value=[250, 250]",
            "duration=1",
        ],
    );
    let at = |t: f64| {
        rows.iter()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
            .unwrap()
    };
    let kappa = |t: f64| at(t).slip_ratio[0].unwrap();
    assert!(
        (kappa(0.01) - 0.997).abs() < 0.005,
        "κ(10 ms) = {}",
        kappa(0.01)
    );
    assert!(
        (kappa(0.1) - 0.97).abs() < 0.005,
        "κ(0.1 s) = {}",
        kappa(0.1)
    );
    let spin = at(0.5).wheel_rates[0].unwrap();
    assert!((113.0..=114.5).contains(&spin), "spin {spin} rad/s");
    // Measured 5.0197 m/s² (= 1.003 μ_slide g) and 5.2965 m/s.
    let a = (at(0.2).v - at(0.05).v) / 0.15;
    assert!((a - 5.019).abs() < 0.02 * 5.019, "a = {a} m/s²");
    let v = at(1.0).v;
    assert!((v - 5.297).abs() < 0.005 * 5.297, "v(1 s) = {v} m/s");
    // The telemetry (N10): μ stays μ_peak, μ_cap is the envelope the spinning wheel works under.
    let spinning = at(0.1);
    assert_eq!(spinning.mu[0], Some(0.8039));
    let cap = spinning.mu_cap[0].unwrap();
    assert!((cap - 0.51).abs() < 0.01, "μ_cap {cap} at slip 0.97");
}

#[test]
fn static_friction_is_the_peak_where_the_sliding_value_would_let_go() {
    // N-T10: parked on tan α = 0.8, between dry asphalt's μ_slide 0.76 and μ_peak 1.17.
    let slope = format!("terrain.slope_angle={}", 0.8f64.atan());
    let parked = run(
        "brake_test",
        &[
            "terrain.law=peak",
            "terrain.surface=dry_asphalt",
            "initial.v=0",
            &slope,
            "duration=10",
        ],
    );
    let creep = parked.last().unwrap().pose[0];
    // atanh(tan α / μ_peak) / k_rest × 10 s = 0.8361 mm; measured 0.8361 mm.
    let expected = (0.8f64 / 1.17).atanh() / 1e4 * 10.0;
    assert!(
        (creep - expected).abs() < 3e-5,
        "crept {creep} m, expected {expected} m"
    );
    // The cause: the same slope under the slip law at μ = μ_slide slides away.
    let sliding = run(
        "brake_test",
        &[
            "terrain.law=slip",
            "terrain.mu=0.76",
            "terrain.slip_stiffness=22.9",
            "initial.v=0",
            &slope,
            "duration=2",
        ],
    );
    let speed = sliding
        .iter()
        .find(|r| r.t >= 1.6)
        .map(|r| r.v.hypot(r.v_lat))
        .unwrap();
    // Measured 0.490 m/s after 1.6 s.
    assert!((speed - 0.5).abs() < 0.05, "{speed} m/s after 1.6 s");
}

#[test]
fn with_no_fall_the_peak_law_is_the_slip_law_bit_for_bit() {
    // N-T8: slide_ratio = 1 on bare μ (0.5, and wet asphalt's 0.8039 with its C = 21.6): a locked
    // brake, a 250 N m launch and a prescribed-rate turn, at dt = 1 and 4 ms.
    let cases: [&[&str]; 3] = [
        &["initial.v=2.5"],
        &[
            "initial.v=0",
            "wheels.mode=torque",
            "controller.value=[250, 250]",
        ],
        &[
            "initial.v=0.5",
            "wheels.mode=prescribed",
            "wheels.rates=[4, 2.5]",
        ],
    ];
    for mu in ["terrain.mu=0.5", "terrain.mu=0.8039"] {
        for case in cases {
            for dt in ["dt=0.001", "dt=0.004"] {
                let mut set = vec![mu, dt, "duration=1.5", "terrain.slip_stiffness=21.6"];
                set.extend_from_slice(case);
                let mut slip = set.clone();
                slip.push("terrain.law=slip");
                let mut peak = set;
                peak.extend(["terrain.law=peak", "terrain.slide_ratio=1"]);
                let (a, b) = (run("brake_test", &slip), run("brake_test", &peak));
                assert_eq!(a.len(), b.len());
                for (x, y) in a.iter().zip(&b) {
                    assert_eq!(
                        x.cells().map(|c| c.map(f64::to_bits)),
                        y.cells().map(|c| c.map(f64::to_bits)),
                        "{mu} {case:?} {dt} at t = {}",
                        x.t
                    );
                }
            }
        }
    }
}

/// `brake_test` from 2.5 m/s on wet asphalt with `more` overrides, stopped at rest.
fn stop_with(more: &[&str]) -> f64 {
    let mut overrides = vec![
        "terrain.law=peak",
        "terrain.surface=wet_asphalt",
        "initial.v=2.5",
        "duration=8",
    ];
    overrides.extend_from_slice(more);
    stopping_distance(&run("brake_test", &overrides))
}

#[test]
fn a_patch_a_schedule_step_and_a_users_surface_bring_their_own_sliding_coefficient() {
    // N-T2's distances v0² / (2 μ_slide g), on the place that names the surface.
    let on_wet = stop_with(&[]);
    assert!((on_wet / 0.6246 - 1.0).abs() < 1e-3, "{on_wet}");
    let snow_patch = stop_with(&[
        r#"terrain.patches=[{shape="rect", surface="snow", min=[-1.0, -1.0], max=[10.0, 1.0]}]"#,
    ]);
    assert!(
        (snow_patch / 2.4503 - 1.0).abs() < 1e-3,
        "snow patch: {snow_patch}"
    );
    // A patch beside the path changes nothing.
    let beside = stop_with(&[
        r#"terrain.patches=[{shape="rect", surface="snow", min=[-1.0, 2.0], max=[10.0, 3.0]}]"#,
    ]);
    assert_eq!(beside, on_wet);
    // A user's surface, from the first step by the schedule: 2.5² / (2 · 0.4 · 9.81) m.
    let mine = stop_with(&[
        "terrain.surfaces.rubber_on_tile={mu_peak=0.6, mu_slide=0.4, peak_slip=0.15, slip_stiffness=15.0}",
        r#"terrain.mu_schedule=[{t=0.0, surface="rubber_on_tile"}]"#,
    ]);
    let expected = 2.5 * 2.5 / (2.0 * 0.4 * 9.81);
    assert!(
        (mine / expected - 1.0).abs() < 1e-3,
        "{mine} against {expected}"
    );
    // The same user surface on the ground: the same stop, bit for bit.
    let ground = stop_with(&[
        "terrain.surfaces.rubber_on_tile={mu_peak=0.6, mu_slide=0.4, peak_slip=0.15, slip_stiffness=15.0}",
        "terrain.surface=rubber_on_tile",
    ]);
    assert_eq!(ground, mine);
}

#[test]
fn a_place_gives_a_mu_or_a_surface_and_a_users_surface_is_checked() {
    let check = |sets: &[&str]| {
        let mut args = vec!["check", "brake_test", "--set", "terrain.law=peak"];
        for set in sets {
            args.extend(["--set", set]);
        }
        let out = common::skidpad(&args);
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).to_string(),
            String::from_utf8_lossy(&out.stdout).to_string(),
        )
    };
    let (code, err, _) = check(&[
        r#"terrain.patches=[{shape="circle", mu=0.3, surface="snow", center=[0.0, 0.0], radius=1.0}]"#,
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("terrain.patches[0]") && err.contains("not both"),
        "{err}"
    );
    let (code, err, _) = check(&[r#"terrain.mu_schedule=[{t=1.0}]"#]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("terrain.mu_schedule[0]") && err.contains("needs mu"),
        "{err}"
    );
    let (code, err, _) = check(&[r#"terrain.mu_schedule=[{t=1.0, surface="gravel"}]"#]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("terrain.mu_schedule[0].surface")
            && err.contains("wet_asphalt")
            && err.contains("terrain.surfaces"),
        "{err}"
    );
    let (code, err, _) = check(&[
        "terrain.surfaces.snow={mu_peak=0.6, mu_slide=0.7, peak_slip=0.15, slip_stiffness=15.0}",
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("terrain.surfaces.snow: \"snow\" is a preset"),
        "{err}"
    );
    assert!(
        err.contains("terrain.surfaces.snow.mu_slide") && err.contains("(0, mu_peak = 0.6]"),
        "{err}"
    );
    // `check` lists every place's surface with its onset.
    let (code, _, out) = check(&[
        "terrain.surfaces.tile={mu_peak=0.6, mu_slide=0.4, peak_slip=0.15, slip_stiffness=15.0}",
        r#"terrain.patches=[{shape="circle", surface="tile", center=[0.0, 0.0], radius=1.0}]"#,
        r#"terrain.mu_schedule=[{t=1.0, surface="snow"}]"#,
    ]);
    assert_eq!(code, Some(0));
    assert!(
        out.contains("terrain.patches[0], tile: C = 15 1/rad, μ_peak = 0.6"),
        "{out}"
    );
    assert!(
        out.contains("terrain.mu_schedule[0] from 1 s, snow: C = 13 1/rad"),
        "{out}"
    );
    assert!(
        out.contains("terrain.surfaces.tile:") && out.contains("onset x_p = 0.1500"),
        "{out}"
    );
}

#[test]
fn a_surface_and_the_peak_law_are_keys_that_check_lists_and_refuses_out_of_range() {
    let ok = common::skidpad(&[
        "check",
        "brake_test",
        "--set",
        "terrain.law=peak",
        "--set",
        "terrain.surface=snow",
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let bad = common::skidpad(&["check", "brake_test", "--set", "terrain.surface=gravel"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("terrain.surface") && err.contains("wet_asphalt"),
        "{err}"
    );
    let ratio = common::skidpad(&[
        "check",
        "brake_test",
        "--set",
        "terrain.law=peak",
        "--set",
        "terrain.slide_ratio=1.5",
    ]);
    assert_eq!(ratio.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&ratio.stderr).contains("terrain.slide_ratio"));
}

#[test]
fn lesson_surfaces_locked_wheels_stop_on_the_sliding_value_and_a_third_shorter_without_the_fall() {
    // The lesson's numbers, and its cause removed: the slip law on the same surfaces has no fall
    // and stops at μ_peak.
    let expected = [
        ("dry_asphalt", 0.4191, 0.2723),
        ("wet_asphalt", 0.6246, 0.3963),
        ("cobblestone", 0.4564, 0.3190),
        ("snow", 2.4503, 1.7154),
    ];
    for (surface, with_peak, without) in expected {
        let set = format!("terrain.surface={surface}");
        let peak = stopping_distance(&run("lesson_surfaces", &[&set]));
        let slip = stopping_distance(&run("lesson_surfaces", &[&set, "terrain.law=slip"]));
        // Measured to the digits given.
        assert!((peak - with_peak).abs() < 2e-4, "{surface}: {peak} m");
        assert!(
            (slip - without).abs() < 2e-4,
            "{surface} without the fall: {slip} m"
        );
        let shorter = 1.0 - slip / peak;
        assert!((0.29..0.37).contains(&shorter), "{surface}: {shorter}");
    }
}

/// `brake_test` under the peak law on `surface`, the spins held at slip ratio `kappa` (N9).
fn held_slip(surface: &str, kappa: f64, v0: f64, dt: f64, duration: f64) -> Vec<Row> {
    run(
        "brake_test",
        &[
            "terrain.law=peak",
            &format!("terrain.surface={surface}"),
            &format!("initial.v={v0}"),
            "wheels.mode=slip",
            &format!("wheels.slip_ratio=[{kappa}, {kappa}]"),
            &format!("dt={dt}"),
            &format!("duration={duration}"),
        ],
    )
}

#[test]
fn the_ideal_slip_holder_brakes_at_the_peak_and_holds_its_slip() {
    // N-T3: κ = −σ_peak from 2.5 m/s: 1.0019 / 1.0028 × v0²/(2 μ_peak g) at 1 ms (wet / dry),
    // 1.0034 / 1.0058 at 4 ms; measured to the fourth digit.
    let g = 9.81;
    for (surface, sigma, mu_peak, at_1ms, at_4ms) in [
        ("wet_asphalt", 0.1307, 0.8039, 1.0019, 1.0034),
        ("dry_asphalt", 0.17, 1.17, 1.0028, 1.0058),
    ] {
        let ideal = 2.5f64.powi(2) / (2.0 * mu_peak * g);
        for (dt, ratio) in [(0.001, at_1ms), (0.004, at_4ms)] {
            let rows = held_slip(surface, -sigma, 2.5, dt, 1.0);
            let d = stopping_distance(&rows) / ideal;
            assert!((d - ratio).abs() < 2e-4, "{surface} at {dt}: {d}");
            // After the first held step, whose prediction has no last step to go by.
            for r in rows.iter().filter(|r| r.t > 5.0 * dt && r.v > 0.5) {
                let kappa = r.slip_ratio[0].unwrap();
                assert!(
                    (kappa + sigma).abs() < 1e-4,
                    "{surface} t = {}: κ = {kappa}",
                    r.t
                );
            }
        }
    }
}

#[test]
fn a_slip_sweep_stops_shortest_at_the_peak() {
    // N-T4 on wet asphalt: each within 1 % of the replica's distance, shortest at −σ_peak.
    let expected = [
        (-0.03, 0.5938),
        (-0.06, 0.4291),
        (-0.1, 0.3999),
        (-0.1307, 0.3970),
        (-0.2, 0.3994),
        (-0.3, 0.4122),
        (-0.5, 0.4635),
        (-0.8, 0.5813),
        (-0.95, 0.6217),
    ];
    let distances: Vec<f64> = expected
        .iter()
        .map(|&(kappa, want)| {
            let d = stopping_distance(&held_slip("wet_asphalt", kappa, 2.5, 0.001, 1.5));
            assert!(
                (d / want - 1.0).abs() < 0.01,
                "κ = {kappa}: {d} m against {want} m"
            );
            d
        })
        .collect();
    let shortest = distances
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0;
    assert_eq!(expected[shortest].0, -0.1307, "{distances:?}");
}

#[test]
fn traction_control_at_the_peak_pulls_half_again_as_hard_as_spinning_wheels() {
    // N-T6: κ = +σ_peak from rest on wet asphalt: v(1 s) = 7.871 / 7.869 / 7.855 / 7.805 m/s at
    // 0.5 / 1 / 2 / 4 ms, a = μ(σ_peak) g = 7.872 m/s²; 49 % more than N-T5's 5.297 m/s.
    for (dt, want) in [
        (0.0005, 7.871),
        (0.001, 7.869),
        (0.002, 7.855),
        (0.004, 7.805),
    ] {
        let rows = held_slip("wet_asphalt", 0.1307, 0.0, dt, 1.0);
        let v = rows.last().unwrap().v;
        assert!((v - want).abs() < 0.005 * want, "dt = {dt}: v(1 s) = {v}");
        if dt == 0.001 {
            let from = rows.iter().find(|r| r.t >= 0.05).unwrap();
            let a = (v - from.v) / (1.0 - from.t);
            assert!((a - 7.872).abs() < 0.005 * 7.872, "a = {a} m/s²");
            assert!(v / 5.297 > 1.45, "{v}");
        }
    }
}

/// Reversals of the spin increment (increments above 1e-4 rad/s that change sign).
fn reversals(rows: &[Row]) -> usize {
    let w: Vec<f64> = rows.iter().map(|r| r.wheel_rates[0].unwrap()).collect();
    let steps: Vec<f64> = w.windows(2).map(|p| p[1] - p[0]).collect();
    steps
        .windows(2)
        .filter(|d| d[0].abs() > 1e-4 && d[1].abs() > 1e-4 && d[0] * d[1] < 0.0)
        .count()
}

#[test]
fn a_constant_brake_torque_settles_below_the_peak_locks_above_it_and_never_chatters() {
    // N-T7: τ = −f r μ_peak N from rolling at 2.5 m/s on wet asphalt (N = m g / 2 = 156.96 N).
    let tau_peak = 0.15 * 0.8039 * 32.0 * 9.81 / 2.0;
    for dt in [0.001, 0.004] {
        for (f, settles, locks) in [
            (0.9, Some(0.055), None),
            (0.99, Some(0.10), None),
            (1.01, None, Some((0.066, 0.076))),
            (1.2, None, Some((0.0135, 0.016))),
            (3.0, None, Some((0.0025, 0.004))),
        ] {
            let tau = -f * tau_peak;
            let rows = run(
                "brake_test",
                &[
                    "terrain.law=peak",
                    "terrain.surface=wet_asphalt",
                    "initial.v=2.5",
                    "wheels.mode=torque",
                    &format!("controller.value=[{tau}, {tau}]"),
                    &format!("dt={dt}"),
                    "duration=0.2",
                ],
            );
            assert_eq!(reversals(&rows), 0, "f = {f} at dt = {dt}");
            let kappa = |t: f64| rows.iter().find(|r| r.t >= t).unwrap().slip_ratio[0].unwrap();
            if let Some(k) = settles {
                // Measured −0.0549 and −0.0986 at 0.1 s.
                assert!(
                    (kappa(0.1) + k).abs() < 0.006,
                    "f = {f}: κ = {}",
                    kappa(0.1)
                );
            }
            if let Some((from, to)) = locks {
                let lock = rows
                    .iter()
                    .find(|r| r.slip_ratio[0].unwrap() < -0.99)
                    .unwrap()
                    .t;
                assert!(
                    (from - dt..=to + dt).contains(&lock),
                    "f = {f} at dt = {dt}: locked at {lock} s"
                );
            }
        }
    }
}

/// Newton iterations a step and unconverged steps of `brake_test` with `set`.
fn solver_cost(set: &[&str]) -> (f64, u64) {
    let mut args = vec!["run", "brake_test", "--json"];
    for s in set {
        args.extend(["--set", s]);
    }
    let out = common::skidpad(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (
        summary["newton_iterations_per_step"].as_f64().unwrap(),
        summary["unconverged_steps"].as_u64().unwrap(),
    )
}

#[test]
fn the_solver_converges_in_a_few_newton_steps_under_the_peak_law() {
    // N-T11: no unconverged step, and at most 4 Newton iterations a step on average (measured
    // 1.13 for the locked stop and 1.16 for the held slip, whose robots rest after 0.5 s, and
    // 2.28 for the launch).
    let moving: [&[&str]; 3] = [
        &["terrain.surface=wet_asphalt", "initial.v=2.5"],
        &[
            "terrain.surface=wet_asphalt",
            "initial.v=0",
            "wheels.mode=torque",
            "controller.value=[250, 250]",
        ],
        &[
            "terrain.surface=wet_asphalt",
            "initial.v=2.5",
            "wheels.mode=slip",
            "wheels.slip_ratio=[-0.1307, -0.1307]",
        ],
    ];
    for set in moving {
        let mut with_law = vec!["terrain.law=peak"];
        with_law.extend_from_slice(set);
        let (mean, unconverged) = solver_cost(&with_law);
        assert!(
            (1.0..=4.0).contains(&mean),
            "{set:?}: {mean} iterations a step"
        );
        assert_eq!(unconverged, 0, "{set:?}");
    }
    // Parked on a slope, every law takes 8 a step (the creep at k_rest, not the envelope, sets
    // it): the peak law adds none.
    let parked = [
        "terrain.surface=dry_asphalt",
        "initial.v=0",
        "terrain.slope_angle=0.6747",
    ];
    let cost = |law: &str| {
        let mut set = vec![law];
        set.extend_from_slice(&parked);
        solver_cost(&set)
    };
    let (peak, slip) = (cost("terrain.law=peak"), cost("terrain.law=slip"));
    assert_eq!(peak, slip);
    assert!(peak.0 <= 8.0 && peak.1 == 0, "{peak:?}");
}

/// Where `lesson_abs` with `set` comes to rest (|v| ≤ 1 mm/s) [m].
fn abs_stop(set: &[&str]) -> f64 {
    let rows = run("lesson_abs", set);
    rows.iter()
        .find(|r| r.t > 0.0 && r.v <= 1e-3)
        .unwrap_or_else(|| rows.last().unwrap())
        .pose[0]
}

#[test]
fn the_tuner_finds_slip_gains_that_beat_locked_wheels_on_every_surface() {
    // Issue: the tuner takes the slip controller's gains over surfaces. The check is what the
    // plant did with the gains it wrote: each surface's stop, against locked wheels there.
    let dir = std::env::temp_dir().join(format!("skidpad-abs-tune-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("abs_tuned.toml");
    let tuned = common::skidpad(&[
        "tune",
        "lesson_abs",
        "--param",
        "controller.slip_kp=1:300:log",
        "--param",
        "controller.slip_ki=100:100000:log",
        "--over",
        "terrain.surface=wet_asphalt,dry_asphalt,snow",
        "--metric",
        "final_e_pos",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        tuned.status.success(),
        "{}",
        String::from_utf8_lossy(&tuned.stderr)
    );
    let file = out.to_str().unwrap();
    for (surface, locked) in [
        ("wet_asphalt", 0.6246),
        ("dry_asphalt", 0.4191),
        ("snow", 2.4503),
    ] {
        let set = format!("terrain.surface={surface}");
        let rows = run(file, &[&set, "duration=6"]);
        let stop = rows.last().unwrap().pose[0];
        // Measured 0.41, 0.31 and 1.75 m: about 0.7 of the locked stop on each.
        assert!(
            stop < 0.8 * locked,
            "{surface}: {stop} m against locked {locked} m"
        );
    }
}

#[test]
fn lesson_abs_the_slip_controller_stops_near_the_ideal_holder_and_without_the_peak_abs_wins_nothing()
 {
    let locked = abs_stop(&["wheels.mode=locked"]);
    let ideal = abs_stop(&["wheels.mode=slip", "wheels.slip_ratio=[-0.1307, -0.1307]"]);
    let controlled = abs_stop(&[]);
    // Measured 0.6246, 0.3970 and 0.4112 m.
    assert!((locked - 0.6246).abs() < 5e-4, "locked {locked} m");
    assert!((ideal - 0.3970).abs() < 5e-4, "held {ideal} m");
    assert!(
        (controlled - 0.4112).abs() < 2e-3,
        "slip controller {controlled} m"
    );
    assert!(
        controlled < ideal + 0.1 * (locked - ideal),
        "{controlled} m"
    );
    // A brake only resists its wheel's turning: once stopped the robot stays where it stopped
    // (before that rule the PI, still asking for κ* = −0.13, drove it backwards to −13 m/s).
    let rows = run("lesson_abs", &["duration=4"]);
    let end = rows.last().unwrap();
    assert!(end.v.abs() < 1e-3, "creeps at {} m/s", end.v);
    assert!(
        (end.pose[0] - controlled).abs() < 2e-3,
        "ends at {} m",
        end.pose[0]
    );
    // The cause removed: the same μ_peak and C with no fall. Locked wheels slide at μ_peak then,
    // and the three stop within 15 mm of one another (measured 0.3963, 0.3970, 0.4112 m).
    let no_peak = [
        "terrain.surface=none",
        "terrain.mu=0.8039",
        "terrain.slip_stiffness=21.6",
        "terrain.slide_ratio=1",
    ];
    let with = |extra: &[&str]| {
        let mut set = no_peak.to_vec();
        set.extend_from_slice(extra);
        abs_stop(&set)
    };
    let stops = [
        with(&["wheels.mode=locked"]),
        with(&["wheels.mode=slip", "wheels.slip_ratio=[-0.1307, -0.1307]"]),
        with(&[]),
    ];
    let spread =
        stops.iter().fold(0.0f64, |m, &s| m.max(s)) - stops.iter().fold(9.0f64, |m, &s| m.min(s));
    assert!(spread < 0.016, "{stops:?}");
}

#[test]
fn the_measured_slip_fails_where_the_ground_speed_lags_or_the_robot_stands() {
    // Under the pose noise of docs/model.md H.4 the observer must still follow the braking:
    // at ω_v = 40 rad/s the stop is 0.44 m, at 10 rad/s its lag reads the wheels as slipping
    // more than they do, the PI lets go, and the stop is longer than on locked wheels.
    let noisy = [
        "sensors.encoder_cpr=4096",
        "sensors.gyro_noise=0.005",
        "sensors.pose_noise_xy=0.005",
        "sensors.pose_noise_theta=0.005",
    ];
    let at = |omega_v: &str| {
        let mut set = noisy.to_vec();
        set.push(omega_v);
        abs_stop(&set)
    };
    let (fast, slow) = (at("controller.omega_v=40"), at("controller.omega_v=10"));
    // Measured 0.4405 and 0.8616 m.
    assert!((fast - 0.4405).abs() < 0.01, "ω_v = 40: {fast} m");
    assert!(slow > 0.625, "ω_v = 10: {slow} m");
    // From rest the slip ratio divides by the speed floor: traction control at κ* = 0.13
    // reaches 6.42 m/s in 1 s, between spinning wheels (5.30) and the ideal holder (7.87).
    let rows = run(
        "lesson_abs",
        &[
            "initial.v=0",
            "controller.slip_target=[0.13, 0.13]",
            "duration=1",
        ],
    );
    let v = rows.last().unwrap().v;
    assert!(
        (v - 6.42).abs() < 0.05,
        "traction control: {v} m/s after 1 s"
    );
}

#[test]
fn lesson_launch_spinning_wheels_lose_a_third_and_traction_control_wins_it_only_with_the_peak() {
    let v_end = |set: &[&str]| run("lesson_launch", set).last().unwrap().v;
    let control = [
        "controller.kind=slip_control",
        "controller.slip_target=[0.13, 0.13]",
    ];
    let holder = ["wheels.mode=slip", "wheels.slip_ratio=[0.1307, 0.1307]"];
    let (spinning, controlled, held) = (v_end(&[]), v_end(&control), v_end(&holder));
    // Measured 5.2965, 6.4224 and 7.8689 m/s.
    assert!((spinning - 5.297).abs() < 0.01, "{spinning}");
    assert!((controlled - 6.42).abs() < 0.05, "{controlled}");
    assert!((held - 7.869).abs() < 0.01, "{held}");
    // The cause removed: with no fall the spinning wheels pull at μ_peak (measured 7.886 m/s),
    // ahead of the slip controller.
    let no_peak = [
        "terrain.surface=none",
        "terrain.mu=0.8039",
        "terrain.slip_stiffness=21.6",
        "terrain.slide_ratio=1",
    ];
    let flat = v_end(&no_peak);
    assert!((flat - 7.886).abs() < 0.01, "{flat}");
    let mut flat_control = no_peak.to_vec();
    flat_control.extend_from_slice(&control);
    assert!(
        v_end(&flat_control) < flat,
        "traction control wins only where there is a peak"
    );
}
