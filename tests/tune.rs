//! `skidpad tune` (docs/model.md L) finds what it claims: the optimum of a dense grid sweep,
//! within the budget, deterministic, with outputs that reproduce the reported objective.

mod common;

use common::skidpad;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use skidpad::scenario;
use skidpad::sweep::Metric;
use skidpad::tune::{
    Aggregate, Conditions, Knob, Objective, Optimiser, Outcome, Over, Space, best_so_far, search,
};

/// The mean RMS error of the best ω_o on a dense grid (at ω_o = 87 rad/s), the reference of
/// problem 1, measured 2026-12-21 with the libm arithmetic (src/math.rs):
/// `skidpad sweep ellipse_ice_noisy --vary controller.omega_o=5:300:296
///  --vary sensors.seed=0:2:3` (every 1 rad/s), the mean over the three seeds at each ω_o.
const GRID_1: f64 = 0.013964994251079207;

/// The worst-case RMS error of the best (ω_o, λ) on a grid, the reference of problem 2: for
/// each μ in 0.08, 0.15, 0.3, `skidpad sweep ellipse_ice --set terrain.patches.0.mu=μ
/// --vary controller.omega_o=10:300:30 --vary controller.lambda=2:100:50`, the largest of the
/// three at each pair.
const GRID_2: f64 = 0.05814093198540226;

/// The objective of `name` (with `set`) searching `knobs` over the product of `over`.
fn objective(
    name: &str,
    set: &[&str],
    knobs: &[&str],
    over: &[&str],
    aggregate: Aggregate,
) -> Objective {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let base = scenario::load(name, &set).unwrap();
    let knobs = knobs.iter().map(|k| Knob::parse(k).unwrap()).collect();
    let space = Space::new(knobs, &base).unwrap();
    let axes = over.iter().map(|o| Over::parse(o).unwrap()).collect();
    let conditions = Conditions::new(axes).unwrap().overrides();
    Objective::new(base, space, conditions, Metric::RmsEPos, aggregate).unwrap()
}

/// Problem 1: ω_o of the two-level GESO on the noisy ice, over noise seeds 0–2, mean RMS error.
fn problem_1() -> Objective {
    objective(
        "ellipse_ice_noisy",
        &[],
        &["controller.omega_o=5:300:log"],
        &["sensors.seed=0,1,2"],
        Aggregate::Mean,
    )
}

/// Problem 2: ω_o and λ of the GESO on `ellipse_ice`, over ice μ ∈ {0.08, 0.15, 0.3}, the
/// worst-case RMS error.
fn problem_2() -> Objective {
    objective(
        "ellipse_ice",
        &[],
        &[
            "controller.omega_o=5:300:log",
            "controller.lambda=2:100:log",
        ],
        &["terrain.patches.0.mu=0.08,0.15,0.3"],
        Aggregate::Max,
    )
}

/// A search of `budget` candidates, and the candidates it scored before its best so far first
/// came within 2 % of `reference` (`None`: never).
fn search_against(
    objective: &Objective,
    optimiser: Optimiser,
    budget: usize,
    reference: f64,
) -> (Outcome, Option<usize>) {
    let candidates = search(objective, optimiser, budget, 0, &|_| {}, &|| false);
    let reached = best_so_far(&candidates)
        .iter()
        .position(|&b| b <= reference * 1.02)
        .map(|i| i + 1);
    (
        Outcome::of(candidates).expect("a finite candidate"),
        reached,
    )
}

#[test]
fn problem_1_one_gain_within_five_per_cent_of_the_grid_in_40_runs_per_condition() {
    let objective = problem_1();
    let (outcome, reached) = search_against(&objective, Optimiser::NelderMead, 40, GRID_1);
    assert!(outcome.candidates.len() <= 40);
    // The noisy objective is rough in ω_o: the best candidate comes within 2.5 % of the grid's
    // optimum, and the least aggressive within 2 % of the best (the one reported) within 4.3 %.
    let best = outcome.candidates[outcome.best].score;
    assert!(
        best <= 1.03 * GRID_1,
        "best {best} against the grid's {GRID_1}"
    );
    let tuned = outcome.tuned().score;
    assert!(
        tuned <= 1.05 * GRID_1,
        "tuned {tuned} against the grid's {GRID_1}"
    );
    // Neither optimiser comes within 2 % of it in 40 candidates (docs/guide/tuning.md).
    let (_, swarm) = search_against(&objective, Optimiser::ParticleSwarm, 40, GRID_1);
    assert_eq!((reached, swarm), (None, None));
}

#[test]
fn problem_2_the_worst_case_beats_the_start_and_matches_the_grid() {
    let objective = problem_2();
    let (outcome, reached) = search_against(&objective, Optimiser::NelderMead, 60, GRID_2);
    let worst = |c: &skidpad::tune::Candidate| c.values.iter().copied().fold(0.0, f64::max);
    let (start, tuned) = (worst(outcome.start()), worst(outcome.tuned()));
    assert!(
        tuned < start,
        "worst condition: tuned {tuned} against the start's {start}"
    );
    assert_eq!(outcome.tuned().score, tuned, "max is the worst condition");
    assert!(
        tuned <= 1.05 * GRID_2,
        "tuned {tuned} against the grid's {GRID_2}"
    );
    // Nelder–Mead reaches 2 % of the grid after 15 candidates; the swarm not in 60.
    let (_, swarm) = search_against(&objective, Optimiser::ParticleSwarm, 60, GRID_2);
    assert_eq!((reached, swarm), (Some(15), None));
}

type Shared<T> = std::rc::Rc<std::cell::RefCell<T>>;

/// The window's overlay of built-in `name` (with the override `set`) in egui's test harness,
/// drawn once, with the session and the overlay's state it draws.
fn overlay(
    name: &str,
    set: &str,
) -> (
    egui_kittest::Harness<'static>,
    Shared<skidpad::sim::Session>,
    Shared<skidpad::ui::UiState>,
) {
    let s = scenario::load(name, &[set.to_string()]).unwrap();
    let session = Shared::new(skidpad::sim::Session::new(s.clone()).into());
    let state = Shared::new(skidpad::ui::UiState::new(&s).into());
    let (shared_session, shared_state) = (session.clone(), state.clone());
    let mut harness = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1280.0, 4000.0))
        .with_accessibility_check(false)
        .build_ui(move |ui| {
            skidpad::ui::draw(
                ui,
                &mut shared_state.borrow_mut(),
                &mut shared_session.borrow_mut(),
            );
        });
    harness.run();
    (harness, session, state)
}

/// Draws frames until the panel's search has finished (at most two minutes); returns how many.
fn wait_for_search(
    harness: &mut egui_kittest::Harness<'static>,
    state: &Shared<skidpad::ui::UiState>,
) -> usize {
    let started = std::time::Instant::now();
    let mut frames = 0;
    while state.borrow().tune.running() {
        harness.step();
        frames += 1;
        assert!(
            started.elapsed().as_secs() < 120,
            "the search did not finish"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    harness.run();
    frames
}

/// The window on `name` with `set`, its Tune panel open, the gain `label` ticked and a search
/// of `budget` candidates started.
fn panel_search(
    name: &str,
    set: &str,
    label: &str,
    budget: &str,
) -> (
    egui_kittest::Harness<'static>,
    Shared<skidpad::sim::Session>,
    Shared<skidpad::ui::UiState>,
) {
    let (mut harness, session, state) = overlay(name, set);
    harness.get_by_role_and_label(Role::Button, "Tune").click();
    harness.run();
    harness.get_by_role_and_label(Role::CheckBox, label).click();
    harness.run();
    // The slider's value box: click to edit, select its text, type, Enter.
    let field = harness.get_by_role_and_label(Role::SpinButton, "budget (candidates)");
    field.click();
    harness.run();
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness
        .get_by_role_and_label(Role::SpinButton, "budget (candidates)")
        .type_text(budget);
    harness.key_press(egui::Key::Enter);
    harness.run();
    harness.get_by_label("Start").click();
    harness.run();
    (harness, session, state)
}

#[test]
fn the_tune_panel_takes_the_new_pairs_and_finds_what_skidpad_tune_finds() {
    // The GESO on the skid steer and the oscillator on the diff drive (docs/model.md O, B.9):
    // the panel's search of one gain over the scenario's own conditions, against the CLI's on
    // the same box and budget.
    for (name, set, label, param) in [
        (
            "ssmr_track_ice",
            "duration=3",
            "ω_o",
            "controller.omega_o=1:1000:log",
        ),
        ("dd_park", "duration=5", "k1", "controller.k1=0.1:20"),
    ] {
        // 5 candidates, the panel's least.
        let (mut harness, _, state) = panel_search(name, set, label, "5");
        wait_for_search(&mut harness, &state);
        assert!(
            harness
                .query_by_label_contains("after 5 candidates")
                .is_some(),
            "{name}: the panel reports the search it ran"
        );
        let edits = state.borrow().tune.tuned_edits().expect("a tuned result");
        let key = param.split('=').next().unwrap();
        let tuned: f64 = edits[0]
            .strip_prefix(&format!("{key}="))
            .unwrap_or_else(|| panic!("{name}: {edits:?}"))
            .parse()
            .unwrap();
        let out = temp(&format!("tune_panel_{name}.toml"));
        let cli = skidpad(&[
            "tune",
            name,
            "--set",
            set,
            "--param",
            param,
            "--budget",
            "5",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(cli.status.success(), "{name}: {}", text(&cli.stderr));
        let written = scenario::load(out.to_str().unwrap(), &[]).unwrap();
        let value = written
            .value(key)
            .unwrap()
            .and_then(|v| v.as_float())
            .unwrap();
        assert_eq!(value, tuned, "{name}");
    }
}

#[test]
fn the_tune_panel_starts_runs_in_the_background_and_applies_the_reported_gains() {
    // 8 candidates, three noise seeds each: the default conditions of the noisy scenario.
    let (mut harness, session, state) = panel_search("ellipse_ice_noisy", "duration=6", "ω_o", "8");
    assert!(
        state.borrow().tune.running(),
        "the search runs in the background"
    );
    // The window keeps drawing frames while it runs.
    let frames = wait_for_search(&mut harness, &state);
    assert!(frames > 5, "only {frames} frames while it ran");
    assert!(
        harness
            .query_by_label_contains("after 8 candidates")
            .is_some(),
        "the panel reports the search it ran"
    );
    let edits = state.borrow().tune.tuned_edits().expect("a tuned result");
    let tuned: f64 = edits[0]
        .strip_prefix("controller.omega_o=")
        .unwrap()
        .parse()
        .unwrap();
    harness.get_by_label("Apply").click();
    harness.run();
    session.borrow_mut().step_once();
    assert_eq!(session.borrow().sim().scenario().controller.omega_o, tuned);
    // The same search from the command line reports the same gain.
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let out = dir.join("tune_panel_same.toml");
    let cli = skidpad(&[
        "tune",
        "ellipse_ice_noisy",
        "--set",
        "duration=6",
        "--param",
        "controller.omega_o=1:1000:log",
        "--over",
        "sensors.seed=0,1,2",
        "--budget",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    let written = scenario::load(out.to_str().unwrap(), &[]).unwrap();
    assert_eq!(written.controller.omega_o, tuned);
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn temp(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// A short tune of ellipse_ice over two ice patches, 4 s a run.
fn short_tune(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "tune",
        "ellipse_ice",
        "--duration",
        "4",
        "--metric-from",
        "1",
        "--param",
        "controller.omega_o=10:300:log",
        "--over",
        "terrain.patches.0.mu=0.1,0.3",
        "--aggregate",
        "cvar:0.5",
        "--budget",
        "6",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    skidpad(&args)
}

#[test]
fn the_tuned_file_reruns_to_the_reported_objective_exactly() {
    let (out, report) = (temp("tune_rerun.toml"), temp("tune_rerun.csv"));
    let chart = temp("tune_rerun.png");
    let run = short_tune(
        &out,
        &[
            "--report",
            report.to_str().unwrap(),
            "--chart",
            chart.to_str().unwrap(),
        ],
    );
    assert!(run.status.success(), "{}", text(&run.stderr));
    let toml = std::fs::read_to_string(&out).unwrap();
    // The header: objective, conditions, aggregate, budget, seed and version.
    let header: Vec<&str> = toml.lines().take_while(|l| l.starts_with('#')).collect();
    let joined = header.join("\n");
    for part in [
        "skidpad 0.1.0",
        "cvar:0.5 over 2 conditions of rms_e_pos",
        "terrain.patches.0.mu=0.1,0.3",
        "controller.omega_o=10:300:log",
        "budget 6 candidates",
        "seed 0",
    ] {
        assert!(joined.contains(part), "{part} not in\n{joined}");
    }
    let objective: f64 = header[1].rsplit("= ").next().unwrap().parse().unwrap();
    // Each condition of the tuned file, run again, and the same aggregate.
    let mut values = Vec::new();
    for mu in ["0.1", "0.3"] {
        let set = format!("terrain.patches.0.mu={mu}");
        let again = skidpad(&["run", out.to_str().unwrap(), "--set", &set, "--json"]);
        assert!(again.status.success(), "{}", text(&again.stderr));
        let summary: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
        values.push(summary["rms_e_pos_m"].as_f64().unwrap());
    }
    assert_eq!(Aggregate::Cvar(0.5).of(&values), objective, "{values:?}");
    // The report: a row per condition, the start's and the tuned gains' metric.
    let table = std::fs::read_to_string(&report).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 3, "{table}");
    assert!(lines[0].starts_with("condition,overrides,start_rms_e_pos"));
    let tuned: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
        .collect();
    assert_eq!(tuned, values);
    let png = image::open(&chart).expect("a PNG chart").to_rgb8();
    assert_eq!(png.dimensions(), (1200, 700));
}

#[test]
fn a_tune_is_deterministic_for_its_seed() {
    let (a, b) = (temp("tune_det_a.toml"), temp("tune_det_b.toml"));
    for (out, extra) in [
        (&a, ["--optimiser", "particle-swarm", "--seed", "7"]),
        (&b, ["--optimiser", "particle-swarm", "--seed", "7"]),
    ] {
        let run = short_tune(out, &extra);
        assert!(run.status.success(), "{}", text(&run.stderr));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let c = temp("tune_det_c.toml");
    let run = short_tune(&c, &["--optimiser", "particle-swarm", "--seed", "8"]);
    assert!(run.status.success());
    assert_ne!(
        std::fs::read(&a).unwrap(),
        std::fs::read(&c).unwrap(),
        "another seed, another swarm"
    );
}

#[test]
fn bad_input_exits_2_naming_the_key_and_the_allowed_values() {
    let out = temp("tune_bad.toml");
    let out_arg = out.to_str().unwrap();
    for (args, says) in [
        (vec!["--param", "controller.nope=1:2"], "controller.nope"),
        (
            vec!["--param", "controller.omega_o=1:50000:log"],
            "controller.omega_o",
        ),
        (
            vec!["--param", "controller.omega_o=5:1"],
            "LO must be below HI",
        ),
        (
            vec![
                "--param",
                "controller.omega_o=5:50",
                "--over",
                "terrain.patches.0.mu=0.1,x",
            ],
            "terrain.patches[0]",
        ),
        (
            vec![
                "--param",
                "controller.omega_o=5:50",
                "--over",
                "terrain.patches.4.mu=0.1",
            ],
            "terrain.patches",
        ),
        (
            vec![
                "--param",
                "controller.omega_o=5:50",
                "--aggregate",
                "cvar:2",
            ],
            "mean, max or cvar:F",
        ),
        (
            vec![
                "--param",
                "controller.omega_o=5:50",
                "--metric",
                "icr_in_band",
            ],
            "allowed rms_e_pos",
        ),
        (
            vec![
                "--param",
                "controller.omega_o=5:50",
                "--over",
                "controller.omega_o=5,6",
            ],
            "also a condition",
        ),
    ] {
        let mut full = vec!["tune", "ellipse_ice", "--out", out_arg];
        full.extend(args.iter());
        let run = skidpad(&full);
        let err = text(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing is written");
    }
}

#[test]
fn a_diverged_run_counts_as_infinite_and_is_reported() {
    // Open-loop torques: beyond a few thousand N m the ideal plant runs away.
    let out = temp("tune_diverged.toml");
    let report = temp("tune_diverged.csv");
    let run = skidpad(&[
        "tune",
        "seed000_s1",
        "--set",
        "controller.kind=open_loop",
        "--set",
        "robot.tau_max=100000",
        "--duration",
        "2",
        "--param",
        "controller.value=1:100000:log",
        "--metric",
        "final_e_pos",
        "--budget",
        "12",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let said = text(&run.stdout);
    assert!(run.status.success(), "{said}{}", text(&run.stderr));
    let diverged: usize = said
        .split(" diverged)")
        .next()
        .and_then(|s| s.rsplit('(').next())
        .and_then(|n| n.trim().parse().ok())
        .expect("the summary counts the diverged runs");
    assert!(diverged > 0, "{said}");
    let tuned = scenario::load(out.to_str().unwrap(), &[]).unwrap();
    assert!(
        tuned.controller.value[0] < 100_000.0,
        "a diverging gain is never chosen"
    );
}

#[test]
fn candidates_scored_together_score_as_each_does_alone_in_the_order_asked() {
    // Two gains over three conditions: the runs of all the candidates share one rayon pool, and
    // each must come back under its own candidate and condition.
    let objective = objective(
        "ellipse_ice_noisy",
        &["duration=2"],
        &[
            "controller.omega_o=5:300:log",
            "controller.lambda=2:100:log",
        ],
        &["terrain.mu=0.05,1", "sensors.seed=0,1"],
        Aggregate::Max,
    );
    let ys = [
        vec![0.2, 0.9],
        vec![0.7, 0.1],
        vec![0.2, 0.9],
        vec![1.0, 0.0],
    ];
    let together = objective.evaluate_all(&ys);
    assert_eq!(together.len(), ys.len());
    for (y, scored) in ys.iter().zip(&together) {
        let alone = objective.evaluate(y);
        assert_eq!(scored.y, alone.y);
        assert_eq!(scored.values, alone.values, "at {y:?}");
        assert_eq!(scored.score, alone.score);
    }
    // Every condition and every candidate scores differently: a mix-up could not pass unseen.
    let mut values = together[0].values.clone();
    values.sort_by(f64::total_cmp);
    values.dedup();
    assert_eq!(values.len(), 4, "{:?}", together[0].values);
    assert_ne!(together[0].values, together[1].values);
}

#[test]
fn any_budget_is_spent_whole_and_never_overrun() {
    // Budgets that run out inside Nelder–Mead's first simplex, or mid-swarm.
    let objective = objective(
        "seed000_s0",
        &["duration=0.5"],
        &[
            "controller.omega_o=5:300:log",
            "controller.lambda=2:100:log",
        ],
        &[],
        Aggregate::Mean,
    );
    for optimiser in [Optimiser::NelderMead, Optimiser::ParticleSwarm] {
        for budget in [1, 2, 3, 4, 7, 9] {
            let candidates = search(&objective, optimiser, budget, 0, &|_| {}, &|| false);
            assert_eq!(candidates.len(), budget, "{optimiser:?}, budget {budget}");
        }
        let stopped = search(&objective, optimiser, 50, 0, &|_| {}, &|| true);
        assert_eq!(stopped.len(), 1, "{optimiser:?}: stopped after the start");
    }
}

#[test]
fn ctrl_c_stops_a_tune_and_keeps_the_best_so_far() {
    let out = temp("tune_sigint.toml");
    let _ = std::fs::remove_file(&out);
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args([
            "tune",
            "ellipse_ice",
            "--param",
            "controller.omega_o=10:300:log",
            "--budget",
            "100000",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let sent = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let done = child.wait_with_output().unwrap();
    let err = text(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{err}");
    assert!(err.contains("stopped by SIGINT after"), "{err}");
    let kept = scenario::load(out.to_str().unwrap(), &[]).expect("the best so far, whole");
    assert!((10.0..=300.0).contains(&kept.controller.omega_o));
}

/// The tuned values of `objective` with another aggregate, after `budget` candidates.
fn tuned_with(objective: &Objective, aggregate: Aggregate, budget: usize) -> Vec<f64> {
    let mut objective = objective.clone();
    objective.aggregate = aggregate;
    let candidates = search(
        &objective,
        Optimiser::NelderMead,
        budget,
        0,
        &|_| {},
        &|| false,
    );
    let outcome = Outcome::of(candidates).unwrap();
    objective.space.values(&outcome.tuned().y)
}

/// Within 0.1 % of each other, one by one.
fn near(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x / y - 1.0).abs() < 1e-3)
}

#[test]
fn what_each_aggregate_picks_on_the_two_problems() {
    let (one, two) = (problem_1(), problem_2());
    // The six searches side by side: each has only three conditions for the cores.
    let picks: Vec<Vec<f64>> = std::thread::scope(|scope| {
        let runs = [
            (&one, Aggregate::Mean, 40),
            (&one, Aggregate::Max, 40),
            (&one, Aggregate::Cvar(0.5), 40),
            (&two, Aggregate::Mean, 60),
            (&two, Aggregate::Cvar(0.5), 60),
            (&two, Aggregate::Max, 60),
        ];
        let handles: Vec<_> = runs
            .into_iter()
            .map(|(o, a, budget)| scope.spawn(move || tuned_with(o, a, budget)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    // Problem 1 (docs/guide/tuning.md): mean 50.0, max 73.5 and CVaR 64.6 rad/s, on a flat, rough objective.
    assert!(near(&picks[0], &[50.0484]), "{:?}", picks[0]);
    assert!(near(&picks[1], &[73.4669]), "{:?}", picks[1]);
    assert!(near(&picks[2], &[64.6435]), "{:?}", picks[2]);
    // Problem 2: mean and CVaR agree on (131, 15.1); the worst case, flat in ω_o on the
    // μ = 0.08 ice, takes (35.8, 15.5).
    assert!(near(&picks[3], &[131.244, 15.0748]), "{:?}", picks[3]);
    assert!(near(&picks[4], &[131.244, 15.0748]), "{:?}", picks[4]);
    assert!(near(&picks[5], &[35.8478, 15.5015]), "{:?}", picks[5]);
}

#[test]
fn the_tune_panel_follows_patches_that_come_and_go() {
    let (mut harness, session, state) = overlay("ellipse_ice", "duration=1");
    state.borrow_mut().tune.open = true;
    harness.run();
    // The patch's slider in the terrain controls, and its μ list in the panel.
    assert!(harness.query_all_by_label("μ patch 1").count() > 0);
    harness.get_by_role_and_label(Role::CheckBox, "ω_o").click();
    harness.run();
    // The patch is deleted while the panel is open: its μ list goes, the tick stays.
    session.borrow_mut().edit("terrain.patches=[]".into());
    harness.run();
    assert_eq!(harness.query_all_by_label("μ patch 1").count(), 0);
    harness.get_by_label("Start").click();
    harness.run();
    wait_for_search(&mut harness, &state);
    assert!(
        state.borrow().tune.tuned_edits().is_some(),
        "a search without the patch"
    );
}

#[test]
fn the_summary_says_when_nelder_mead_leaves_cores_idle() {
    let out = temp("tune_idle.toml");
    let summary = |mus: &str, optimiser: &str| {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_skidpad"))
            .args(["tune", "ellipse_ice", "--duration", "1", "--budget", "3"])
            .args([
                "--param",
                "controller.omega_o=10:300:log",
                "--optimiser",
                optimiser,
            ])
            .args(["--over", &format!("terrain.patches.0.mu={mus}")])
            .args(["--out", out.to_str().unwrap()])
            .env("RAYON_NUM_THREADS", "2")
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", text(&run.stderr));
        let printed = text(&run.stdout) + &text(&run.stderr);
        let line = printed.lines().find(|l| l.contains("simulating took"));
        line.expect("the summary gives the share").to_string()
    };
    let three = summary("0.1,0.2,0.3", "nelder-mead");
    assert!(
        three.contains("on 2 threads (Nelder–Mead scores one candidate at a time, and a candidate's 3 runs cannot keep 2 cores busy"),
        "{three}"
    );
    // Two runs fill two cores; the swarm's particles fill them whatever the conditions.
    assert!(!summary("0.1,0.3", "nelder-mead").contains("Nelder"));
    assert!(!summary("0.1,0.2,0.3", "particle-swarm").contains("Nelder"));
}

/// The web build's Tune panel searches a slice of runs at a time (`tune::Sliced`): it must find
/// what one whole search finds, candidate for candidate, however the runs are sliced, with both
/// optimisers, over several conditions (so that a slice ends inside a candidate).
#[test]
fn a_search_in_slices_finds_what_the_whole_search_finds() {
    use skidpad::tune::Sliced;
    let objective = objective(
        "seed000_s0",
        &["duration=0.5"],
        &[
            "controller.omega_o=5:300:log",
            "controller.lambda=2:100:log",
        ],
        &["controller.k=[1,1,2],[1,2,2],[2,2,4]"],
        Aggregate::Max,
    );
    let strip = |c: &skidpad::tune::Candidate| (c.y.clone(), c.values.clone(), c.score);
    for optimiser in [Optimiser::NelderMead, Optimiser::ParticleSwarm] {
        let whole: Vec<_> = search(&objective, optimiser, 25, 0, &|_| {}, &|| false)
            .iter()
            .map(strip)
            .collect();
        for runs in [1, 2, 5] {
            let mut sliced = Sliced::new(objective.clone(), optimiser, 25, 0);
            let mut slices = 0;
            while !sliced.finished() {
                let progress = sliced.slice(runs);
                assert!(progress.evaluations <= 25);
                slices += 1;
                assert!(slices < 10_000, "{optimiser:?} never finishes");
            }
            // Three runs a candidate: a slice of one run finishes a candidate every third slice.
            assert!(
                slices >= 25 * 3 / runs,
                "{optimiser:?}, {runs}: {slices} slices"
            );
            let (_, candidates) = sliced.into_parts();
            let found: Vec<_> = candidates.iter().map(strip).collect();
            assert_eq!(found, whole, "{optimiser:?} in slices of {runs} runs");
        }
    }
}
