//! Switching a kind on a built-in (docs/guide/scenarios.md, "Switching a kind"): the built-in's
//! own keys that the new kind does not read leave without a word, a warning names only keys that
//! the user set, and a switch back restores what the built-in wrote.

use skidpad::scenario::{self, BUILTIN, Kinds, kind_names};

/// The kind sections that `skidpad keys` lists a choice for.
const SECTIONS: [&str; 5] = ["robot", "plant", "controller", "reference", "sensors"];

fn current_kind(s: &scenario::Scenario, section: &str) -> String {
    let k = Kinds::of(s);
    match section {
        "robot" => k.robot.name().to_string(),
        "plant" => k.plant.name().to_string(),
        "controller" => k.controller.name().to_string(),
        "reference" => k.reference.name().to_string(),
        _ => s.sensors.kind.name().to_string(),
    }
}

#[test]
fn every_switch_of_every_built_in_warns_of_nothing_the_user_did_not_write() {
    let mut loaded = 0;
    let mut refused = 0;
    for (name, _) in BUILTIN {
        let base = scenario::load(name, &[]).unwrap();
        assert!(base.warnings().is_empty(), "{name}: {:?}", base.warnings());
        for section in SECTIONS {
            for kind in kind_names(section) {
                if *kind == current_kind(&base, section) {
                    continue;
                }
                let key = format!("{section}.kind");
                match scenario::load(name, &[format!("{key}={kind}")]) {
                    Ok(s) => {
                        loaded += 1;
                        assert_eq!(current_kind(&s, section), *kind, "{name} {key}={kind}");
                        assert!(
                            s.warnings().is_empty(),
                            "{name} {key}={kind} warns of keys the user never set: {:?}",
                            s.warnings()
                        );
                    }
                    // A kind that cannot run with the others (the GESO on the skid steer, a
                    // tracking law with a fixed target): the error is about kinds, never about
                    // a field that the built-in wrote and the user did not. An open loop's
                    // `signal` is its kind of command: torques where the plant takes velocities
                    // cannot run.
                    Err(e) => {
                        refused += 1;
                        for p in &e.problems {
                            assert!(
                                p.key.ends_with(".kind") || p.key == "controller.signal",
                                "{name} {key}={kind}: refused for {}: {}",
                                p.key,
                                p.message
                            );
                        }
                    }
                }
            }
        }
    }
    // 21 built-ins × 5 sections: most switches run, some pairs do not fit.
    assert!(
        loaded > 100 && refused > 10,
        "{loaded} loaded, {refused} refused"
    );
}

#[test]
fn the_issues_examples_switch_without_a_word() {
    for kind in ["computed_torque", "open_loop"] {
        let s = scenario::load("ellipse_ice", &[format!("controller.kind={kind}")]).unwrap();
        assert!(s.warnings().is_empty(), "{kind}: {:?}", s.warnings());
    }
    // The skid steer under Kanayama's law on an ellipse: the point's pose leaves.
    let s = scenario::load(
        "ssmr_rapier_gamma8",
        &[
            "controller.kind=kanayama".into(),
            "reference.kind=ellipse".into(),
        ],
    )
    .unwrap();
    assert_eq!(s.reference.kind_name(), "ellipse");
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    let saved: toml::Table = s.to_toml().unwrap().parse().unwrap();
    assert!(saved["reference"].get("pose").is_none(), "{saved:?}");
}

#[test]
fn a_warning_names_each_key_the_user_set_and_the_new_kind_does_not_read() {
    let s = scenario::load(
        "ellipse_ice",
        &[
            "controller.omega_o=50".into(),
            "controller.kind=computed_torque".into(),
        ],
    )
    .unwrap();
    let warnings = s.warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].starts_with("controller.omega_o is set"),
        "{warnings:?}"
    );
    // A field of the old reference that the user set has no place in the new one: dropped.
    let s = scenario::load(
        "seed000_s1",
        &["reference.rate=0.5".into(), "reference.kind=circle".into()],
    )
    .unwrap();
    assert_eq!(
        s.value("reference.rate").unwrap(),
        Some(toml::Value::Float(0.5))
    );
    let s = scenario::load(
        "ssmr_rapier_gamma8",
        &[
            "reference.pose=[1, 0, 0]".into(),
            "controller.kind=kanayama".into(),
            "reference.kind=line".into(),
        ],
    )
    .unwrap();
    let warnings = s.warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("reference.pose") && warnings[0].contains("reference.kind = line"),
        "{warnings:?}"
    );
}

#[test]
fn a_switch_and_back_restores_what_the_built_in_wrote() {
    for (name, kind, other) in [
        ("ellipse_ice", "controller", "computed_torque"),
        ("ssmr_rapier_gamma8", "plant", "ideal"),
        ("ellipse_ice", "plant", "ideal"),
        ("seed000_s1", "reference", "circle"),
    ] {
        let base = scenario::load(name, &[]).unwrap();
        let there = base
            .with_overrides(&[format!("{kind}.kind={other}")])
            .unwrap();
        assert_ne!(there.to_toml().unwrap(), base.to_toml().unwrap());
        let back = there
            .with_overrides(&[format!("{kind}.kind={}", current_kind(&base, kind))])
            .unwrap();
        assert_eq!(
            back.to_toml().unwrap(),
            base.to_toml().unwrap(),
            "{name}: {kind} there and back"
        );
        assert!(back.warnings().is_empty(), "{name}: {:?}", back.warnings());
    }
}

#[test]
fn without_a_switch_a_file_s_own_unread_gain_still_warns_and_an_ignored_key_fails() {
    let s = scenario::parse(
        "my.toml",
        "[controller]\nkind = \"computed_torque\"\nomega_o = 50.0\n",
        &[],
    )
    .unwrap();
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    let e = scenario::load("seed000_s1", &["terrain.mu=0.3".into()]).unwrap_err();
    assert_eq!(e.problems[0].key, "terrain.mu", "{e}");
}

#[test]
fn a_key_left_at_its_default_reads_as_the_default() {
    let s = scenario::load("ellipse_ice", &[]).unwrap();
    // Unset, with a "none" default: one control sample a step.
    assert_eq!(s.value("controller.rate").unwrap(), None);
    assert_eq!(
        s.value("controller.omega_o").unwrap(),
        Some(toml::Value::Float(s.controller.omega_o))
    );
    // A key of another controller, unread here: its table default.
    assert_eq!(
        s.value("controller.gamma").unwrap(),
        Some(toml::Value::Float(8.0))
    );
    assert_eq!(
        s.value("controller.k[2]").unwrap(),
        Some(toml::Value::Float(s.controller.k[2]))
    );
    let e = s.value("controller.omega_oo").unwrap_err();
    assert!(e.to_string().contains("skidpad keys"), "{e}");
}

#[test]
fn the_plant_s_structure_keys_are_the_ones_validation_refuses_on_the_ideal_plant() {
    let set = [
        (
            "terrain.patches",
            "[{shape='circle',mu=0.1,center=[0,0],radius=1}]",
        ),
        ("terrain.mu_schedule", "[{t=1.0,mu=0.5}]"),
        (
            "terrain.surfaces",
            "{tile={mu_peak=0.6,mu_slide=0.4,peak_slip=0.15,slip_stiffness=15.0}}",
        ),
        ("obstacles", "[{shape='circle',center=[5,5],radius=1}]"),
        ("wheels.mode", "locked"),
        ("sensors.kind", "onboard"),
    ];
    let keys: Vec<&str> = scenario::params::STRUCTURE
        .iter()
        .map(|(k, _)| *k)
        .collect();
    assert_eq!(
        keys,
        set.map(|(k, _)| k),
        "the switch knows the keys validation checks"
    );
    for (key, value) in set {
        let e = scenario::load("seed000_s1", &[format!("{key}={value}")]).unwrap_err();
        assert!(e.problems.iter().any(|p| p.key == key), "{key}: {e}");
        // On rapier each is read, and a switch there keeps the user's value.
        let s = scenario::load(
            "seed000_s1",
            &[format!("{key}={value}"), "plant.kind=rapier".into()],
        )
        .unwrap();
        assert!(s.warnings().is_empty(), "{key}: {:?}", s.warnings());
    }
}

/// `controller.kind` switches live, mid-run, between every controller that fits the robot and
/// the reference (docs/model.md O, B.9): the new law drives from the next step, without a reset.
#[test]
fn the_controller_switches_live_between_every_kind_that_fits() {
    use skidpad::scenario::{ControllerKind, controllers_for};
    use skidpad::sim::Session;
    for name in ["ellipse_ice", "ssmr_track", "dd_park", "ssmr_rapier_gamma8"] {
        let base = scenario::load(name, &[]).unwrap();
        let regulation = base.reference.kind().is_regulation();
        let kinds: Vec<ControllerKind> = controllers_for(base.robot.kind(), base.plant.kind)
            .into_iter()
            .filter(|k| k.info().regulation.is_none_or(|r| r == regulation))
            .collect();
        assert!(kinds.len() >= 2, "{name}: {kinds:?}");
        let mut session = Session::new(base);
        let mut t = 0.0;
        for kind in kinds.iter().chain(kinds.iter().rev()) {
            session.edit(format!("controller.kind={}", kind.name()));
            assert_eq!(session.edit_error, None, "{name} → {}", kind.name());
            assert_eq!(session.scenario.controller.kind, *kind, "{name}");
            t += 0.05;
            session.run_until(t);
            let last = session.history().last().unwrap();
            assert!(
                (last.t - t).abs() < 1e-9,
                "{name} → {}: stopped at {}",
                kind.name(),
                last.t
            );
        }
    }
}
