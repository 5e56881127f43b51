//! The colours shared by the scene, the plots and the legends: Okabe–Ito for series (safe for
//! colour-blind viewers), a μ ramp from ice to asphalt, and a slip ramp from grey to red.

use egui::Color32;

/// Okabe–Ito orange: the trail and the robot's measured quantities.
pub const ORANGE: Color32 = Color32::from_rgb(0xE6, 0x9F, 0x00);
/// Okabe–Ito sky blue.
pub const SKY: Color32 = Color32::from_rgb(0x56, 0xB4, 0xE9);
/// The second robot of a comparison, in the scene and in the plots.
pub const VARIANT: Color32 = SKY;
/// Okabe–Ito bluish green: friction forces, estimates.
pub const GREEN: Color32 = Color32::from_rgb(0x00, 0x9E, 0x73);
/// Okabe–Ito blue: the reference.
pub const BLUE: Color32 = Color32::from_rgb(0x00, 0x72, 0xB2);
/// Okabe–Ito vermillion: targets, limits, warnings.
pub const VERMILLION: Color32 = Color32::from_rgb(0xD5, 0x5E, 0x00);
/// Okabe–Ito reddish purple: the ICR.
pub const PURPLE: Color32 = Color32::from_rgb(0xCC, 0x79, 0xA7);
/// Okabe–Ito yellow.
pub const YELLOW: Color32 = Color32::from_rgb(0xF0, 0xE4, 0x42);
/// Near-black for the chassis and text.
pub const INK: Color32 = Color32::from_rgb(0x2B, 0x2D, 0x33);
/// Grid lines.
pub const GRID: Color32 = Color32::from_rgb(0xD4, 0xD7, 0xDD);
/// Walls and obstacles.
pub const OBSTACLE: Color32 = Color32::from_rgb(0x4A, 0x4E, 0x57);

/// Series colours in order, for plots with several lines.
pub const SERIES: [Color32; 6] = [ORANGE, BLUE, GREEN, VERMILLION, PURPLE, SKY];

/// The μ range of the colour ramp.
pub const MU_RANGE: (f64, f64) = (0.0, 1.5);

fn mix(a: Color32, b: Color32, t: f64) -> Color32 {
    let t = t.clamp(0.0, 1.0) as f32;
    let lerp = |x: u8, y: u8| (f32::from(x) + (f32::from(y) - f32::from(x)) * t).round() as u8;
    Color32::from_rgb(lerp(a.r(), b.r()), lerp(a.g(), b.g()), lerp(a.b(), b.b()))
}

/// Ground colour for friction μ: pale ice blue at 0 to asphalt grey at 1.5.
pub fn mu_color(mu: f64) -> Color32 {
    let ice = Color32::from_rgb(0xD9, 0xEE, 0xFF);
    let wet = Color32::from_rgb(0xB5, 0xC9, 0xDA);
    let asphalt = Color32::from_rgb(0x9A, 0x9E, 0xA6);
    let t = (mu - MU_RANGE.0) / (MU_RANGE.1 - MU_RANGE.0);
    if t < 0.4 {
        mix(ice, wet, t / 0.4)
    } else {
        mix(wet, asphalt, (t - 0.4) / 0.6)
    }
}

/// Slip rate at which a wheel is drawn fully red [rad/s].
pub const SLIP_FULL: f64 = 5.0;

/// Wheel colour for slip rate ζ: grey while rolling, orange, then red at |ζ| ≥ 5 rad/s.
pub fn slip_color(slip: f64) -> Color32 {
    let t = if slip.is_finite() {
        (slip.abs() / SLIP_FULL).min(1.0)
    } else {
        1.0
    };
    let rolling = Color32::from_rgb(0x55, 0x58, 0x60);
    let red = Color32::from_rgb(0xD0, 0x21, 0x1C);
    if t < 0.5 {
        mix(rolling, ORANGE, t / 0.5)
    } else {
        mix(ORANGE, red, (t - 0.5) / 0.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_are_monotone_and_saturate() {
        assert_eq!(mu_color(-1.0), mu_color(0.0));
        assert_eq!(mu_color(9.0), mu_color(1.5));
        assert!(
            mu_color(0.0).r() > mu_color(1.5).r(),
            "ice is lighter than asphalt"
        );
        assert_eq!(
            slip_color(f64::NAN),
            slip_color(100.0),
            "NaN draws as full slip"
        );
        assert_eq!(slip_color(-0.0), slip_color(0.0));
    }
}
