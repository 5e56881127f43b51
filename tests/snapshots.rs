//! Screenshot regression tests: frames that `skidpad shot` renders through the window's own
//! drawing code, against goldens. `UPDATE_SNAPSHOTS=1 cargo test --release --test snapshots`
//! rewrites them (on WGPU_BACKEND=vulkan, the pinned backend).

mod common;

use common::golden::{BUDGET, SIZE, assert_golden, options, render};
use skidpad::app::Shooter;

fn shooter() -> Shooter {
    Shooter::new().expect("a GPU adapter (apt-get install mesa-vulkan-drivers)")
}

fn golden(name: &str, scenario: &str, t: f64, ui: bool) {
    let mut shooter = shooter();
    let image = render(&mut shooter, scenario, &[], t, ui);
    assert_eq!(image.dimensions(), (SIZE[0], SIZE[1]));
    assert_golden(&image, name, &shooter.adapter_name());
}

#[test]
fn seed000_s1_at_5_s() {
    golden("seed000_s1_5s", "seed000_s1", 5.0, true);
}

#[test]
fn seed000_s1_at_20_s() {
    golden("seed000_s1_20s", "seed000_s1", 20.0, true);
}

#[test]
fn seed001_gamma8_at_10_s() {
    golden("seed001_gamma8_10s", "seed001_gamma8", 10.0, true);
}

#[test]
fn seed001_gamma40_at_10_s() {
    golden("seed001_gamma40_10s", "seed001_gamma40", 10.0, true);
}

/// On the ice patch, at the top of the ellipse.
#[test]
fn ellipse_ice_mid_skid() {
    golden("ellipse_ice_5s", "ellipse_ice", 5.0, true);
}

#[test]
fn scene_only() {
    golden("ellipse_ice_scene_5s", "ellipse_ice", 5.0, false);
}

/// Side by side: GESO (orange) against the baseline (sky blue, dashed in the plots).
#[test]
fn comparison_of_two_controllers() {
    let mut shooter = shooter();
    let s = skidpad::scenario::load("ellipse_ice", &[]).unwrap();
    let mut session = skidpad::sim::Session::new(s);
    session
        .compare(vec!["controller.kind=computed_torque".into()])
        .unwrap();
    session.run_until(8.0);
    let image = shooter.render(&mut session, SIZE, true).unwrap();
    assert_golden(&image, "compare_ellipse_ice_8s", &shooter.adapter_name());
}

/// The other software backend passes against the same goldens and tolerance.
#[test]
fn the_gl_backend_matches_the_goldens() {
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        eprintln!("UPDATE_SNAPSHOTS is set: goldens come from the pinned backend only, skipped");
        return;
    }
    let mut gl = Shooter::with_backends(wgpu::Backends::GL).expect("Mesa's GL adapter (llvmpipe)");
    for (name, scenario, t, ui) in [
        ("seed000_s1_5s", "seed000_s1", 5.0, true),
        ("ellipse_ice_scene_5s", "ellipse_ice", 5.0, false),
    ] {
        let image = render(&mut gl, scenario, &[], t, ui);
        assert_golden(&image, name, &gl.adapter_name());
    }
}

#[test]
fn two_renders_in_one_process_are_byte_identical() {
    let mut shooter = shooter();
    let a = render(&mut shooter, "seed001_gamma40", &[], 3.0, true);
    let b = render(&mut shooter, "seed001_gamma40", &[], 3.0, true);
    assert!(a.as_raw() == b.as_raw(), "two renders differ");
}

/// Compares `image` with golden `name` in a scratch copy, so that a mutant never touches the
/// real goldens; true if the comparison accepts it.
fn accepted(image: &image::RgbaImage, name: &str) -> bool {
    let scratch = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("snapshot-mutants");
    std::fs::create_dir_all(&scratch).unwrap();
    std::fs::copy(
        format!("tests/snapshots/{name}.png"),
        scratch.join(format!("{name}.png")),
    )
    .unwrap();
    egui_kittest::try_image_snapshot_options(image, name, &options().output_path(scratch)).is_ok()
}

/// Tests of the test: the comparison catches a robot moved by three pixels and a plot line
/// drawn in another colour, and accepts the unchanged frame.
#[test]
fn the_comparison_catches_small_changes() {
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        eprintln!("UPDATE_SNAPSHOTS is set: the comparison would accept anything, skipped");
        return;
    }
    let mut shooter = shooter();
    let name = "ellipse_ice_scene_5s";
    let image = render(&mut shooter, "ellipse_ice", &[], 5.0, false);
    assert!(accepted(&image, name), "the unchanged frame must pass");
    // Move the robot: shift a 40 px box around it by 3 px to the right.
    let s = skidpad::scenario::load("ellipse_ice", &[]).unwrap();
    let mut session = skidpad::sim::Session::new(s);
    session.run_until(5.0);
    let view = skidpad::render::Viewport {
        x: 0.0,
        y: 0.0,
        width: 1280.0,
        height: 720.0,
    };
    let mut camera = skidpad::ui::SceneCamera::default();
    camera.fit(&session, &view);
    let row = session.history().last().unwrap();
    let p = camera.camera.to_screen([row.pose[0], row.pose[1]], &view);
    let (cx, cy) = (p.x as i64, p.y as i64);
    let mut moved = image.clone();
    for y in (cy - 20).max(0)..(cy + 20).min(719) {
        for x in ((cx - 20).max(3)..(cx + 20).min(1279)).rev() {
            let from = *image.get_pixel((x - 3) as u32, y as u32);
            moved.put_pixel(x as u32, y as u32, from);
        }
    }
    assert_ne!(
        moved.as_raw(),
        image.as_raw(),
        "the mutation changed the frame"
    );
    assert!(!accepted(&moved, name), "a robot moved by 3 px must fail");
    // Recolour one plot line: the orange series in the plots panel become purple.
    let name = "seed000_s1_5s";
    let image = render(&mut shooter, "seed000_s1", &[], 5.0, true);
    assert!(accepted(&image, name));
    let orange = skidpad::render::palette::ORANGE;
    let mut recoloured = image.clone();
    let mut changed = 0;
    for (x, _, px) in recoloured.enumerate_pixels_mut() {
        let near = |a: u8, b: u8| (i16::from(a) - i16::from(b)).abs() < 40;
        if x > 830 && near(px[0], orange.r()) && near(px[1], orange.g()) && near(px[2], orange.b())
        {
            *px = image::Rgba([0xCC, 0x79, 0xA7, 255]);
            changed += 1;
        }
    }
    assert!(changed > BUDGET, "the plot line has {changed} pixels");
    assert!(
        !accepted(&recoloured, name),
        "a plot drawn in another colour must fail"
    );
}

/// A lost device is noticed (the window then ends with a message instead of drawing again).
#[test]
fn a_lost_gpu_device_is_reported() {
    let gpu =
        skidpad::render::Gpu::new(skidpad::render::Gpu::instance(), None).expect("an adapter");
    let lost = gpu.watch_device_lost();
    assert_eq!(lost.reason(), None);
    gpu.device.destroy();
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
    let reason = lost.reason().expect("the loss is reported");
    assert!(reason.contains("Destroyed"), "{reason}");
}
