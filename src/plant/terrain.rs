//! The ground's friction map: a default μ or named surface with an optional time schedule, and
//! patches (docs/model.md D, "Terrain", and N1).

use crate::math;
use crate::scenario::{PatchConfig, Surface, TerrainConfig};

/// Friction coefficient and surface at any point and time.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    /// Shared: a copy of the plant shares its terrain until an edit brings another.
    config: std::sync::Arc<TerrainConfig>,
}

impl Terrain {
    /// The terrain of a scenario's `[terrain]` section.
    pub fn new(config: &TerrainConfig) -> Self {
        Self {
            config: std::sync::Arc::new(config.clone()),
        }
    }

    /// The surface of the ground outside the patches at time `t`: the last schedule step with
    /// `t_i ≤ t`, or before the first `terrain.surface` or the bare `terrain.mu`.
    pub fn base_surface(&self, t: f64) -> Surface {
        let c = &self.config;
        c.mu_schedule
            .iter()
            .rev()
            .find(|step| step.t <= t)
            .map_or_else(
                || c.ground_surface(),
                |step| c.place_surface(step.mu, step.surface.as_deref()),
            )
    }

    /// μ of the ground outside the patches at time `t` (a surface's μ_peak).
    pub fn base_mu(&self, t: f64) -> f64 {
        self.base_surface(t).mu_peak
    }

    /// μ at world point `p` and time `t`: the last patch listed that contains `p`, else the ground
    /// (a surface's μ_peak).
    pub fn mu_at(&self, p: [f64; 2], t: f64) -> f64 {
        self.surface_at(p, t).mu_peak
    }

    /// The surface at world point `p` and time `t` (N1): the last patch listed that contains
    /// `p`, else the ground's at `t`.
    pub fn surface_at(&self, p: [f64; 2], t: f64) -> Surface {
        let c = &self.config;
        match c.patches.iter().rev().find(|patch| contains(patch, p)) {
            Some(patch) => c.patch_surface(patch),
            None => self.base_surface(t),
        }
    }
}

/// True if the point `p` lies inside the patch (edges count as inside).
pub fn contains(patch: &PatchConfig, p: [f64; 2]) -> bool {
    match patch {
        PatchConfig::Rect { min, max, .. } => {
            p[0] >= min[0] && p[0] <= max[0] && p[1] >= min[1] && p[1] <= max[1]
        }
        PatchConfig::Circle { center, radius, .. } => {
            math::hypot(p[0] - center[0], p[1] - center[1]) <= *radius
        }
        PatchConfig::Polygon { points, .. } => polygon_contains(points, p),
    }
}

/// Even-odd rule point-in-polygon test.
fn polygon_contains(points: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    let mut j = points.len().wrapping_sub(1);
    for (i, a) in points.iter().enumerate() {
        let b = points[j];
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::MuStep;

    fn terrain() -> Terrain {
        Terrain::new(&TerrainConfig {
            mu: 1.0,
            patches: vec![
                PatchConfig::Rect {
                    mu: Some(0.15),
                    surface: None,
                    min: [-3.0, 4.5],
                    max: [3.0, 7.5],
                },
                PatchConfig::Circle {
                    mu: Some(0.5),
                    surface: None,
                    center: [3.0, 6.0],
                    radius: 1.0,
                },
                PatchConfig::Polygon {
                    mu: Some(0.3),
                    surface: None,
                    points: vec![[10.0, 0.0], [12.0, 0.0], [11.0, 2.0]],
                },
            ],
            mu_schedule: vec![MuStep {
                t: 5.0,
                mu: Some(0.8),
                surface: None,
            }],
            ..Default::default()
        })
    }

    #[test]
    fn the_last_patch_listed_wins() {
        let t = terrain();
        assert_eq!(t.mu_at([0.0, 6.0], 0.0), 0.15);
        assert_eq!(
            t.mu_at([2.5, 6.0], 0.0),
            0.5,
            "inside both: the circle is listed later"
        );
        assert_eq!(t.mu_at([11.0, 1.0], 0.0), 0.3);
        assert_eq!(t.mu_at([11.0, 2.5], 0.0), 1.0, "outside the triangle");
        assert_eq!(t.mu_at([0.0, 0.0], 0.0), 1.0);
    }

    #[test]
    fn the_schedule_changes_the_ground_only() {
        let t = terrain();
        assert_eq!(t.mu_at([0.0, 0.0], 4.999), 1.0);
        assert_eq!(t.mu_at([0.0, 0.0], 5.0), 0.8);
        assert_eq!(t.mu_at([0.0, 6.0], 6.0), 0.15, "patches keep their μ");
    }

    #[test]
    fn patches_and_steps_may_name_a_surface_a_preset_or_the_users() {
        let mine = Surface {
            stiffness: 8.0,
            mu_peak: 0.3,
            peak_slip: 0.2,
            mu_slide: 0.25,
        };
        let mut config = TerrainConfig {
            mu: 1.0,
            surfaces: [("gravel".to_string(), mine)].into(),
            ..Default::default()
        };
        config.patches.push(PatchConfig::Circle {
            mu: None,
            surface: Some("snow".to_string()),
            center: [0.0, 5.0],
            radius: 1.0,
        });
        config.mu_schedule.push(MuStep {
            t: 2.0,
            mu: None,
            surface: Some("gravel".to_string()),
        });
        let t = Terrain::new(&config);
        let snow = crate::scenario::SurfaceName::Snow.preset().unwrap();
        assert_eq!(t.surface_at([0.0, 5.0], 0.0), snow);
        assert_eq!(t.surface_at([0.0, 0.0], 1.0), config.bare_surface(1.0));
        assert_eq!(t.surface_at([0.0, 0.0], 2.0), mine);
        assert_eq!(t.mu_at([0.0, 0.0], 3.0), 0.3);
        assert_eq!(
            t.surface_at([0.0, 5.0], 3.0),
            snow,
            "the patch outlasts the step"
        );
    }
}
