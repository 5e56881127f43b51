//! The application: a [`Session`] (simulation, history, playback, camera) and the frame that
//! the window and the offscreen renderer draw from it.

mod frame;
mod session;
mod shot;
mod track;
mod window;

pub use frame::{Frame, FrameBuilder, VARIANT_COLOR};
pub use session::{
    MAX_STEPS_PER_FRAME, RecordedEdit, SPEED_FACTORS, Session, SessionRecord, Speed, Status,
    Variant,
};
pub use shot::Shooter;
pub use window::{WindowError, open};
