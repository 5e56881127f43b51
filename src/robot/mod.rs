//! Robot parameters and the nominal models derived from them.
//!
//! Both the plants and the controllers read these models: a plant builds its *true* model (which
//! may carry the S1 model error of SPEC A.6), a controller builds the *nominal* one from the same
//! scenario fields. Nothing here integrates anything.

mod diff_drive;
mod io;
mod outline;
mod skid_steer;

pub use diff_drive::DiffDriveModel;
pub use io::{Command, Measurement};
pub use outline::Outline;
pub use skid_steer::SkidSteerModel;
