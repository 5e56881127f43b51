//! The one image-comparison policy, for skidpad's own goldens and for `shot --expect`: a frame
//! matches its golden when at most `budget` pixels differ by more than `threshold` (egui_kittest's
//! YIQ distance). Mesa's Vulkan (lavapipe) and GL (llvmpipe) backends render skidpad's frames
//! identically here; the small budget leaves room for driver updates, while a robot moved by three
//! pixels (about a hundred pixels) or a recoloured plot line (thousands) fails.

use std::path::{Path, PathBuf};

use egui_kittest::{SnapshotError, SnapshotOptions};

/// How far a frame may be from its golden.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Policy {
    /// Per-pixel YIQ distance above which a pixel counts as failed (0 to 1000).
    pub threshold: f32,
    /// Failed pixels allowed.
    pub budget: usize,
}

impl Default for Policy {
    fn default() -> Self {
        Self {
            threshold: Self::DEFAULT_THRESHOLD,
            budget: Self::DEFAULT_BUDGET,
        }
    }
}

impl Policy {
    /// The default per-pixel threshold (egui_kittest's own).
    pub const DEFAULT_THRESHOLD: f32 = 0.6;
    /// The default failed-pixel budget.
    pub const DEFAULT_BUDGET: usize = 20;

    /// egui_kittest's options for this policy, writing its `.new.png` and `.diff.png` into
    /// `folder`.
    pub fn options(self, folder: &Path) -> SnapshotOptions {
        SnapshotOptions::new()
            .threshold(self.threshold)
            .max_failed_pixels(self.budget)
            .output_path(folder)
    }
}

/// What a comparison with a golden found.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Within the policy.
    Match,
    /// Too many pixels differ; the diff image is written.
    Mismatch {
        /// Pixels over the threshold.
        failed: usize,
        /// The diff image: the changed pixels marked over a faded frame.
        diff: PathBuf,
    },
    /// The frame and the golden differ in size.
    SizeMismatch {
        /// The golden's size.
        expected: (u32, u32),
        /// The frame's size.
        actual: (u32, u32),
    },
}

/// Compares `image` with the golden PNG at `golden` (which must exist) under `policy`.
pub fn compare(image: &image::RgbaImage, golden: &Path, policy: Policy) -> Result<Verdict, String> {
    let folder = golden
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = golden
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .ok_or_else(|| format!("{}: not a file name", golden.display()))?;
    match egui_kittest::try_image_snapshot_options(image, name, &policy.options(folder)) {
        Ok(()) => Ok(Verdict::Match),
        Err(SnapshotError::Diff {
            diff, diff_path, ..
        }) => {
            mark_over_faded(image, &diff_path)?;
            Ok(Verdict::Mismatch {
                failed: usize::try_from(diff).unwrap_or(0),
                diff: diff_path,
            })
        }
        Err(SnapshotError::SizeMismatch {
            expected, actual, ..
        }) => Ok(Verdict::SizeMismatch { expected, actual }),
        Err(e) => Err(format!("{}: {e}", golden.display())),
    }
}

/// How much of the frame shows under the marks of a diff image.
const FADED: f32 = 0.3;

/// Rewrites egui_kittest's diff image (the changed pixels on white) as the changed pixels marked
/// in red over the frame faded to `FADED`, so that a reader sees where in the picture they are.
fn mark_over_faded(frame: &image::RgbaImage, diff_path: &Path) -> Result<(), String> {
    let marks = image::open(diff_path)
        .map_err(|e| format!("{}: {e}", diff_path.display()))?
        .to_rgba8();
    let mut out = frame.clone();
    for (x, y, pixel) in out.enumerate_pixels_mut() {
        let changed = marks
            .get_pixel_checked(x, y)
            .is_some_and(|m| m[3] > 0 && (m[0] < 250 || m[1] < 250 || m[2] < 250));
        *pixel = if changed {
            image::Rgba([220, 20, 20, 255])
        } else {
            let fade = |c: u8| (255.0 - FADED * (255.0 - f32::from(c))) as u8;
            image::Rgba([fade(pixel[0]), fade(pixel[1]), fade(pixel[2]), 255])
        };
    }
    out.save(diff_path)
        .map_err(|e| format!("cannot write the diff {}: {e}", diff_path.display()))
}
