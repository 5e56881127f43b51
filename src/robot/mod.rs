//! Robot parameters and the nominal models derived from them.
//!
//! Both the plants and the controllers read these models: a plant builds its *true* model (which
//! may carry the S1 model error of docs/model.md A.6), a controller builds the *nominal* one from the same
//! scenario fields. The robot's sensors ([`Sensors`]) turn the plant's true motion into the
//! [`Measurement`] that a controller reads (docs/model.md H.4).

mod diff_drive;
mod io;
mod outline;
mod sensors;
mod skid_steer;

pub use diff_drive::DiffDriveModel;
pub use io::{Command, Measurement, TrueState};
pub use outline::Outline;
pub use sensors::Sensors;
pub use skid_steer::SkidSteerModel;
