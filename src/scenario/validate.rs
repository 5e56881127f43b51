//! The checks of a typed scenario that are more than one number in its range (the parameter
//! table checks those): lists of patches, schedules and obstacles, limits that tie two values
//! together, and the fit of robot, plant, controller and reference. Every check names its dotted
//! key, the value it found and what is allowed, in units.

use super::error::Problem;
use super::kinds::{Kinds, Signal};
use super::params::{self, COORD, MU, Range as Allowed};
use super::schema::{
    ControllerConfig, ObstacleConfig, OpenLoopSignal, PatchConfig, RobotConfig, Scenario,
    SensorKind, TerrainConfig, VIEW_LAYERS, VIEW_PLOTS, WheelMode,
};

/// Collects problems while walking a scenario.
#[derive(Default)]
struct Checker {
    problems: Vec<Problem>,
}

impl Checker {
    fn number(&mut self, key: &str, value: f64, allowed: Allowed, unit: &str) {
        if !allowed.contains(value) {
            self.problems.push(Problem::new(
                key,
                format!(
                    "{value} is out of range: allowed {}",
                    allowed.describe(unit)
                ),
            ));
        }
    }

    fn numbers(&mut self, key: &str, values: &[f64], allowed: Allowed, unit: &str) {
        for (i, &v) in values.iter().enumerate() {
            self.number(&format!("{key}[{i}]"), v, allowed, unit);
        }
    }

    fn fail(&mut self, key: &str, message: impl Into<String>) {
        self.problems.push(Problem::new(key, message));
    }
}

/// Checks every field of `s` and the fit of its parts; returns all problems found.
pub fn validate(s: &Scenario) -> Vec<Problem> {
    let mut c = Checker::default();
    if s.dt.is_finite() && s.duration.is_finite() && s.dt > s.duration {
        c.fail(
            "dt",
            format!("{} s is longer than duration = {} s", s.dt, s.duration),
        );
    }
    check_terrain(&mut c, &s.terrain, Kinds::of(s));
    check_obstacles(&mut c, &s.obstacles);
    check_controller(&mut c, &s.controller, s.dt, Kinds::of(s));
    check_timing(&mut c, s);
    check_view(&mut c, s);
    check_robot(&mut c, s);
    check_fit(&mut c, s);
    c.problems
}

fn check_terrain(c: &mut Checker, t: &TerrainConfig, kinds: Kinds) {
    check_surfaces(c, t, kinds);
    if t.surface != "none" {
        check_surface_name(c, t, "terrain.surface", &t.surface);
    }
    for (i, patch) in t.patches.iter().enumerate() {
        let key = format!("terrain.patches[{i}]");
        let (mu, surface) = patch.ground();
        check_place(c, t, &key, mu, surface, "a patch");
        match patch {
            PatchConfig::Rect { min, max, .. } => {
                c.numbers(&format!("{key}.min"), min, COORD, "m");
                c.numbers(&format!("{key}.max"), max, COORD, "m");
                if min[0] >= max[0] || min[1] >= max[1] {
                    c.fail(
                        &format!("{key}.max"),
                        "must be larger than min in x and in y",
                    );
                }
            }
            PatchConfig::Circle { center, radius, .. } => {
                c.numbers(&format!("{key}.center"), center, COORD, "m");
                c.number(
                    &format!("{key}.radius"),
                    *radius,
                    Allowed::positive(10_000.0),
                    "m",
                );
            }
            PatchConfig::Polygon { points, .. } => {
                if points.len() < 3 {
                    c.fail(
                        &format!("{key}.points"),
                        "a polygon needs at least 3 points",
                    );
                }
                for (j, p) in points.iter().enumerate() {
                    c.numbers(&format!("{key}.points[{j}]"), p, COORD, "m");
                }
            }
        }
    }
    for (i, step) in t.mu_schedule.iter().enumerate() {
        let key = format!("terrain.mu_schedule[{i}]");
        c.number(
            &format!("{key}.t"),
            step.t,
            Allowed::closed(0.0, 86_400.0),
            "s",
        );
        check_place(
            c,
            t,
            &key,
            step.mu,
            step.surface.as_deref(),
            "a schedule step",
        );
        if i > 0 && step.t <= t.mu_schedule[i - 1].t {
            c.fail(&format!("{key}.t"), "schedule times must increase strictly");
        }
    }
}

/// A place (a patch or a schedule step) gives a bare μ or a surface's name, not both (N1).
fn check_place(
    c: &mut Checker,
    t: &TerrainConfig,
    key: &str,
    mu: Option<f64>,
    surface: Option<&str>,
    what: &str,
) {
    match (mu, surface) {
        (Some(mu), None) => c.number(&format!("{key}.mu"), mu, MU, ""),
        (None, Some(name)) => check_surface_name(c, t, &format!("{key}.surface"), name),
        (Some(_), Some(_)) => c.fail(
            key,
            format!("{what} gives mu or surface, not both: the surface brings its own μ"),
        ),
        (None, None) => c.fail(
            key,
            format!("{what} needs mu (a bare friction coefficient) or surface (a name)"),
        ),
    }
}

/// A surface's name is a preset of docs/model.md N.2 or a key of `terrain.surfaces`.
fn check_surface_name(c: &mut Checker, t: &TerrainConfig, key: &str, name: &str) {
    if t.named(name).is_none() {
        let quoted = |names: Vec<&str>| {
            let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
            quoted.join(", ")
        };
        let presets = quoted(super::SurfaceName::NAMES[1..].to_vec());
        let own = match t.surfaces.keys().map(String::as_str).collect::<Vec<_>>() {
            own if own.is_empty() => "none yet".to_string(),
            own => quoted(own),
        };
        c.fail(
            key,
            format!(
                "{name:?} is not a surface: allowed a preset of docs/model.md N.2 ({presets}) or \
                 a name defined in terrain.surfaces ({own})"
            ),
        );
    }
}

/// A user's surfaces (N1): a name of their own, and the four numbers in the ranges of the bare
/// μ's keys, with μ_slide ≤ μ_peak.
fn check_surfaces(c: &mut Checker, t: &TerrainConfig, kinds: Kinds) {
    let range = |key: &str| params::find(key, kinds).map_or(MU, |p| p.range);
    for (name, s) in &t.surfaces {
        let key = format!("terrain.surfaces.{name}");
        if name == "none" || super::SurfaceName::preset_named(name).is_some() {
            c.fail(
                &key,
                format!(
                    "{name:?} is a preset of docs/model.md N.2: give your surface another name"
                ),
            );
        }
        c.number(&format!("{key}.mu_peak"), s.mu_peak, MU, "");
        c.number(
            &format!("{key}.slip_stiffness"),
            s.stiffness,
            range("terrain.slip_stiffness"),
            "1/rad",
        );
        c.number(
            &format!("{key}.peak_slip"),
            s.peak_slip,
            range("terrain.peak_slip"),
            "",
        );
        if !(s.mu_slide > 0.0 && s.mu_slide <= s.mu_peak) {
            c.fail(
                &format!("{key}.mu_slide"),
                format!(
                    "{} is out of range: allowed (0, mu_peak = {}]",
                    s.mu_slide, s.mu_peak
                ),
            );
        }
    }
}

fn check_obstacles(c: &mut Checker, obstacles: &[ObstacleConfig]) {
    for (i, o) in obstacles.iter().enumerate() {
        let key = format!("obstacles[{i}]");
        match o {
            ObstacleConfig::Box {
                center,
                half_extents,
                angle,
            } => {
                c.numbers(&format!("{key}.center"), center, COORD, "m");
                c.numbers(
                    &format!("{key}.half_extents"),
                    half_extents,
                    Allowed::positive(10_000.0),
                    "m",
                );
                c.number(
                    &format!("{key}.angle"),
                    *angle,
                    Allowed::closed(-100.0, 100.0),
                    "rad",
                );
            }
            ObstacleConfig::Circle { center, radius } => {
                c.numbers(&format!("{key}.center"), center, COORD, "m");
                c.number(
                    &format!("{key}.radius"),
                    *radius,
                    Allowed::positive(10_000.0),
                    "m",
                );
            }
        }
    }
}

fn check_controller(c: &mut Checker, k: &ControllerConfig, dt: f64, kinds: Kinds) {
    if params::reads("controller.omega_o", kinds) && k.omega_o * dt > 1.0 {
        c.fail(
            "controller.omega_o",
            format!(
                "ω_o·dt = {} exceeds 1, the observer's stability limit (docs/model.md G.1): lower \
                 controller.omega_o or dt",
                k.omega_o * dt
            ),
        );
    }
    let [a, b] = k.xi0;
    if a.hypot(b) < 1e-9 {
        c.fail(
            "controller.xi0",
            "must not be [0, 0]: it is normalised to unit length",
        );
    }
    if let Some(steps) = &k.schedule {
        for (i, step) in steps.iter().enumerate() {
            let key = format!("controller.schedule[{i}]");
            c.number(
                &format!("{key}.t"),
                step.t,
                Allowed::closed(0.0, 86_400.0),
                "s",
            );
            c.numbers(
                &format!("{key}.value"),
                &step.value,
                Allowed::closed(-1e5, 1e5),
                "",
            );
            if i > 0 && step.t <= steps[i - 1].t {
                c.fail(&format!("{key}.t"), "schedule times must increase strictly");
            }
        }
    }
}

/// True if `value` is a whole multiple of `unit` (to round-off).
fn is_multiple(value: f64, unit: f64) -> bool {
    let ratio = value / unit;
    (ratio - ratio.round()).abs() <= 1e-9 * ratio.abs().max(1.0)
}

/// (H11), (H8): the control period is whole steps, and latencies and fix periods are whole
/// control periods; counts and seeds are whole numbers.
fn check_timing(c: &mut Checker, s: &Scenario) {
    let dt = s.dt;
    if let Some(rate) = s.controller.rate
        && rate > 0.0
        && (!is_multiple(1.0 / rate, dt) || 1.0 / rate < dt * (1.0 - 1e-9))
    {
        c.fail(
            "controller.rate",
            format!(
                "{rate} Hz does not divide 1/dt = {} Hz: the control period must be a whole \
                 number of steps of dt = {dt} s",
                1.0 / dt
            ),
        );
        return;
    }
    let period = s.control_period();
    if !is_multiple(s.controller.latency, dt) {
        c.fail(
            "controller.latency",
            format!(
                "{} s is not a whole number of steps of dt = {dt} s",
                s.controller.latency
            ),
        );
    }
    let sensors = &s.sensors;
    if sensors.kind != SensorKind::Onboard {
        return;
    }
    if !is_multiple(sensors.pose_latency, period) {
        c.fail(
            "sensors.pose_latency",
            format!(
                "{} s is not a whole number of control periods of {period} s",
                sensors.pose_latency
            ),
        );
    }
    if sensors.pose_rate > 0.0
        && (!is_multiple(1.0 / sensors.pose_rate, period)
            || 1.0 / sensors.pose_rate < period * (1.0 - 1e-9))
    {
        c.fail(
            "sensors.pose_rate",
            format!(
                "{} Hz does not divide the control rate {} Hz: a fix comes every whole number \
                 of control samples",
                sensors.pose_rate,
                1.0 / period
            ),
        );
    }
    for (key, value) in [
        ("sensors.encoder_cpr", sensors.encoder_cpr),
        ("sensors.seed", sensors.seed),
    ] {
        if value.is_finite() && value.fract() != 0.0 {
            c.fail(key, format!("{value} is not a whole number"));
        }
    }
}

/// Every plot and layer a view names exists.
fn check_view(c: &mut Checker, s: &Scenario) {
    let lists = [
        ("view.plots", &s.view.plots, &VIEW_PLOTS[..]),
        ("view.layers", &s.view.layers, &VIEW_LAYERS[..]),
    ];
    for (key, names, allowed) in lists {
        for (i, name) in names.iter().flatten().enumerate() {
            if !allowed.contains(&name.as_str()) {
                c.fail(
                    &format!("{key}[{i}]"),
                    format!("unknown name {name:?}: allowed {}", allowed.join(", ")),
                );
            }
        }
    }
}

/// (H4): a caster behind the centre of mass.
fn check_robot(c: &mut Checker, s: &Scenario) {
    if let RobotConfig::DiffDrive(r) = &s.robot
        && let Some(x) = r.caster_x
    {
        let l = r.mc * r.d / (r.mc + 2.0 * r.mw);
        if x <= l {
            c.fail(
                "robot.caster_x",
                format!(
                    "{x} m is not behind the centre of mass (l = m_c d / m = {l:.4} m): the \
                     caster would carry more than the weight (H4)"
                ),
            );
        }
    }
}

fn check_fit(c: &mut Checker, s: &Scenario) {
    let kinds = Kinds::of(s);
    let kind = kinds.controller;
    if !kind.fits(kinds.robot, kinds.plant) {
        let names: Vec<&str> = super::controllers_for(kinds.robot, kinds.plant)
            .iter()
            .map(|k| k.name())
            .collect();
        c.fail(
            "controller.kind",
            format!(
                "{} does not fit robot.kind = {} on plant.kind = {}: allowed {}",
                kind.name(),
                s.robot.kind_name(),
                kinds.plant.name(),
                names.join(", ")
            ),
        );
    }
    let regulation = kinds.reference.is_regulation();
    match kind.info().regulation {
        Some(true) if !regulation => c.fail(
            "reference.kind",
            format!(
                "{} cannot be used with controller.kind = {}, a regulator: use point",
                s.reference.kind_name(),
                kind.name()
            ),
        ),
        Some(false) if regulation => c.fail(
            "reference.kind",
            format!(
                "point needs a regulator (controller.kind = oscillator); {} tracks a moving \
                 reference (ellipse, circle, line, figure8)",
                kind.name()
            ),
        ),
        _ => {}
    }
    let uses = kinds.plant_uses();
    if kind.info().output.is_none() && !uses.servo {
        let signal = s.controller.signal.unwrap_or(match uses.input {
            Signal::Torque => OpenLoopSignal::Torque,
            Signal::Velocity => OpenLoopSignal::Velocity,
        });
        let takes = match signal {
            OpenLoopSignal::Torque => Signal::Torque,
            OpenLoopSignal::Velocity => Signal::Velocity,
        };
        if !uses.takes(takes) {
            let need = match uses.input {
                Signal::Torque => "torque",
                Signal::Velocity => "velocity",
            };
            c.fail(
                "controller.signal",
                format!(
                    "robot.kind = {} on the {} plant takes {need} commands",
                    s.robot.kind_name(),
                    kinds.plant.name()
                ),
            );
        }
    }
    let structure = [
        (
            "terrain.patches",
            !s.terrain.patches.is_empty(),
            uses.patches,
        ),
        (
            "terrain.mu_schedule",
            !s.terrain.mu_schedule.is_empty(),
            uses.patches,
        ),
        (
            "terrain.surfaces",
            !s.terrain.surfaces.is_empty(),
            uses.wheel_contacts,
        ),
        ("obstacles", !s.obstacles.is_empty(), uses.obstacles),
        (
            "wheels.mode",
            s.wheels.mode != WheelMode::Torque,
            uses.wheel_contacts,
        ),
        (
            "sensors.kind",
            s.sensors.kind == SensorKind::Onboard,
            uses.wheel_contacts,
        ),
    ];
    for (key, set, modelled) in structure {
        if set && !modelled {
            let what = match key {
                "obstacles" => "the ideal plants have no walls or obstacles",
                "wheels.mode" => "the ideal plants have no wheel contacts to lock or drive",
                "sensors.kind" => {
                    "the ideal plants keep the seed papers' exact measurement (sensors.kind = \
                     ideal); onboard sensors read wheel encoders"
                }
                "terrain.surfaces" => "the ideal plants have no wheel contacts for a surface",
                _ => "the ideal plants have uniform ground",
            };
            c.fail(key, format!("needs plant.kind = rapier; {what}"));
        }
    }
}
