//! What the web page (docs/web.md) computes, checked natively on the same library calls: the
//! summary it writes for `&t=SECONDS` is the CLI's `run --duration SECONDS --json` bit for bit
//! here (in a browser, to 1e-9: see docs/web.md), a Share link
//! names the built-in and its edits where they give the scenario exactly (and the whole TOML
//! otherwise), and an opened file replaces the scenario or replays a session. The page itself is
//! tested in headless Chromium by `scripts/web test` (web/tests/run.mjs).

mod common;

use common::skidpad;
use skidpad::scenario;
use skidpad::sim::Session;
use skidpad::ui::{Shared, shared};

/// The page's numbers for `name` run to `t` with `sets`, as web/src/lib.rs makes them.
fn page_summary(name: &str, sets: &[&str], t: f64) -> serde_json::Map<String, serde_json::Value> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scenario = scenario::load(name, &sets).unwrap();
    let to_t = scenario.with_overrides(&[format!("duration={t}")]).unwrap();
    skidpad::sim::run_summary(&to_t)
}

#[test]
fn the_pages_summary_is_the_clis_run_json_to_the_same_time() {
    for (name, sets, t) in [
        ("seed000_s1", vec![], 4.0),
        ("ellipse_ice", vec![], 7.0),
        ("ellipse_ice_noisy", vec!["controller.omega_o=50"], 3.0),
        ("ssmr_rapier_gamma8", vec![], 2.5),
    ] {
        let page = page_summary(name, &sets, t);
        let mut args = vec!["run", name, "--json"];
        let duration = t.to_string();
        args.extend(["--duration", &duration]);
        for set in &sets {
            args.extend(["--set", set]);
        }
        let out = skidpad(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for (key, value) in &page {
            if key != "wall_s" {
                assert_eq!(Some(value), cli.get(key), "{name}: {key}");
            }
        }
        assert_eq!(
            page["rows"],
            serde_json::json!((t * 1000.0) as u64 + 1),
            "{name}"
        );
    }
}

#[test]
fn a_share_link_names_the_builtin_and_its_edits_only_where_they_give_the_scenario() {
    let origin = (
        "ellipse_ice".to_string(),
        vec!["controller.omega_o=50".to_string()],
    );
    let mut session = Session::new(scenario::load("ellipse_ice", &origin.1).unwrap());
    session.run_until(0.5);
    session.edit("controller.lambda=[10, 10]".into());
    session.run_until(1.0);
    let want = Shared::Builtin {
        name: "ellipse_ice".into(),
        sets: vec![
            "controller.omega_o=50".into(),
            "controller.lambda=[10, 10]".into(),
        ],
    };
    assert_eq!(shared(&session, Some(&origin)), Ok(want));
    // A scenario from a file has no built-in to name: the whole TOML, which loads as it.
    let toml = match shared(&session, None).unwrap() {
        Shared::Toml(text) => text,
        other => panic!("{other:?}"),
    };
    let reopened = scenario::from_file_text("the link's scenario", &toml).unwrap();
    assert_eq!(
        reopened.to_toml().unwrap(),
        session.scenario.to_toml().unwrap()
    );
    // After a reset the edits are part of the start, which the built-in and its sets no longer
    // give: the TOML again.
    session.edit("robot.mass=40".into());
    session.reset();
    assert!(matches!(
        shared(&session, Some(&origin)),
        Ok(Shared::Toml(_))
    ));
}
