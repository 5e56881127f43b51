//! The `Default` of each scenario section, from the parameter table: the schema's types
//! ([`super::schema`]) know nothing of the table, and the table ([`super::params`]) fills them.

use super::schema::{
    CircleConfig, ControllerConfig, DiffDriveConfig, DisturbanceConfig, EllipseConfig,
    Figure8Config, InitialConfig, LineConfig, PointConfig, SensorsConfig, ServoConfig,
    SkidSteerConfig, TerrainConfig, WheelsConfig,
};

/// Implements `Default` from the parameter table: the defaults of a section for the kinds that
/// `text` names.
macro_rules! defaults_from_table {
    ($($ty:ty => $text:literal, $section:literal;)*) => {$(
        impl Default for $ty {
            fn default() -> Self {
                super::params::section_default($text, $section)
            }
        }
    )*};
}

defaults_from_table! {
    DiffDriveConfig => "", "robot";
    SkidSteerConfig => "robot.kind = 'skid_steer'", "robot";
    TerrainConfig => "plant.kind = 'rapier'", "terrain";
    WheelsConfig => "", "wheels";
    ServoConfig => "", "servo";
    EllipseConfig => "", "reference";
    CircleConfig => "reference.kind = 'circle'", "reference";
    LineConfig => "reference.kind = 'line'", "reference";
    Figure8Config => "reference.kind = 'figure8'", "reference";
    PointConfig => "reference.kind = 'point'", "reference";
    ControllerConfig => "", "controller";
    SensorsConfig => "", "sensors";
    DisturbanceConfig => "", "disturbance";
    InitialConfig => "", "initial";
}
