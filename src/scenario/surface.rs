//! Surfaces of the peak law (docs/model.md N): four numbers a user reads off a μ–slip plot, the
//! named presets fitted to Burckhardt's published curves, and the curve they give.

use serde::{Deserialize, Serialize};

use crate::math;

/// One contact's surface (N1): its slip stiffness, peak and sliding coefficients, and the slip at
/// which the fall starts. A user's own surface in `terrain.surfaces.NAME` is one of these.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    /// Slip stiffness C: force per unit load per unit slip at zero slip [1/rad].
    #[serde(rename = "slip_stiffness")]
    pub stiffness: f64,
    /// Peak friction coefficient μ_peak.
    pub mu_peak: f64,
    /// Slip σ_peak from which the force may fall.
    pub peak_slip: f64,
    /// Sliding friction coefficient μ_slide ≤ μ_peak, reached at |σ| = 1.
    pub mu_slide: f64,
}

/// The named surfaces of docs/model.md N.2: `terrain.surface` takes one.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceName {
    /// No surface: the ground is the bare `terrain.mu` (N1).
    #[default]
    None,
    /// Dry asphalt.
    DryAsphalt,
    /// Wet asphalt.
    WetAsphalt,
    /// Cobblestone, dry.
    Cobblestone,
    /// Packed snow.
    Snow,
    /// Ice: Burckhardt's fit has no fall, so this one is a slip-law surface.
    Ice,
}

impl SurfaceName {
    /// Every name, `none` first, as the parameter table lists them.
    pub const NAMES: &'static [&'static str] = &[
        "none",
        "dry_asphalt",
        "wet_asphalt",
        "cobblestone",
        "snow",
        "ice",
    ];

    /// The preset of table N.2, or `None` for the bare μ. The rounded numbers are the definition.
    pub fn preset(self) -> Option<Surface> {
        let s = |stiffness, mu_peak, peak_slip, mu_slide| Surface {
            stiffness,
            mu_peak,
            peak_slip,
            mu_slide,
        };
        match self {
            Self::None => None,
            Self::DryAsphalt => Some(s(22.9, 1.170, 0.1700, 0.7600)),
            Self::WetAsphalt => Some(s(21.6, 0.8039, 0.1307, 0.5100)),
            Self::Cobblestone => Some(s(7.50, 0.9986, 0.3995, 0.6979)),
            Self::Snow => Some(s(13.0, 0.1857, 0.06053, 0.1300)),
            // c3 = 0: no peak, so the onset is past every slip.
            Self::Ice => Some(s(11.0, 0.05, 1.0, 0.05)),
        }
    }

    /// The name a scenario file uses.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The preset a scenario file names, or `None` for `"none"` and for a name that N.2 lacks.
    pub fn preset_named(name: &str) -> Option<Surface> {
        Self::presets()
            .find(|(n, _)| n.name() == name)
            .map(|(_, s)| s)
    }

    /// Every named surface with its preset.
    pub fn presets() -> impl Iterator<Item = (Self, Surface)> {
        [
            Self::DryAsphalt,
            Self::WetAsphalt,
            Self::Cobblestone,
            Self::Snow,
            Self::Ice,
        ]
        .into_iter()
        .filter_map(|n| n.preset().map(|s| (n, s)))
    }
}

impl Default for Surface {
    fn default() -> Self {
        Self::NONE
    }
}

impl Surface {
    /// No friction at all: a caster's contact, whose law reads no surface.
    pub const NONE: Self = Self {
        stiffness: 1.0,
        mu_peak: 0.0,
        peak_slip: 1.0,
        mu_slide: 0.0,
    };

    /// The surface under a wheel whose friction factor (D2) is `factor`: both coefficients
    /// scaled (N1).
    pub fn scaled(self, factor: f64) -> Self {
        Self {
            mu_peak: factor * self.mu_peak,
            mu_slide: factor * self.mu_slide,
            ..self
        }
    }

    /// The onset x_p = max(σ_peak, 3 μ_peak / C) of the fall (N2): past it tanh has risen to
    /// 0.995 of the peak.
    pub fn onset(&self) -> f64 {
        self.peak_slip.max(3.0 * self.mu_peak / self.stiffness)
    }

    /// The envelope M(x) of (N2) at slip x = |σ| ≥ 0: μ_peak up to x_p, a cubic fall to μ_slide
    /// at x = 1, μ_slide beyond. C¹ and non-increasing.
    pub fn envelope(&self, x: f64) -> f64 {
        let x_p = self.onset();
        if self.mu_slide >= self.mu_peak || x_p >= 1.0 || x <= x_p {
            return self.mu_peak;
        }
        if x >= 1.0 {
            return self.mu_slide;
        }
        let u = (x - x_p) / (1.0 - x_p);
        self.mu_slide + (self.mu_peak - self.mu_slide) * (1.0 - 3.0 * u * u + 2.0 * u * u * u)
    }

    /// Its four numbers and the onset, as `skidpad keys` and `check` list them.
    pub fn describe(&self) -> String {
        if self.mu_slide >= self.mu_peak || self.onset() >= 1.0 {
            return format!(
                "C = {} 1/rad, μ = {}, no fall: a slip-law surface",
                self.stiffness, self.mu_peak
            );
        }
        format!(
            "C = {} 1/rad, μ_peak = {}, σ_peak = {}, μ_slide = {}, onset x_p = {:.4}",
            self.stiffness,
            self.mu_peak,
            self.peak_slip,
            self.mu_slide,
            self.onset()
        )
    }

    /// The steady force per unit load μ(x) = M(x) tanh(C x / M(x)) of (N3).
    pub fn curve(&self, x: f64) -> f64 {
        let m = self.envelope(x);
        if m <= 0.0 {
            return 0.0;
        }
        m * math::tanh(self.stiffness * x / m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest value of (N3) and where it lies, on a fine grid.
    fn maximum(s: &Surface) -> (f64, f64) {
        (1..=200_000)
            .map(|i| {
                let x = f64::from(i) * 1e-5;
                (x, s.curve(x))
            })
            .fold((0.0, 0.0), |best, p| if p.1 > best.1 { p } else { best })
    }

    #[test]
    fn each_preset_gives_the_tabulated_maximum_and_slides_at_mu_slide() {
        // Table N.2: where the maximum of (N3) lies and its value, to the table's digits.
        let expected = [
            (SurfaceName::DryAsphalt, 0.187, 1.168),
            (SurfaceName::WetAsphalt, 0.146, 0.8030),
            (SurfaceName::Cobblestone, 0.412, 0.9941),
            (SurfaceName::Snow, 0.069, 0.1857),
        ];
        for (name, at, value) in expected {
            let s = name.preset().unwrap();
            let (x, m) = maximum(&s);
            assert!((x - at).abs() < 1.5e-3, "{name:?}: max at {x}");
            assert!((m - value).abs() < 5e-4 * value, "{name:?}: max {m}");
            // μ(1) = μ(2) = μ_slide: a locked, spinning or reversed wheel slides (N3).
            for x in [1.0, 2.0] {
                assert!((s.curve(x) - s.mu_slide).abs() < 1e-8, "{name:?} at {x}");
            }
        }
        let ice = SurfaceName::Ice.preset().unwrap();
        assert!((ice.curve(1.0) - 0.05).abs() < 1e-12 && ice.envelope(0.5) == 0.05);
    }

    #[test]
    fn the_envelope_falls_smoothly_and_no_faster_than_its_bound() {
        for (name, s) in SurfaceName::presets() {
            let x_p = s.onset();
            let bound = 1.5 * (s.mu_peak - s.mu_slide) / (1.0 - x_p).max(1e-12);
            let h = 1e-6;
            let mut last = s.envelope(0.0);
            for i in 1..=3000 {
                let x = f64::from(i) * 1e-3;
                let m = s.envelope(x);
                assert!(m <= last + 1e-15, "{name:?} rises at {x}");
                let slope = (s.envelope(x + h) - s.envelope(x - h)) / (2.0 * h);
                assert!(
                    slope.abs() <= bound * (1.0 + 1e-6),
                    "{name:?}: M' = {slope} at {x}"
                );
                last = m;
            }
        }
    }

    #[test]
    fn below_the_onset_the_curve_is_the_slip_law() {
        let s = SurfaceName::WetAsphalt.preset().unwrap();
        for i in 0..=100 {
            let x = s.onset() * f64::from(i) / 100.0;
            assert_eq!(
                s.curve(x),
                s.mu_peak * math::tanh(s.stiffness * x / s.mu_peak)
            );
        }
    }
}
