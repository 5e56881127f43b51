//! skidpad in other people's pipelines: screenshot regressions (`shot --expect`, `snapshots`), number
//! regressions (`--assert`) and cluster jobs (`--shard auto`, `--emit`).

use std::process::{Command, Output};

mod common;

use common::skidpad;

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

/// A folder of stand-ins for `sbatch` and GNU `parallel` that run what they are given here, as
/// the scheduler would: `sbatch` runs an `--array=1-N` script once per task with the
/// `SLURM_ARRAY_TASK_*` variables set, and `parallel -q` runs its command once per input line
/// with `{}` replaced.
fn schedulers(dir: &std::path::Path) {
    std::fs::create_dir_all(dir).unwrap();
    let sbatch = r#"#!/bin/bash
set -euo pipefail
script=$(mktemp)
cat > "$script"
range=$(sed -n 's/^#SBATCH --array=\(.*\)$/\1/p' "$script")
if [ -n "$range" ]; then
  first=${range%-*}; last=${range#*-}
  for id in $(seq "$first" "$last"); do
    SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=$first SLURM_ARRAY_TASK_COUNT=$((last - first + 1)) \
      bash "$script"
  done
else
  bash "$script"
fi
echo 4242
"#;
    let parallel = r#"#!/bin/bash
set -euo pipefail
[ "$1" = "-q" ] && shift
while read -r item; do
  args=()
  for a in "$@"; do args+=("${a//\{\}/$item}"); done
  "${args[@]}"
done
"#;
    for (name, text) in [("sbatch", sbatch), ("parallel", parallel)] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        std::process::Command::new("chmod")
            .arg("+x")
            .arg(&path)
            .status()
            .unwrap();
    }
}

#[test]
fn emitted_cluster_scripts_merge_to_the_table_of_one_local_sweep() {
    let root = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("emit");
    let _ = std::fs::remove_dir_all(&root);
    let bin = root.join("bin");
    schedulers(&bin);
    let skidpad_dir = std::path::Path::new(env!("CARGO_BIN_EXE_skidpad"))
        .parent()
        .unwrap();
    let path = format!(
        "{}:{}:{}",
        bin.display(),
        skidpad_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let grid = [
        "--duration",
        "6",
        "--set",
        "terrain.patches=[]",
        "--vary",
        "controller.omega_o=10:100:5",
        "--vary",
        "controller.lambda.0=5:20:2",
    ];
    let local = root.join("local.csv");
    let out = skidpad(
        &[
            &["sweep", "ellipse_ice"][..],
            &grid,
            &["--out", local.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let expected = std::fs::read_to_string(&local).unwrap();
    for emit in ["slurm", "parallel"] {
        let work = root.join(emit);
        std::fs::create_dir_all(&work).unwrap();
        let table = work.join("mu.csv");
        let printed = skidpad(
            &[
                &["sweep", "ellipse_ice"][..],
                &grid,
                &[
                    "--shards",
                    "3",
                    "--emit",
                    emit,
                    "--out",
                    table.to_str().unwrap(),
                ],
            ]
            .concat(),
        );
        assert!(printed.status.success(), "{}", stderr(&printed));
        let script = work.join("job.sh");
        std::fs::write(&script, &printed.stdout).unwrap();
        let ran = std::process::Command::new("bash")
            .arg(&script)
            .current_dir(&work)
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(ran.status.success(), "{emit}: {}", stderr(&ran));
        for k in 1..=3 {
            let shard = std::fs::read_to_string(work.join(format!("mu_{k}.csv"))).unwrap();
            let first = shard.lines().next().unwrap();
            assert!(first.contains(&format!("shard={k}/3")), "{emit}: {first}");
            if emit == "slurm" {
                assert!(
                    first.contains(&format!("shard_from=slurm:{k}-1/3")),
                    "{first}"
                );
            }
        }
        assert_eq!(std::fs::read_to_string(&table).unwrap(), expected, "{emit}");
    }
}

#[test]
fn shard_auto_reads_the_scheduler_or_names_what_it_looked_for() {
    let run = |env: &[(&str, &str)], extra: &[&str]| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_skidpad"));
        cmd.args([
            "sweep",
            "seed000_s1",
            "--duration",
            "1",
            "--vary",
            "controller.omega_o=10:100:4",
        ])
        .args(["--shard", "auto"])
        .args(extra)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX");
        for (k, v) in env {
            cmd.env(k, v);
        }
        cmd.output().unwrap()
    };
    let none = run(&[], &[]);
    let err = stderr(&none);
    assert_eq!(none.status.code(), Some(2), "{err}");
    assert!(
        err.contains("SLURM_ARRAY_TASK_ID") && err.contains("JOB_COMPLETION_INDEX"),
        "{err}"
    );
    let k8s = run(&[("JOB_COMPLETION_INDEX", "1")], &["--shards", "2"]);
    assert!(k8s.status.success(), "{}", stderr(&k8s));
    let table = String::from_utf8_lossy(&k8s.stdout);
    assert!(
        table
            .lines()
            .next()
            .unwrap()
            .contains("shard=2/2 shard_from=k8s:1/2"),
        "{table}"
    );
    // Combinations 1 and 3 of 0..4 belong to the second of two slices.
    let indices: Vec<&str> = table
        .lines()
        .skip(2)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(indices, ["1", "3"]);
}

#[test]
fn shot_expect_matches_a_golden_fails_on_a_change_and_writes_one_on_request() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("expect");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let golden = dir.join("gamma8.png");
    let g = golden.to_str().unwrap();
    let shot = |extra: &[&str], env: Option<(&str, &str)>| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_skidpad"));
        cmd.args([
            "shot",
            "seed001_gamma8",
            "--at",
            "2",
            "--size",
            "640x360",
            "--expect",
            g,
        ])
        .args(extra)
        .env_remove("UPDATE_SNAPSHOTS");
        if let Some((k, v)) = env {
            cmd.env(k, v);
        }
        cmd.output().unwrap()
    };
    let missing = shot(&[], None);
    assert_eq!(missing.status.code(), Some(2), "{}", stderr(&missing));
    assert!(
        stderr(&missing).contains("--update"),
        "{}",
        stderr(&missing)
    );
    let written = shot(&[], Some(("UPDATE_SNAPSHOTS", "1")));
    assert!(
        written.status.success() && golden.exists(),
        "{}",
        stderr(&written)
    );
    let same = shot(&[], None);
    assert!(same.status.success(), "{}", stderr(&same));
    // The same frame with another Γ moves the robot and its plots: thousands of pixels.
    let changed = shot(&["--set", "controller.gamma=6"], None);
    let err = stderr(&changed);
    assert_eq!(changed.status.code(), Some(1), "{err}");
    assert!(
        err.contains("pixels over the threshold 0.6, the budget is 20"),
        "{err}"
    );
    assert!(
        dir.join("gamma8.diff.png").exists(),
        "the diff image is written"
    );
    // A budget as large as the change lets it pass.
    let lenient = shot(
        &["--set", "controller.gamma=6", "--budget", "1000000"],
        None,
    );
    assert!(lenient.status.success(), "{}", stderr(&lenient));
    let rewritten = shot(&["--set", "controller.gamma=6", "--update"], None);
    assert!(rewritten.status.success(), "{}", stderr(&rewritten));
    assert!(
        shot(&["--set", "controller.gamma=6"], None)
            .status
            .success()
    );
}

#[test]
fn a_snapshot_suite_reports_each_entry_in_a_table_and_in_junit() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("suite");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("goldens")).unwrap();
    let suite = dir.join("suite.toml");
    let manifest = |gamma: f64| {
        format!(
            "[[snapshot]]\nname = \"gamma8_2s\"\nscenario = \"seed001_gamma8\"\nat = 2.0\n\
             size = \"640x360\"\nexpect = \"goldens/gamma8_2s.png\"\n\
             sets = [\"controller.gamma={gamma}\"]\n\n\
             [[snapshot]]\nname = \"brake_scene\"\nscenario = \"brake_test\"\nat = 1.0\n\
             size = \"480x270\"\nplots = [\"velocity\"]\nlayers = [\"trail\"]\n\
             expect = \"goldens/brake.png\"\n"
        )
    };
    std::fs::write(&suite, manifest(8.0)).unwrap();
    let s = suite.to_str().unwrap();
    let junit = dir.join("report.xml");
    let j = junit.to_str().unwrap();
    let written = skidpad(&["snapshots", s, "--update"]);
    assert!(written.status.success(), "{}", stderr(&written));
    let pass = skidpad(&["snapshots", s, "--junit", j]);
    let table = String::from_utf8_lossy(&pass.stdout).into_owned();
    assert!(pass.status.success(), "{table}{}", stderr(&pass));
    assert!(
        table.contains("gamma8_2s") && table.contains("2 of 2 snapshots passed"),
        "{table}"
    );
    let report = std::fs::read_to_string(&junit).unwrap();
    assert!(
        report.contains("tests=\"2\"") && report.contains("failures=\"0\""),
        "{report}"
    );
    // Another Γ changes the first frame, not the second.
    std::fs::write(&suite, manifest(6.0)).unwrap();
    let fail = skidpad(&["snapshots", s, "--junit", j]);
    let table = String::from_utf8_lossy(&fail.stdout).into_owned();
    assert_eq!(fail.status.code(), Some(1), "{table}{}", stderr(&fail));
    assert!(
        table.contains("MISMATCH") && table.contains("1 of 2 snapshots passed"),
        "{table}"
    );
    assert!(dir.join("goldens/gamma8_2s.diff.png").exists());
    let report = std::fs::read_to_string(&junit).unwrap();
    assert!(
        report.contains("failures=\"1\"") && report.contains("<failure"),
        "{report}"
    );
    // A bad key in the manifest names the file, the entry and the keys there are.
    std::fs::write(&suite, "[[snapshot]]\nname = \"x\"\nscenario = \"brake_test\"\nat = 1\nexpect = \"a.png\"\nsize_px = 3\n").unwrap();
    let bad = skidpad(&["snapshots", s]);
    let err = stderr(&bad);
    assert_eq!(bad.status.code(), Some(2), "{err}");
    assert!(
        err.contains("size_px") && err.contains("snapshot[0]") && err.contains("keys of an entry"),
        "{err}"
    );
    // A golden that is not a PNG (here the manifest itself) is refused before --update writes.
    let own =
        "[[snapshot]]\nname = \"x\"\nscenario = \"brake_test\"\nat = 1\nexpect = \"suite.toml\"\n";
    std::fs::write(&suite, own).unwrap();
    let refused = skidpad(&["snapshots", s, "--update"]);
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    assert!(
        stderr(&refused).contains("must be a .png"),
        "{}",
        stderr(&refused)
    );
    assert_eq!(std::fs::read_to_string(&suite).unwrap(), own);
}
