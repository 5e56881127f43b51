//! The slip law of docs/model.md K on the rapier plant: K-T1 to K-T9, each against its value from
//! the steady-state analysis or from physics, and each claim also without its cause (the same
//! run under the tanh law, or with the cause taken away).

mod common;

use common::{deceleration, run};
use glam::DVec2;
use skidpad::plant::rapier::ContactLaw;
use skidpad::plant::rapier::law::{ContactMotion, FrictionLaw, SlipLaw, TanhLaw};
use skidpad::scenario::{self, Surface};
use skidpad::sim::{Row, Sim};

const G: f64 = 9.81;

/// The seed skid steer's wheel radius and half track [m] (B1).
const SS_R: f64 = 0.0265;
const SS_C: f64 = 0.034;
/// The seed diff drive: half track [m], and the centre of mass behind the axle,
/// l = d m_c / (m_c + 2 m_w) [m] (A1).
const DD_B: f64 = 0.15;
const DD_L: f64 = 0.3 * 30.0 / 32.0;
const DD_R: f64 = 0.15;

/// Runs `name` with `overrides` and returns the rows with the solver's mean Newton iterations
/// and its count of non-converged steps (K-T9).
fn run_counting(name: &str, overrides: &[String]) -> (Vec<Row>, f64, u64) {
    let scenario = scenario::load(name, overrides).expect("the scenario is valid");
    let mut sim = Sim::new(&scenario);
    let mut rows = Vec::new();
    sim.run(|row| rows.push(*row))
        .unwrap_or_else(|d| panic!("{name} {overrides:?}: {d}"));
    let report = sim.solver_report();
    (
        rows,
        report.iterations as f64 / report.steps as f64,
        report.unconverged,
    )
}

fn strings(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

/// The solver's work over every run of this file must stay within K-T9; each test checks its
/// own runs.
fn assert_solver_cost(label: &str, mean_iterations: f64, unconverged: u64) {
    assert_eq!(unconverged, 0, "{label}: non-converged solves (K-T9)");
    assert!(
        mean_iterations <= 4.0,
        "{label}: {mean_iterations} Newton iterations a step (K-T9)"
    );
}

// ---------------------------------------------------------------- K-T1: the law itself

/// A contact on a bare μ with the slip stiffness C = 10 (K3).
fn motion(ground: DVec2, rim: f64, mu: f64) -> ContactMotion {
    ContactMotion {
        ground,
        forward: DVec2::X,
        rim,
        capacity: mu * 9.81,
        mu,
        surface: Surface {
            stiffness: 10.0,
            mu_peak: mu,
            peak_slip: 0.15,
            mu_slide: mu,
        },
    }
}

#[test]
fn k_t1_the_slip_law_is_d4_with_the_gain_c_over_mu_v() {
    let law = SlipLaw {
        v_eps: 1e-4,
        k_rest: 1e4,
    };
    for (ground, rim, mu) in [
        (DVec2::new(1.0, 0.02), 1.05, 0.5),
        (DVec2::new(-0.3, 0.1), -0.2, 1.0),
        (DVec2::new(5.0, -0.4), 0.0, 0.2),
        (DVec2::new(0.02, 0.01), 0.03, 1.5),
    ] {
        let m = motion(ground, rim, mu);
        let v = m.reference_speed(1e-4);
        assert!(v > 10.0 / (mu * 1e4), "a sliding contact, not capped");
        let frozen = law.freeze(&m);
        let tanh = TanhLaw {
            k_f: 10.0 / (mu * v),
            k_rest: 10.0 / (mu * v),
        }
        .freeze(&m);
        let s = m.slip();
        let (f_slip, _) = frozen.force(s);
        let (f_tanh, _) = tanh.force(s);
        assert!(
            (f_slip - f_tanh).length() <= 1e-12 * f_tanh.length(),
            "(K4): {f_slip} vs {f_tanh}"
        );
        // (K3) written out: μN tanh((C/μ)|σ|) σ̂ with σ = s / V.
        let sigma = s / v;
        let expected = m.capacity * (10.0 / mu * sigma.length()).tanh() * sigma.normalize();
        assert!((f_slip - expected).length() <= 1e-12 * expected.length());
        assert!(f_slip.length() <= m.capacity, "|F| ≤ μN");
        assert!(
            -f_slip.dot(s) <= 0.0,
            "the force on the chassis opposes the slip"
        );
        assert!(frozen.k <= 1e4, "k ≤ k_rest");
    }
    // Small slip: F = N C σ, the slope −N C (per unit load: C).
    let m = motion(DVec2::new(1.0, 1e-7), 1.0, 0.5);
    let (f, _) = law.freeze(&m).force(m.slip());
    let slope = f.y / (m.slip().y / m.reference_speed(1e-4)) / 9.81;
    assert!((slope / 10.0 - 1.0).abs() < 1e-4, "slope {slope}");
    // At rest the cap holds: the gain is k_rest, whatever V is below C / (μ k_rest).
    let still = law.freeze(&motion(DVec2::new(1e-5, 0.0), 0.0, 0.5));
    assert_eq!(still.k, 1e4);
    // μ = 0: no force.
    let ice = law.freeze(&motion(DVec2::new(1.0, 0.3), 0.5, 0.0));
    assert_eq!(ice.force(DVec2::new(0.5, 0.3)).0, DVec2::ZERO);
}

// ---------------------------------------------------------------- K-T2, K-T3: the skid steer's turn

/// The seed skid steer on prescribed rates [10, 5]·scale, μ = 1, after 20 s:
/// (ω / ω_kin, x_ICR [m]), with ω_kin = r (w_R − w_L) / (2c).
fn skid_steer_turn(scale: f64, extra: &[&str]) -> (f64, f64) {
    let (right, left) = (10.0 * scale, 5.0 * scale);
    let mut overrides = strings(&[
        "terrain.mu=1",
        "wheels.mode=prescribed",
        "controller.kind=open_loop",
        "controller.signal=torque",
        "controller.value=[0, 0]",
        "duration=20",
    ]);
    overrides.push(format!("wheels.rates=[{right}, {left}]"));
    overrides.extend(extra.iter().map(|s| s.to_string()));
    let (rows, mean, unconverged) = run_counting("ssmr_rapier_gamma8", &overrides);
    assert_solver_cost(&format!("turn ×{scale} {extra:?}"), mean, unconverged);
    let last = rows.last().unwrap();
    let kinematic = SS_R * (right - left) / (2.0 * SS_C);
    (last.omega / kinematic, -last.v_lat / last.omega)
}

#[test]
fn k_t2_under_the_slip_law_the_turn_does_not_depend_on_speed() {
    let slip = ["terrain.law=slip", "terrain.slip_stiffness=10"];
    let (slow, slow_icr) = skid_steer_turn(0.05, &slip);
    let (fast, fast_icr) = skid_steer_turn(0.2, &slip);
    assert!((slow - 0.43906).abs() < 5e-4, "×0.05: ω/ω_kin = {slow}");
    assert!((fast - 0.43895).abs() < 5e-4, "×0.2: ω/ω_kin = {fast}");
    assert!((slow - fast).abs() < 5e-4, "{slow} vs {fast}");
    assert!((slow_icr + 6.79e-3).abs() < 0.15e-3, "x_ICR {slow_icr}");
    assert!((fast_icr + 6.72e-3).abs() < 0.15e-3, "x_ICR {fast_icr}");
}

#[test]
fn k_t2_prime_under_the_tanh_law_the_same_turn_varies_with_speed() {
    // (D4) alone: k_rest = k_f, so that no rest blend acts.
    let tanh = ["terrain.law=tanh", "terrain.k_f=100", "terrain.k_rest=100"];
    let (slow, slow_icr) = skid_steer_turn(0.05, &tanh);
    let (fast, fast_icr) = skid_steer_turn(0.2, &tanh);
    assert!((slow - 0.4350).abs() < 5e-4, "×0.05: ω/ω_kin = {slow}");
    assert!((fast - 0.4365).abs() < 5e-4, "×0.2: ω/ω_kin = {fast}");
    assert!((slow_icr + 4.40e-3).abs() < 0.15e-3, "x_ICR {slow_icr}");
    assert!((fast_icr + 5.30e-3).abs() < 0.15e-3, "x_ICR {fast_icr}");
    // The change across speeds that the slip law takes away: 0.35 % and 0.9 mm.
    assert!(fast - slow > 1e-3, "{slow} → {fast}");
    assert!(slow_icr - fast_icr > 0.6e-3, "{slow_icr} → {fast_icr}");
}

#[test]
fn k_t3_the_turn_depends_on_c_and_not_on_v_eps() {
    for (c, expected) in [(5.0, 0.42947), (10.0, 0.43895), (20.0, 0.44137)] {
        let stiffness = format!("terrain.slip_stiffness={c}");
        let (ratio, _) = skid_steer_turn(0.2, &["terrain.law=slip", &stiffness]);
        assert!((ratio - expected).abs() < 5e-4, "C = {c}: {ratio}");
    }
    let (low, _) = skid_steer_turn(0.2, &["terrain.law=slip", "terrain.v_eps=1e-4"]);
    let (high, _) = skid_steer_turn(0.2, &["terrain.law=slip", "terrain.v_eps=0.01"]);
    assert!((low - high).abs() < 1e-4, "v_eps: {low} vs {high}");
}

// ---------------------------------------------------------------- K-T4, K-T5: the diff drive's circle

/// The seed diff drive on prescribed rates that roll it at `v` around a circle of radius 5 m,
/// μ = 0.5, no caster force, for `duration` seconds.
fn dd_circle(v: f64, duration: f64, extra: &[&str]) -> (Vec<Row>, f64, u64) {
    let radius = 5.0;
    let omega = v / radius;
    let right = (v + DD_B * omega) / DD_R;
    let left = (v - DD_B * omega) / DD_R;
    let mut overrides = strings(&[
        "terrain.law=slip",
        "terrain.mu=0.5",
        "wheels.mode=prescribed",
        "controller.kind=open_loop",
        "controller.signal=torque",
        "controller.value=[0, 0]",
        "initial.pose=[0, 0, 0]",
    ]);
    overrides.push(format!("wheels.rates=[{right}, {left}]"));
    overrides.push(format!("initial.v={v}"));
    overrides.push(format!("initial.omega={omega}"));
    overrides.push(format!("duration={duration}"));
    overrides.extend(extra.iter().map(|s| s.to_string()));
    // brake_test: the seed diff drive on the rapier plant, with no caster.
    run_counting("brake_test", &overrides)
}

/// v_fold of the diff drive at μ = 0.5, R = 5 m, C = 10 (the steady-state analysis of K.1).
const V_FOLD: f64 = 1.878;

#[test]
fn k_t4_the_diff_drive_holds_its_circle_below_the_fold_and_spins_out_above() {
    for v_eps in ["terrain.v_eps=1e-4", "terrain.v_eps=0.05"] {
        let below = 0.97 * V_FOLD;
        let (rows, mean, unconverged) = dd_circle(below, 30.0, &[v_eps]);
        assert_solver_cost("below the fold", mean, unconverged);
        let last = rows.last().unwrap();
        assert!(
            (last.omega / 0.70271 - 1.0).abs() < 5e-3,
            "{v_eps}: ω = {}",
            last.omega
        );
        let five_before = &rows[rows.len() - 5001];
        assert!(
            (last.omega - five_before.omega).abs() < 1e-5,
            "{v_eps}: steady, ω drifted {}",
            last.omega - five_before.omega
        );
        let above = 1.03 * V_FOLD;
        let (rows, mean, unconverged) = dd_circle(above, 20.0, &[v_eps]);
        assert_solver_cost("above the fold", mean, unconverged);
        let spin = rows.iter().find(|r| r.omega > 4.0 * above / 5.0);
        assert!(spin.is_some(), "{v_eps}: at {above} m/s it spins out");
    }
}

#[test]
fn k_t5_the_linear_yaw_balance_and_cornering_stiffness() {
    let v = 0.5;
    for c in [10.0, 20.0] {
        let stiffness = format!("terrain.slip_stiffness={c}");
        let (rows, mean, unconverged) = dd_circle(v, 20.0, &[&stiffness]);
        assert_solver_cost("yaw balance", mean, unconverged);
        let last = rows.last().unwrap();
        // (K7): ω / (v/R) = 1 / (1 − l v² / (g C b²)), tan α at P0 = −ω v / (g C).
        let ratio = 1.0 / (1.0 - DD_L * v * v / (G * c * DD_B * DD_B));
        let measured = last.omega / (v / 5.0);
        assert!(
            (measured - ratio).abs() < 5e-4,
            "C = {c}: {measured} vs {ratio}"
        );
        let tan_alpha = -last.omega * last.v / (G * c);
        let at_p0 = last.v_lat / last.v;
        assert!(
            (at_p0 / tan_alpha - 1.0).abs() < 0.03,
            "C = {c}: tan α = {at_p0} vs {tan_alpha}"
        );
        // The telemetry's tan α of the axle wheels (K8) is the same slip angle.
        for (i, a) in last.tan_alpha.iter().take(2).enumerate() {
            let a = a.expect("the rapier plant reports tan α");
            assert!((a / tan_alpha - 1.0).abs() < 0.05, "wheel {i}: {a}");
        }
    }
}

#[test]
fn k_t5_without_the_cause_a_rigid_tyre_has_no_yaw_amplification() {
    // C → ∞ is rigid Coulomb friction (K7): the same circle at C = 1000 keeps ω = v/R.
    let (rows, _, _) = dd_circle(0.5, 20.0, &["terrain.slip_stiffness=1000"]);
    let last = rows.last().unwrap();
    let measured = last.omega / 0.1;
    assert!((measured - 1.0).abs() < 5e-4, "{measured}");
}

#[test]
fn n_t9_small_slips_are_the_slip_law_under_the_peak_law_bit_for_bit() {
    // N-T9: K-T5's circles (C = 10 and 20) and K-T4's below the fold never pass the onset of a
    // bare μ = 0.5 (x_p = max(0.15, 3 μ / C)), so the peak law with its fall (slide_ratio 0.7)
    // gives the slip law's motion exactly.
    for (v, c, duration, ratio) in [
        (0.5, 10.0, 20.0, 1.03290),
        (0.5, 20.0, 20.0, 1.01619),
        (0.97 * V_FOLD, 10.0, 30.0, 1.9286),
    ] {
        let stiffness = format!("terrain.slip_stiffness={c}");
        let (slip, ..) = dd_circle(v, duration, &[&stiffness]);
        let (peak, ..) = dd_circle(
            v,
            duration,
            &[&stiffness, "terrain.law=peak", "terrain.slide_ratio=0.7"],
        );
        let motion = |r: &Row| (r.pose, r.v, r.v_lat, r.omega, r.slip_ratio, r.tan_alpha);
        assert!(
            slip.iter().map(motion).eq(peak.iter().map(motion)),
            "v = {v}, C = {c}: the laws part"
        );
        let measured = peak.last().unwrap().omega / (v / 5.0);
        assert!(
            (measured - ratio).abs() < 5e-4,
            "v = {v}, C = {c}: {measured}"
        );
        // Why they agree: every wheel's slip stays short of the onset, where the envelope is
        // still μ_peak (the telemetry's μ_cap says so).
        let onset = 0.15_f64.max(3.0 * 0.5 / c);
        let largest = peak
            .iter()
            .flat_map(|r| r.slip_ratio.iter().take(2).chain(&r.tan_alpha[..2]))
            .flatten()
            .fold(0.0_f64, |m, s| m.max(s.abs()));
        assert!(largest < onset, "v = {v}, C = {c}: |σ| reached {largest}");
        assert!(
            peak.iter()
                .all(|r| r.mu_cap[..2].iter().all(|cap| *cap == Some(0.5))),
            "v = {v}, C = {c}: an envelope fell"
        );
    }
}

// ---------------------------------------------------------------- K-T6, K-T7: braking and holding

#[test]
fn k_t6_locked_wheels_brake_at_mu_g_tanh_c_over_mu() {
    for c in [5.0, 10.0] {
        for mu in [0.2, 0.5, 1.0] {
            for v0 in [2.0, 6.0] {
                let overrides = vec![
                    "terrain.law=slip".to_string(),
                    format!("terrain.slip_stiffness={c}"),
                    format!("terrain.mu={mu}"),
                    format!("initial.v={v0}"),
                    format!("duration={}", v0 / (mu * G) + 0.5),
                ];
                let (rows, mean, unconverged) = run_counting("brake_test", &overrides);
                assert_solver_cost("brake", mean, unconverged);
                let a = deceleration(&rows, v0);
                let expected = mu * G * (c / mu).tanh();
                assert!(expected >= 0.9999 * mu * G);
                assert!((a / expected - 1.0).abs() < 0.02, "{overrides:?}: a = {a}");
                let last = rows.last().unwrap();
                assert!(last.v.abs() < 1e-3, "at rest: v = {}", last.v);
                let distance = last.pose[0];
                let stop = v0 * v0 / (2.0 * mu * G);
                assert!(
                    (distance / stop - 1.0).abs() < 0.02,
                    "{overrides:?}: {distance} m"
                );
            }
        }
    }
}

/// Creep [m] over 10 s of a robot on locked wheels on a slope of tan α = μ/2 downhill along
/// `downhill` [rad], under the slip law.
fn creep(name: &str, mu: f64, downhill: f64, extra: &[String]) -> (f64, f64, u64) {
    let mut overrides = vec![
        "terrain.law=slip".to_string(),
        format!("terrain.mu={mu}"),
        format!("terrain.slope_angle={}", (mu / 2.0).atan()),
        format!("terrain.slope_direction={downhill}"),
        "wheels.mode=locked".into(),
        "controller.kind=open_loop".into(),
        "controller.signal=torque".into(),
        "controller.value=[0, 0]".into(),
        "initial.v=0".into(),
        "initial.omega=0".into(),
        "initial.pose=[0, 0, 0]".into(),
        "duration=10".into(),
    ];
    if name == "ssmr_rapier_gamma8" {
        overrides.push("robot.mu_wheel=[1, 1, 1, 1]".into());
    }
    overrides.extend(extra.iter().cloned());
    let (rows, mean, unconverged) = run_counting(name, &overrides);
    let last = rows.last().unwrap();
    (last.pose[0].hypot(last.pose[1]), mean, unconverged)
}

#[test]
fn k_t7_locked_wheels_hold_a_slope_at_half_the_friction() {
    // The cap k_rest = 10⁴ s/m: tanh(k u) = ½ gives u = atanh(½) / k_rest, 0.549 mm in 10 s.
    let expected = 0.5f64.atanh() / 1e4 * 10.0;
    for mu in [0.5, 1.5] {
        for c in [5.0, 10.0] {
            let stiffness = vec![format!("terrain.slip_stiffness={c}")];
            let cases = [
                ("brake_test", 0.0),
                ("ssmr_rapier_gamma8", 0.0),
                ("ssmr_rapier_gamma8", std::f64::consts::FRAC_PI_2),
            ];
            for (name, downhill) in cases {
                let (crept, mean, unconverged) = creep(name, mu, downhill, &stiffness);
                assert_solver_cost("slope", mean, unconverged);
                assert!(
                    (crept - expected).abs() < 0.02e-3,
                    "{name} μ = {mu}, C = {c}, ψ = {downhill}: {crept} m vs {expected} m"
                );
            }
        }
    }
}

#[test]
fn k_t7_without_the_cap_a_floor_on_v_soft_enough_lets_it_creep() {
    // k_rest = 10⁶ leaves k = C / (μ v_eps) = 2000 s/m: five times the creep, 2.75 mm.
    let extra = strings(&[
        "terrain.slip_stiffness=10",
        "terrain.v_eps=0.01",
        "terrain.k_rest=1e6",
    ]);
    let (crept, _, unconverged) = creep("brake_test", 0.5, 0.0, &extra);
    assert_eq!(unconverged, 0);
    let expected = 0.5f64.atanh() / 2000.0 * 10.0;
    assert!(
        (crept / expected - 1.0).abs() < 0.02,
        "{crept} m vs {expected} m"
    );
}

// ---------------------------------------------------------------- K-T8: the closed-loop circle

/// v²/R where the circle_test first loses its circle (e_pos > 0.5 m).
fn circle_lost_at(overrides: &[&str]) -> f64 {
    let rows = run("circle_test", overrides);
    let lost = rows
        .iter()
        .find(|r| r.e_pos > 0.5)
        .expect("the ramp reaches the limit");
    assert!(lost.t > 10.0, "the ramp is slow: lost at {} s", lost.t);
    lost.v * lost.v / 5.0
}

#[test]
fn k_t8_the_closed_loop_circle_is_lost_at_the_yaw_balanced_coulomb_limit() {
    let coulomb = 0.5 * G / (1.0 + (DD_L / DD_B).powi(2)).sqrt();
    let a = circle_lost_at(&["terrain.law=slip", "terrain.slip_stiffness=10"]);
    println!("K-T8: lost at v²/R = {a} m/s², Coulomb {coulomb}");
    assert!((a / 2.3 - 1.0).abs() < 0.10, "v²/R = {a} m/s²");
    assert!((a / coulomb - 1.0).abs() < 0.10, "{a} vs {coulomb}");
}

#[test]
fn k_t8_the_lateral_velocity_criterion_fires_early_under_the_slip_law() {
    // The ordinary steady slip angle of a C = 10 tyre passes |v_lat| = 0.05 m/s at 1.50 m/s²
    // (measured), long before the circle is lost: that criterion means nothing here.
    let slip = ["terrain.law=slip", "terrain.slip_stiffness=10"];
    let rows = run("circle_test", &slip);
    let onset = rows.iter().find(|r| r.v_lat.abs() > 0.05).unwrap();
    let a = onset.v * onset.v / 5.0;
    assert!((a / 1.50 - 1.0).abs() < 0.05, "|v_lat| > 0.05 at {a} m/s²");
    assert!(a < 0.7 * circle_lost_at(&slip), "{a} m/s²");
}

// ---------------------------------------------------------------- the plant, seen by the window

#[test]
fn every_loaded_wheel_sits_on_the_curve_of_its_law() {
    // The friction-law plot puts each wheel at (|s| / V, |F| / μN): on the law's curve
    // tanh((C/μ)|σ|) wherever the gain is not capped.
    let overrides = strings(&[
        "terrain.law=slip",
        "terrain.slip_stiffness=8",
        "wheels.mode=prescribed",
        "wheels.rates=[10, 4]",
        "controller.kind=open_loop",
        "controller.signal=torque",
        "controller.value=[0, 0]",
        "duration=3",
    ]);
    let scenario = scenario::load("ssmr_rapier_gamma8", &overrides).unwrap();
    let mut sim = Sim::new(&scenario);
    sim.run(|_| {}).unwrap();
    let wheels = sim.view(None).robot.wheels;
    assert_eq!(wheels.len(), 4);
    for (i, w) in wheels.iter().enumerate() {
        let (f, cap, s, v, mu) = (
            w.force.unwrap(),
            w.capacity.unwrap(),
            w.slip_velocity.unwrap(),
            w.reference_speed.unwrap(),
            w.mu.unwrap(),
        );
        let sigma = s[0].hypot(s[1]) / v;
        let share = f[0].hypot(f[1]) / cap;
        let curve = (8.0 / mu * sigma).tanh();
        assert!(sigma > 0.01, "wheel {i} slips: σ = {sigma}");
        assert!(
            (share - curve).abs() < 1e-6,
            "wheel {i}: {share} vs {curve}"
        );
    }
}

#[test]
fn switching_the_law_mid_run_acts_on_the_plant_at_once() {
    // lesson_same_slip at the slow rate: 0.398 ω_kin under tanh, 0.439 under the slip law.
    let overrides = strings(&["terrain.law=tanh", "wheels.rates=[0.4, 0.2]"]);
    let scenario = scenario::load("lesson_same_slip", &overrides).unwrap();
    let kinematic = SS_R * (0.4 - 0.2) / (2.0 * SS_C);
    let mut session = skidpad::sim::Session::new(scenario);
    session.run_until(5.0);
    let before = session.history().row(session.history().len() - 1).omega / kinematic;
    session.edit("terrain.law=slip".into());
    session.run_until(10.0);
    let after = session.history().row(session.history().len() - 1).omega / kinematic;
    assert!((before - 0.398).abs() < 5e-4, "tanh: {before}");
    assert!(
        (after - 0.439).abs() < 5e-4,
        "slip, without a reset: {after}"
    );
}
