//! What each kind of robot, plant, controller and reference is, said once.
//!
//! Everything that used to match on the robot × plant × controller matrix reads these
//! descriptions instead: validation, the parameter table, the UI's controls and the CLI. A new
//! controller kind gets its [`ControllerKind::info`] arm here (the compiler asks for it) and its
//! rows in [`super::params`].

use serde::{Deserialize, Serialize};

use super::schema::{ControllerKind, PlantKind, ReferenceConfig, RobotConfig, Scenario};

/// The robot kinds (`robot.kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotKind {
    /// Seed-000 differential-drive robot (docs/model.md A.1).
    DiffDrive,
    /// Seed-001 four-wheel skid-steering robot (docs/model.md B.2, D).
    SkidSteer,
}

impl RobotKind {
    /// The `robot.kind` string.
    pub fn name(self) -> &'static str {
        match self {
            Self::DiffDrive => "diff_drive",
            Self::SkidSteer => "skid_steer",
        }
    }
}

/// The reference kinds (`reference.kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// (A20) ellipse.
    Ellipse,
    /// Circle, optionally speeding up.
    Circle,
    /// Straight line at constant speed.
    Line,
    /// Lemniscate of Gerono.
    Figure8,
    /// A fixed target pose (regulation).
    Point,
}

impl ReferenceKind {
    /// Every reference kind, in the order menus list them.
    pub const ALL: [ReferenceKind; 5] = [
        Self::Ellipse,
        Self::Circle,
        Self::Line,
        Self::Figure8,
        Self::Point,
    ];

    /// The `reference.kind` string.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ellipse => "ellipse",
            Self::Circle => "circle",
            Self::Line => "line",
            Self::Figure8 => "figure8",
            Self::Point => "point",
        }
    }

    /// True for a fixed target (regulation) rather than a moving reference (tracking).
    pub fn is_regulation(self) -> bool {
        self == Self::Point
    }
}

/// The kinds of one scenario: enough to say which parameters apply to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Kinds {
    /// `robot.kind`.
    pub robot: RobotKind,
    /// `plant.kind`.
    pub plant: PlantKind,
    /// `controller.kind`.
    pub controller: ControllerKind,
    /// `reference.kind`.
    pub reference: ReferenceKind,
}

impl Kinds {
    /// The kinds of a typed scenario.
    pub fn of(s: &Scenario) -> Self {
        Self {
            robot: s.robot.kind(),
            plant: s.plant.kind,
            controller: s.controller.kind,
            reference: s.reference.kind(),
        }
    }

    /// What the plant of these kinds takes and models.
    pub fn plant_uses(&self) -> PlantUses {
        self.plant.uses(self.robot)
    }
}

/// What a command means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// Wheel or side torques [N m].
    Torque,
    /// Body velocities [v, ω].
    Velocity,
}

/// What a plant takes and what of the scenario it models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlantUses {
    /// The command it integrates.
    pub input: Signal,
    /// The other command it applies exactly, if any: the ideal skid-steer plant integrates
    /// torques too (docs/model.md O.4).
    pub also: Option<Signal>,
    /// A velocity servo (docs/model.md E) turns velocity commands into its torques.
    pub servo: bool,
    /// Ground friction: `terrain.mu`, `k_f`, `g` and `robot.mu_wheel`.
    pub friction: bool,
    /// Friction patches and the μ schedule.
    pub patches: bool,
    /// Walls and obstacles.
    pub obstacles: bool,
    /// Per-wheel contacts: wheel modes (locked, prescribed) and the caster load.
    pub wheel_contacts: bool,
    /// The injected skid and slip of docs/model.md A.6.
    pub injection: bool,
}

impl PlantUses {
    /// True if the plant applies `signal` itself (without a servo).
    pub fn takes(&self, signal: Signal) -> bool {
        self.input == signal || self.also == Some(signal)
    }
}

impl PlantKind {
    /// What this plant does for `robot`.
    pub fn uses(self, robot: RobotKind) -> PlantUses {
        match (self, robot) {
            // docs/model.md A.4: torques in, the seed's injected skid/slip, no ground model; or
            // velocities applied exactly (B.9).
            (Self::Ideal, RobotKind::DiffDrive) => PlantUses {
                input: Signal::Torque,
                also: Some(Signal::Velocity),
                servo: false,
                friction: false,
                patches: false,
                obstacles: false,
                wheel_contacts: false,
                injection: true,
            },
            // docs/model.md B.2: perfect velocity tracking on uniform ground with lateral friction;
            // or side torques through the dynamics (B3) of docs/model.md O.4.
            (Self::Ideal, RobotKind::SkidSteer) => PlantUses {
                input: Signal::Velocity,
                also: Some(Signal::Torque),
                servo: false,
                friction: true,
                patches: false,
                obstacles: false,
                wheel_contacts: false,
                injection: false,
            },
            // docs/model.md D: a rigid body with per-wheel Coulomb friction.
            (Self::Rapier, _) => PlantUses {
                input: Signal::Torque,
                also: None,
                servo: true,
                friction: true,
                patches: true,
                obstacles: true,
                wheel_contacts: true,
                injection: false,
            },
        }
    }
}

/// What a controller kind outputs and what it needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControllerInfo {
    /// The command it produces; `None` for the open loop, which produces either.
    pub output: Option<Signal>,
    /// The robots it is written for.
    pub robots: &'static [RobotKind],
    /// It needs a fixed target (`Some(true)`), a moving reference (`Some(false)`), or either.
    pub regulation: Option<bool>,
    /// It needs wheels on the ground (a plant with per-wheel contacts).
    pub wheel_contacts: bool,
}

impl ControllerKind {
    /// Every controller kind, in the order menus list them.
    pub const ALL: [ControllerKind; 6] = [
        Self::Geso,
        Self::ComputedTorque,
        Self::Oscillator,
        Self::Kanayama,
        Self::OpenLoop,
        Self::SlipControl,
    ];

    /// What this controller is.
    pub fn info(self) -> ControllerInfo {
        use RobotKind::*;
        match self {
            // docs/model.md A.8 on the diff drive, O on the skid steer.
            Self::Geso | Self::ComputedTorque => ControllerInfo {
                output: Some(Signal::Torque),
                robots: &[DiffDrive, SkidSteer],
                regulation: Some(false),
                wheel_contacts: false,
            },
            Self::Kanayama => ControllerInfo {
                output: Some(Signal::Velocity),
                robots: &[DiffDrive, SkidSteer],
                regulation: Some(false),
                wheel_contacts: false,
            },
            // docs/model.md B on the skid steer, B.9 on the diff drive.
            Self::Oscillator => ControllerInfo {
                output: Some(Signal::Velocity),
                robots: &[DiffDrive, SkidSteer],
                regulation: Some(true),
                wheel_contacts: false,
            },
            Self::OpenLoop => ControllerInfo {
                output: None,
                robots: &[DiffDrive, SkidSteer],
                regulation: None,
                wheel_contacts: false,
            },
            // docs/model.md N.3: it holds a slip, not a path; it needs wheels on the ground.
            Self::SlipControl => ControllerInfo {
                output: Some(Signal::Torque),
                robots: &[DiffDrive, SkidSteer],
                regulation: None,
                wheel_contacts: true,
            },
        }
    }

    /// True if this controller can drive `robot` on `plant`: the robot is one it is written
    /// for, and the plant takes its output directly or through the velocity servo.
    pub fn fits(self, robot: RobotKind, plant: PlantKind) -> bool {
        let info = self.info();
        let uses = plant.uses(robot);
        info.robots.contains(&robot)
            && (!info.wheel_contacts || uses.wheel_contacts)
            && match info.output {
                None => true,
                Some(out) => uses.takes(out) || (out == Signal::Velocity && uses.servo),
            }
    }
}

/// The names `section.kind` takes, for messages.
pub fn kind_names(section: &str) -> &'static [&'static str] {
    match section {
        "robot" => &["diff_drive", "skid_steer"],
        "plant" => &["ideal", "rapier"],
        "controller" => &[
            "geso",
            "computed_torque",
            "oscillator",
            "kanayama",
            "open_loop",
            "slip_control",
        ],
        "reference" => &["ellipse", "circle", "line", "figure8", "point"],
        "sensors" => &["ideal", "onboard"],
        _ => &[],
    }
}

/// The controllers that `robot` accepts on `plant`.
pub fn controllers_for(robot: RobotKind, plant: PlantKind) -> Vec<ControllerKind> {
    ControllerKind::ALL
        .into_iter()
        .filter(|k| k.fits(robot, plant))
        .collect()
}

impl RobotConfig {
    /// The kind of this robot.
    pub fn kind(&self) -> RobotKind {
        match self {
            Self::DiffDrive(_) => RobotKind::DiffDrive,
            Self::SkidSteer(_) => RobotKind::SkidSteer,
        }
    }
}

impl ReferenceConfig {
    /// The kind of this reference.
    pub fn kind(&self) -> ReferenceKind {
        match self {
            Self::Ellipse(_) => ReferenceKind::Ellipse,
            Self::Circle(_) => ReferenceKind::Circle,
            Self::Line(_) => ReferenceKind::Line,
            Self::Figure8(_) => ReferenceKind::Figure8,
            Self::Point(_) => ReferenceKind::Point,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_controller_fits_every_robot_on_every_plant_that_has_what_it_needs() {
        // The ideal plants apply velocities exactly (docs/model.md B.2, B.9) and rapier turns
        // them into torques through its servo; the GESO and computed torque run on both robots'
        // models (A.8, O). Slip control needs wheels on the ground (N.3): rapier's.
        for robot in [RobotKind::DiffDrive, RobotKind::SkidSteer] {
            assert_eq!(
                controllers_for(robot, PlantKind::Rapier),
                ControllerKind::ALL,
                "{robot:?}"
            );
            let ideal = controllers_for(robot, PlantKind::Ideal);
            assert_eq!(ideal.len(), ControllerKind::ALL.len() - 1, "{robot:?}");
            assert!(!ideal.contains(&ControllerKind::SlipControl));
        }
    }
}
