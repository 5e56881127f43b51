//! The scenario file format: one TOML table per section, every field named as in docs/model.md.
//!
//! Unknown keys are rejected (`deny_unknown_fields`). A file names only what it changes: loading
//! fills every other number from the parameter table ([`super::params`]) before the text is typed,
//! so these structs hold no defaults of their own and every value in them is the one that runs.
//! A switch of kind puts aside the keys the new kinds do not read ([`super::switch`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::surface::{Surface, SurfaceName};

/// A complete simulation setup: robot, plant, terrain, reference, controller, disturbance,
/// initial state and timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name shown in the window title and summaries.
    #[serde(default)]
    pub name: String,
    /// One or two sentences on what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// For teaching: what to watch, what to try, which slider to move (shown in a side panel).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub lesson: String,
    /// Fixed integration step [s].
    pub dt: f64,
    /// Simulated time [s].
    pub duration: f64,
    /// The RMS and max position errors of summaries and sweeps count from this time on [s].
    pub metric_from: f64,
    /// The robot and its parameters.
    pub robot: RobotConfig,
    /// Which plant model integrates the robot.
    pub plant: PlantConfig,
    /// Ground friction and gravity.
    pub terrain: TerrainConfig,
    /// The trajectory or target pose to follow.
    pub reference: ReferenceConfig,
    /// The controller and its gains.
    pub controller: ControllerConfig,
    /// Injected skid/slip (A.6) and model error (S1).
    pub disturbance: DisturbanceConfig,
    /// Initial state of the robot.
    pub initial: InitialConfig,
    /// Velocity servo for kinematic controllers on the torque-driven rapier plant (docs/model.md E).
    pub servo: ServoConfig,
    /// Wheel drive mode: torque-driven, locked (a brake) or spinning at prescribed rates.
    pub wheels: WheelsConfig,
    /// What the controller measures: exact truth, or the robot's own sensors (docs/model.md H.4).
    pub sensors: SensorsConfig,
    /// What the window and `shot` show: plots and scene layers.
    #[serde(default, skip_serializing_if = "ViewConfig::is_default")]
    pub view: ViewConfig,
    /// Walls and obstacles that collide with the chassis (rapier plant).
    #[serde(default)]
    pub obstacles: Vec<ObstacleConfig>,
    /// What the file and its `--set` overrides wrote, before defaults: what an edit is applied
    /// to, and what tells a set key from a default.
    #[serde(skip)]
    pub(crate) source: toml::Table,
    /// Which keys the user set, and what kind switches put aside (docs/guide/scenarios.md).
    #[serde(skip)]
    pub(crate) edits: Edits,
}

/// The robot: its kind selects the parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RobotConfig {
    /// Seed-000 differential-drive robot (docs/model.md A.1).
    DiffDrive(DiffDriveConfig),
    /// Seed-001 four-wheel skid-steering robot (docs/model.md B.2, D).
    SkidSteer(SkidSteerConfig),
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self::DiffDrive(DiffDriveConfig::default())
    }
}

impl RobotConfig {
    /// The `robot.kind` string of this robot.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::DiffDrive(_) => "diff_drive",
            Self::SkidSteer(_) => "skid_steer",
        }
    }
}

/// Parameters of the differential-drive robot, docs/model.md A.1 (seed values by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffDriveConfig {
    /// Platform mass without wheels [kg].
    pub mc: f64,
    /// Mass of one wheel with rotor [kg].
    pub mw: f64,
    /// Platform inertia about the vertical axis through P0 [kg m²].
    pub ic: f64,
    /// Wheel spin inertia [kg m²].
    pub iw: f64,
    /// Wheel inertia about a diameter [kg m²].
    pub im: f64,
    /// Wheel radius [m].
    pub r: f64,
    /// Half track [m].
    pub b: f64,
    /// Distance from P0 back to the platform's centre of mass [m].
    pub d: f64,
    /// Torque limit per wheel [N m].
    pub tau_max: f64,
    /// Fraction of the weight carried by the passive caster (rapier plant, docs/model.md D); unset, it
    /// follows from `caster_x` (H4), or is 0 without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub caster_load: Option<f64>,
    /// Caster position behind P0 [m] (H4); unset, the caster has no position and no rolling
    /// resistance (the seed's model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub caster_x: Option<f64>,
    /// No-load speed of a wheel under its own torque [rad/s]; `inf` for no back-EMF (H1).
    pub free_speed: f64,
    /// Electrical time constant T_e of the torque [s]; 0 for none (H2).
    pub motor_lag: f64,
    /// Rolling-resistance coefficient C_rr (H3).
    pub rolling_resistance: f64,
}

/// A robot's drive train on the rapier plant: the motor envelope (H1), its lag (H2) and the
/// wheels' rolling resistance (H3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveTrain {
    /// Stall torque per spin state: `robot.tau_max` [N m] (H1).
    pub tau_stall: f64,
    /// No-load speed of a wheel under its own torque [rad/s]; `inf` for no back-EMF (H1).
    pub free_speed: f64,
    /// Electrical time constant T_e of the torque [s]; 0 for none (H2).
    pub motor_lag: f64,
    /// Rolling-resistance coefficient C_rr (H3).
    pub rolling_resistance: f64,
}

impl RobotConfig {
    /// The drive train of either robot.
    pub fn drive_train(&self) -> DriveTrain {
        match self {
            Self::DiffDrive(r) => DriveTrain {
                tau_stall: r.tau_max,
                free_speed: r.free_speed,
                motor_lag: r.motor_lag,
                rolling_resistance: r.rolling_resistance,
            },
            Self::SkidSteer(r) => DriveTrain {
                tau_stall: r.tau_max,
                free_speed: r.free_speed,
                motor_lag: r.motor_lag,
                rolling_resistance: r.rolling_resistance,
            },
        }
    }
}

/// Parameters of the skid-steering robot, docs/model.md B.2 and D (seed values by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkidSteerConfig {
    /// COM to rear axle [m].
    pub a: f64,
    /// COM to front axle [m].
    pub b: f64,
    /// Half track [m].
    pub c: f64,
    /// Mass [kg].
    pub m: f64,
    /// Yaw inertia about the COM [kg m²].
    pub i: f64,
    /// Wheel radius [m].
    pub r: f64,
    /// Spin inertia of one wheel [kg m²].
    pub iw: f64,
    /// Per-wheel friction factor, wheels 1–4 = rear-left, front-left, front-right, rear-right;
    /// multiplied by `terrain.mu`.
    pub mu_wheel: [f64; 4],
    /// Torque limit per side [N m].
    pub tau_max: f64,
    /// No-load speed of a wheel under its own torque [rad/s]; `inf` for no back-EMF (H1).
    pub free_speed: f64,
    /// Electrical time constant T_e of the torque [s]; 0 for none (H2).
    pub motor_lag: f64,
    /// Rolling-resistance coefficient C_rr (H3).
    pub rolling_resistance: f64,
}

/// Which model integrates the robot.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantConfig {
    /// The plant model.
    #[serde(default)]
    pub kind: PlantKind,
}

/// The plant models.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    /// The seed papers' ODE models, docs/model.md A.4 and B.2, integrated with RK4.
    #[default]
    Ideal,
    /// A rapier2d rigid body with per-wheel Coulomb friction (docs/model.md D): skid and slip happen.
    Rapier,
}

impl PlantKind {
    /// The `plant.kind` string.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ideal => "ideal",
            Self::Rapier => "rapier",
        }
    }
}

/// The law of the rapier plant's wheel contacts (`terrain.law`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionLawKind {
    /// (D4): tanh of the slip velocity, with the gain k_f and the rest stiffness of (H3b).
    #[default]
    Tanh,
    /// (K1)–(K4): tanh of the slip ratio and slip angle, with the slip stiffness C.
    Slip,
    /// (N1)–(N6): the slip law under an envelope that falls past a peak to a sliding value.
    Peak,
}

impl FrictionLawKind {
    /// The name a scenario file uses.
    pub fn name(self) -> &'static str {
        match self {
            Self::Tanh => "tanh",
            Self::Slip => "slip",
            Self::Peak => "peak",
        }
    }
}

/// Ground friction and gravity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainConfig {
    /// Friction coefficient of the ground outside every patch.
    pub mu: f64,
    /// The named surface of the ground outside the patches (N.2 or `surfaces`), in place of
    /// `mu`; `"none"` reads `mu`.
    #[serde(default = "no_surface")]
    pub surface: String,
    /// A user's own surfaces by name (N1), for `surface`, a patch or a schedule step.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub surfaces: BTreeMap<String, Surface>,
    /// The wheel contacts' law on the rapier plant: (D4), the slip law (K3) or the peak law (N3).
    pub law: FrictionLawKind,
    /// Smoothing gain of the friction law tanh(k_f s) [s/m]; unset means the plant's default
    /// (ideal skid-steer 10, rapier 100).
    pub k_f: f64,
    /// Slip stiffness C of the slip law (K3) [1/rad].
    pub slip_stiffness: f64,
    /// Floor v_eps of the slip law's reference speed (K1) [m/s].
    pub v_eps: f64,
    /// μ_slide / μ_peak of a bare μ under the peak law (N1).
    pub slide_ratio: f64,
    /// σ_peak of a bare μ under the peak law (N1).
    pub peak_slip: f64,
    /// Floor v_static of the speed in the peak law's envelope slip (N4) [m/s].
    pub v_static: f64,
    /// Law stiffness of a contact at rest, k_rest of (H3b) [s/m]; the slip law's cap (K4).
    pub k_rest: f64,
    /// Gravity [m/s²].
    pub g: f64,
    /// Tilt α of the ground plane [rad] (H5).
    pub slope_angle: f64,
    /// Downhill direction ψ of the tilt, world frame [rad] (H5).
    pub slope_direction: f64,
    /// Patches with their own μ; where patches overlap, the last one listed wins.
    #[serde(default)]
    pub patches: Vec<PatchConfig>,
    /// Changes of the ground's μ over time, in increasing `t` (for example ice to asphalt).
    #[serde(default)]
    pub mu_schedule: Vec<MuStep>,
}

/// A region of the ground with its own friction coefficient; coordinates in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum PatchConfig {
    /// Axis-aligned rectangle between two corners.
    Rect {
        /// Friction coefficient inside, a bare μ (N1); a patch gives this or `surface`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mu: Option<f64>,
        /// Named surface inside (N.2 or `terrain.surfaces`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        surface: Option<String>,
        /// Corner with the smaller coordinates.
        min: [f64; 2],
        /// Corner with the larger coordinates.
        max: [f64; 2],
    },
    /// Disc.
    Circle {
        /// Friction coefficient inside, a bare μ (N1); a patch gives this or `surface`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mu: Option<f64>,
        /// Named surface inside (N.2 or `terrain.surfaces`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        surface: Option<String>,
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
    },
    /// Simple polygon, vertices in order.
    Polygon {
        /// Friction coefficient inside, a bare μ (N1); a patch gives this or `surface`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mu: Option<f64>,
        /// Named surface inside (N.2 or `terrain.surfaces`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        surface: Option<String>,
        /// At least three vertices.
        points: Vec<[f64; 2]>,
    },
}

fn no_surface() -> String {
    "none".to_string()
}

impl TerrainConfig {
    /// (N1): a bare μ (of the ground, a patch or a schedule step) as a surface, from the global
    /// keys `slip_stiffness`, `peak_slip` and `slide_ratio`.
    pub fn bare_surface(&self, mu: f64) -> Surface {
        Surface {
            stiffness: self.slip_stiffness,
            mu_peak: mu,
            peak_slip: self.peak_slip,
            mu_slide: self.slide_ratio * mu,
        }
    }

    /// The surface a name stands for: a user's own (`surfaces`) or a preset of N.2; `None` for
    /// `"none"` and for a name neither has (validation reports that).
    pub fn named(&self, name: &str) -> Option<Surface> {
        self.surfaces
            .get(name)
            .copied()
            .or_else(|| SurfaceName::preset_named(name))
    }

    /// The surface of a place that gives a bare μ or a surface's name (N1). A place with
    /// neither, which validation refuses, reads as no friction.
    pub fn place_surface(&self, mu: Option<f64>, surface: Option<&str>) -> Surface {
        match (surface.and_then(|name| self.named(name)), mu) {
            (Some(named), _) => named,
            (None, Some(mu)) => self.bare_surface(mu),
            (None, None) => Surface::NONE,
        }
    }

    /// The surface of the ground outside the patches before any schedule step.
    pub fn ground_surface(&self) -> Surface {
        self.place_surface(Some(self.mu), Some(&self.surface))
    }

    /// The surface inside a patch.
    pub fn patch_surface(&self, patch: &PatchConfig) -> Surface {
        let (mu, surface) = patch.ground();
        self.place_surface(mu, surface)
    }

    /// Every surface name a scenario may give: `"none"`, the presets of N.2, then the user's.
    pub fn surface_names(&self) -> Vec<String> {
        SurfaceName::NAMES
            .iter()
            .map(|n| n.to_string())
            .chain(self.surfaces.keys().cloned())
            .collect()
    }
}

impl PatchConfig {
    /// The patch's bare μ and surface name, one of which it gives.
    pub fn ground(&self) -> (Option<f64>, Option<&str>) {
        match self {
            Self::Rect { mu, surface, .. }
            | Self::Circle { mu, surface, .. }
            | Self::Polygon { mu, surface, .. } => (*mu, surface.as_deref()),
        }
    }

    /// The patch's bare μ and surface name, to edit.
    pub fn ground_mut(&mut self) -> (&mut Option<f64>, &mut Option<String>) {
        match self {
            Self::Rect { mu, surface, .. }
            | Self::Circle { mu, surface, .. }
            | Self::Polygon { mu, surface, .. } => (mu, surface),
        }
    }
}

/// From time `t` on, the ground outside the patches has friction `mu` or the surface `surface`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuStep {
    /// Start of this step [s].
    pub t: f64,
    /// Friction coefficient from `t` on, a bare μ (N1); a step gives this or `surface`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// Named surface from `t` on (N.2 or `terrain.surfaces`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<String>,
}

/// A wall or obstacle: a fixed rapier collider.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleConfig {
    /// A rectangle, possibly rotated (walls are long thin boxes).
    Box {
        /// Centre [m].
        center: [f64; 2],
        /// Half extents [m].
        half_extents: [f64; 2],
        /// Rotation [rad].
        #[serde(default)]
        angle: f64,
    },
    /// A round post.
    Circle {
        /// Centre [m].
        center: [f64; 2],
        /// Radius [m].
        radius: f64,
    },
}

/// How the wheels turn on the rapier plant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WheelMode {
    /// The controller's torques drive the wheels.
    #[default]
    Torque,
    /// Spin held at 0 from `wheels.from` on, as a brake does.
    Locked,
    /// Spin held at `wheels.rates` from `wheels.from` on.
    Prescribed,
    /// Spin held each step at the rate that gives the slip ratio `wheels.slip_ratio` (N9): the
    /// ideal slip holder of the peak law's tests and lessons.
    Slip,
}

/// Wheel drive mode on the rapier plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelsConfig {
    /// Torque-driven, locked, prescribed or at a held slip.
    #[serde(default)]
    pub mode: WheelMode,
    /// When the mode takes over from torque drive [s].
    pub from: f64,
    /// Prescribed spin rates [right, left] [rad/s].
    pub rates: [f64; 2],
    /// Held slip ratios κ [right, left] under `mode = "slip"`: > 0 driving, < 0 braking (N9).
    pub slip_ratio: [f64; 2],
}

/// Gains of the cascade velocity servo (E1)–(E4). Unset values take the robot's defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoConfig {
    /// Apply the rate limiter (E2).
    pub rate_limiter: bool,
    /// Acceleration limit of the rate limiter [m/s²] (E2).
    pub a_max: f64,
    /// Yaw-acceleration limit of the rate limiter [rad/s²] (E2).
    pub alpha_max: f64,
    /// Outer loop: proportional gains [on v, on ω] (E3).
    pub outer_kp: [f64; 2],
    /// Outer loop: integral gains [on v, on ω] [1/s] (E3).
    pub outer_ki: [f64; 2],
    /// Outer loop: integrator bounds [m/s, rad/s] (E3).
    pub outer_limit: [f64; 2],
    /// Effective track factor χ (E4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chi: Option<f64>,
    /// Inner wheel-rate loop: proportional gain [N m s/rad] (E4).
    pub inner_kp: f64,
    /// Inner wheel-rate loop: integral gain [N m/rad] (E4).
    pub inner_ki: f64,
    /// Inner wheel-rate loop: integrator bound [N m] (E4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_limit: Option<f64>,
    /// Diff-drive only: poles Λ of the model-based velocity loop [1/s].
    pub lambda: [f64; 2],
}

/// The reference: a trajectory to track, or a pose to stabilise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ReferenceConfig {
    /// x = cx + A cos(ωt), y = cy + B sin(ωt) (A20 with A = 10, B = 6, ω = 1).
    Ellipse(EllipseConfig),
    /// A circle of radius R at rate ω, starting at angle 0.
    Circle(CircleConfig),
    /// A straight line at constant speed.
    Line(LineConfig),
    /// A lemniscate of Gerono: x = cx + A sin(ωt), y = cy + B sin(ωt) cos(ωt).
    Figure8(Figure8Config),
    /// A fixed target pose (regulation).
    Point(PointConfig),
}

impl Default for ReferenceConfig {
    fn default() -> Self {
        Self::Ellipse(EllipseConfig::default())
    }
}

impl ReferenceConfig {
    /// The `reference.kind` string of this reference.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::Ellipse(_) => "ellipse",
            Self::Circle(_) => "circle",
            Self::Line(_) => "line",
            Self::Figure8(_) => "figure8",
            Self::Point(_) => "point",
        }
    }
}

/// Ellipse reference (A20)–(A22).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EllipseConfig {
    /// Semi-axes [A, B] along world x and y [m].
    pub semi_axes: [f64; 2],
    /// Parameter rate ω [rad/s]; the seed uses 1.
    pub rate: f64,
    /// Centre [m].
    pub center: [f64; 2],
}

/// Circle reference, counter-clockwise from angle 0, optionally speeding up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleConfig {
    /// Radius [m].
    pub radius: f64,
    /// Angular rate about the centre at t = 0 [rad/s].
    pub rate: f64,
    /// Angular acceleration: the rate grows by this much per second [rad/s²].
    pub ramp: f64,
    /// Centre [m].
    pub center: [f64; 2],
}

/// Straight-line reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineConfig {
    /// Start point [m].
    pub start: [f64; 2],
    /// Direction of travel [rad].
    pub heading: f64,
    /// Speed [m/s].
    pub speed: f64,
}

/// Figure-eight reference (lemniscate of Gerono).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Figure8Config {
    /// Half width A and height scale B [m].
    pub size: [f64; 2],
    /// Parameter rate ω [rad/s].
    pub rate: f64,
    /// Centre [m].
    pub center: [f64; 2],
}

/// Fixed target pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointConfig {
    /// Target [x, y, θ] [m, m, rad].
    pub pose: [f64; 3],
}

/// The controller kinds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// GESO-based robust tracking (A31)–(A39).
    #[default]
    Geso,
    /// Computed-torque baseline (A41).
    ComputedTorque,
    /// Tunable-oscillator practical stabiliser with velocity and time scaling (B11)–(B36).
    Oscillator,
    /// Kanayama kinematic tracking law, velocity commands (A27)–(A29).
    Kanayama,
    /// Constant or piecewise-constant torques or velocities.
    OpenLoop,
    /// A PI per side on the measured slip ratio: ABS and traction control (N.3).
    SlipControl,
}

impl ControllerKind {
    /// The `controller.kind` string.
    pub fn name(self) -> &'static str {
        match self {
            Self::Geso => "geso",
            Self::ComputedTorque => "computed_torque",
            Self::Oscillator => "oscillator",
            Self::Kanayama => "kanayama",
            Self::OpenLoop => "open_loop",
            Self::SlipControl => "slip_control",
        }
    }

    /// Its name in a sentence: "the GESO", "computed torque".
    pub fn title(self) -> &'static str {
        match self {
            Self::Geso => "the GESO",
            Self::ComputedTorque => "computed torque",
            Self::Oscillator => "the tunable oscillator",
            Self::Kanayama => "Kanayama's law",
            Self::OpenLoop => "the open loop",
            Self::SlipControl => "the slip controller",
        }
    }
}

/// What an open-loop controller outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OpenLoopSignal {
    /// [τ_right, τ_left] [N m] (diff-drive).
    Torque,
    /// [v, ω] [m/s, rad/s].
    Velocity,
}

/// The plots a view may name, top to bottom as the window stacks them.
pub const VIEW_PLOTS: [&str; 9] = [
    "error",
    "x_icr",
    "disturbance",
    "torque",
    "gamma",
    "slip",
    "velocity",
    "kinematic",
    "friction_law",
];
/// The scene layers a view may name.
pub const VIEW_LAYERS: [&str; 3] = ["trail", "icr", "forces"];

/// What a scenario shows when it opens: unset, the window picks plots that suit the robot and
/// controller, and the trail and ICR layers.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewConfig {
    /// Plots, by name (see [`VIEW_PLOTS`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plots: Option<Vec<String>>,
    /// Scene layers that are on, by name (see [`VIEW_LAYERS`]); the others are off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layers: Option<Vec<String>>,
    /// Follow the robot from the start, with this much of the world across the scene [m];
    /// unset, the camera shows the whole scenario.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub follow_span: Option<f64>,
}

impl ViewConfig {
    /// True if it names nothing.
    pub fn is_default(&self) -> bool {
        self.plots.is_none() && self.layers.is_none() && self.follow_span.is_none()
    }
}

/// What the measurement a controller reads is built from (docs/model.md H.4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorKind {
    /// The exact pose and the true over-ground v, ω (the seed papers' set-up).
    #[default]
    Ideal,
    /// Encoders, a gyro and a pose fix with dead reckoning (H6)–(H10).
    Onboard,
}

impl SensorKind {
    /// The `sensors.kind` string.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ideal => "ideal",
            Self::Onboard => "onboard",
        }
    }
}

/// The robot's sensors (docs/model.md H.4); only `kind = "onboard"` reads the other fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsConfig {
    /// Exact truth or onboard sensors.
    pub kind: SensorKind,
    /// Encoder counts per wheel revolution; 0 = the exact angle (H6).
    pub encoder_cpr: f64,
    /// Gyro white noise σ_g per control sample [rad/s] (H7).
    pub gyro_noise: f64,
    /// Gyro bias random-walk density σ_b [rad/s/√s] (H7).
    pub gyro_bias_walk: f64,
    /// Pose-fix position noise σ_xy per axis [m] (H8).
    pub pose_noise_xy: f64,
    /// Pose-fix heading noise σ_θ [rad] (H8).
    pub pose_noise_theta: f64,
    /// Pose-fix rate f_loc [Hz]; 0 = a fix at every control sample (H8).
    pub pose_rate: f64,
    /// Pose-fix latency L [s] (H8), (H9).
    pub pose_latency: f64,
    /// Seed of the one generator that draws every noise sample.
    pub seed: f64,
}

/// One step of an open-loop schedule: from time `t` on, output `value`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleStep {
    /// Start of this step [s].
    pub t: f64,
    /// The output pair from `t` on.
    pub value: [f64; 2],
}

/// The controller and all gains. Unset gains take the defaults of the chosen kind; gains that the
/// kind does not use are kept (so that switching kinds keeps them) and reported by `check`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Which controller runs.
    pub kind: ControllerKind,
    /// Control rate f_c [Hz]; unset, one sample per step (H11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<f64>,
    /// Actuation latency L_a [s]: a command acts from its sample time + L_a (H11).
    pub latency: f64,
    /// Kinematic gains [k1, k2, k3] of (A29).
    pub k: [f64; 3],
    /// Velocity-loop poles Λ = diag(λ_v, λ_ω) [1/s] (A36).
    pub lambda: [f64; 2],
    /// Observer bandwidth ω_o [rad/s] (A34).
    pub omega_o: f64,
    /// The skid steer's nominal ICR offset x₀ ahead of its centre of mass [m], in the model of
    /// the GESO and computed torque (docs/model.md O.1).
    pub x_icr: f64,
    /// GESO: the kinematic level (I1)–(I3).
    pub kinematic_level: bool,
    /// GESO: bandwidth ω_k of the kinematic ESO [rad/s] (I2).
    pub omega_k: f64,
    /// GESO: the k3·d̂2 term of (I3).
    pub skid_compensation: bool,
    /// GESO: the traction rule (I4)–(I7).
    pub traction_rule: bool,
    /// GESO: rim slip that raises the traction flag [m/s] (I6).
    pub slip_detect: f64,
    /// GESO: time the flag stays up after [s] (I6).
    pub slip_hold: f64,
    /// GESO: decay rate of the estimates while the flag is up [1/s] (I7).
    pub estimate_decay: f64,
    /// GESO and slip control: bandwidth ω_v of the ground-speed observer on the pose fixes
    /// [rad/s] (I4).
    pub omega_v: f64,
    /// Slip control: target slip ratio per side [right, left], > 0 driving, < 0 braking (N.3).
    pub slip_target: [f64; 2],
    /// Slip control: proportional gain on the slip-ratio error [N m].
    pub slip_kp: f64,
    /// Slip control: integral gain on the slip-ratio error [N m/s].
    pub slip_ki: f64,
    /// Slip control: floor of the speed the measured slip ratio is divided by [m/s].
    pub slip_speed_floor: f64,
    /// GESO: window of the wheel rates for the rim slip [s]; 0 = one control period (I5).
    pub detect_window: f64,
    /// Oscillator: decay rate k1 of z* (B25) [1/s].
    pub k1: f64,
    /// Oscillator: decay rate k2 of z3 (B28) [1/s].
    pub k2: f64,
    /// Oscillator: disturbance bound ρ [m/s] (B28).
    pub rho: f64,
    /// Oscillator: Young's-inequality weight ε3 (B28).
    pub eps3: f64,
    /// Oscillator: initial amplitudes φ_i0 (B30).
    pub phi0: [f64; 2],
    /// Oscillator: amplitude decay rates α_i [1/s] (B30).
    pub alpha: [f64; 2],
    /// Oscillator: final amplitudes ε_i (B30).
    pub eps: [f64; 2],
    /// Oscillator: initial phase vector ξ(0) (B23); normalised to unit length.
    pub xi0: [f64; 2],
    /// Oscillator: velocity limit Γ on |v_x ω| [m/s²] (B34).
    pub gamma: f64,
    /// Oscillator: scale (v_x, ω) so that |v_x ω| ≤ Γ (B35).
    pub velocity_scaling: bool,
    /// Oscillator: run the oscillator in scaled time τ_s (B33), (B36).
    pub time_scaling: bool,
    /// Open loop: what the output pair means.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signal: Option<OpenLoopSignal>,
    /// Open loop: constant output pair (used before the first schedule step).
    pub value: [f64; 2],
    /// Open loop: piecewise-constant schedule, in increasing `t`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<Vec<ScheduleStep>>,
}

/// Injected skid/slip (A23)–(A25) and the S1 model error (docs/model.md A.6), diff-drive ideal plant only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceConfig {
    /// Inject the skid μ(t) and slips ζ_r(t), ζ_l(t) of (A24).
    pub enabled: bool,
    /// Length T_d of the window wd(t) (A23) [s].
    pub window: f64,
    /// Amplitude of the lateral skid μ(t) [m/s].
    pub skid_amplitude: f64,
    /// Frequency of μ(t) [Hz] (5π rad/s = 2.5 Hz).
    pub skid_frequency: f64,
    /// Amplitudes of ζ_r(t), ζ_l(t) [rad/s].
    pub slip_amplitude: [f64; 2],
    /// Frequencies of ζ_r(t), ζ_l(t) [Hz].
    pub slip_frequency: [f64; 2],
    /// Scenario S1: the true plant differs from the controllers' nominal model.
    pub model_error: bool,
    /// S1: true platform mass [kg].
    pub true_mc: f64,
    /// S1: true platform inertia [kg m²].
    pub true_ic: f64,
    /// S1: viscous wheel friction β [N m s/rad] (per side's spin on the skid steer).
    pub true_beta: f64,
    /// The skid steer's true mass under the model error [kg] (docs/model.md O).
    pub true_m: f64,
    /// The skid steer's true yaw inertia under the model error [kg m²].
    pub true_i: f64,
}

/// Initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialConfig {
    /// Pose [x, y, θ] of the reference point [m, m, rad].
    pub pose: [f64; 3],
    /// Forward speed [m/s].
    pub v: f64,
    /// Yaw rate [rad/s].
    pub omega: f64,
}

/// What the edits of a scenario have done: which keys the user set, and what kind switches put
/// aside (the rules are in [`super::switch`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Edits {
    /// The keys the user set, as vector or section keys (`controller.k`, `reference.rate`).
    pub user: std::collections::BTreeSet<String>,
    /// The file's keys that a switch put aside, to come back with kinds that read them.
    pub stash: toml::Table,
    /// The user's keys that the last switch dropped, each with why: for a warning.
    pub dropped: Vec<String>,
    /// The controller the file or built-in named, before any edit.
    pub written_controller: Option<ControllerKind>,
}
