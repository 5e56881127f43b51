//! Bad input never panics: fuzzed scenario text and `--set` values, extreme slider values, and
//! files that cannot be written.

use proptest::prelude::*;
use skidpad::scenario;
use skidpad::sim::{Session, Status};

/// Keys a user can set, with the sliders' sections among them.
const KEYS: [&str; 24] = [
    "dt",
    "duration",
    "robot.mc",
    "robot.r",
    "robot.b",
    "robot.d",
    "robot.tau_max",
    "terrain.mu",
    "terrain.k_f",
    "terrain.g",
    "reference.rate",
    "reference.semi_axes",
    "controller.kind",
    "controller.k",
    "controller.lambda",
    "controller.omega_o",
    "controller.gamma",
    "controller.k1",
    "controller.eps",
    "controller.value",
    "disturbance.window",
    "initial.pose",
    "initial.v",
    "servo.a_max",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        (-1e12f64..1e12).prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("[1, 2, 3]".to_string()),
        Just("[0, 0]".to_string()),
        Just("[1e300, -1e300]".to_string()),
        Just("\"text\"".to_string()),
        Just("computed_torque".to_string()),
        Just("{ a = 1 }".to_string()),
        "[ -~]{0,12}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 300,
        // A fixed seed keeps CI deterministic; change it to explore new inputs.
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5151_0001),
        ..ProptestConfig::default()
    })]

    /// Arbitrary text as a scenario file: an error or a scenario, never a panic.
    #[test]
    fn scenario_text_never_panics(text in "[ -~\n]{0,200}") {
        let _ = scenario::parse("fuzz", &text, &[]);
    }

    /// Arbitrary `--set` arguments on a real scenario: an error naming a key, or a valid
    /// scenario that runs without NaN.
    #[test]
    fn set_values_never_panic(key in prop::sample::select(KEYS.to_vec()), v in value()) {
        let arg = format!("{key}={v}");
        match scenario::load("seed000_s1", std::slice::from_ref(&arg)) {
            Err(e) => prop_assert!(!e.problems.is_empty()),
            Ok(s) => {
                let mut s = s;
                s.duration = s.duration.min(0.2).min(2000.0 * s.dt);
                let mut sim = skidpad::sim::Sim::new(&s);
                let mut rows = 0;
                let _ = sim.run(|row| {
                    rows += 1;
                    assert!(row.cells().iter().flatten().all(|c| c.is_finite()), "{arg}: NaN in a row");
                });
                prop_assert!(rows > 0);
            }
        }
    }

    /// Random bytes as `--set` arguments: never a panic.
    #[test]
    fn set_syntax_never_panics(arg in "[ -~]{0,40}") {
        let _ = scenario::load("seed001_gamma8", &[arg]);
    }

    /// Session files, arbitrary or nearly right (steps, times and edits drawn at random): an
    /// error or a record, never a panic; a record replays to its end or says why not.
    #[test]
    fn session_files_never_panic(
        until in prop_oneof![Just("0.05".to_string()), Just("-1".to_string()), Just("nan".to_string()), "[0-9.e+-]{1,6}"],
        step in 0u64..80,
        edit in prop_oneof![
            Just("controller.k=[1, 1, 2]".to_string()),
            Just("controller.bogus=3".to_string()),
            Just("robot.mc=50".to_string()),
            Just("controller.kind=computed_torque".to_string()),
            "[ -~]{0,20}",
        ],
        noise in "[ -~\n]{0,40}",
    ) {
        let text = format!(
            "until = {until}\n[scenario]\nduration = 0.1\n[[edits]]\nstep = {step}\nedit = {edit:?}\n{noise}"
        );
        if let Ok(record) = skidpad::sim::SessionRecord::from_toml("fuzz", &text) {
            let _ = Session::replay_record(&record);
        }
    }

    /// Arbitrary shard files: `--merge` refuses or merges, never panics.
    #[test]
    fn merge_input_never_panics(
        a in "(# skidpad sweep scenario=s hash=0 shard=1/2 total=[0-9] grid=x=1:2:2\n)?index,x,rms_e_pos\n([0-9]{1,2},[0-9.]{0,4},[ -~]{0,6}\n){0,4}",
        b in "[ -~\n]{0,80}",
    ) {
        let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
        let (pa, pb) = (dir.join("fuzz_merge_a.csv"), dir.join("fuzz_merge_b.csv"));
        std::fs::write(&pa, &a).unwrap();
        std::fs::write(&pb, &b).unwrap();
        let _ = skidpad::sweep::merge(&[pa.as_path(), pb.as_path()], Vec::new(), true);
        let _ = skidpad::sweep::merge(&[pa.as_path(), pa.as_path()], Vec::new(), false);
    }
}

/// Every slider at 0, at its bounds and far beyond: the edit is refused with a reason or the run
/// goes on, and no row shows a NaN; a divergence pauses the run and says why.
#[test]
fn extreme_slider_values_never_show_nan() {
    let edits = [
        "controller.k=[0, 0, 0]",
        "controller.k=[20, 200, 50]",
        "controller.k=[1e6, 1e6, 1e6]",
        "controller.lambda=[0.5, 0.5]",
        "controller.lambda=[1e4, 1e4]",
        "controller.omega_o=1",
        "controller.omega_o=1000",
        "controller.omega_o=1e9",
        "terrain.mu=0",
        "terrain.mu=3",
        "terrain.k_f=1",
        "terrain.k_f=10000",
        "controller.kind=computed_torque",
    ];
    for scenario_name in ["seed000_s1", "ellipse_ice"] {
        for edit in edits {
            let s = scenario::load(scenario_name, &[]).unwrap();
            let mut session = Session::new(s);
            session.run_until(0.5);
            session.edit(edit.to_string());
            session.run_until(2.0);
            for row in session.history().rows() {
                let cells = row.cells();
                assert!(
                    cells.iter().flatten().all(|c| c.is_finite()),
                    "{scenario_name} {edit}: a non-finite cell at t = {}",
                    row.t
                );
            }
            if let Status::Diverged(why) = &session.status {
                assert!(why.contains("diverged at t ="), "{why}");
                assert!(!session.playing);
            }
        }
    }
}

/// Oscillator sliders at their extremes on the skid-steering robot.
#[test]
fn extreme_oscillator_values_never_show_nan() {
    for edit in [
        "controller.gamma=0.5",
        "controller.gamma=1e4",
        "controller.k1=1000",
        "controller.eps=[1e-6, 1e-6]",
        "controller.phi0=[0, 0]",
        "controller.alpha=[100, 100]",
        "controller.rho=100",
    ] {
        for name in ["seed001_gamma8", "ssmr_rapier_gamma8"] {
            let mut session = Session::new(scenario::load(name, &[]).unwrap());
            session.run_until(0.2);
            session.edit(edit.to_string());
            session.run_until(1.5);
            assert!(
                session
                    .history()
                    .rows()
                    .all(|r| r.cells().iter().flatten().all(|c| c.is_finite())),
                "{name} {edit}"
            );
        }
    }
}

/// A save into a place that cannot be written is reported, and the session runs on.
#[test]
fn an_unwritable_file_is_reported_and_the_session_keeps_running() {
    let mut session = Session::new(scenario::load("seed001_gamma8", &[]).unwrap());
    session.run_until(0.1);
    for message in [
        skidpad::ui::save_scenario(
            &session,
            "/proc/skidpad_cannot_write.toml",
            &skidpad::ui::Disk,
        ),
        skidpad::ui::save_session(&session, "/no/such/dir/x.session.toml", &skidpad::ui::Disk),
        skidpad::ui::export_csv(&session, "/proc/skidpad.csv", &skidpad::ui::Disk),
    ] {
        assert!(message.starts_with("cannot"), "{message}");
    }
    session.run_until(0.3);
    assert!((session.time() - 0.3).abs() < 1e-9, "still running");
}
