//! Range and consistency checks of a typed scenario. Every check names its dotted key, the value
//! it found and what is allowed, in units.

use super::error::Problem;
use super::schema::{
    ControllerConfig, ControllerKind, DisturbanceConfig, ObstacleConfig, OpenLoopSignal,
    PatchConfig, PlantKind, ReferenceConfig, RobotConfig, Scenario, ServoConfig, TerrainConfig,
    WheelMode,
};

/// An interval of allowed values, shown as `(0, 1000]` in messages.
#[derive(Debug, Clone, Copy)]
struct Allowed {
    lo: f64,
    lo_open: bool,
    hi: f64,
}

impl Allowed {
    /// (0, hi]
    const fn positive(hi: f64) -> Self {
        Self {
            lo: 0.0,
            lo_open: true,
            hi,
        }
    }

    /// [lo, hi]
    const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
        }
    }

    fn contains(self, v: f64) -> bool {
        v.is_finite()
            && v <= self.hi
            && if self.lo_open {
                v > self.lo
            } else {
                v >= self.lo
            }
    }

    fn describe(self, unit: &str) -> String {
        let open = if self.lo_open { "(" } else { "[" };
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        format!("{open}{}, {}]{unit}", self.lo, self.hi)
    }
}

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

    fn optional<const N: usize>(
        &mut self,
        key: &str,
        values: Option<[f64; N]>,
        allowed: Allowed,
        unit: &str,
    ) {
        if let Some(v) = values {
            self.numbers(key, &v, allowed, unit);
        }
    }

    fn scalar(&mut self, key: &str, value: Option<f64>, allowed: Allowed, unit: &str) {
        if let Some(v) = value {
            self.number(key, v, allowed, unit);
        }
    }

    fn fail(&mut self, key: &str, message: impl Into<String>) {
        self.problems.push(Problem::new(key, message));
    }
}

// Lower bounds well above round-off: tiny lengths, masses or inertias make the models 0/0.
const LENGTH: Allowed = Allowed::closed(1e-3, 100.0);
const MASS: Allowed = Allowed::closed(1e-3, 10_000.0);
const INERTIA: Allowed = Allowed::closed(1e-7, 10_000.0);
const GAIN: Allowed = Allowed::closed(0.0, 10_000.0);
const RATE: Allowed = Allowed::positive(10_000.0);
const COORD: Allowed = Allowed::closed(-10_000.0, 10_000.0);

/// Checks every field of `s` and the fit of its parts; returns all problems found.
pub fn validate(s: &Scenario) -> Vec<Problem> {
    let mut c = Checker::default();
    c.number("dt", s.dt, Allowed::closed(1e-5, 0.05), "s");
    c.number("duration", s.duration, Allowed::positive(86_400.0), "s");
    if s.dt.is_finite() && s.duration.is_finite() && s.dt > s.duration {
        c.fail(
            "dt",
            format!("{} s is longer than duration = {} s", s.dt, s.duration),
        );
    }
    check_robot(&mut c, &s.robot);
    check_terrain(&mut c, &s.terrain);
    check_servo(&mut c, &s.servo);
    check_obstacles(&mut c, &s.obstacles);
    c.number(
        "wheels.from",
        s.wheels.from,
        Allowed::closed(0.0, 86_400.0),
        "s",
    );
    c.numbers(
        "wheels.rates",
        &s.wheels.rates,
        Allowed::closed(-10_000.0, 10_000.0),
        "rad/s",
    );
    check_reference(&mut c, &s.reference);
    check_controller(&mut c, &s.controller, s.dt);
    check_disturbance(&mut c, &s.disturbance);
    c.numbers("initial.pose", &s.initial.pose, COORD, "m or rad");
    c.number(
        "initial.v",
        s.initial.v,
        Allowed::closed(-100.0, 100.0),
        "m/s",
    );
    c.number(
        "initial.omega",
        s.initial.omega,
        Allowed::closed(-100.0, 100.0),
        "rad/s",
    );
    check_fit(&mut c, s);
    c.problems
}

fn check_robot(c: &mut Checker, robot: &RobotConfig) {
    match robot {
        RobotConfig::DiffDrive(r) => {
            c.number("robot.mc", r.mc, MASS, "kg");
            c.number("robot.mw", r.mw, Allowed::closed(0.0, 1000.0), "kg");
            c.number("robot.ic", r.ic, INERTIA, "kg m²");
            c.number("robot.iw", r.iw, Allowed::closed(1e-7, 100.0), "kg m²");
            c.number("robot.im", r.im, Allowed::closed(0.0, 100.0), "kg m²");
            c.number("robot.r", r.r, LENGTH, "m");
            c.number("robot.b", r.b, LENGTH, "m");
            c.number("robot.d", r.d, Allowed::closed(0.0, 100.0), "m");
            c.number(
                "robot.tau_max",
                r.tau_max,
                Allowed::closed(1e-6, 100_000.0),
                "N m",
            );
        }
        RobotConfig::SkidSteer(r) => {
            c.number("robot.a", r.a, LENGTH, "m");
            c.number("robot.b", r.b, LENGTH, "m");
            c.number("robot.c", r.c, LENGTH, "m");
            c.number("robot.m", r.m, MASS, "kg");
            c.number("robot.i", r.i, INERTIA, "kg m²");
            c.number("robot.r", r.r, LENGTH, "m");
            c.number("robot.iw", r.iw, Allowed::closed(1e-7, 100.0), "kg m²");
            c.numbers("robot.mu_wheel", &r.mu_wheel, Allowed::closed(0.0, 2.0), "");
            c.number(
                "robot.tau_max",
                r.tau_max,
                Allowed::closed(1e-6, 100_000.0),
                "N m",
            );
        }
    }
}

const MU: Allowed = Allowed::closed(0.0, 3.0);

fn check_terrain(c: &mut Checker, t: &TerrainConfig) {
    c.number("terrain.mu", t.mu, MU, "");
    c.scalar("terrain.k_f", t.k_f, Allowed::closed(1e-3, 10_000.0), "s/m");
    c.number("terrain.g", t.g, Allowed::closed(1e-3, 100.0), "m/s²");
    for (i, patch) in t.patches.iter().enumerate() {
        let key = format!("terrain.patches[{i}]");
        c.number(&format!("{key}.mu"), patch.mu(), MU, "");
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
        c.number(&format!("{key}.mu"), step.mu, MU, "");
        if i > 0 && step.t <= t.mu_schedule[i - 1].t {
            c.fail(&format!("{key}.t"), "schedule times must increase strictly");
        }
    }
}

fn check_servo(c: &mut Checker, s: &ServoConfig) {
    c.scalar("servo.a_max", s.a_max, Allowed::positive(1000.0), "m/s²");
    c.scalar(
        "servo.alpha_max",
        s.alpha_max,
        Allowed::positive(10_000.0),
        "rad/s²",
    );
    c.optional(
        "servo.outer_kp",
        s.outer_kp,
        Allowed::closed(0.0, 100.0),
        "",
    );
    c.optional(
        "servo.outer_ki",
        s.outer_ki,
        Allowed::closed(0.0, 1000.0),
        "1/s",
    );
    c.optional(
        "servo.outer_limit",
        s.outer_limit,
        Allowed::closed(0.0, 100.0),
        "m/s or rad/s",
    );
    c.scalar("servo.chi", s.chi, Allowed::positive(10.0), "");
    c.scalar(
        "servo.inner_kp",
        s.inner_kp,
        Allowed::closed(0.0, 10_000.0),
        "N m s/rad",
    );
    c.scalar(
        "servo.inner_ki",
        s.inner_ki,
        Allowed::closed(0.0, 100_000.0),
        "N m/rad",
    );
    c.scalar(
        "servo.inner_limit",
        s.inner_limit,
        Allowed::closed(0.0, 100_000.0),
        "N m",
    );
    c.optional("servo.lambda", s.lambda, RATE, "1/s");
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

fn check_reference(c: &mut Checker, reference: &ReferenceConfig) {
    // Lower bounds keep v_r² and ω_r³ of (A21) from underflowing to 0/0.
    let rate = Allowed::closed(1e-4, 10.0);
    let size = Allowed::closed(1e-3, 10_000.0);
    match reference {
        ReferenceConfig::Ellipse(e) => {
            c.numbers("reference.semi_axes", &e.semi_axes, size, "m");
            c.number("reference.rate", e.rate, rate, "rad/s");
            c.numbers("reference.center", &e.center, COORD, "m");
        }
        ReferenceConfig::Circle(e) => {
            c.number("reference.radius", e.radius, size, "m");
            c.number("reference.rate", e.rate, rate, "rad/s");
            c.numbers("reference.center", &e.center, COORD, "m");
        }
        ReferenceConfig::Line(l) => {
            c.numbers("reference.start", &l.start, COORD, "m");
            c.number(
                "reference.heading",
                l.heading,
                Allowed::closed(-100.0, 100.0),
                "rad",
            );
            c.number(
                "reference.speed",
                l.speed,
                Allowed::closed(0.0, 100.0),
                "m/s",
            );
        }
        ReferenceConfig::Figure8(e) => {
            c.numbers("reference.size", &e.size, size, "m");
            c.number("reference.rate", e.rate, rate, "rad/s");
            c.numbers("reference.center", &e.center, COORD, "m");
        }
        ReferenceConfig::Point(p) => c.numbers("reference.pose", &p.pose, COORD, "m or rad"),
    }
}

fn check_controller(c: &mut Checker, k: &ControllerConfig, dt: f64) {
    c.optional("controller.k", k.k, GAIN, "");
    c.optional("controller.lambda", k.lambda, RATE, "1/s");
    c.scalar("controller.omega_o", k.omega_o, RATE, "rad/s");
    if let Some(w) = k.omega_o
        && w * dt > 1.0
    {
        c.fail(
            "controller.omega_o",
            format!(
                "ω_o·dt = {} exceeds 1, the observer's stability limit (SPEC G.1): lower \
                 controller.omega_o or dt",
                w * dt
            ),
        );
    }
    c.scalar("controller.k1", k.k1, Allowed::positive(1000.0), "1/s");
    c.scalar("controller.k2", k.k2, Allowed::positive(1000.0), "1/s");
    c.scalar("controller.rho", k.rho, Allowed::closed(0.0, 100.0), "m/s");
    c.scalar("controller.eps3", k.eps3, Allowed::closed(1e-6, 100.0), "");
    c.optional("controller.phi0", k.phi0, Allowed::closed(0.0, 100.0), "");
    c.optional(
        "controller.alpha",
        k.alpha,
        Allowed::closed(0.0, 100.0),
        "1/s",
    );
    c.optional("controller.eps", k.eps, Allowed::closed(1e-6, 100.0), "");
    c.optional("controller.xi0", k.xi0, Allowed::closed(-100.0, 100.0), "");
    if let Some([a, b]) = k.xi0
        && a.hypot(b) < 1e-9
    {
        c.fail(
            "controller.xi0",
            "must not be [0, 0]: it is normalised to unit length",
        );
    }
    c.scalar(
        "controller.gamma",
        k.gamma,
        Allowed::positive(10_000.0),
        "m/s²",
    );
    c.optional("controller.value", k.value, Allowed::closed(-1e5, 1e5), "");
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

fn check_disturbance(c: &mut Checker, d: &DisturbanceConfig) {
    c.number(
        "disturbance.window",
        d.window,
        Allowed::closed(1e-3, 1000.0),
        "s",
    );
    let amplitude = Allowed::closed(0.0, 100.0);
    let frequency = Allowed::closed(0.0, 1000.0);
    c.number(
        "disturbance.skid_amplitude",
        d.skid_amplitude,
        amplitude,
        "m/s",
    );
    c.number(
        "disturbance.skid_frequency",
        d.skid_frequency,
        frequency,
        "Hz",
    );
    c.numbers(
        "disturbance.slip_amplitude",
        &d.slip_amplitude,
        amplitude,
        "rad/s",
    );
    c.numbers(
        "disturbance.slip_frequency",
        &d.slip_frequency,
        frequency,
        "Hz",
    );
    c.number("disturbance.true_mc", d.true_mc, MASS, "kg");
    c.number("disturbance.true_ic", d.true_ic, INERTIA, "kg m²");
    c.number(
        "disturbance.true_beta",
        d.true_beta,
        Allowed::closed(0.0, 100.0),
        "N m s/rad",
    );
}

/// The controllers that a robot accepts on a plant.
pub fn controllers_for(robot: &RobotConfig, plant: PlantKind) -> &'static [ControllerKind] {
    use ControllerKind::*;
    match (robot, plant) {
        (RobotConfig::DiffDrive(_), PlantKind::Ideal) => &[Geso, ComputedTorque, OpenLoop],
        (RobotConfig::DiffDrive(_), PlantKind::Rapier) => {
            &[Geso, ComputedTorque, Kanayama, OpenLoop]
        }
        (RobotConfig::SkidSteer(_), _) => &[Oscillator, Kanayama, OpenLoop],
    }
}

fn check_fit(c: &mut Checker, s: &Scenario) {
    let kind = s.controller.kind;
    let plant = s.plant.kind;
    let allowed = controllers_for(&s.robot, plant);
    if !allowed.contains(&kind) {
        let names: Vec<&str> = allowed.iter().map(|k| k.name()).collect();
        c.fail(
            "controller.kind",
            format!(
                "{} does not fit robot.kind = {} on plant.kind = {}: allowed {}",
                kind.name(),
                s.robot.kind_name(),
                plant.name(),
                names.join(", ")
            ),
        );
    }
    let regulation = matches!(s.reference, ReferenceConfig::Point(_));
    match kind {
        ControllerKind::Oscillator if !regulation => c.fail(
            "reference.kind",
            format!(
                "{} cannot be used with controller.kind = oscillator, a regulator: use point",
                s.reference.kind_name()
            ),
        ),
        ControllerKind::Geso | ControllerKind::ComputedTorque | ControllerKind::Kanayama
            if regulation =>
        {
            c.fail(
                "reference.kind",
                format!(
                    "point needs controller.kind = oscillator; {} tracks a moving reference \
                     (ellipse, circle, line, figure8)",
                    kind.name()
                ),
            )
        }
        ControllerKind::OpenLoop if plant == PlantKind::Ideal => {
            let wants_torque = matches!(s.robot, RobotConfig::DiffDrive(_));
            let signal = s.controller.signal.unwrap_or(if wants_torque {
                OpenLoopSignal::Torque
            } else {
                OpenLoopSignal::Velocity
            });
            if (signal == OpenLoopSignal::Torque) != wants_torque {
                let need = if wants_torque { "torque" } else { "velocity" };
                c.fail(
                    "controller.signal",
                    format!(
                        "robot.kind = {} on the ideal plant takes {need} commands",
                        s.robot.kind_name()
                    ),
                );
            }
        }
        _ => {}
    }
    let robot_is_diff = matches!(s.robot, RobotConfig::DiffDrive(_));
    if !robot_is_diff && (s.disturbance.enabled || s.disturbance.model_error) {
        c.fail(
            "disturbance",
            "the injected skid/slip and model error (SPEC A.6) apply to robot.kind = diff_drive \
             only: set disturbance.enabled = false and disturbance.model_error = false",
        );
    }
    if plant == PlantKind::Rapier && s.disturbance.enabled {
        c.fail(
            "disturbance.enabled",
            "on plant.kind = rapier skid and slip come from the friction physics, nothing \
             injects them: set it to false (disturbance.model_error still applies)",
        );
    }
    if plant == PlantKind::Ideal {
        let rapier_only = [
            ("terrain.patches", !s.terrain.patches.is_empty()),
            ("terrain.mu_schedule", !s.terrain.mu_schedule.is_empty()),
            ("obstacles", !s.obstacles.is_empty()),
            ("wheels.mode", s.wheels.mode != WheelMode::Torque),
        ];
        for (key, used) in rapier_only {
            if used {
                c.fail(
                    key,
                    "needs plant.kind = rapier; the ideal plants have uniform ground",
                );
            }
        }
    }
}
