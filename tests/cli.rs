//! The `skidpad` binary: exit codes, error messages, CSV output and determinism.

use std::path::PathBuf;
use std::process::{Command, Output};

fn skidpad(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn temp_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

const S1: &str = "assets/scenarios/seed000_s1.toml";

/// Asserts exit code 2, no panic, and an error that names `key` and contains `expect`.
fn assert_bad_input(args: &[&str], key: &str, expect: &str) {
    let out = skidpad(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(
        err.contains(key),
        "{args:?}: the error does not name {key}: {err}"
    );
    assert!(
        err.contains(expect),
        "{args:?}: expected {expect:?} in {err}"
    );
}

#[test]
fn unknown_key_names_the_key_and_the_allowed_ones() {
    assert_bad_input(
        &["check", S1, "--set", "robot.mcc=3"],
        "robot.mcc",
        "expected one of `mc`",
    );
    assert_bad_input(
        &["run", S1, "--set", "controler.k=[1,1,2]"],
        "controler",
        "unknown field",
    );
    let file = temp_path("unknown_key.toml");
    std::fs::write(&file, "[robot]\nkind = \"diff_drive\"\nmass = 3\n").unwrap();
    assert_bad_input(
        &["check", file.to_str().unwrap()],
        "robot.mass",
        "unknown field",
    );
}

#[test]
fn wrong_type_names_the_key_and_the_type() {
    assert_bad_input(
        &["check", S1, "--set", "robot.mc=heavy"],
        "robot.mc",
        "expected f64",
    );
    assert_bad_input(
        &["check", S1, "--set", "controller.k=[1,2]"],
        "controller.k",
        "length 3",
    );
    assert_bad_input(
        &["check", S1, "--set", "controller.kind=pid"],
        "controller.kind",
        "expected one of `geso`",
    );
}

#[test]
fn out_of_range_values_give_the_allowed_range() {
    assert_bad_input(
        &["check", S1, "--set", "robot.mc=-30"],
        "robot.mc",
        "allowed [0.001, 10000] kg",
    );
    assert_bad_input(
        &["run", S1, "--set", "dt=0"],
        "dt",
        "allowed [0.00001, 0.05] s",
    );
    assert_bad_input(&["run", S1, "--set", "dt=-0.001"], "dt", "out of range");
    assert_bad_input(
        &["check", S1, "--set", "robot.mc=nan"],
        "robot.mc",
        "out of range",
    );
    assert_bad_input(&["run", S1, "--duration", "-1"], "duration", "out of range");
}

#[test]
fn a_controller_that_does_not_fit_the_reference_is_rejected() {
    // Every controller drives both robots (docs/model.md O, B.9), but a regulator needs a fixed
    // target and a tracking law a moving reference.
    assert_bad_input(
        &["check", S1, "--set", "controller.kind=oscillator"],
        "reference.kind",
        "ellipse cannot be used with controller.kind = oscillator, a regulator: use point",
    );
    assert_bad_input(
        &["check", "seed001_gamma8", "--set", "controller.kind=geso"],
        "reference.kind",
        "point needs a regulator",
    );
}

/// The ideal diff-drive plant (docs/model.md A.4) has no ground model: a terrain key there would do
/// nothing, so `check` refuses it and names the plant that has one.
#[test]
fn a_key_the_plant_ignores_is_refused() {
    assert_bad_input(
        &["check", S1, "--set", "terrain.mu=0.1"],
        "terrain.mu",
        "no ground friction model (use plant.kind = rapier)",
    );
    assert_bad_input(
        &["check", "ellipse_ice", "--set", "disturbance.enabled=true"],
        "disturbance.enabled",
        "only the ideal diff-drive plant injects skid and slip",
    );
    assert_bad_input(
        &["check", "seed001_gamma8", "--set", "servo.a_max=3"],
        "servo.a_max",
        "only the rapier plant has a velocity servo",
    );
    // The same key where the plant reads it is fine.
    let ok = skidpad(&["check", "ellipse_ice", "--set", "terrain.mu=0.1"]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
}

#[test]
fn missing_files_and_unwritable_outputs_are_named() {
    assert_bad_input(
        &["check", "no/such/scenario.toml"],
        "no/such/scenario.toml",
        "no such file",
    );
    assert_bad_input(
        &["run", S1, "--csv", "/no/such/dir/out.csv"],
        "/no/such/dir/out.csv",
        "cannot write the CSV file",
    );
    assert_bad_input(&["check", S1, "--set", "robot.mc"], "robot.mc", "key=value");
    // `-` is standard output only where a CSV can go there; elsewhere it is no file name.
    for (args, flag) in [
        (&["run", S1, "--mcap", "-"][..], "--mcap"),
        (
            &["sweep", S1, "--vary", "controller.k.0=1:2:2", "--out", "-"][..],
            "--out",
        ),
    ] {
        assert_bad_input(args, flag, "standard output (-) takes only the CSV");
    }
    assert!(!std::path::Path::new("-").exists(), "no file named '-'");
}

#[test]
fn valid_scenarios_pass_check() {
    for name in [
        "seed000_s0",
        "seed000_s1",
        "seed000_seed_gains",
        "seed001_gamma8",
        "seed001_gamma40",
    ] {
        let out = skidpad(&["check", &format!("assets/scenarios/{name}.toml")]);
        assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
    }
}

#[test]
fn the_same_scenario_gives_byte_identical_csv() {
    let (a, b) = (temp_path("det_a.csv"), temp_path("det_b.csv"));
    for path in [&a, &b] {
        let out = skidpad(&["run", S1, "--csv", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    }
    let (a, b) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(a.len() > 1_000_000, "20 001 rows of 48 columns");
    assert!(a == b, "two runs differ");
    let text = String::from_utf8(a).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), skidpad::sim::COLUMNS.join(","));
    assert_eq!(lines.count(), 20_001, "rows at t = 0, 0.001, …, 20 s");
}

/// `skidpad run … --csv - | head -1`: the reader leaves after the header, and the run ends
/// with status 0 and no error, as Unix tools do; a full disk is still an error.
#[test]
fn a_reader_that_leaves_early_is_no_error_and_a_full_disk_is() {
    use std::io::{BufRead, BufReader, Read};
    let mut child = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(["run", S1, "--csv", "-"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut header = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut header)
        .unwrap();
    assert!(header.starts_with("t,x,y,"), "{header}");
    let mut errors = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut errors)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(status.success(), "{status}: {errors}");
    assert!(!errors.contains("error:"), "{errors}");
    if std::path::Path::new("/dev/full").exists() {
        let out = skidpad(&["run", S1, "--csv", "/dev/full"]);
        assert_eq!(out.status.code(), Some(2));
        assert!(stderr(&out).contains("No space left"), "{}", stderr(&out));
    }
}

#[test]
fn run_prints_the_summary() {
    let out = skidpad(&["run", "seed001_gamma8", "--duration", "2"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "2.000 s simulated",
        "final position error",
        "RMS position error",
        "real time",
        "max |v_x ω|",
    ] {
        assert!(text.contains(needle), "summary lacks {needle:?}: {text}");
    }
}

#[test]
fn divergence_exits_1_and_keeps_the_csv_up_to_it() {
    // 2 × 100 kN m on 0.15 m wheels accelerates at ≈ 41 km/s²: past 1000 m/s within 0.03 s.
    let csv = temp_path("diverged.csv");
    let out = skidpad(&[
        "run",
        S1,
        "--set",
        "controller.kind=open_loop",
        "--set",
        "robot.tau_max=100000",
        "--set",
        "controller.value=[100000, 100000]",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("diverged at t = 0.0"), "{err}");
    assert!(err.contains("v = "), "names the state: {err}");
    let text = std::fs::read_to_string(csv).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(
        rows.len() > 20 && rows.len() < 40,
        "{} rows kept",
        rows.len()
    );
    let last_v: f64 = rows
        .last()
        .unwrap()
        .split(',')
        .nth(11)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        last_v.is_finite() && last_v < 1000.0,
        "the kept rows are sane: v = {last_v}"
    );
}

#[test]
fn shot_writes_the_frame_as_png() {
    let out = temp_path("shot.png");
    let _ = std::fs::remove_file(&out);
    let run = skidpad(&[
        "shot",
        "seed001_gamma8",
        "--at",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--size",
        "640x360",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let image = image::open(&out).expect("a PNG");
    assert_eq!((image.width(), image.height()), (640, 360));
    let text = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(text.contains("t = 2.000 s"), "{text}");
}

#[test]
fn shot_rejects_bad_arguments_with_the_allowed_values() {
    let out = temp_path("bad.png");
    let path = out.to_str().unwrap();
    assert_bad_input(
        &["shot", S1, "--at", "99", "--out", path],
        "--at",
        "allowed 0 to duration = 20 s",
    );
    assert_bad_input(
        &["shot", S1, "--at", "-1", "--out", path],
        "--at",
        "outside the run",
    );
    assert_bad_input(
        &["shot", S1, "--at", "1", "--out", "x.jpg"],
        "--out",
        "must end in .png",
    );
    assert_bad_input(
        &["shot", S1, "--at", "1", "--out", path, "--size", "10x10"],
        "--size",
        "16 to 8192",
    );
    assert_bad_input(
        &["shot", S1, "--at", "1", "--out", "/no/such/dir/a.png"],
        "/no/such/dir/a.png",
        "cannot write",
    );
}

#[test]
fn a_saved_session_replays_to_the_same_csv() {
    let scenario = skidpad::scenario::load("seed000_s1", &[]).unwrap();
    let mut session = skidpad::sim::Session::new(scenario);
    session.run_until(1.0);
    session.edit("controller.k=[1,2,2]".into());
    session.run_until(2.0);
    let file = temp_path("replay.session.toml");
    std::fs::write(&file, session.record().to_toml().unwrap()).unwrap();
    let (a, b) = (temp_path("replay_a.csv"), temp_path("replay_b.csv"));
    for csv in [&a, &b] {
        let out = skidpad(&[
            "replay",
            file.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        assert!(String::from_utf8_lossy(&out.stdout).contains("replayed 1 edits"));
    }
    let text = std::fs::read_to_string(&a).unwrap();
    assert!(text == std::fs::read_to_string(&b).unwrap());
    let rows = text.lines().count() - 1;
    assert_eq!(
        rows,
        session.history().len(),
        "the replay has every row of the session"
    );
    let last: f64 = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((last - 2.0).abs() < 1e-9);
    // `--csv -` is standard output, as for `run`, with the summary on standard error.
    let piped = skidpad(&["replay", file.to_str().unwrap(), "--csv", "-"]);
    assert_eq!(piped.status.code(), Some(0), "{}", stderr(&piped));
    assert!(
        String::from_utf8_lossy(&piped.stdout) == text,
        "the same CSV on stdout"
    );
    assert!(stderr(&piped).contains("replayed 1 edits"));
    let bad = temp_path("bad.session.toml");
    std::fs::write(&bad, "until = 1.0\n[scenario]\ndt = -1\n").unwrap();
    assert_bad_input(&["replay", bad.to_str().unwrap()], "dt", "out of range");
}

#[test]
fn sweep_writes_one_row_per_run_and_rejects_bad_grids() {
    let out = temp_path("sweep.csv");
    let run = skidpad(&[
        "sweep",
        "seed001_gamma8",
        "--vary",
        "controller.gamma=4:8:3",
        "--set",
        "duration=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("# skidpad sweep scenario=seed001_gamma8 hash="),
        "{text}"
    );
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("index,controller.gamma,rms_e_pos,"),
        "{text}"
    );
    assert_eq!(lines.count(), 3, "one row per run");
    assert!(stderr(&run).contains("3 runs"));
    let chart = temp_path("sweep.png");
    let run = skidpad(&[
        "sweep",
        "seed001_gamma8",
        "--vary",
        "controller.gamma=4:8:3",
        "--set",
        "duration=1",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        chart.to_str().unwrap(),
        "--metric",
        "max_v_omega",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let image = image::open(&chart).expect("the chart is a PNG");
    assert_eq!((image.width(), image.height()), (1200, 700));
    assert_bad_input(
        &["sweep", S1, "--vary", "terrain.mu=1:2"],
        "--vary",
        "KEY=START:STOP:COUNT",
    );
    assert_bad_input(
        &["sweep", S1, "--vary", "terrain.mu=1:2:3", "--shard", "4/3"],
        "--shard",
        "K/N",
    );
    assert_bad_input(
        &["sweep", S1, "--vary", "terrain.muu=1:2:2"],
        "terrain.muu",
        "unknown field",
    );
    assert_bad_input(
        &["sweep", S1, "--vary", "terrain.mu=-1:2:2"],
        "terrain.mu",
        "out of range",
    );
    assert_bad_input(
        &["sweep", "--merge", "/no/such.csv"],
        "/no/such.csv",
        "cannot read",
    );
}

#[test]
fn a_backend_this_build_lacks_is_named_with_the_adapters_there_are() {
    let out = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(["shot", "seed001_gamma8", "--at", "1", "--out"])
        .arg(temp_path("no_adapter.png"))
        .env("WGPU_BACKEND", "metal") // not compiled in on Linux
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("does not have") && err.contains("metal is for macOS"),
        "{err}"
    );
    assert!(err.contains("the adapters here: "), "{err}");
    assert!(
        !err.contains("apt-get install"),
        "the drivers are installed: {err}"
    );
}

/// A sweep killed part-way keeps the rows it finished; `--resume` runs only the rest and gives
/// the same table as an uninterrupted sweep.
#[test]
fn a_resumed_sweep_ends_with_the_same_table() {
    let whole = temp_path("resume_whole.csv");
    let cut = temp_path("resume_cut.csv");
    let args = |out: &PathBuf| {
        vec![
            "sweep".to_string(),
            S1.to_string(),
            "--set".into(),
            "duration=1".into(),
            "--vary".into(),
            "controller.omega_o=20:200:6".into(),
            "--out".into(),
            out.to_string_lossy().into_owned(),
        ]
    };
    let run = |a: &[String]| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let out = skidpad(&a);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        stderr(&out)
    };
    run(&args(&whole));
    let text = std::fs::read_to_string(&whole).unwrap();
    assert!(
        text.starts_with("# skidpad sweep scenario=seed000_s1"),
        "{text}"
    );
    // Keep the provenance line, the header and two rows, as a killed sweep would leave them.
    let kept: String = text.lines().take(4).map(|l| format!("{l}\n")).collect();
    std::fs::write(&cut, kept).unwrap();
    let mut resume = args(&cut);
    resume.push("--resume".into());
    let log = run(&resume);
    assert!(log.contains("4 runs") && log.contains("2 kept"), "{log}");
    assert_eq!(std::fs::read_to_string(&cut).unwrap(), text);
    // A table of another grid is not continued.
    let mut other = resume.clone();
    other[5] = "controller.omega_o=20:200:7".into();
    let a: Vec<&str> = other.iter().map(String::as_str).collect();
    let out = skidpad(&a);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("another sweep"), "{}", stderr(&out));
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn keys_prints_the_parameter_table_filtered_by_kind_and_as_json() {
    let all = stdout(&skidpad(&["keys"]));
    for key in [
        "controller.omega_o",
        "robot.free_speed",
        "sensors.gyro_noise",
        "controller.gamma",
    ] {
        assert!(all.contains(key), "{key} missing from `skidpad keys`");
    }
    // The oscillator's gains are not the GESO's, and the ideal plant has no sensors.
    let geso = stdout(&skidpad(&[
        "keys",
        "--controller",
        "geso",
        "--plant",
        "ideal",
    ]));
    assert!(geso.contains("controller.omega_o") && !geso.contains("controller.gamma"));
    assert!(!geso.contains("sensors.gyro_noise"), "{geso}");
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&skidpad(&["keys", "--json", "--plant", "rapier"]))).unwrap();
    let rows = json.as_array().unwrap();
    let free = rows
        .iter()
        .find(|r| r["key"] == "robot.free_speed")
        .unwrap();
    assert_eq!(free["default"], "120");
    assert_eq!(free["unit"], "rad/s");
    assert_eq!(free["inf_allowed"], true);
    assert_bad_input(
        &["keys", "--robot", "tank"],
        "--robot",
        "allowed diff_drive, skid_steer",
    );
}

#[test]
fn run_json_is_one_object_and_metric_from_sets_the_error_window() {
    let summary = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["run", S1, "--json"];
        args.extend_from_slice(extra);
        let out = skidpad(&args);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        serde_json::from_str(stdout(&out).trim()).unwrap()
    };
    let whole = summary(&[]);
    assert_eq!(whole["rows"], 20001);
    assert_eq!(whole["metric_from_s"], 0.0);
    // From t = 0 the max is the 9.2 m start offset; from 5 s it is the tracking error.
    assert!(whole["max_e_pos_m"].as_f64().unwrap() > 9.0);
    let late = summary(&["--metric-from", "5"]);
    assert!(late["max_e_pos_m"].as_f64().unwrap() < 0.01, "{late}");
    assert_eq!(late["final_e_pos_m"], whole["final_e_pos_m"]);
}

#[test]
fn csv_to_standard_output_keeps_the_summary_on_standard_error() {
    let out = skidpad(&[
        "run",
        S1,
        "--csv",
        "-",
        "--duration",
        "0.002",
        "--columns",
        "t,x",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(
        stdout(&out),
        "t,x\n0,1\n0.001,1.0000088176439015\n0.002,1.0000357324930087\n"
    );
    assert!(stderr(&out).contains("final position error"));
    assert_bad_input(
        &[
            "run",
            S1,
            "--csv",
            "-",
            "--compare",
            "controller.kind=computed_torque",
        ],
        "--csv -",
        "with --compare give a file",
    );
}

#[test]
fn quiet_silences_warnings_and_completions_are_printed() {
    let unused = ["check", S1, "--set", "controller.gamma=3"];
    assert!(stderr(&skidpad(&unused)).contains("warning: controller.gamma is set"));
    let mut quiet = vec!["--quiet"];
    quiet.extend_from_slice(&unused);
    let out = skidpad(&quiet);
    assert_eq!(out.status.code(), Some(0));
    assert!(stderr(&out).is_empty(), "{}", stderr(&out));
    for shell in ["bash", "zsh", "fish"] {
        let script = stdout(&skidpad(&["completions", shell]));
        assert!(
            script.contains("skidpad") && script.contains("keys"),
            "{shell}"
        );
    }
}

#[test]
fn scenarios_lists_robot_plant_and_controller() {
    let list = stdout(&skidpad(&["scenarios"]));
    let line = list.lines().find(|l| l.starts_with("hillside ")).unwrap();
    assert!(line.contains("diff_drive") && line.contains("rapier") && line.contains("geso"));
    let line = list
        .lines()
        .find(|l| l.starts_with("seed001_gamma8 "))
        .unwrap();
    assert!(line.contains("skid_steer") && line.contains("ideal") && line.contains("oscillator"));
}

#[test]
fn duration_applies_to_sweep_and_check() {
    let out = skidpad(&["check", S1, "--duration", "3"]);
    assert!(stdout(&out).contains("3 s at dt"), "{}", stdout(&out));
    let out = skidpad(&[
        "sweep",
        S1,
        "--duration",
        "0.5",
        "--vary",
        "controller.omega_o=50:100:2",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(
        stdout(&out).lines().filter(|l| !l.starts_with('#')).count(),
        3
    );
}

#[test]
fn shot_takes_the_plots_and_layers_to_show_and_names_the_allowed_ones() {
    let out = temp_path("view.png");
    let ok = skidpad(&[
        "shot",
        S1,
        "--at",
        "1",
        "--duration",
        "1",
        "--plots",
        "error,torque",
        "--layers",
        "",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
    assert_bad_input(
        &[
            "shot",
            S1,
            "--at",
            "1",
            "--plots",
            "eror",
            "--out",
            out.to_str().unwrap(),
        ],
        "--plots",
        "allowed error, x_icr, disturbance",
    );
    assert_bad_input(
        &["check", S1, "--set", "view.layers=[\"trails\"]"],
        "view.layers[0]",
        "allowed trail, icr, forces",
    );
}

#[test]
fn plot_overlays_tables_and_lists_the_diverged_runs() {
    let table = temp_path("diverged_sweep.csv");
    std::fs::write(
        &table,
        "index,terrain.mu,rms_e_pos,max_e_pos,final_e_pos,saturation_pct,max_v_omega,\
         icr_in_band,diverged,diverged_at\n\
         0,0.1,0.5,0.9,0.4,,2,,false,\n\
         1,0.5,,,,,,,true,3.25\n\
         2,1,0.01,0.05,0.001,,2,,false,\n",
    )
    .unwrap();
    let png = temp_path("overlay.png");
    let out = skidpad(&[
        "plot",
        table.to_str().unwrap(),
        table.to_str().unwrap(),
        "--log-y",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("at terrain.mu = 0.5: diverged"),
        "{}",
        stderr(&out)
    );
    assert!(image::open(&png).is_ok());
    assert_bad_input(
        &["plot", S1, "--out", png.to_str().unwrap()],
        "seed000_s1.toml",
        "is not a sweep CSV",
    );
}

#[test]
fn check_show_reads_set_and_default_keys_and_names_an_unknown_one() {
    let out = skidpad(&[
        "check",
        "ellipse_ice",
        "--show",
        "controller.omega_o",
        "--show",
        "controller.rate",
        "--show",
        "controller.gamma",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines,
        [
            "controller.omega_o = 100.0",
            "controller.rate = none: 1/dt: a sample every step",
            "controller.gamma = 8.0",
        ]
    );
    assert_bad_input(
        &["check", "ellipse_ice", "--show", "controller.omega_oo"],
        "--show controller.omega_oo",
        "skidpad keys",
    );
}

#[test]
fn a_switch_of_controller_on_a_built_in_prints_no_warning_but_a_set_gain_does() {
    let out = skidpad(&["run", "ellipse_ice", "--set", "controller.kind=open_loop"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
    let out = skidpad(&[
        "run",
        "ellipse_ice",
        "--set",
        "controller.omega_o=50",
        "--set",
        "controller.kind=computed_torque",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert_eq!(err.matches("warning").count(), 1, "{err}");
    assert!(err.contains("controller.omega_o is set"), "{err}");
}

#[test]
fn plot_names_are_one_vocabulary_and_a_bad_one_names_the_flag() {
    let help = String::from_utf8_lossy(&skidpad(&["shot", "--help"]).stdout).into_owned();
    for name in skidpad::scenario::VIEW_PLOTS {
        assert!(help.contains(name), "shot --help does not list {name}");
    }
    let png = temp_path("bad_plots.png");
    assert_bad_input(
        &[
            "shot",
            "ellipse_ice",
            "--out",
            png.to_str().unwrap(),
            "--plots",
            "error,law",
        ],
        "--plots",
        "no plot is called \"law\": allowed error, x_icr",
    );
    assert_bad_input(
        &[
            "shot",
            "ellipse_ice",
            "--out",
            png.to_str().unwrap(),
            "--layers",
            "trails",
        ],
        "--layers",
        "allowed trail, icr, forces",
    );
}

#[test]
fn sweep_varies_a_gain_over_decades_and_over_a_list() {
    let table = temp_path("sweep_log.csv");
    let out = skidpad(&[
        "sweep",
        "seed000_s0",
        "--duration",
        "0.2",
        "--vary",
        "controller.omega_o=1:1000:4:log",
        "--vary",
        "controller.k.1=1,3",
        "--out",
        table.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&table).unwrap();
    let values: Vec<String> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("index"))
        .map(|l| l.split(',').skip(1).take(2).collect::<Vec<_>>().join(" "))
        .collect();
    assert_eq!(
        values,
        [
            "1 1", "1 3", "10 1", "10 3", "100 1", "100 3", "1000 1", "1000 3"
        ]
    );
}
