//! The ground's friction map: a default μ or named surface with an optional time schedule, and
//! patches (docs/model.md D, "Terrain", and N1).

use crate::math;
use crate::scenario::{PatchConfig, Surface, TerrainConfig};

/// Friction coefficient and surface at any point and time.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    config: TerrainConfig,
}

impl Terrain {
    /// The terrain of a scenario's `[terrain]` section.
    pub fn new(config: &TerrainConfig) -> Self {
        Self {
            config: config.clone(),
        }
    }

    /// μ of the ground outside the patches at time `t`: the last schedule step with `t_i ≤ t`,
    /// or before the first `terrain.mu` (a named surface's μ_peak).
    pub fn base_mu(&self, t: f64) -> f64 {
        self.config
            .mu_schedule
            .iter()
            .rev()
            .find(|step| step.t <= t)
            .map_or_else(
                || {
                    self.config
                        .surface
                        .preset()
                        .map_or(self.config.mu, |s| s.mu_peak)
                },
                |step| step.mu,
            )
    }

    /// μ at world point `p` and time `t`: the last patch listed that contains `p`, else the ground
    /// (a named surface's μ_peak).
    pub fn mu_at(&self, p: [f64; 2], t: f64) -> f64 {
        self.surface_at(p, t).mu_peak
    }

    /// The surface at world point `p` and time `t` (N1): a patch's bare μ, a schedule step's
    /// from its time on, else the ground's named surface or bare `terrain.mu`.
    pub fn surface_at(&self, p: [f64; 2], t: f64) -> Surface {
        let c = &self.config;
        if let Some(patch) = c.patches.iter().rev().find(|patch| contains(patch, p)) {
            return c.bare_surface(patch.mu());
        }
        let scheduled = c.mu_schedule.first().is_some_and(|step| step.t <= t);
        c.surface_of(self.base_mu(t), !scheduled)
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
                    mu: 0.15,
                    min: [-3.0, 4.5],
                    max: [3.0, 7.5],
                },
                PatchConfig::Circle {
                    mu: 0.5,
                    center: [3.0, 6.0],
                    radius: 1.0,
                },
                PatchConfig::Polygon {
                    mu: 0.3,
                    points: vec![[10.0, 0.0], [12.0, 0.0], [11.0, 2.0]],
                },
            ],
            mu_schedule: vec![MuStep { t: 5.0, mu: 0.8 }],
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
}
