//! The built-in scenarios, compiled into the binary from `assets/scenarios/`.

/// Name and TOML text of every built-in scenario.
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "seed000_s0",
        include_str!("../../assets/scenarios/seed000_s0.toml"),
    ),
    (
        "seed000_s1",
        include_str!("../../assets/scenarios/seed000_s1.toml"),
    ),
    (
        "seed000_seed_gains",
        include_str!("../../assets/scenarios/seed000_seed_gains.toml"),
    ),
    (
        "seed001_gamma8",
        include_str!("../../assets/scenarios/seed001_gamma8.toml"),
    ),
    (
        "seed001_gamma40",
        include_str!("../../assets/scenarios/seed001_gamma40.toml"),
    ),
];

/// The TOML text of the built-in scenario `name` (with or without `.toml`).
pub fn builtin_source(name: &str) -> Option<&'static str> {
    let name = name.trim_end_matches(".toml");
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}
