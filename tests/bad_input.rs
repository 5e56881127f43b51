//! Every bad input of the batch-pipeline issue, with its exit code and a phrase of its message:
//! no panic, no hang (each run has a deadline), no data lost, and the message says what is wrong
//! with what was typed.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn temp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// Runs the binary with `env` set, under a 60 s deadline; returns the exit code and stderr.
fn skidpad(args: &[&str], env: &[(&str, &str)]) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(args)
        .envs(env.iter().copied())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
            return (status.code(), err);
        }
        if Instant::now() > deadline {
            child.kill().unwrap();
            panic!("{args:?} hangs");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A session file of a short ideal-plant run with one edit.
fn session_file(name: &str, until: &str, step: u64, edit: &str) -> String {
    let path = temp(name);
    std::fs::write(
        &path,
        format!(
            "until = {until}\n[scenario]\nname = \"s\"\nduration = 2.0\n[[edits]]\nstep = {step}\nedit = \"{edit}\"\n"
        ),
    )
    .unwrap();
    path.to_string_lossy().into_owned()
}

/// Arguments, environment, the expected exit code and a phrase of the message.
type Case<'a> = (Vec<&'a str>, Vec<(&'a str, &'a str)>, i32, &'a str);

#[test]
fn each_bad_input_exits_with_its_code_and_names_the_problem() {
    let shard = temp("bad_shard.csv");
    let (code, err) = skidpad(
        &[
            "sweep",
            "seed000_s1",
            "--set",
            "duration=0.5",
            "--vary",
            "controller.omega_o=50:100:2",
            "--out",
            shard.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(code, Some(0), "{err}");
    let shard_text = std::fs::read(&shard).unwrap();
    let shard = shard.to_str().unwrap();
    let refused = session_file(
        "bad_refused.session.toml",
        "1.5",
        1000,
        "controller.bogus=3",
    );
    let reset = session_file("bad_reset.session.toml", "1.5", 500, "robot.mc=50");
    let step0 = session_file("bad_step0.session.toml", "1.5", 0, "controller.k=[1,1,2]");
    let until_neg = session_file("bad_until.session.toml", "-1", 10, "controller.k=[1,1,2]");
    let until_nan = session_file(
        "bad_until_nan.session.toml",
        "nan",
        10,
        "controller.k=[1,1,2]",
    );
    let until_far = session_file(
        "bad_until_far.session.toml",
        "99",
        10,
        "controller.k=[1,1,2]",
    );
    let beyond = session_file(
        "bad_beyond.session.toml",
        "1.0",
        1500,
        "controller.k=[1,1,2]",
    );
    let cases: Vec<Case> = vec![
        (
            vec!["sweep", "--merge", shard, shard, "--out", shard],
            vec![],
            2,
            "also an input",
        ),
        (vec!["replay", &refused], vec![], 2, "controller.bogus"),
        (vec!["replay", &reset], vec![], 2, "needs a reset"),
        (vec!["replay", &step0], vec![], 2, "before the first sample"),
        (vec!["replay", &until_neg], vec![], 2, "until"),
        (vec!["replay", &until_nan], vec![], 2, "until"),
        (vec!["replay", &until_far], vec![], 2, "outside the run"),
        (vec!["replay", &beyond], vec![], 2, "beyond until"),
        (
            vec![
                "shot",
                "seed000_s1",
                "--at",
                "1",
                "--out",
                "/tmp/skidpad_bad_adapter.png",
            ],
            vec![("WGPU_ADAPTER_NAME", "nvidia")],
            2,
            "matches no adapter",
        ),
        (
            vec![
                "shot",
                "seed000_s1",
                "--at",
                "1",
                "--out",
                "/tmp/skidpad_bad_backend.png",
            ],
            vec![("WGPU_BACKEND", "bogus")],
            2,
            "names no backend",
        ),
        (
            vec![
                "sweep",
                "seed000_s1",
                "--vary",
                "controller.omega_o=50:150:16",
                "--out",
                "/nonexistent/x.csv",
            ],
            vec![],
            2,
            "does not exist",
        ),
        (
            vec![
                "sweep",
                "seed000_s1",
                "--vary",
                "controller.omega_o=50:150:16",
                "--plot",
                "x.jpg",
            ],
            vec![],
            2,
            "must end in .png",
        ),
        (
            vec![
                "shot",
                "seed000_s1",
                "--at",
                "20",
                "--out",
                "/nonexistent/x.png",
            ],
            vec![],
            2,
            "does not exist",
        ),
        (
            vec!["run", "seed000_s1", "--csv", "/tmp"],
            vec![],
            2,
            "is a folder",
        ),
        (
            vec!["run", "seed000_s1", "--mcap", "/tmp/x.txt"],
            vec![],
            2,
            "must end in .mcap",
        ),
        (
            vec!["replay", &refused, "--csv", "/nonexistent/x.csv"],
            vec![],
            2,
            "does not exist",
        ),
        (
            vec![
                "sweep",
                "seed000_s1",
                "--vary",
                "controller.omega_o=50:150:2",
                "--vary",
                "controller.omega_o=1:2:2",
            ],
            vec![],
            2,
            "given twice",
        ),
        (
            vec!["check", "seed000_s1", "--set", "terrain.mu=0.1"],
            vec![],
            2,
            "no ground friction model",
        ),
        // Item 7: each message says what is wrong with what was typed.
        (
            vec!["check", "assets"],
            vec![],
            2,
            "is a folder, not a scenario file",
        ),
        (
            vec!["run", "seed000_s1", "--duration", "nan"],
            vec![],
            2,
            "duration: NaN is not a finite number",
        ),
        (
            vec!["run", "seed000_s1", "--compare", "bogus"],
            vec![],
            2,
            "needs the form key=value",
        ),
        (
            vec!["sweep", "seed000_s1", "--vary", "controller.bogus=1:2:2"],
            vec![],
            2,
            "unknown field `bogus`",
        ),
        (
            vec!["sweep", "seed000_s1", "--vary", "controller.kind=1:2:2"],
            vec![],
            2,
            "must be a name: one of geso",
        ),
        (
            vec!["check", "seed000_s1", "--set", "robot=5"],
            vec![],
            2,
            "is a section",
        ),
        (
            vec!["check", "seed000_s1", "--set", "controller.k=[1, 2"],
            vec![],
            2,
            "not valid TOML",
        ),
        (
            vec!["check", "seed000_s1", "--set", "robot.mc=1e400"],
            vec![],
            2,
            "not a finite number",
        ),
        (
            vec!["check", "seed000_s1", "--set", "wheels.mode=\"locked\""],
            vec![],
            2,
            "no wheel contacts",
        ),
        (
            vec![
                "check",
                "seed000_s1",
                "--set",
                "obstacles=[{shape=\"circle\",center=[1,1],radius=1}]",
            ],
            vec![],
            2,
            "no walls or obstacles",
        ),
        (
            vec!["replay", "assets/scenarios/seed000_s1.toml"],
            vec![],
            2,
            "this is a scenario, not a session",
        ),
        (
            vec![
                "run",
                "seed000_s1",
                "--duration",
                "2",
                "--compare",
                "controller.kind=open_loop",
                "--compare",
                "controller.value=[100000, 100000]",
                "--compare",
                "robot.tau_max=100000",
            ],
            vec![],
            1,
            "the base run did not",
        ),
        // The drive train and sensors (docs/model.md H): each bad value names its key and what is allowed.
        (
            vec!["check", "ellipse_ice", "--set", "controller.rate=300"],
            vec![],
            2,
            "controller.rate: 300 Hz does not divide 1/dt",
        ),
        (
            vec!["check", "ellipse_ice", "--set", "controller.latency=0.0005"],
            vec![],
            2,
            "controller.latency: 0.0005 s is not a whole number of steps",
        ),
        (
            vec!["check", "seed000_s1", "--set", "sensors.kind=onboard"],
            vec![],
            2,
            "sensors.kind: needs plant.kind = rapier",
        ),
        (
            vec!["check", "ellipse_ice", "--set", "sensors.kind=perfect"],
            vec![],
            2,
            "sensors.kind",
        ),
        (
            vec!["check", "ellipse_ice", "--set", "robot.caster_x=0.2"],
            vec![],
            2,
            "robot.caster_x: 0.2 m is not behind the centre of mass",
        ),
        (
            vec!["check", "ellipse_ice", "--set", "robot.free_speed=-5"],
            vec![],
            2,
            "robot.free_speed",
        ),
        (
            vec!["check", "ellipse_ice", "--set", "sensors.encoder_cpr=10.5"],
            vec![],
            2,
            "sensors.encoder_cpr: 10.5 is not a whole number",
        ),
        (
            vec!["check", "ellipse_ice", "--set", "sensors.pose_rate=300"],
            vec![],
            2,
            "sensors.pose_rate: 300 Hz does not divide the control rate",
        ),
        (
            vec!["check", "seed000_s1", "--set", "terrain.slope_angle=0.1"],
            vec![],
            2,
            "terrain.slope_angle",
        ),
        // Item 9: a huge run says how big it is and wants --force.
        (
            vec![
                "run",
                "seed000_s1",
                "--set",
                "duration=86400",
                "--set",
                "dt=0.00001",
            ],
            vec![],
            2,
            "--force",
        ),
    ];
    for (args, env, expected, phrase) in &cases {
        let started = Instant::now();
        let (code, err) = skidpad(args, env);
        assert_eq!(code, Some(*expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert!(
            err.contains(phrase),
            "{args:?}: expected {phrase:?} in {err}"
        );
        // Outputs are checked before any work: the 16-run sweeps fail at once.
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "{args:?} did the work first"
        );
    }
    assert_eq!(
        std::fs::read(shard).unwrap(),
        shard_text,
        "the refused merge left its input as it was"
    );
}

/// Without `XDG_RUNTIME_DIR` (cron, CI, Slurm, sudo) a successful shot prints no "error:" line.
#[test]
fn a_successful_shot_without_a_runtime_dir_prints_no_error() {
    let out = temp("no_xdg.png");
    let mut command = Command::new(env!("CARGO_BIN_EXE_skidpad"));
    command
        .args([
            "shot",
            "seed000_s1",
            "--at",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .env_remove("XDG_RUNTIME_DIR");
    let result = command.output().unwrap();
    let err = String::from_utf8_lossy(&result.stderr);
    if result.status.code() != Some(0) && err.contains("no GPU adapter") {
        eprintln!("skipped: no GPU adapter here");
        return;
    }
    assert_eq!(result.status.code(), Some(0), "{err}");
    assert!(!err.contains("error:"), "{err}");
}
