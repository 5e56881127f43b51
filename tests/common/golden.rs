//! The one place that sets the image-snapshot policy: goldens in `tests/snapshots/`, made on
//! lavapipe (WGPU_BACKEND=vulkan, as `.ci/run` pins it), compared with egui_kittest.

use egui_kittest::SnapshotOptions;
use skidpad::app::Shooter;
use skidpad::app::golden::Policy;
use skidpad::sim::Session;

/// Size of every golden frame.
pub const SIZE: [u32; 2] = [1280, 720];

/// The policy of `skidpad::app::golden`, the same that `shot --expect` applies, on the goldens in
/// `tests/snapshots/`.
pub fn options() -> SnapshotOptions {
    Policy::default().options(std::path::Path::new("tests/snapshots"))
}

/// Pixels allowed to exceed the threshold.
pub const BUDGET: usize = Policy::DEFAULT_BUDGET;

/// Renders `scenario` (with overrides) at `t` seconds.
pub fn render(
    shooter: &mut Shooter,
    scenario: &str,
    overrides: &[&str],
    t: f64,
    ui: bool,
) -> image::RgbaImage {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let s = skidpad::scenario::load(scenario, &overrides).expect("built-in scenario");
    let mut session = Session::new(s);
    session.run_until(t);
    shooter
        .render(&mut session, SIZE, ui)
        .expect("the frame renders")
}

/// Compares with `tests/snapshots/{name}.png`; a failure names the adapter, and egui_kittest
/// leaves `{name}.new.png` and `{name}.diff.png` beside the golden.
pub fn assert_golden(image: &image::RgbaImage, name: &str, adapter: &str) {
    if let Err(e) = egui_kittest::try_image_snapshot_options(image, name, &options()) {
        panic!("snapshot {name} on {adapter}: {e}");
    }
}
