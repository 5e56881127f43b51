//! The built-in scenarios, compiled into the binary from `assets/scenarios/`.

macro_rules! builtin {
    ($($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!("../../assets/scenarios/", $name, ".toml")))),*]
    };
}

/// Name and TOML text of every built-in scenario.
pub const BUILTIN: &[(&str, &str)] = builtin!(
    "seed000_s0",
    "seed000_s1",
    "seed000_seed_gains",
    "seed001_gamma8",
    "seed001_gamma40",
    "ellipse_ice",
    "ellipse_ice_deep",
    "ellipse_ice_skid",
    "ellipse_model_error",
    "ellipse_ice_noisy",
    "hillside",
    "brake_test",
    "circle_test",
    "ssmr_rapier_gamma8",
    "ssmr_rapier_gamma40",
    "ssmr_track",
    "ssmr_track_ice",
    "ssmr_track_model_error",
    "dd_park",
    "lesson_tracking",
    "lesson_observer",
    "lesson_turn_in_place",
    "lesson_same_slip",
    "lesson_soft_tyre",
    "lesson_surfaces",
    "lesson_abs",
    "lesson_launch",
    "lesson_tune_worst_case",
);

/// The TOML text of the built-in scenario `name` (with or without `.toml`).
pub fn builtin_source(name: &str) -> Option<&'static str> {
    let name = name.trim_end_matches(".toml");
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}
