//! skidpad: a simulator for wheeled mobile robots that skid and slip.
//!
//! A [`scenario::Scenario`] (TOML) becomes a deterministic fixed-step [`sim::Sim`]: a
//! [`plant`] integrates the robot, a [`control`] law drives it, and every step yields one
//! telemetry [`sim::Row`] (docs/model.md F). Equation numbers in comments, such as (A39), refer to
//! `docs/model.md`.

pub mod app;
pub mod control;
pub mod math;
pub mod plant;
pub mod render;
pub mod robot;
pub mod scenario;
pub mod sim;
pub mod sweep;
pub mod tune;
pub mod ui;
