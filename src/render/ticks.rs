//! Tick marks for the plots: labelled steps of 1, 2, 2.5 or 5 × 10ⁿ chosen for the axis length in
//! pixels, with unlabelled minor marks between, and labels with as many decimals as the step
//! needs. egui_plot's default spacer steps by powers of ten, which left one label on a 10 s time
//! axis.

use egui_plot::{GridInput, GridMark, Plot};

/// Pixels the grid spacer's `base_step_size` stands for (egui_plot's minimum grid spacing).
const BASE_STEP_PX: f64 = 8.0;

/// Spacing that labelled ticks aim for, and below which a tick is not labelled [px].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spacing {
    /// Labelled ticks are at least this far apart on a long axis.
    pub target: f64,
    /// On a short axis they come closer, down to this, so that it still has about `labels`.
    pub least: f64,
    /// The number of labels a short axis aims for.
    pub labels: f64,
    /// A tick closer than this to its neighbour carries no label (egui_plot's `label_spacing`).
    pub hide_below: f32,
}

/// Time axes: labels are wide.
pub const X: Spacing = Spacing {
    target: 48.0,
    least: 40.0,
    labels: 5.0,
    hide_below: 36.0,
};
/// Value axes: labels are one line high.
pub const Y: Spacing = Spacing {
    target: 24.0,
    least: 15.5,
    labels: 5.0,
    hide_below: 14.0,
};

impl Spacing {
    /// The spacing to aim for on an axis `length` pixels long.
    fn for_length(self, length: f64) -> f64 {
        (length / self.labels).clamp(self.least, self.target)
    }
}

/// The smallest step of 1, 2, 2.5 or 5 × 10ⁿ that is at least `min_step`.
pub fn nice_step(min_step: f64) -> f64 {
    if !(min_step.is_finite() && min_step > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(min_step.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|step| *step >= min_step * (1.0 - 1e-9))
        .unwrap_or(10.0 * decade)
}

/// Multiples of `step` inside `bounds`.
fn multiples((lo, hi): (f64, f64), step: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    if last - first > 10_000 {
        return Vec::new();
    }
    (first..=last).map(|k| k as f64 * step).collect()
}

/// The project's ticks and labels on both axes, and no dragging, zooming or scrolling: the
/// plots follow the run, not the mouse.
pub fn fixed_axes(plot: Plot<'_>) -> Plot<'_> {
    plot.x_grid_spacer(spacer(X))
        .y_grid_spacer(spacer(Y))
        .x_axis_formatter(|mark, _| label(mark))
        .y_axis_formatter(|mark, _| label(mark))
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
}

/// A grid spacer for egui_plot: labelled steps for `spacing`, and minor marks at a fifth of them
/// (too close to be labelled).
pub fn spacer(spacing: Spacing) -> impl Fn(GridInput) -> Vec<GridMark> {
    move |input: GridInput| {
        let per_px = input.base_step_size / BASE_STEP_PX;
        let length = (input.bounds.1 - input.bounds.0).abs() / per_px.max(f64::MIN_POSITIVE);
        let step = nice_step(per_px * spacing.for_length(length));
        let minor = step / 5.0;
        let mut marks: Vec<GridMark> = multiples(input.bounds, minor)
            .into_iter()
            .map(|value| GridMark {
                value,
                step_size: minor,
            })
            .collect();
        marks.extend(
            multiples(input.bounds, step)
                .into_iter()
                .map(|value| GridMark {
                    value,
                    step_size: step,
                }),
        );
        marks
    }
}

/// Ticks of a logarithmic axis drawn in log10 units: every decade, 2 and 5 times each decade
/// (labelled where there is room, so that even an axis spanning less than a decade has labels),
/// and the other whole multiples unlabelled between.
pub fn log_spacer(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let mut marks = Vec::new();
    for decade in (lo.floor() as i32 - 1)..=(hi.ceil() as i32) {
        for k in 1..10 {
            let value = f64::from(decade) + f64::from(k).log10();
            let step_size = match k {
                1 => 1.0,
                2 | 5 => 0.3,
                _ => 0.05,
            };
            if (lo - 1e-9..=hi + 1e-9).contains(&value) {
                marks.push(GridMark { value, step_size });
            }
        }
    }
    marks
}

/// A tick's label with the decimals its step needs (`0.25`, `10`, `-0.004`).
pub fn label(mark: GridMark) -> String {
    // The fewest decimals that write the step exactly (0.25 needs two).
    let decimals = (0..9)
        .find(|&d| {
            let scaled = mark.step_size * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(9) as usize;
    let text = format!("{:.*}", decimals, mark.value);
    // No "-0" at zero.
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_step(0.7), 1.0);
        assert_eq!(nice_step(1.2), 2.0);
        assert_eq!(nice_step(2.2), 2.5);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(0.0031), 0.005);
        assert_eq!(nice_step(20.0), 20.0);
    }

    /// The ticks that carry a label on an axis of `length_px` over `bounds`, as egui_plot decides
    /// it: the spacer's marks whose own step is wider than the axis hides labels below.
    fn labelled(bounds: (f64, f64), length_px: f64, spacing: Spacing) -> Vec<f64> {
        let per_px = (bounds.1 - bounds.0) / length_px;
        let marks = spacer(spacing)(GridInput {
            bounds,
            base_step_size: per_px * BASE_STEP_PX,
        });
        marks
            .into_iter()
            .filter(|m| m.step_size / per_px > f64::from(spacing.hide_below))
            .map(|m| m.value)
            .collect()
    }

    #[test]
    fn a_ten_second_time_axis_has_a_label_every_second_or_two() {
        // The plot column of a 1280 × 720 window is about 400 px wide; 300 px at the least.
        for width in [300.0, 400.0, 1200.0] {
            let ticks = labelled((7.3, 17.3), width, X);
            assert!(ticks.len() >= 4, "{width} px: {ticks:?}");
            let gap = ticks[1] - ticks[0];
            assert!(
                gap * width / 10.0 >= X.least - 1e-9,
                "{width} px: labels {gap} s apart"
            );
        }
        // And so has a value axis: at least two labels on the 60 px of four plots stacked in
        // 720 px, three from 110 px.
        for (height, least) in [(60.0, 2), (110.0, 3), (300.0, 5)] {
            for bounds in [
                (-0.0044, 0.0044),
                (-260.0, 260.0),
                (-0.17, 0.17),
                (-0.3, 1.3),
            ] {
                let ticks = labelled(bounds, height, Y);
                assert!(
                    ticks.len() >= least,
                    "{height} px over {bounds:?}: {ticks:?}"
                );
            }
        }
    }

    #[test]
    fn labels_have_the_decimals_of_their_step_and_no_minus_zero() {
        let mark = |value, step_size| GridMark { value, step_size };
        assert_eq!(label(mark(2.0, 2.0)), "2");
        assert_eq!(label(mark(0.25, 0.05)), "0.25");
        assert_eq!(label(mark(0.75, 0.25)), "0.75");
        assert_eq!(label(mark(-0.0, 0.1)), "0.0");
        assert_eq!(label(mark(-0.004, 0.002)), "-0.004");
    }
}
