//! The 2D camera: world metres (y up) to physical pixels (y down), with pan, zoom about a
//! point and fit-to-bounds.

use glam::DVec2;

/// A rectangle of the target in physical pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    /// Left edge [px].
    pub x: f64,
    /// Top edge [px].
    pub y: f64,
    /// Width [px].
    pub width: f64,
    /// Height [px].
    pub height: f64,
}

impl Viewport {
    /// The centre [px].
    pub fn center(&self) -> DVec2 {
        DVec2::new(self.x + self.width / 2.0, self.y + self.height / 2.0)
    }
}

/// Looks at `center` [m] with `scale` pixels per metre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// World point at the viewport's centre [m].
    pub center: DVec2,
    /// Zoom [px/m].
    pub scale: f64,
}

/// Zoom limits [px/m]: from a 100 km view to a millimetre view.
pub const SCALE_RANGE: (f64, f64) = (0.01, 100_000.0);

impl Default for Camera {
    fn default() -> Self {
        Self {
            center: DVec2::ZERO,
            scale: 40.0,
        }
    }
}

impl Camera {
    /// World [m] → screen [px].
    pub fn to_screen(&self, p: [f64; 2], view: &Viewport) -> DVec2 {
        let c = view.center();
        DVec2::new(
            c.x + (p[0] - self.center.x) * self.scale,
            c.y - (p[1] - self.center.y) * self.scale,
        )
    }

    /// Screen [px] → world [m].
    pub fn to_world(&self, p: DVec2, view: &Viewport) -> DVec2 {
        let c = view.center();
        DVec2::new(
            self.center.x + (p.x - c.x) / self.scale,
            self.center.y - (p.y - c.y) / self.scale,
        )
    }

    /// Moves the view by a drag of `delta` pixels.
    pub fn pan(&mut self, delta: DVec2) {
        self.center += DVec2::new(-delta.x, delta.y) / self.scale;
    }

    /// Zooms by `factor`, keeping the world point under `cursor` where it is.
    pub fn zoom_about(&mut self, factor: f64, cursor: DVec2, view: &Viewport) {
        if !factor.is_finite() || factor <= 0.0 {
            return;
        }
        let anchor = self.to_world(cursor, view);
        self.scale = (self.scale * factor).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
        let moved = self.to_world(cursor, view);
        self.center += anchor - moved;
    }

    /// Shows the box [min, max] [m] whole, with `margin` pixels to spare on every side.
    pub fn fit(&mut self, min: DVec2, max: DVec2, view: &Viewport, margin: f64) {
        let size = (max - min).max(DVec2::splat(1e-3));
        let usable = DVec2::new(
            (view.width - 2.0 * margin).max(1.0),
            (view.height - 2.0 * margin).max(1.0),
        );
        self.center = (min + max) / 2.0;
        self.scale = (usable.x / size.x)
            .min(usable.y / size.y)
            .clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VIEW: Viewport = Viewport {
        x: 100.0,
        y: 50.0,
        width: 800.0,
        height: 600.0,
    };

    #[test]
    fn screen_and_world_round_trip_with_y_up() {
        let cam = Camera {
            center: DVec2::new(2.0, -1.0),
            scale: 50.0,
        };
        let s = cam.to_screen([3.0, 0.0], &VIEW);
        assert_eq!(
            s,
            DVec2::new(500.0 + 50.0, 350.0 - 50.0),
            "1 m right and up"
        );
        let back = cam.to_world(s, &VIEW);
        assert!((back - DVec2::new(3.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor() {
        let mut cam = Camera::default();
        let cursor = DVec2::new(700.0, 120.0);
        let before = cam.to_world(cursor, &VIEW);
        cam.zoom_about(2.5, cursor, &VIEW);
        assert_eq!(cam.scale, 100.0);
        assert!((cam.to_world(cursor, &VIEW) - before).length() < 1e-12);
        cam.zoom_about(f64::NAN, cursor, &VIEW);
        assert_eq!(cam.scale, 100.0, "a NaN zoom is ignored");
    }

    #[test]
    fn fit_shows_the_whole_box() {
        let mut cam = Camera::default();
        let (min, max) = (DVec2::new(-10.0, -6.0), DVec2::new(10.0, 6.0));
        cam.fit(min, max, &VIEW, 20.0);
        for corner in [min, max, DVec2::new(min.x, max.y), DVec2::new(max.x, min.y)] {
            let s = cam.to_screen(corner.to_array(), &VIEW);
            assert!(
                s.x >= VIEW.x + 19.9 && s.x <= VIEW.x + VIEW.width - 19.9,
                "{s}"
            );
            assert!(
                s.y >= VIEW.y + 19.9 && s.y <= VIEW.y + VIEW.height - 19.9,
                "{s}"
            );
        }
        // The limiting axis is filled: 760 px for 20 m.
        assert!((cam.scale - 38.0).abs() < 1e-12);
    }
}
