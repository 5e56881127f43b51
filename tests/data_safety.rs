//! Nothing is lost: no output may overwrite an input, SIGINT and SIGTERM close every file whole,
//! and every output a script reads is what it says (JSON where asked, row counts as written,
//! a metric without values refused).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::skidpad;

fn temp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A scenario file of a short ideal-plant run, fresh for each test.
fn scenario_file(name: &str) -> PathBuf {
    let path = temp(name);
    std::fs::write(&path, "duration = 0.5\n").unwrap();
    path
}

/// A sweep of two short runs of `scenario` into the table `name`; returns its path.
fn small_sweep(scenario: &str, name: &str) -> PathBuf {
    let table = temp(name);
    let out = skidpad(&[
        "sweep",
        scenario,
        "--duration",
        "0.5",
        "--vary",
        "controller.omega_o=10:20:2",
        "--out",
        table.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    table
}

#[test]
fn no_verb_writes_over_its_own_input() {
    let scenario = scenario_file("own_input.toml");
    let s = scenario.to_str().unwrap();
    let before = std::fs::read(&scenario).unwrap();
    let table = small_sweep(s, "own_input_table.csv");
    let t = table.to_str().unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["run", s, "--csv", s],
        vec!["run", s, "--mcap", s],
        vec!["run", s, "--csv", s, "--compare", "dt=0.002"],
        vec![
            "sweep",
            s,
            "--vary",
            "controller.omega_o=10:20:2",
            "--out",
            s,
        ],
        vec![
            "sweep",
            s,
            "--vary",
            "controller.omega_o=10:20:2",
            "--plot",
            s,
        ],
        vec!["sweep", "--merge", t, "--out", t],
        vec!["shot", s, "--at", "0.1", "--out", s],
        vec!["plot", t, "--out", t],
    ];
    for args in cases {
        let out = skidpad(&args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("it is also an input") || err.contains("must end in"),
            "{args:?}: {err}"
        );
        assert_eq!(
            std::fs::read(&scenario).unwrap(),
            before,
            "{args:?} changed the input"
        );
    }
    // A saved session is replay's input.
    let session = temp("own_input.session.toml");
    let record = "until = 0.2\n[scenario]\nname = \"s\"\nduration = 0.5\n";
    std::fs::write(&session, record).unwrap();
    let out = skidpad(&[
        "replay",
        session.to_str().unwrap(),
        "--csv",
        session.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("it is also an input"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&session).unwrap(), record);
    // The variant's file is an output too: FILE.variant.csv may not be the scenario either.
    let base = temp("own_input.csv");
    let variant_of = temp("own_input.variant.csv");
    std::fs::write(&variant_of, "duration = 0.5\n").unwrap();
    let out = skidpad(&[
        "run",
        variant_of.to_str().unwrap(),
        "--csv",
        base.to_str().unwrap(),
        "--compare",
        "dt=0.002",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert_eq!(
        std::fs::read_to_string(&variant_of).unwrap(),
        "duration = 0.5\n"
    );
    // Two outputs in one file are refused as well.
    let both = temp("both.mcap");
    let out = skidpad(&[
        "run",
        s,
        "--csv",
        both.to_str().unwrap(),
        "--mcap",
        both.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("goes there too"),
        "{}",
        text(&out.stderr)
    );
}

/// Starts a long run writing CSV and MCAP, waits until the CSV holds rows, sends `signal`.
fn interrupted_run(signal: &str, stem: &str) -> (Output, PathBuf, PathBuf) {
    let csv = temp(&format!("{stem}.csv"));
    let mcap = temp(&format!("{stem}.mcap"));
    let _ = std::fs::remove_file(&csv);
    let child = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args([
            "run",
            "ellipse_ice",
            "--duration",
            "2000",
            "--csv",
            csv.to_str().unwrap(),
            "--mcap",
            mcap.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let deadline = Instant::now() + Duration::from_secs(60);
    while std::fs::metadata(&csv).map_or(0, |m| m.len()) < 500_000 {
        assert!(Instant::now() < deadline, "the run wrote no rows");
        std::thread::sleep(Duration::from_millis(20));
    }
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    (out, csv, mcap)
}

/// Every CSV row has every field, and the file ends on a whole line; returns the rows.
fn whole_rows(csv: &Path) -> Vec<csv::StringRecord> {
    let bytes = std::fs::read(csv).unwrap();
    assert_eq!(bytes.last(), Some(&b'\n'), "the CSV ends on a whole line");
    let mut reader = csv::Reader::from_reader(&bytes[..]);
    let fields = reader.headers().unwrap().len();
    let rows: Vec<csv::StringRecord> = reader
        .records()
        .map(|r| r.expect("every row has every field"))
        .collect();
    assert!(rows.iter().all(|r| r.len() == fields));
    rows
}

#[test]
fn sigint_and_sigterm_close_the_csv_and_the_mcap_whole() {
    for (signal, name, code) in [("-INT", "SIGINT", 130), ("-TERM", "SIGTERM", 143)] {
        let (out, csv, mcap) = interrupted_run(signal, &format!("signal_{name}"));
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{name}: {err}");
        assert!(
            err.contains(&format!("stopped by {name} at t = ")),
            "{name}: {err}"
        );
        let rows = whole_rows(&csv);
        assert!(
            rows.len() >= 500,
            "{name}: {} rows in 500 kB or more",
            rows.len()
        );
        let last_t: f64 = rows.last().unwrap()[0].parse().unwrap();
        assert!(
            err.contains(&format!("{last_t:.3} s")),
            "{name}: {err} (last row at {last_t})"
        );
        // The MCAP has its summary and footer, and one /pose message per CSV row.
        let bytes = std::fs::read(&mcap).unwrap();
        let summary = mcap::Summary::read(&bytes)
            .expect("the MCAP reads")
            .expect("the MCAP has a summary");
        assert!(!summary.channels.is_empty());
        let poses = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.expect("every message reads"))
            .filter(|m| m.channel.topic == "/pose")
            .count();
        assert_eq!(poses, rows.len(), "{name}");
    }
}

#[test]
fn a_compared_run_prints_json_when_asked() {
    let out = skidpad(&[
        "run",
        "seed000_s1",
        "--duration",
        "0.5",
        "--compare",
        "controller.kind=computed_torque",
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let value: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(value["compare"][0], "controller.kind=computed_torque");
    assert!(value["base"]["rms_e_pos_m"].is_number());
    assert!(value["variant"]["rms_e_pos_m"].is_number());
    assert_ne!(
        value["base"]["rms_e_pos_m"],
        value["variant"]["rms_e_pos_m"]
    );
}

#[test]
fn the_summary_counts_the_rows_it_wrote() {
    let csv = temp("every.csv");
    let thinned = |extra: &[&str]| {
        let args = [
            "run",
            "seed000_s1",
            "--duration",
            "1",
            "--every",
            "400",
            "--csv",
        ];
        skidpad(&[&args[..], &[csv.to_str().unwrap()], extra].concat())
    };
    let out = thinned(&[]);
    let lines = std::fs::read_to_string(&csv).unwrap().lines().count() as u64 - 1;
    assert_eq!(lines, 4, "rows 0, 400, 800 and the last, 1000");
    assert!(
        text(&out.stdout).contains(&format!("({lines} rows)")),
        "{}",
        text(&out.stdout)
    );
    let json = thinned(&["--json"]);
    let value: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(value["rows_written"], lines);
    assert_eq!(value["rows"], 1001);
}

#[test]
fn a_reader_that_closes_standard_output_still_gets_the_summary_on_standard_error() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(["run", "seed000_s1", "--duration", "5", "--csv", "-"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut head = [0u8; 64];
    std::io::Read::read_exact(child.stdout.as_mut().unwrap(), &mut head).unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("RMS position error"), "{err}");
    assert!(
        err.contains("5.000 s simulated"),
        "the run went on to its end: {err}"
    );
    assert!(err.contains("its reader closed standard output"), "{err}");
}

#[test]
fn a_metric_without_values_is_refused_with_those_that_have_them() {
    let table = small_sweep("seed000_s1", "no_icr.csv");
    let chart = temp("no_icr.png");
    let _ = std::fs::remove_file(&chart);
    let out = skidpad(&[
        "plot",
        table.to_str().unwrap(),
        "--metric",
        "icr_in_band",
        "--out",
        chart.to_str().unwrap(),
    ]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("icr_in_band has no value"), "{err}");
    assert!(err.contains("metrics with values: rms_e_pos"), "{err}");
    assert!(!err.contains("icr_in_band,") && !chart.exists(), "{err}");
    // With the metric that has values, the same table charts.
    let out = skidpad(&[
        "plot",
        table.to_str().unwrap(),
        "--out",
        chart.to_str().unwrap(),
    ]);
    assert!(
        out.status.success() && chart.exists(),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn arguments_that_would_be_ignored_are_refused() {
    let table = temp("bad_vary.csv");
    let _ = std::fs::remove_file(&table);
    // A bad --vary key leaves no file behind.
    let out = skidpad(&[
        "sweep",
        "seed000_s1",
        "--vary",
        "controller.omega_oo=10:20:2",
        "--out",
        table.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(!table.exists(), "a header-only table was left");
    let refused: [(&[&str], &str); 4] = [
        (
            &[
                "sweep",
                "seed000_s1",
                "--set",
                "controller.omega_o=50",
                "--vary",
                "controller.omega_o=10:20:2",
            ],
            "also fixed by --set",
        ),
        (
            &[
                "sweep",
                "seed000_s1",
                "--duration",
                "1",
                "--vary",
                "duration=1:2:2",
            ],
            "also fixed by --duration",
        ),
        (
            &["sweep", "seed000_s1", "--merge", "a.csv"],
            "cannot be used with",
        ),
        (
            &[
                "shot",
                "seed000_s1",
                "--at",
                "0",
                "--out",
                "x.png",
                "--no-ui",
                "--plots",
                "error",
            ],
            "cannot be used with",
        ),
    ];
    for (args, phrase) in refused {
        let out = skidpad(args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(phrase), "{args:?}: {err}");
    }
}

#[test]
fn a_file_named_like_a_builtin_says_which_was_read_and_how_to_name_the_other() {
    let folder = temp("shadow");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(folder.join("ellipse_ice"), "not = [toml").unwrap();
    let run = |name: &str| {
        Command::new(env!("CARGO_BIN_EXE_skidpad"))
            .args(["check", name])
            .current_dir(&folder)
            .output()
            .unwrap()
    };
    let out = run("ellipse_ice");
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("the file ellipse_ice"), "{err}");
    assert!(err.contains("builtin:ellipse_ice"), "{err}");
    let out = run("builtin:ellipse_ice");
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("ellipse_ice: ok"));
}

#[test]
fn a_check_applies_only_where_the_scenario_reads_its_key() {
    // The oscillator reads no controller.omega_o: a coarse step is no observer problem for it.
    let out = skidpad(&["check", "seed001_gamma40", "--set", "dt=0.02"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // The GESO reads it, and the same step is refused there, naming the key.
    let out = skidpad(&["check", "seed000_s1", "--set", "dt=0.02"]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("controller.omega_o") && err.contains("exceeds 1"),
        "{err}"
    );
}

#[test]
fn keys_says_which_robot_or_reference_each_row_is_for_and_lists_the_kinds() {
    let all = text(&skidpad(&["keys"]).stdout);
    let rows_of = |key: &str| -> Vec<&str> {
        all.lines()
            .filter(|l| l.split_whitespace().next() == Some(key))
            .collect()
    };
    let b = rows_of("robot.b");
    assert_eq!(b.len(), 2, "{b:?}");
    assert!(b[0].contains("robot.kind = diff_drive") && b[1].contains("robot.kind = skid_steer"));
    let rate = rows_of("reference.rate");
    assert_eq!(rate.len(), 3, "{rate:?}");
    assert!(
        rate.iter().all(|l| l.contains("reference.kind = ")),
        "{rate:?}"
    );
    let sensors = rows_of("sensors.kind");
    assert_eq!(sensors.len(), 1);
    assert!(sensors[0].contains("one of ideal, onboard"), "{sensors:?}");
    let json: serde_json::Value =
        serde_json::from_slice(&skidpad(&["keys", "--json"]).stdout).unwrap();
    let fors: Vec<&str> = json
        .as_array()
        .unwrap()
        .iter()
        .filter(|row| row["key"] == "robot.b")
        .map(|row| row["for"].as_str().unwrap())
        .collect();
    assert_eq!(fors, ["robot.kind = diff_drive", "robot.kind = skid_steer"]);
}

#[test]
fn a_run_shorter_than_its_error_window_scores_the_whole_run_and_says_so() {
    // ellipse_ice scores from t = 5 s; cut to 2 s the window would be empty.
    let out = skidpad(&["run", "ellipse_ice", "--duration", "2"]);
    let (stdout, err) = (text(&out.stdout), text(&out.stderr));
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("metric_from = 5 s is past the end of the run"),
        "{err}"
    );
    assert!(
        stdout.contains("RMS position error") && stdout.contains("(t ≥ 0 s)"),
        "{stdout}"
    );
    let full = text(&skidpad(&["run", "ellipse_ice", "--duration", "6"]).stdout);
    assert!(full.contains("(t ≥ 5 s)"), "{full}");
}

#[test]
fn a_sweep_stopped_by_sigint_keeps_its_rows_and_resumes_to_the_same_table() {
    let grid = ["--vary", "controller.omega_o=10:200:120", "--duration", "5"];
    let whole = temp("sweep_whole.csv");
    let out = skidpad(
        &[
            &["sweep", "ellipse_ice"][..],
            &grid,
            &["--out", whole.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let part = temp("sweep_part.csv");
    let _ = std::fs::remove_file(&part);
    let child = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(["sweep", "ellipse_ice"])
        .args(grid)
        .args(["--out", part.to_str().unwrap()])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    let lines = |p: &Path| std::fs::read_to_string(p).map_or(0, |t| t.lines().count());
    while lines(&part) < 6 {
        assert!(Instant::now() < deadline, "the sweep wrote no rows");
        std::thread::sleep(Duration::from_millis(5));
    }
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let stopped = child.wait_with_output().unwrap();
    let err = text(&stopped.stderr);
    assert_eq!(stopped.status.code(), Some(130), "{err}");
    assert!(
        err.contains("stopped by SIGINT after") && err.contains("--resume runs the"),
        "{err}"
    );
    let kept = std::fs::read_to_string(&part).unwrap();
    assert!(kept.ends_with('\n'));
    let full = std::fs::read_to_string(&whole).unwrap();
    assert!(
        full.starts_with(&kept),
        "the kept rows are the first rows of the whole table"
    );
    assert!(kept.len() < full.len(), "it stopped before the end");
    let resumed = skidpad(
        &[
            &["sweep", "ellipse_ice"][..],
            &grid,
            &["--out", part.to_str().unwrap(), "--resume"],
        ]
        .concat(),
    );
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    assert_eq!(std::fs::read_to_string(&part).unwrap(), full);
}
