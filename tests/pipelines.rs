//! skidpad in other people's pipelines: number regressions with `--assert`.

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

#[test]
fn run_assert_passes_fails_with_the_value_or_names_a_bad_metric() {
    // ellipse_ice tracks to 0.30 mm RMS over t ≥ 5 s with the wheels never saturated.
    let pass = skidpad(&[
        "run",
        "ellipse_ice",
        "--assert",
        "rms_e_pos < 0.001",
        "--assert",
        "saturation_pct == 0",
    ]);
    assert!(pass.status.success(), "{}", stderr(&pass));
    let fail = skidpad(&["run", "ellipse_ice", "--assert", "rms_e_pos < 1e-5"]);
    let err = stderr(&fail);
    assert_eq!(fail.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--assert 'rms_e_pos < 1e-5' failed: the value is 0.000"),
        "{err}"
    );
    // The same run without its cause (the ice) passes the tighter bound the ice breaks.
    let dry = skidpad(&[
        "run",
        "ellipse_ice",
        "--set",
        "terrain.patches=[]",
        "--assert",
        "rms_e_pos < 0.0002",
    ]);
    assert!(dry.status.success(), "{}", stderr(&dry));
    let icy = skidpad(&["run", "ellipse_ice", "--assert", "rms_e_pos < 0.0002"]);
    assert_eq!(icy.status.code(), Some(1), "{}", stderr(&icy));
    for (bad, phrase) in [
        ("rms < 1", "no metric \"rms\""),
        ("rms_e_pos ~ 1", "OP one of"),
        ("icr_in_band > 0.5", "has no value for this scenario"),
    ] {
        let out = skidpad(&["run", "seed000_s1", "--duration", "1", "--assert", bad]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains(phrase), "{bad}: {err}");
    }
}

#[test]
fn sweep_assert_lists_the_runs_that_fail() {
    // The observer bandwidth of the seed GESO on the S1 model error: 10 rad/s is too slow.
    let out = skidpad(&[
        "sweep",
        "seed000_s1",
        "--metric-from",
        "10",
        "--vary",
        "controller.omega_o=10:100:2",
        "--assert",
        "rms_e_pos < 0.005",
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("run 0 (controller.omega_o=10): --assert 'rms_e_pos < 0.005' failed"),
        "{err}"
    );
    assert!(!err.contains("run 1 ("), "ω_o = 100 holds: {err}");
}
