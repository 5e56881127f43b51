//! Parameter sweeps: real metrics over a grid, deterministic shards that merge back to the whole.

use skidpad::scenario;
use skidpad::sweep::{self, Grid, Provenance, Shard, SweepRow, Vary};

fn grid(args: &[&str]) -> Grid {
    Grid::new(args.iter().map(|a| Vary::parse(a).unwrap()).collect()).unwrap()
}

fn run(name: &str, overrides: &[&str], g: &Grid, shard: Shard) -> Vec<SweepRow> {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let s = scenario::load(name, &overrides).unwrap();
    sweep::run(&s, g, shard, &|| {}).unwrap()
}

/// The example: the GESO's and the baseline's error over μ; with the S1 model error the
/// GESO is better wherever traction holds.
#[test]
fn geso_beats_the_baseline_across_friction() {
    let g = grid(&["terrain.mu=0.3:1.5:3"]);
    let common = ["terrain.patches=[]"];
    let geso = run("ellipse_ice", &common, &g, Shard::ALL);
    let base = run(
        "ellipse_ice",
        &[common[0], "controller.kind=computed_torque"],
        &g,
        Shard::ALL,
    );
    for (a, b) in geso.iter().zip(&base) {
        assert_eq!(a.values, b.values);
        assert!(
            a.rms_e_pos < 0.2 * b.rms_e_pos,
            "μ = {}: {} vs {}",
            a.values[0],
            a.rms_e_pos,
            b.rms_e_pos
        );
    }
}

#[test]
fn shards_merge_back_to_the_whole_sweep() {
    let g = grid(&[
        "disturbance.skid_amplitude=0.1:0.3:3",
        "controller.omega_o=50:150:2",
    ]);
    let base = scenario::load("seed000_s1", &["duration=2".into()]).unwrap();
    let write = |g: &Grid, base: &scenario::Scenario, shard: Shard, rows: &[SweepRow]| {
        let mut out = Vec::new();
        sweep::write_rows(&mut out, g, &Provenance::new(base, g, shard), rows).unwrap();
        out
    };
    let whole = write(
        &g,
        &base,
        Shard::ALL,
        &run("seed000_s1", &["duration=2"], &g, Shard::ALL),
    );
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let mut paths = Vec::new();
    for k in 1..=4 {
        let shard = Shard { k, n: 4 };
        let rows = run("seed000_s1", &["duration=2"], &g, shard);
        let path = dir.join(format!("shard_{k}.csv"));
        std::fs::write(&path, write(&g, &base, shard, &rows)).unwrap();
        paths.push(path);
    }
    paths.reverse(); // order of the files does not matter
    let mut merged = Vec::new();
    let inputs: Vec<&std::path::Path> = paths.iter().map(|p| p.as_path()).collect();
    assert_eq!(sweep::merge(&inputs, &mut merged, false).unwrap().rows, 6);
    assert!(merged == whole, "merged shards differ from the whole sweep");
    // A shard given twice is refused.
    let twice = [inputs[0], inputs[0]];
    assert!(
        sweep::merge(&twice, Vec::new(), false)
            .unwrap_err()
            .contains("appears in two shards")
    );
    // A missing shard is refused, and named; --allow-partial lists what is missing.
    let three = &inputs[..3];
    let err = sweep::merge(three, Vec::new(), false).unwrap_err();
    assert!(err.contains("missing") && err.contains("1/4"), "{err}");
    let partial = sweep::merge(three, Vec::new(), true).unwrap();
    assert_eq!(partial.missing, [0, 4], "shard 1/4 holds 0 and 4");
    // A shard of another scenario, or of another grid, is refused.
    let other = scenario::load("seed000_s1", &["duration=2".into(), "robot.mc=31".into()]).unwrap();
    let foreign = dir.join("shard_foreign.csv");
    std::fs::write(&foreign, write(&g, &other, Shard { k: 1, n: 4 }, &[])).unwrap();
    let err = sweep::merge(&[inputs[0], foreign.as_path()], Vec::new(), false).unwrap_err();
    assert!(err.contains("scenario"), "{err}");
    let g2 = grid(&[
        "disturbance.skid_amplitude=0.1:0.4:3",
        "controller.omega_o=50:150:2",
    ]);
    let regridded = dir.join("shard_regridded.csv");
    std::fs::write(&regridded, write(&g2, &base, Shard { k: 1, n: 4 }, &[])).unwrap();
    let err = sweep::merge(&[inputs[0], regridded.as_path()], Vec::new(), false).unwrap_err();
    assert!(err.contains("grid"), "{err}");
}

#[test]
fn a_diverging_run_is_marked_and_the_others_finish() {
    let g = grid(&["robot.tau_max=10:100000:2"]);
    let rows = run(
        "seed000_s1",
        &[
            "controller.kind=open_loop",
            "controller.value=[100000, 100000]",
            "duration=1",
        ],
        &g,
        Shard::ALL,
    );
    assert_eq!(rows[0].diverged_at, None, "10 N m cannot blow up in 1 s");
    let t = rows[1].diverged_at.expect("100 kN m diverges");
    assert!(t > 0.0 && t < 0.1, "diverged at {t} s");
}

#[test]
fn the_icr_band_fraction_falls_with_gamma() {
    let rows = run(
        "seed001_gamma8",
        &[],
        &grid(&["controller.gamma=8:40:2"]),
        Shard::ALL,
    );
    let (slow, fast) = (rows[0].icr_in_band.unwrap(), rows[1].icr_in_band.unwrap());
    assert!(slow > fast + 0.1, "Γ = 8: {slow}, Γ = 40: {fast}");
    assert!(rows[0].max_v_omega <= 8.0 * 1.01);
}

/// The new pairs sweep like the others (docs/model.md O, B.9): Γ over dd_park parks below the
/// drive's grip and loses the robot above it, and the GESO on the skid steer keeps ahead of
/// Kanayama's law over the ellipse's rate.
#[test]
fn the_oscillator_on_the_diff_drive_and_the_geso_on_the_skid_steer_sweep() {
    let park = run(
        "dd_park",
        &[],
        &grid(&["controller.gamma=0.5,1,8"]),
        Shard::ALL,
    );
    let finals: Vec<f64> = park.iter().map(|r| r.final_e_pos).collect();
    // Measured 0.16 mm, 0.14 mm and 5.9 m.
    assert!(finals[0] < 5e-4 && finals[1] < 5e-4, "{finals:?}");
    assert!(finals[2] > 2.0, "{finals:?}");
    let rates = grid(&["reference.rate=0.3,0.5"]);
    let geso = run("ssmr_track", &[], &rates, Shard::ALL);
    let kanayama = run(
        "ssmr_track",
        &["controller.kind=kanayama"],
        &rates,
        Shard::ALL,
    );
    for (g, k) in geso.iter().zip(&kanayama) {
        assert!(
            g.rms_e_pos < k.rms_e_pos / 2.0,
            "{:?}: {} vs {}",
            g.values,
            g.rms_e_pos,
            k.rms_e_pos
        );
        assert_eq!(g.icr_in_band, Some(1.0), "{:?}", g.values);
    }
}
