//! The chassis outline of each robot, for collisions and drawing.

use crate::scenario::RobotConfig;

/// A rectangle in the body frame: centre relative to the reference point and half extents [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outline {
    /// Centre relative to the reference point [m].
    pub center: [f64; 2],
    /// Half length and half width [m].
    pub half: [f64; 2],
}

impl Outline {
    /// The chassis of `robot`: the diff-drive platform reaches from its centre of mass region
    /// behind P0 to one wheel radius ahead of it; the skid-steer body spans both axles.
    pub fn of(robot: &RobotConfig) -> Self {
        match robot {
            RobotConfig::DiffDrive(r) => {
                let length = r.d + 2.0 * r.r;
                Self {
                    center: [r.r - length / 2.0, 0.0],
                    half: [length / 2.0, r.b * 0.8],
                }
            }
            RobotConfig::SkidSteer(r) => Self {
                center: [(r.b - r.a) / 2.0, 0.0],
                half: [(r.a + r.b) / 2.0 + r.r, r.c],
            },
        }
    }

    /// Its corners, counter-clockwise, in the body frame.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let ([cx, cy], [hx, hy]) = (self.center, self.half);
        [
            [cx - hx, cy - hy],
            [cx + hx, cy - hy],
            [cx + hx, cy + hy],
            [cx - hx, cy + hy],
        ]
    }
}
