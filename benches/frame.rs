//! CPU time of one window frame: the egui overlay with its plots over 60 s of 1 kHz telemetry,
//! tessellation, the scene mesh, and its upload to the GPU (issue target: ≤ 4 ms).

use criterion::{Criterion, criterion_group, criterion_main};

use skidpad::app::Composer;
use skidpad::render::{Gpu, Mesh, OFFSCREEN_FORMAT};
use skidpad::scenario;
use skidpad::sim::Session;
use skidpad::ui::PlotKind;

fn input(size: [f32; 2]) -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(size[0], size[1]),
        )),
        ..Default::default()
    }
}

fn frame(c: &mut Criterion) {
    let s = scenario::load("ellipse_ice", &["duration=60".into()]).expect("built-in scenario");
    let mut builder = Composer::new(&s);
    let mut session = Session::new(s);
    session.run_until(60.0);
    assert!(session.history().len() > 59_000);
    builder.ui.plots = PlotKind::ALL.to_vec();
    builder.ui.window = skidpad::ui::TimeWindow::All;
    // Warm up: fonts, layout and the plots' memory settle in the first passes.
    for _ in 0..3 {
        builder.build(input([1600.0, 900.0]), &mut session);
    }
    let gpu = Gpu::new(Gpu::instance(), None).ok();
    let mut pipeline = gpu
        .as_ref()
        .map(|g| skidpad::render::ScenePipeline::new(&g.device, OFFSCREEN_FORMAT));
    if gpu.is_none() {
        eprintln!("no GPU adapter: the upload is not measured");
    }
    c.bench_function("frame_cpu_60s_all_plots", |b| {
        b.iter(|| {
            let frame = builder.build(input([1600.0, 900.0]), &mut session);
            if let (Some(g), Some(p)) = (&gpu, pipeline.as_mut()) {
                p.upload(&g.device, &g.queue, &builder.mesh, [1600, 900]);
                // Submitting hands the staged writes over, as a frame does.
                g.queue.submit([]);
            }
            std::hint::black_box((frame.egui.primitives.len(), builder.mesh.indices.len()))
        })
    });
    let mesh: &Mesh = &builder.mesh;
    eprintln!(
        "scene mesh: {} vertices, {} triangles",
        mesh.vertices.len(),
        mesh.indices.len() / 3
    );
}

/// One offscreen 1280×720 frame with the overlay, rendered and read back (the part of
/// `skidpad shot` after the simulation).
fn shot(c: &mut Criterion) {
    let Ok(mut shooter) = skidpad::app::Shooter::new() else {
        eprintln!("no GPU adapter: shot not measured");
        return;
    };
    let s = scenario::load("seed000_s1", &[]).expect("built-in scenario");
    let mut session = Session::new(s);
    session.run_until(10.0);
    let mut group = c.benchmark_group("shot");
    group.sample_size(10);
    group.bench_function("render_1280x720_with_overlay", |b| {
        b.iter(|| {
            std::hint::black_box(
                shooter
                    .render(&mut session, [1280, 720], true)
                    .expect("renders"),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, frame, shot);
criterion_main!(benches);
