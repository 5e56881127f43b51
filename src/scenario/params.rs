//! The parameter table: every number (and switch) a user may tweak, once.
//!
//! Each row holds a dotted key, its default (per robot or plant where it differs), the allowed
//! range, the unit, a one-line meaning with its equation in docs/model.md, whether an edit acts live or needs
//! a reset, the kinds that use it and, for the window, a slider range. Everything else reads this
//! table:
//! - loading fills every unset key with its default ([`resolve`]), so a typed
//!   [`Scenario`](super::Scenario) holds the numbers that run and a saved one writes them all;
//! - validation checks each value against its range ([`check_ranges`]), refuses a key that the
//!   plant or robot ignores and warns about a gain the controller does not read
//!   ([`check_explicit`]);
//! - a live edit is told from one that needs a reset ([`is_live`]);
//! - the window's sliders and their tooltips, and `skidpad keys`.
//!
//! The equations are described in `docs/model.md`; equation numbers such as (A34) refer to it.

use std::fmt::Write as _;

use super::kinds::{Kinds, PlantUses, ReferenceKind, RobotKind};
use super::schema::{ControllerKind, FrictionLawKind, PlantKind};
use super::surface::SurfaceName;
use super::{Scenario, TerrainConfig};

/// A value of the table: a default, or what a slider edits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// One number.
    Number(f64),
    /// A fixed-length vector of numbers.
    List(&'static [f64]),
    /// A switch.
    Flag(bool),
    /// One of a few names; the first is the default.
    Choice(&'static [&'static str]),
    /// No fixed default: unset, the value is derived from another one (the text says how).
    Derived(&'static str),
}

impl Value {
    /// The value as TOML, or `None` for a derived one.
    pub fn to_toml(self) -> Option<toml::Value> {
        match self {
            Self::Number(v) => Some(toml::Value::Float(v)),
            Self::List(v) => Some(toml::Value::Array(
                v.iter().map(|&x| toml::Value::Float(x)).collect(),
            )),
            Self::Flag(b) => Some(toml::Value::Boolean(b)),
            Self::Choice(names) => names.first().map(|n| toml::Value::String(n.to_string())),
            Self::Derived(_) => None,
        }
    }

    /// As a person would write it: `0.15`, `[1, 1, 2]`, `true`.
    pub fn describe(self) -> String {
        match self {
            Self::Number(v) => format!("{v}"),
            Self::List(v) => {
                let items: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
                format!("[{}]", items.join(", "))
            }
            Self::Flag(b) => format!("{b}"),
            Self::Choice(names) => names.first().map_or_else(String::new, |n| n.to_string()),
            Self::Derived(how) => format!("({how})"),
        }
    }
}

/// The allowed values of a number: `(lo, hi]` or `[lo, hi]`, and `inf` where that means "none".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// The lower bound itself is excluded.
    pub lo_open: bool,
    /// Upper bound (included).
    pub hi: f64,
    /// `inf` is allowed too (no limit).
    pub infinite: bool,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            infinite: false,
        }
    }

    /// `(0, hi]`.
    pub const fn positive(hi: f64) -> Self {
        Self {
            lo: 0.0,
            lo_open: true,
            hi,
            infinite: false,
        }
    }

    /// The same range, with `inf` allowed as well.
    pub const fn or_infinite(self) -> Self {
        Self {
            infinite: true,
            ..self
        }
    }

    /// True if `v` is finite and inside.
    pub fn contains(self, v: f64) -> bool {
        if self.infinite && v == f64::INFINITY {
            return true;
        }
        v.is_finite()
            && v <= self.hi
            && if self.lo_open {
                v > self.lo
            } else {
                v >= self.lo
            }
    }

    /// `(0, 1000] rad/s`.
    pub fn describe(self, unit: &str) -> String {
        let open = if self.lo_open { "(" } else { "[" };
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let infinite = if self.infinite { " or inf" } else { "" };
        format!("{open}{}, {}]{unit}{infinite}", self.lo, self.hi)
    }
}

/// What a slider offers of a range (the table's range may be far wider).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slider {
    /// Left end.
    pub lo: f64,
    /// Right end.
    pub hi: f64,
    /// Logarithmic scale.
    pub log: bool,
}

/// Which plant capability a parameter needs (see [`PlantUses`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Need {
    /// Any plant.
    Nothing,
    /// Ground friction.
    Friction,
    /// Per-wheel contacts.
    WheelContacts,
    /// The injected skid/slip of docs/model.md A.6.
    Injection,
    /// The velocity servo of docs/model.md E.
    Servo,
}

impl Need {
    fn met_by(self, uses: PlantUses) -> bool {
        match self {
            Self::Nothing => true,
            Self::Friction => uses.friction,
            Self::WheelContacts => uses.wheel_contacts,
            Self::Injection => uses.injection,
            Self::Servo => uses.servo,
        }
    }

    fn reason(self) -> &'static str {
        match self {
            Self::Nothing => "",
            Self::Friction => "this plant has no ground friction model (use plant.kind = rapier)",
            Self::WheelContacts => "this plant has no wheel contacts (use plant.kind = rapier)",
            Self::Injection => {
                "only the ideal diff-drive plant injects skid and slip (docs/model.md A.6); on the rapier \
                 plant they come from the friction physics"
            }
            Self::Servo => "only the rapier plant has a velocity servo (docs/model.md E)",
        }
    }
}

/// A default: one value, or one that depends on the kinds.
#[derive(Debug, Clone, Copy)]
pub enum Default {
    /// The same for every kind.
    Fixed(Value),
    /// Depends on the robot, plant or controller.
    Per(fn(Kinds) -> Value),
}

/// One row of the table.
#[derive(Debug, Clone, Copy)]
pub struct Param {
    /// The dotted key, such as `controller.omega_o`.
    pub key: &'static str,
    /// Short names for the window, one per element (`["k1", "k2", "k3"]`).
    pub labels: &'static [&'static str],
    /// SI unit, empty for a pure number.
    pub unit: &'static str,
    /// One line: what it is, with its equation number.
    pub meaning: &'static str,
    /// Its default.
    pub default: Default,
    /// Allowed values (of every element).
    pub range: Range,
    /// The window's slider, if it has one.
    pub slider: Option<Slider>,
    /// An edit acts from the next step on (otherwise it waits for a reset).
    pub live: bool,
    /// The robots whose section or model has it (empty: every robot).
    pub robots: &'static [RobotKind],
    /// The references whose section has it (empty: every reference).
    pub references: &'static [ReferenceKind],
    /// The controllers that read it (empty: not a controller parameter).
    pub controllers: &'static [ControllerKind],
    /// What the plant must model for it to matter.
    pub needs: Need,
    /// The wheel law that reads it (empty: every law).
    pub laws: &'static [FrictionLawKind],
    /// The names a choice takes beyond its own, from the scenario (a ground surface may be one
    /// of `terrain.surfaces`).
    pub names_from: Option<fn(&Scenario) -> Vec<String>>,
    /// (key, off): another key that takes this one's place while it holds anything but `off`.
    pub set_aside_by: Option<(&'static str, &'static str)>,
}

/// Whether a row matters for a scenario.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Applies {
    /// It is read.
    Used,
    /// The running controller does not read it; it is kept for a switch of kind.
    UnusedByController,
    /// The plant or robot ignores it: setting it is an error, with this reason.
    Ignored(String),
}

const fn row(
    key: &'static str,
    labels: &'static [&'static str],
    unit: &'static str,
    meaning: &'static str,
    default: Value,
    range: Range,
) -> Param {
    Param {
        key,
        labels,
        unit,
        meaning,
        default: Default::Fixed(default),
        range,
        slider: None,
        live: false,
        robots: &[],
        references: &[],
        controllers: &[],
        needs: Need::Nothing,
        laws: &[],
        names_from: None,
        set_aside_by: None,
    }
}

impl Param {
    const fn live(self) -> Self {
        Self { live: true, ..self }
    }
    const fn slider(self, lo: f64, hi: f64) -> Self {
        Self {
            slider: Some(Slider { lo, hi, log: false }),
            ..self
        }
    }
    const fn log_slider(self, lo: f64, hi: f64) -> Self {
        Self {
            slider: Some(Slider { lo, hi, log: true }),
            ..self
        }
    }
    const fn robots(self, robots: &'static [RobotKind]) -> Self {
        Self { robots, ..self }
    }
    const fn references(self, references: &'static [ReferenceKind]) -> Self {
        Self { references, ..self }
    }
    const fn controllers(self, controllers: &'static [ControllerKind]) -> Self {
        Self {
            controllers,
            live: true,
            ..self
        }
    }
    const fn needs(self, needs: Need) -> Self {
        Self { needs, ..self }
    }
    const fn under(self, laws: &'static [FrictionLawKind]) -> Self {
        Self { laws, ..self }
    }
    const fn names_from(self, f: fn(&Scenario) -> Vec<String>) -> Self {
        Self {
            names_from: Some(f),
            ..self
        }
    }
    const fn set_aside_by(self, key: &'static str, off: &'static str) -> Self {
        Self {
            set_aside_by: Some((key, off)),
            ..self
        }
    }
    const fn per(self, f: fn(Kinds) -> Value) -> Self {
        Self {
            default: Default::Per(f),
            ..self
        }
    }

    /// True if the wheel law `law` reads it.
    pub fn read_under(&self, law: FrictionLawKind) -> bool {
        self.laws.is_empty() || self.laws.contains(&law)
    }

    /// The section (`controller`) of the key.
    pub fn section(&self) -> &'static str {
        self.key.split_once('.').map_or("", |(s, _)| s)
    }

    /// The field name (`omega_o`) of the key.
    pub fn field(&self) -> &'static str {
        self.key.rsplit('.').next().unwrap_or(self.key)
    }

    /// Its default for `kinds`.
    pub fn default_for(&self, kinds: Kinds) -> Value {
        match self.default {
            Default::Fixed(v) => v,
            Default::Per(f) => f(kinds),
        }
    }

    /// True if the scenario's sections hold this row at all: the robot section of its robot,
    /// the reference section of its reference.
    pub fn belongs(&self, kinds: Kinds) -> bool {
        let section_robot = self.section() != "robot" || self.robots.contains(&kinds.robot);
        let section_reference =
            self.section() != "reference" || self.references.contains(&kinds.reference);
        section_robot && section_reference
    }

    /// The robot or reference this row is for, such as `robot.kind = skid_steer`; empty where
    /// the row is the same for every one (a key may have one row per robot, with its own default
    /// and meaning).
    pub fn scope(&self) -> String {
        let robots: Vec<&str> = self.robots.iter().map(|r| RobotKind::name(*r)).collect();
        let references: Vec<&str> = self.references.iter().map(|r| r.name()).collect();
        let mut parts = Vec::new();
        if self.section() == "robot" && !robots.is_empty() {
            parts.push(format!("robot.kind = {}", robots.join(" or ")));
        }
        if self.section() == "reference" && !references.is_empty() {
            parts.push(format!("reference.kind = {}", references.join(" or ")));
        }
        parts.join(", ")
    }

    /// Whether it matters for `kinds`.
    pub fn applies(&self, kinds: Kinds) -> Applies {
        if !self.robots.is_empty() && !self.robots.contains(&kinds.robot) {
            let names: Vec<&str> = self.robots.iter().map(|r| RobotKind::name(*r)).collect();
            return Applies::Ignored(format!(
                "applies to robot.kind = {} only",
                names.join(" or ")
            ));
        }
        if !self.needs.met_by(kinds.plant_uses()) {
            return Applies::Ignored(self.needs.reason().to_string());
        }
        if !self.controllers.is_empty() && !self.controllers.contains(&kinds.controller) {
            return Applies::UnusedByController;
        }
        Applies::Used
    }

    /// The names a choice row allows, or `None` for a number or a switch.
    pub fn names(&self) -> Option<&'static [&'static str]> {
        match self.default {
            Default::Fixed(Value::Choice(names)) => Some(names),
            _ => None,
        }
    }

    /// The names a choice offers in `s`: its own, or the scenario's where it takes those.
    pub fn choices(&self, s: &Scenario) -> Vec<String> {
        match self.names_from {
            Some(names) => names(s),
            None => self
                .names()
                .unwrap_or_default()
                .iter()
                .map(|n| n.to_string())
                .collect(),
        }
    }

    /// Its meaning, with the key that takes its place where one can.
    pub fn description(&self) -> String {
        match self.set_aside_by {
            Some((key, off)) => format!("{}; not read while {key} is not {off:?}", self.meaning),
            None => self.meaning.to_string(),
        }
    }

    /// Why the row is not read where `values` (a scenario as a TOML tree) holds them: the key
    /// that takes its place, with its value.
    pub fn set_aside_in(&self, values: &toml::Table) -> Option<String> {
        let (key, off) = self.set_aside_by?;
        match lookup(values, key) {
            Some(toml::Value::String(v)) if v != off => {
                Some(format!("not read: {key} = {v} takes its place"))
            }
            _ => None,
        }
    }

    /// The allowed values as a person reads them: `[0.5, 1000] 1/rad`, or `"tanh" or "slip"`.
    pub fn allowed(&self) -> String {
        match self.names() {
            Some(names) => {
                let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
                quoted.join(" or ")
            }
            None => self.range.describe(self.unit),
        }
    }

    /// The tooltip: meaning, unit, range and default.
    pub fn tooltip(&self, kinds: Kinds) -> String {
        let mut tip = self.meaning.to_string();
        let _ = write!(
            tip,
            "\n{} = {} by default; allowed {}; {}",
            self.key,
            self.default_for(kinds).describe(),
            self.allowed(),
            if self.live {
                "acts at once"
            } else {
                "needs a reset"
            }
        );
        tip
    }
}

use ControllerKind::{ComputedTorque, Geso, Kanayama, OpenLoop, Oscillator, SlipControl};
use ReferenceKind::{Circle, Ellipse, Figure8, Line, Point};
use RobotKind::{DiffDrive, SkidSteer};
use Value::{Choice, Flag, List, Number};

const TRACKING: &[ControllerKind] = &[Geso, ComputedTorque, Kanayama];
const DYNAMIC: &[ControllerKind] = &[Geso, ComputedTorque];
const OSCILLATOR: &[ControllerKind] = &[Oscillator];
const SERVOED: &[ControllerKind] = &[Oscillator, Kanayama, OpenLoop];
const DD: &[RobotKind] = &[DiffDrive];
const BOTH: &[RobotKind] = &[DiffDrive, SkidSteer];
const SS: &[RobotKind] = &[SkidSteer];
const CURVES: &[ReferenceKind] = &[Ellipse, Circle, Figure8];
/// The laws that read a slip stiffness and a reference speed: the slip law and the peak law.
const SLIP_LAWS: &[FrictionLawKind] = &[FrictionLawKind::Slip, FrictionLawKind::Peak];

// Lower bounds well above round-off: tiny lengths, masses or inertias make the models 0/0.
const LENGTH: Range = Range::closed(1e-3, 100.0);
const MASS: Range = Range::closed(1e-3, 10_000.0);
const INERTIA: Range = Range::closed(1e-7, 10_000.0);
const SPIN_INERTIA: Range = Range::closed(1e-7, 100.0);
const TORQUE: Range = Range::closed(1e-6, 100_000.0);
const GAIN: Range = Range::closed(0.0, 10_000.0);
const RATE: Range = Range::positive(10_000.0);
/// World coordinates [m] (and angles [rad] of poses).
pub const COORD: Range = Range::closed(-10_000.0, 10_000.0);
const TIME: Range = Range::closed(0.0, 86_400.0);
/// Friction coefficients, of the ground and of patches.
pub const MU: Range = Range::closed(0.0, 3.0);
// Lower bounds keep v_r² and ω_r³ of (A21) from underflowing to 0/0.
const REF_RATE: Range = Range::closed(1e-4, 10.0);
const REF_SIZE: Range = Range::closed(1e-3, 10_000.0);
const FLAG: Range = Range::closed(0.0, 1.0);
const NOISE: Range = Range::closed(0.0, 10.0);

/// k_f: the seed-001 smoothing on the ideal skid-steer plant, docs/model.md D's default on rapier.
fn default_k_f(k: Kinds) -> Value {
    match k.plant {
        PlantKind::Ideal => Number(10.0),
        PlantKind::Rapier => Number(100.0),
    }
}

/// The rapier plant measures with the robot's own sensors (docs/model.md H.4); the ideal plants keep the
/// seed papers' exact measurement.
fn default_sensors(plant: PlantKind) -> super::schema::SensorKind {
    match plant {
        PlantKind::Ideal => super::schema::SensorKind::Ideal,
        PlantKind::Rapier => super::schema::SensorKind::Onboard,
    }
}

/// The keys that choose a kind rather than set a number, with what each chooses; the names
/// allowed are [`super::kind_names`] of the section.
pub const CHOICES: &[(&str, &str)] = &[
    (
        "robot.kind",
        "the robot: the seed-000 differential drive or the seed-001 four-wheel skid steer (A.1, B.2)",
    ),
    (
        "plant.kind",
        "the plant: the seed paper's ODE model, or the rapier world with friction at each wheel (D)",
    ),
    (
        "controller.kind",
        "the controller; with --robot and --plant, the ones that fit them",
    ),
    (
        "reference.kind",
        "the reference: a path to track, or a fixed target pose (point) to regulate to",
    ),
    (
        "sensors.kind",
        "what the controller measures: the exact truth (ideal), or encoders, a gyro and a pose fix (onboard, H.4)",
    ),
];

/// The default of the choice `key` (see [`CHOICES`]) for `kinds`.
pub fn choice_default(key: &str, kinds: Kinds) -> &'static str {
    match key {
        "robot.kind" => RobotKind::name(kinds.robot),
        "plant.kind" => kinds.plant.name(),
        "controller.kind" => {
            let fits = super::controllers_for(kinds.robot, kinds.plant);
            match fits.first() {
                Some(first) if !fits.contains(&kinds.controller) => first.name(),
                _ => kinds.controller.name(),
            }
        }
        "reference.kind" => kinds.reference.name(),
        _ => default_sensors(kinds.plant).name(),
    }
}

/// Every parameter, grouped by section.
#[rustfmt::skip]
pub static PARAMS: &[Param] = &[
    // Timing.
    row("dt", &["dt"], "s", "fixed integration and control step", Number(1e-3), Range::closed(1e-5, 0.05)),
    row("duration", &["duration"], "s", "simulated time", Number(20.0), Range::positive(86_400.0)),
    row("metric_from", &["metrics from"], "s", "RMS and max position errors count from this time on: a start away from the reference is not tracking error", Number(0.0), TIME),
    // The diff-drive robot, docs/model.md A.1.
    row("robot.mc", &["m_c"], "kg", "(A3) platform mass without wheels", Number(30.0), MASS).robots(DD),
    row("robot.mw", &["m_w"], "kg", "(A3) mass of one wheel with rotor", Number(1.0), Range::closed(0.0, 1000.0)).robots(DD),
    row("robot.ic", &["I_c"], "kg m²", "(A4) platform inertia about the vertical axis through P0", Number(15.625), INERTIA).robots(DD),
    row("robot.iw", &["I_w"], "kg m²", "(A4) wheel spin inertia", Number(0.005), SPIN_INERTIA).robots(DD),
    row("robot.im", &["I_m"], "kg m²", "(A4) wheel inertia about a diameter", Number(0.0025), Range::closed(0.0, 100.0)).robots(DD),
    row("robot.r", &["r"], "m", "(A1) wheel radius", Number(0.15), LENGTH).robots(DD),
    row("robot.b", &["b"], "m", "(A1) half track", Number(0.15), LENGTH).robots(DD),
    row("robot.d", &["d"], "m", "(A1) distance from P0 back to the platform's centre of mass", Number(0.3), Range::closed(0.0, 100.0)).robots(DD),
    row("robot.tau_max", &["τ_max"], "N m", "(A15), (H1) torque limit per wheel: the motor's stall torque", Number(250.0), TORQUE).robots(DD),
    row("robot.free_speed", &["w_free"], "rad/s", "(H1) no-load wheel speed: the motor's torque falls to 0 there", Number(120.0), Range::positive(1e6).or_infinite()).log_slider(10.0, 1000.0).robots(DD).needs(Need::WheelContacts),
    row("robot.caster_x", &["x_c"], "m", "(H4) caster position behind P0: it carries m g l / x_c", Value::Derived("none: the seed's model, no caster position"), LENGTH).robots(DD).needs(Need::WheelContacts),
    row("robot.caster_load", &["caster load"], "", "(D2), (H4) fraction of the weight on the passive caster", Value::Derived("l / caster_x with a caster position, else 0"), Range::closed(0.0, 0.95)).robots(DD).needs(Need::WheelContacts),
    // The skid-steering robot, docs/model.md B.2 and D.
    row("robot.a", &["a"], "m", "(B1) COM to rear axle", Number(0.039), LENGTH).robots(SS),
    row("robot.b", &["b"], "m", "(B1) COM to front axle", Number(0.039), LENGTH).robots(SS),
    row("robot.c", &["c"], "m", "(B1) half track", Number(0.034), LENGTH).robots(SS),
    row("robot.m", &["m"], "kg", "(B4) mass", Number(1.0), MASS).robots(SS),
    row("robot.i", &["I"], "kg m²", "(B4) yaw inertia about the COM", Number(0.0036), INERTIA).robots(SS),
    row("robot.r", &["r"], "m", "(B1) wheel radius", Number(0.0265), LENGTH).robots(SS),
    row("robot.iw", &["I_w"], "kg m²", "(D5) spin inertia of one wheel", Number(2e-5), SPIN_INERTIA).robots(SS),
    row("robot.mu_wheel", &["μ_w1", "μ_w2", "μ_w3", "μ_w4"], "", "(B5) per-wheel friction factor (rear-left, front-left, front-right, rear-right), times terrain.mu", List(&[1.0, 0.8, 0.8, 1.0]), Range::closed(0.0, 2.0)).robots(SS).needs(Need::Friction),
    row("robot.tau_max", &["τ_max"], "N m", "(E4), (H1) torque limit per side: the motors' stall torque", Number(0.5), TORQUE).robots(SS),
    row("robot.free_speed", &["w_free"], "rad/s", "(H1) no-load wheel speed: the motors' torque falls to 0 there", Number(300.0), Range::positive(1e6).or_infinite()).log_slider(10.0, 3000.0).robots(SS).needs(Need::WheelContacts),
    // Both robots.
    row("robot.motor_lag", &["T_e"], "s", "(H2) electrical time constant of the torque; 0 for none", Number(0.0), Range::closed(0.0, 10.0)).slider(0.0, 0.2).robots(BOTH).needs(Need::WheelContacts),
    row("robot.rolling_resistance", &["C_rr"], "", "(H3) rolling-resistance coefficient of the wheels (and a placed caster)", Number(0.01), Range::closed(0.0, 0.5)).robots(BOTH).slider(0.0, 0.05).needs(Need::WheelContacts),
    // Ground.
    row("terrain.mu", &["μ ground"], "", "(D2) friction coefficient of the ground outside the patches", Number(1.0), MU).slider(0.0, 2.0).live().needs(Need::Friction).set_aside_by("terrain.surface", "none"),
    row("terrain.surface", &["surface"], "", "(N1) named surface of the ground outside the patches, a preset of docs/model.md N.2 or a name of terrain.surfaces, in place of terrain.mu: under peak its four numbers, under slip its C and μ_peak, under tanh its μ_peak", Choice(SurfaceName::NAMES), FLAG).live().needs(Need::WheelContacts).names_from(|s| TerrainConfig::surface_names(&s.terrain)),
    row("terrain.law", &["friction law"], "", "(D4) tanh of the slip velocity, (K3) the slip law in slip ratio and slip angle, or (N3) the peak law, whose force falls past a peak, for the wheel contacts", Choice(&["tanh", "slip", "peak"]), FLAG).live().needs(Need::WheelContacts),
    row("terrain.k_f", &["k_f"], "s/m", "(D4) smoothing of the friction law tanh(k_f s); not read under terrain.law = slip", Number(100.0), Range::closed(1e-3, 10_000.0)).per(default_k_f).log_slider(1.0, 1000.0).live().needs(Need::Friction).under(&[FrictionLawKind::Tanh]),
    row("terrain.slip_stiffness", &["C"], "1/rad", "(K3) slip stiffness of a bare μ under terrain.law = slip or peak (a named surface brings its own): force per unit load per unit slip; small rubber wheels 5–20, large C tends to Coulomb", Number(10.0), Range::closed(0.5, 1000.0)).log_slider(0.5, 1000.0).live().needs(Need::WheelContacts).under(SLIP_LAWS),
    row("terrain.v_eps", &["v_ε"], "m/s", "(K1) floor of a wheel's reference speed V under terrain.law = slip or peak; keep it below the lowest rim speed of interest", Number(1e-4), Range::closed(1e-6, 1.0)).log_slider(1e-6, 0.1).live().needs(Need::WheelContacts).under(SLIP_LAWS),
    row("terrain.slide_ratio", &["μ_slide / μ_peak"], "", "(N1) sliding over peak coefficient of a bare μ under terrain.law = peak; 1 gives the slip law, Burckhardt's surfaces have 0.63–0.70", Number(0.7), Range::positive(1.0)).slider(0.3, 1.0).live().needs(Need::WheelContacts).under(&[FrictionLawKind::Peak]),
    row("terrain.peak_slip", &["σ_peak"], "", "(N1) slip at which a bare μ's force may start to fall under terrain.law = peak; the onset used is x_p = max(σ_peak, 3μ/C) (N2)", Number(0.15), Range::closed(0.01, 0.9)).slider(0.01, 0.9).live().needs(Need::WheelContacts).under(&[FrictionLawKind::Peak]),
    row("terrain.v_static", &["v_static"], "m/s", "(N4) floor of the speed in the peak law's envelope slip: below it a contact keeps μ_peak (static friction); keep it above creep / σ_peak", Number(0.05), Range::closed(1e-3, 1.0)).log_slider(1e-3, 1.0).live().needs(Need::WheelContacts).under(&[FrictionLawKind::Peak]),
    row("terrain.k_rest", &["k_rest"], "s/m", "(H3b) law stiffness of a contact at rest, so that loads below breakaway do not creep; k_f switches it off; the cap on the slip law's gain (K4)", Number(1e4), Range::closed(1e-3, 1e6)).log_slider(10.0, 1e5).live().needs(Need::WheelContacts),
    row("terrain.g", &["g"], "m/s²", "(B7) gravity", Number(9.81), Range::closed(1e-3, 100.0)).needs(Need::Friction),
    row("terrain.slope_angle", &["slope α"], "rad", "(H5) tilt of the ground plane", Number(0.0), Range::closed(0.0, 1.2)).slider(0.0, 0.6).live().needs(Need::WheelContacts),
    row("terrain.slope_direction", &["downhill ψ"], "rad", "(H5) downhill direction of the tilt, world frame", Number(0.0), Range::closed(-10.0, 10.0)).slider(-std::f64::consts::PI, std::f64::consts::PI).live().needs(Need::WheelContacts),
    // Wheel drive mode on the rapier plant.
    row("sensors.encoder_cpr", &["encoder CPR"], "", "(H6) encoder counts per wheel revolution; 0 = the exact angle", Number(0.0), Range::closed(0.0, 1e7)).slider(0.0, 8192.0).needs(Need::WheelContacts),
    row("sensors.gyro_noise", &["σ_g"], "rad/s", "(H7) gyro white noise per control sample", Number(0.0), NOISE).slider(0.0, 0.05).needs(Need::WheelContacts),
    row("sensors.gyro_bias_walk", &["σ_b"], "rad/s/√s", "(H7) gyro bias random-walk density", Number(0.0), NOISE).slider(0.0, 0.01).needs(Need::WheelContacts),
    row("sensors.pose_noise_xy", &["σ_xy"], "m", "(H8) pose-fix noise per axis", Number(0.0), NOISE).slider(0.0, 0.05).needs(Need::WheelContacts),
    row("sensors.pose_noise_theta", &["σ_θ"], "rad", "(H8) pose-fix heading noise", Number(0.0), NOISE).slider(0.0, 0.05).needs(Need::WheelContacts),
    row("sensors.pose_rate", &["f_loc"], "Hz", "(H8) pose-fix rate; 0 = a fix at every control sample", Number(0.0), Range::closed(0.0, 100_000.0)).slider(0.0, 100.0).needs(Need::WheelContacts),
    row("sensors.pose_latency", &["L"], "s", "(H8), (H9) age of a pose fix when it arrives", Number(0.0), Range::closed(0.0, 10.0)).slider(0.0, 0.2).needs(Need::WheelContacts),
    row("sensors.seed", &["noise seed"], "", "seed of the generator that draws every noise sample", Number(0.0), Range::closed(0.0, 9_007_199_254_740_992.0)).needs(Need::WheelContacts),
    row("wheels.from", &["from"], "s", "when wheels.mode takes over from torque drive", Number(0.0), TIME).needs(Need::WheelContacts),
    row("wheels.rates", &["ω_right", "ω_left"], "rad/s", "prescribed wheel spin rates (wheels.mode = prescribed)", List(&[0.0, 0.0]), Range::closed(-10_000.0, 10_000.0)).needs(Need::WheelContacts),
    row("wheels.slip_ratio", &["κ_right", "κ_left"], "", "(N9) slip ratios held under wheels.mode = slip: > 0 driving, < 0 braking", List(&[0.0, 0.0]), Range::closed(-0.999, 0.999)).needs(Need::WheelContacts),
    // The velocity servo, docs/model.md E.
    row("servo.rate_limiter", &["rate limiter (E2)"], "", "(E2) limit the commanded accelerations", Flag(true), FLAG).controllers(SERVOED).needs(Need::Servo),
    row("servo.a_max", &["a_max"], "m/s²", "(E2) acceleration limit of the rate limiter", Number(6.0), Range::positive(1000.0)).log_slider(0.1, 50.0).controllers(SERVOED).needs(Need::Servo),
    row("servo.alpha_max", &["α_max"], "rad/s²", "(E2) yaw-acceleration limit of the rate limiter", Number(60.0), Range::positive(10_000.0)).log_slider(1.0, 500.0).controllers(SERVOED).needs(Need::Servo),
    row("servo.outer_kp", &["outer k_p,v", "outer k_p,ω"], "", "(E3) outer-loop proportional gains on v and ω", List(&[0.5, 1.0]), Range::closed(0.0, 100.0)).robots(SS).controllers(SERVOED).needs(Need::Servo),
    row("servo.outer_ki", &["outer k_i,v", "outer k_i,ω"], "1/s", "(E3) outer-loop integral gains on v and ω", List(&[5.0, 5.0]), Range::closed(0.0, 1000.0)).robots(SS).controllers(SERVOED).needs(Need::Servo),
    row("servo.outer_limit", &["|I_v|", "|I_ω|"], "m/s, rad/s", "(E3) outer-loop integrator bounds", List(&[1.0, 3.0]), Range::closed(0.0, 100.0)).robots(SS).controllers(SERVOED).needs(Need::Servo),
    row("servo.chi", &["χ"], "", "(E4) effective track factor", Value::Derived("from robot.c: 2.3 at c = 0.034 m, 1.3 at 0.06 m"), Range::positive(10.0)).robots(SS).controllers(SERVOED).needs(Need::Servo),
    row("servo.inner_kp", &["inner k_p"], "N m s/rad", "(E4) wheel-rate loop proportional gain", Number(0.02), Range::closed(0.0, 10_000.0)).robots(SS).controllers(SERVOED).needs(Need::Servo),
    row("servo.inner_ki", &["inner k_i"], "N m/rad", "(E4) wheel-rate loop integral gain", Number(0.5), Range::closed(0.0, 100_000.0)).robots(SS).controllers(SERVOED).needs(Need::Servo),
    row("servo.inner_limit", &["|I_j|"], "N m", "(E4) wheel-rate loop integrator bound", Value::Derived("robot.tau_max"), Range::closed(0.0, 100_000.0)).robots(SS).controllers(SERVOED).needs(Need::Servo),
    row("servo.lambda", &["servo λ_v", "servo λ_ω"], "1/s", "(A41) poles of the diff-drive robot's model-based velocity loop", List(&[20.0, 20.0]), RATE).robots(DD).controllers(SERVOED).needs(Need::Servo),
    // References.
    row("reference.semi_axes", &["A", "B"], "m", "(A20) semi-axes along world x and y", List(&[10.0, 6.0]), REF_SIZE).references(&[Ellipse]),
    row("reference.rate", &["ω"], "rad/s", "(A20) parameter rate of the ellipse", Number(1.0), REF_RATE).references(&[Ellipse]),
    row("reference.rate", &["ω"], "rad/s", "angular rate about the centre at t = 0", Number(0.5), REF_RATE).references(&[Circle]),
    row("reference.rate", &["ω"], "rad/s", "parameter rate of the figure eight", Number(0.3), REF_RATE).references(&[Figure8]),
    row("reference.center", &["x_c", "y_c"], "m", "centre of the curve", List(&[0.0, 0.0]), COORD).references(CURVES),
    row("reference.radius", &["R"], "m", "circle radius", Number(5.0), REF_SIZE).references(&[Circle]),
    row("reference.ramp", &["ω'"], "rad/s²", "the circle's rate grows by this much per second", Number(0.0), Range::closed(-10.0, 10.0)).references(&[Circle]),
    row("reference.size", &["A", "B"], "m", "half width and height scale of the figure eight", List(&[6.0, 6.0]), REF_SIZE).references(&[Figure8]),
    row("reference.start", &["x_0", "y_0"], "m", "start point of the line", List(&[0.0, 0.0]), COORD).references(&[Line]),
    row("reference.heading", &["heading"], "rad", "direction of travel of the line", Number(0.0), Range::closed(-100.0, 100.0)).references(&[Line]),
    row("reference.speed", &["speed"], "m/s", "speed along the line", Number(1.0), Range::closed(0.0, 100.0)).references(&[Line]),
    row("reference.pose", &["x", "y", "θ"], "m, m, rad", "target pose (regulation)", List(&[0.0, 0.0, 0.0]), COORD).references(&[Point]),
    // Controllers.
    row("controller.rate", &["f_c"], "Hz", "(H11) control rate; must divide 1/dt", Value::Derived("1/dt: a sample every step"), Range::positive(1e6)),
    row("controller.latency", &["L_a"], "s", "(H11) actuation latency: a command acts from its sample time + L_a", Number(0.0), Range::closed(0.0, 10.0)),
    row("controller.k", &["k1", "k2", "k3"], "", "(A29) kinematic gains: along-track, lateral, heading", List(&[1.0, 1.0, 2.0]), GAIN).log_slider(0.1, 300.0).controllers(TRACKING),
    row("controller.lambda", &["λ_v", "λ_ω"], "1/s", "(A36) velocity-loop poles", List(&[20.0, 20.0]), RATE).log_slider(0.5, 200.0).controllers(DYNAMIC),
    row("controller.x_icr", &["x_ICR,0"], "m", "(O2) the skid steer's nominal ICR offset ahead of its centre of mass, in the GESO's and computed torque's model", Number(0.0), Range::closed(-1.0, 1.0)).robots(SS).controllers(DYNAMIC),
    row("controller.omega_o", &["ω_o"], "rad/s", "(A34) observer bandwidth; ω_o·dt ≤ 1", Number(100.0), RATE).log_slider(1.0, 1000.0).controllers(&[Geso]),
    row("controller.kinematic_level", &["kinematic level (I1)"], "", "(I1)–(I3) the kinematic ESO on the pose errors", Flag(false), FLAG).controllers(&[Geso]),
    row("controller.omega_k", &["ω_k"], "rad/s", "(I2) bandwidth of the kinematic ESO", Number(10.0), RATE).log_slider(1.0, 100.0).controllers(&[Geso]),
    row("controller.skid_compensation", &["skid term k3·d2 (I3)"], "", "(I3) add k3·d̂2 to ω_c: the robot crabs into a steady skid", Flag(true), FLAG).controllers(&[Geso]),
    row("controller.traction_rule", &["traction rule (I7)"], "", "(I4)–(I7) decay the estimates while a wheel slides", Flag(false), FLAG).controllers(&[Geso]),
    row("controller.slip_detect", &["s_det"], "m/s", "(I6) rim slip that raises the traction flag", Number(0.15), Range::closed(1e-3, 10.0)).log_slider(0.01, 1.0).controllers(&[Geso]),
    row("controller.slip_hold", &["t_hold"], "s", "(I6) how long the flag stays up after the slip falls", Number(0.3), Range::closed(0.0, 10.0)).slider(0.0, 2.0).controllers(&[Geso]),
    row("controller.estimate_decay", &["decay"], "1/s", "(I7) decay rate of f̂ and d̂ while the flag is up", Number(10.0), RATE).log_slider(1.0, 100.0).controllers(&[Geso]),
    row("controller.omega_v", &["ω_v"], "rad/s", "(I4) bandwidth of the ground-speed observer on the pose fixes", Number(40.0), RATE).log_slider(1.0, 200.0).controllers(&[Geso, SlipControl]),
    row("controller.slip_target", &["κ*_right", "κ*_left"], "", "(N.3) target slip ratio per side: > 0 drives (traction control), < 0 brakes (ABS); a surface's peak is at ±σ_peak", List(&[-0.13, -0.13]), Range::closed(-0.999, 0.999)).slider(-0.999, 0.999).controllers(&[SlipControl]),
    row("controller.slip_kp", &["k_p,κ"], "N m", "(N.3) proportional gain of the slip PI, torque per unit of slip-ratio error", Number(30.0), Range::closed(0.0, 100_000.0)).log_slider(1.0, 1000.0).controllers(&[SlipControl]),
    row("controller.slip_ki", &["k_i,κ"], "N m/s", "(N.3) integral gain of the slip PI", Number(20000.0), Range::closed(0.0, 1e7)).log_slider(10.0, 1e5).controllers(&[SlipControl]),
    row("controller.slip_speed_floor", &["v_floor"], "m/s", "(N.3) floor of the speed the measured slip ratio is divided by; below it the slip reads small and the PI backs off", Number(0.1), Range::closed(1e-3, 10.0)).log_slider(0.01, 1.0).controllers(&[SlipControl]),
    row("controller.detect_window", &["T_detect"], "s", "(I5) window of the wheel rates for the rim slip; 0 = one control period", Number(0.0), Range::closed(0.0, 1.0)).slider(0.0, 0.1).controllers(&[Geso]),
    row("controller.k1", &["k1"], "1/s", "(B25) decay rate of z*", Number(4.0), Range::positive(1000.0)).slider(0.1, 20.0).controllers(OSCILLATOR),
    row("controller.k2", &["k2"], "1/s", "(B28) decay rate of z3", Number(4.0), Range::positive(1000.0)).slider(0.1, 20.0).controllers(OSCILLATOR),
    row("controller.rho", &["ρ"], "m/s", "(B28) disturbance bound", Number(0.5), Range::closed(0.0, 100.0)).slider(0.0, 5.0).controllers(OSCILLATOR),
    row("controller.eps3", &["ε3"], "", "(B28) Young's-inequality weight", Number(0.05), Range::closed(1e-6, 100.0)).log_slider(0.001, 5.0).controllers(OSCILLATOR),
    row("controller.phi0", &["φ1", "φ2"], "", "(B30) initial oscillator amplitudes", List(&[1.0, 1.0]), Range::closed(0.0, 100.0)).slider(0.0, 5.0).controllers(OSCILLATOR),
    row("controller.alpha", &["α1", "α2"], "1/s", "(B30) amplitude decay rates", List(&[0.5, 0.5]), Range::closed(0.0, 100.0)).slider(0.0, 5.0).controllers(OSCILLATOR),
    row("controller.eps", &["ε1", "ε2"], "", "(B30) final amplitudes", List(&[0.02, 0.02]), Range::closed(1e-6, 100.0)).slider(0.001, 1.0).controllers(OSCILLATOR),
    row("controller.xi0", &["ξ1(0)", "ξ2(0)"], "", "(B23) initial phase vector, normalised to unit length", List(&[1.0, 0.0]), Range::closed(-100.0, 100.0)).controllers(OSCILLATOR),
    row("controller.gamma", &["Γ"], "m/s²", "(B34) limit on |v_x ω|", Number(8.0), Range::positive(10_000.0)).log_slider(0.5, 100.0).controllers(OSCILLATOR),
    row("controller.velocity_scaling", &["velocity scaling (B35)"], "", "(B35) scale (v_x, ω) so that |v_x ω| ≤ Γ", Flag(true), FLAG).controllers(OSCILLATOR),
    row("controller.time_scaling", &["time scaling (B36)"], "", "(B33), (B36) run the oscillator in scaled time", Flag(true), FLAG).controllers(OSCILLATOR),
    row("controller.value", &["right / v", "left / ω"], "N m or m/s, rad/s", "open-loop output before the first schedule step", List(&[0.0, 0.0]), Range::closed(-1e5, 1e5)).slider(-250.0, 250.0).controllers(&[OpenLoop]),
    // Injected skid/slip and model error, docs/model.md A.6.
    row("disturbance.enabled", &["inject skid/slip"], "", "(A24) inject the skid μ(t) and slips ζ(t)", Flag(false), FLAG).needs(Need::Injection),
    row("disturbance.window", &["T_d"], "s", "(A23) length of the window wd(t)", Number(3.0), Range::closed(1e-3, 1000.0)).needs(Need::Injection),
    row("disturbance.skid_amplitude", &["μ amplitude"], "m/s", "(A24) amplitude of the lateral skid μ(t)", Number(0.3), Range::closed(0.0, 100.0)).needs(Need::Injection),
    row("disturbance.skid_frequency", &["μ frequency"], "Hz", "(A24) frequency of μ(t)", Number(2.5), Range::closed(0.0, 1000.0)).needs(Need::Injection),
    row("disturbance.slip_amplitude", &["ζ_r amplitude", "ζ_l amplitude"], "rad/s", "(A24) amplitudes of ζ_r(t), ζ_l(t)", List(&[1.0, 0.8]), Range::closed(0.0, 100.0)).needs(Need::Injection),
    row("disturbance.slip_frequency", &["ζ_r frequency", "ζ_l frequency"], "Hz", "(A24) frequencies of ζ_r(t), ζ_l(t)", List(&[2.0, 3.0]), Range::closed(0.0, 1000.0)).needs(Need::Injection),
    row("disturbance.model_error", &["model error (S1)"], "", "(A.6 S1, O) the true plant differs from the controllers' nominal model", Flag(false), FLAG),
    row("disturbance.true_mc", &["true m_c"], "kg", "(A.6 S1) true platform mass", Number(36.0), MASS).robots(DD),
    row("disturbance.true_ic", &["true I_c"], "kg m²", "(A.6 S1) true platform inertia", Number(18.75), INERTIA).robots(DD),
    row("disturbance.true_beta", &["true β"], "N m s/rad", "(A.6 S1, D5) viscous wheel friction", Number(0.3), Range::closed(0.0, 100.0)).robots(DD),
    row("disturbance.true_m", &["true m"], "kg", "(O) the skid steer's true mass under the model error, 20 % above the seed's", Number(1.2), MASS).robots(SS),
    row("disturbance.true_i", &["true I"], "kg m²", "(O) the skid steer's true yaw inertia under the model error, 20 % above the seed's", Number(0.00432), INERTIA).robots(SS),
    row("disturbance.true_beta", &["true β"], "N m s/rad", "(O, D5) viscous loss on each side's spin under the model error", Number(0.003), Range::closed(0.0, 100.0)).robots(SS),
    // Start.
    row("initial.pose", &["x_0", "y_0", "θ_0"], "m, m, rad", "initial pose of the reference point", List(&[0.0, 0.0, 0.0]), COORD),
    row("initial.v", &["v_0"], "m/s", "initial forward speed", Number(0.0), Range::closed(-100.0, 100.0)),
    row("initial.omega", &["ω_0"], "rad/s", "initial yaw rate", Number(0.0), Range::closed(-100.0, 100.0)),
    row("view.follow_span", &["follow span"], "m", "follow the robot from the start, with this much of the world across the scene", Value::Derived("unset: show the whole scenario"), Range::closed(0.1, 10_000.0)),
];

/// The row of `key` for `kinds`; an element key (`controller.k[1]`) finds its vector's row. Of a
/// key with a row per robot outside the robot's section (`disturbance.true_beta`), the robot's.
pub fn find(key: &str, kinds: Kinds) -> Option<&'static Param> {
    let key = base_key(key);
    let rows = PARAMS.iter().filter(|p| p.key == key);
    let first = rows.clone().next()?;
    let for_robot = |p: &&Param| p.robots.is_empty() || p.robots.contains(&kinds.robot);
    let mut belonging = rows.filter(|p| p.belongs(kinds));
    let found = belonging
        .clone()
        .find(for_robot)
        .or_else(|| belonging.next());
    Some(found.unwrap_or(first))
}

/// The rows that hold a scenario of `kinds`: one per key, the one [`find`] gives.
pub fn rows_for(kinds: Kinds) -> impl Iterator<Item = &'static Param> {
    PARAMS.iter().filter(move |p| {
        p.belongs(kinds) && find(p.key, kinds).is_some_and(|f| std::ptr::eq(f, *p))
    })
}

/// `controller.k[1]` → `controller.k`.
/// `controller.k.1` → `controller.k` too (an element, by either spelling).
pub fn base_key(key: &str) -> &str {
    let key = key.split_once('[').map_or(key, |(base, _)| base);
    let mut end = 0;
    for (i, part) in key.split('.').enumerate() {
        if !part.is_empty() && part.bytes().all(|b| b.is_ascii_digit()) {
            break;
        }
        end += part.len() + usize::from(i > 0);
    }
    &key[..end]
}

/// Whether a plant that does `PlantUses` models a key.
pub type Modelled = fn(PlantUses) -> bool;

/// The keys outside the number table (lists, modes) that only some plants model, with what the
/// plant must model for each: validation refuses them where it does not, and a switch of plant
/// puts a file's aside ([`super::switch`]).
pub const STRUCTURE: &[(&str, Modelled)] = &[
    ("terrain.patches", |u| u.patches),
    ("terrain.mu_schedule", |u| u.patches),
    ("terrain.surfaces", |u| u.wheel_contacts),
    ("obstacles", |u| u.obstacles),
    ("wheels.mode", |u| u.wheel_contacts),
    ("sensors.kind", |u| u.wheel_contacts),
];

/// Keys outside the table (lists and choices) that act live.
const LIVE_STRUCTURE: &[&str] = &[
    "controller.kind",
    "controller.signal",
    "controller.schedule",
    "terrain.patches",
    "terrain.mu_schedule",
];

/// True if an edit of `key` acts from the next step on; false if it needs a reset.
pub fn is_live(key: &str, kinds: Kinds) -> bool {
    let key = base_key(key.trim());
    match find(key, kinds) {
        Some(p) => p.live,
        None => LIVE_STRUCTURE
            .iter()
            .any(|k| key == *k || key.starts_with(&format!("{k}."))),
    }
}

/// The kinds a raw scenario table names; unset or unknown kinds take the defaults (serde reports
/// unknown ones later).
pub fn kinds_of(table: &toml::Table) -> Kinds {
    let kind = |section: &str| -> Option<toml::Value> {
        table.get(section)?.as_table()?.get("kind").cloned()
    };
    fn parse<T: serde::de::DeserializeOwned>(v: Option<toml::Value>, default: T) -> T {
        v.and_then(|v| v.try_into().ok()).unwrap_or(default)
    }
    Kinds {
        robot: parse(kind("robot"), RobotKind::DiffDrive),
        plant: parse(kind("plant"), PlantKind::Ideal),
        controller: parse(kind("controller"), ControllerKind::Geso),
        reference: parse(kind("reference"), ReferenceKind::Ellipse),
    }
}

/// Looks up a dotted key in a TOML tree; a list item or vector element goes by its index,
/// spelled either way (`terrain.patches.0.mu`, `controller.k[1]`).
pub fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let key = key.replace('[', ".").replace(']', "");
    let mut parts = key.split('.');
    let mut node = table.get(parts.next()?)?;
    for part in parts {
        node = match node {
            toml::Value::Table(t) => t.get(part)?,
            toml::Value::Array(items) => items.get(part.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(node)
}

fn section_mut<'a>(table: &'a mut toml::Table, section: &str) -> Option<&'a mut toml::Table> {
    if section.is_empty() {
        return Some(table);
    }
    table
        .entry(section.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
}

/// Fills every unset key of `table` with its default for the kinds it names, and writes the
/// kinds themselves, so that the typed scenario holds every number that runs.
pub fn resolve(table: &mut toml::Table) {
    let kinds = kinds_of(table);
    for (section, kind) in [
        ("robot", toml::Value::try_from(kinds.robot)),
        ("plant", toml::Value::try_from(kinds.plant)),
        ("controller", toml::Value::try_from(kinds.controller)),
        ("reference", toml::Value::try_from(kinds.reference)),
        (
            "sensors",
            toml::Value::try_from(default_sensors(kinds.plant)),
        ),
    ] {
        if let (Some(t), Ok(kind)) = (section_mut(table, section), kind) {
            t.entry("kind").or_insert(kind);
        }
    }
    for p in rows_for(kinds) {
        let Some(value) = p.default_for(kinds).to_toml() else {
            continue;
        };
        if let Some(t) = section_mut(table, p.section()) {
            t.entry(p.field()).or_insert(value);
        }
    }
}

/// The defaults of one section for the kinds that `text` (TOML) names, typed. Only for the
/// `Default` impls of the schema, whose texts are fixed: a failure is a bug in this table.
pub(crate) fn section_default<T: serde::de::DeserializeOwned>(text: &str, section: &str) -> T {
    let mut table: toml::Table = text.parse().unwrap_or_default();
    resolve(&mut table);
    let mut body = match table.remove(section) {
        Some(toml::Value::Table(t)) => t,
        _ => toml::Table::new(),
    };
    if matches!(section, "robot" | "reference") {
        body.remove("kind");
    }
    toml::Value::Table(body).try_into().unwrap_or_else(|e| {
        panic!("the parameter table's defaults of [{section}] are not a section: {e}")
    })
}

/// Checks every number of a resolved scenario against its row's range; the problems name the
/// key (with `[i]` for a vector element).
pub fn check_ranges(values: &toml::Table, kinds: Kinds, problems: &mut Vec<super::Problem>) {
    for p in rows_for(kinds) {
        let Some(value) = lookup(values, p.key) else {
            continue;
        };
        let numbers: Vec<(String, f64)> = match value {
            toml::Value::Float(v) => vec![(p.key.to_string(), *v)],
            toml::Value::Integer(v) => vec![(p.key.to_string(), *v as f64)],
            toml::Value::Array(items) => items
                .iter()
                .enumerate()
                .filter_map(|(i, v)| Some((format!("{}[{i}]", p.key), as_number(v)?)))
                .collect(),
            _ => Vec::new(),
        };
        for (key, v) in numbers {
            if !p.range.contains(v) {
                problems.push(super::Problem::new(
                    key,
                    format!("{v} is out of range: allowed {}", p.range.describe(p.unit)),
                ));
            }
        }
    }
}

fn as_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(x) => Some(*x as f64),
        _ => None,
    }
}

/// Whether the scenario's kinds read `key`: a check on its value (a stability limit, say) is
/// for those kinds alone.
pub fn reads(key: &str, kinds: Kinds) -> bool {
    find(key, kinds).is_some_and(|p| matches!(p.applies(kinds), Applies::Used))
}

/// What the explicitly written keys of `source` (the file plus `--set`) do for `kinds`: the
/// keys the plant or robot ignores (errors), and the gains the controller does not read
/// (warnings).
pub fn check_explicit(source: &toml::Table, kinds: Kinds) -> (Vec<super::Problem>, Vec<String>) {
    let mut errors = Vec::new();
    let mut unused = Vec::new();
    let mut seen = Vec::new();
    for p in PARAMS {
        if seen.contains(&p.key) || lookup(source, p.key).is_none() {
            continue;
        }
        seen.push(p.key);
        let p = find(p.key, kinds).unwrap_or(p);
        match p.applies(kinds) {
            Applies::Used => {}
            Applies::UnusedByController => unused.push(p.key.to_string()),
            Applies::Ignored(why) => errors.push(super::Problem::new(
                p.key,
                format!("is ignored here: {why}"),
            )),
        }
    }
    (errors, unused)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(robot: RobotKind, plant: PlantKind, controller: ControllerKind) -> Kinds {
        Kinds {
            robot,
            plant,
            controller,
            reference: ReferenceKind::Ellipse,
        }
    }

    #[test]
    fn a_named_surface_sets_the_ground_mu_aside_and_offers_the_scenarios_own_names() {
        let row = |key| PARAMS.iter().find(|p| p.key == key).unwrap();
        let (mu, surface) = (row("terrain.mu"), row("terrain.surface"));
        let s = crate::scenario::load(
            "ellipse_ice",
            &[
                "terrain.law=peak".into(),
                "terrain.surfaces.gravel={mu_peak=0.6, mu_slide=0.5, peak_slip=0.2, slip_stiffness=8}"
                    .into(),
            ],
        )
        .unwrap();
        let values = |s: &Scenario| toml::Table::try_from(s).unwrap();
        assert_eq!(mu.set_aside_in(&values(&s)), None, "no surface: μ is read");
        assert!(surface.choices(&s).contains(&"gravel".to_string()));
        assert!(surface.choices(&s).contains(&"ice".to_string()));
        assert_eq!(
            mu.choices(&s),
            Vec::<String>::new(),
            "μ is a number, not a choice"
        );
        let named = s
            .with_overrides(&["terrain.surface=gravel".into()])
            .unwrap();
        assert_eq!(
            mu.set_aside_in(&values(&named)).as_deref(),
            Some("not read: terrain.surface = gravel takes its place")
        );
        assert!(
            mu.description()
                .ends_with("not read while terrain.surface is not \"none\"")
        );
    }

    #[test]
    fn every_row_has_a_unit_or_is_a_pure_number_a_meaning_and_an_in_range_default() {
        let all_kinds = [
            kinds(DiffDrive, PlantKind::Ideal, Geso),
            kinds(DiffDrive, PlantKind::Rapier, Kanayama),
            kinds(SkidSteer, PlantKind::Ideal, Oscillator),
            kinds(SkidSteer, PlantKind::Rapier, Oscillator),
        ];
        // Dimensionless rows say so by an empty unit; every one of those is listed here, so a
        // row that forgot its unit fails.
        let pure = [
            "robot.caster_load",
            "robot.rolling_resistance",
            "sensors.encoder_cpr",
            "sensors.seed",
            "robot.mu_wheel",
            "terrain.mu",
            "terrain.surface",
            "wheels.slip_ratio",
            "terrain.slide_ratio",
            "terrain.peak_slip",
            "servo.rate_limiter",
            "servo.outer_kp",
            "servo.chi",
            "controller.k",
            "controller.eps3",
            "controller.phi0",
            "controller.eps",
            "controller.xi0",
            "controller.velocity_scaling",
            "controller.kinematic_level",
            "controller.slip_target",
            "controller.skid_compensation",
            "controller.traction_rule",
            "controller.time_scaling",
            "disturbance.enabled",
            "disturbance.model_error",
            "terrain.law",
        ];
        for p in PARAMS {
            assert!(
                !p.unit.is_empty() || pure.contains(&p.key),
                "{} has no unit",
                p.key
            );
            assert!(p.meaning.len() > 8, "{} has no meaning", p.key);
            assert!(!p.labels.is_empty(), "{} has no label", p.key);
            assert!(p.range.lo <= p.range.hi, "{} has an empty range", p.key);
            for k in all_kinds {
                match p.default_for(k) {
                    Value::Number(v) => assert!(p.range.contains(v), "{} default", p.key),
                    Value::List(v) => {
                        assert_eq!(v.len(), p.labels.len(), "{} labels", p.key);
                        assert!(v.iter().all(|&x| p.range.contains(x)), "{}", p.key);
                    }
                    Value::Flag(_) | Value::Choice(_) | Value::Derived(_) => {}
                }
            }
            if let Some(s) = p.slider {
                assert!(
                    p.range.contains(s.lo) || (p.range.lo_open && s.lo > p.range.lo),
                    "{} slider starts outside its range",
                    p.key
                );
                assert!(
                    s.hi <= p.range.hi,
                    "{} slider ends outside its range",
                    p.key
                );
            }
        }
    }

    #[test]
    fn a_key_has_one_row_per_kind() {
        for (i, p) in PARAMS.iter().enumerate() {
            for q in &PARAMS[i + 1..] {
                if p.key != q.key {
                    continue;
                }
                let overlap_robot = p.robots.iter().any(|r| q.robots.contains(r));
                let overlap_ref = p.references.iter().any(|r| q.references.contains(r));
                assert!(
                    !(overlap_robot || overlap_ref),
                    "{} has two rows for one kind",
                    p.key
                );
            }
        }
    }

    #[test]
    fn live_and_reset_follow_the_table() {
        let k = kinds(DiffDrive, PlantKind::Rapier, Geso);
        assert!(is_live("controller.omega_o", k));
        assert!(is_live("controller.k[2]", k));
        assert!(is_live("terrain.patches", k));
        assert!(is_live("controller.kind", k));
        assert!(!is_live("robot.mc", k));
        assert!(!is_live("initial.v", k));
        assert!(!is_live("dt", k));
    }

    #[test]
    fn resolve_fills_the_defaults_of_the_named_kinds() {
        let mut t: toml::Table = "[robot]\nkind = \"skid_steer\"\n[plant]\nkind = \"rapier\"\n"
            .parse()
            .unwrap();
        resolve(&mut t);
        assert_eq!(lookup(&t, "robot.c").and_then(as_number), Some(0.034));
        assert!(lookup(&t, "robot.mc").is_none(), "a diff-drive field");
        assert_eq!(lookup(&t, "terrain.k_f").and_then(as_number), Some(100.0));
        let mut t: toml::Table = "[robot]\nkind = \"skid_steer\"\n".parse().unwrap();
        resolve(&mut t);
        assert_eq!(lookup(&t, "terrain.k_f").and_then(as_number), Some(10.0));
        assert!(lookup(&t, "servo.chi").is_none(), "derived stays unset");
    }

    #[test]
    fn explicit_keys_the_plant_ignores_are_errors_and_unread_gains_warnings() {
        let source: toml::Table = "[terrain]\nmu = 0.1\n[controller]\ngamma = 3.0\n"
            .parse()
            .unwrap();
        let (errors, unused) = check_explicit(&source, kinds(DiffDrive, PlantKind::Ideal, Geso));
        assert_eq!(errors.len(), 1);
        assert_eq!(errors[0].key, "terrain.mu");
        assert!(
            errors[0].message.contains("rapier"),
            "{}",
            errors[0].message
        );
        assert_eq!(unused, ["controller.gamma"]);
        let (errors, _) = check_explicit(&source, kinds(DiffDrive, PlantKind::Rapier, Geso));
        assert!(errors.is_empty());
    }
}
