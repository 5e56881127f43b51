//! Steps per second of each ideal plant with its controller (issue: at least 1000× real time).
//!
//! `cargo bench --bench plants` runs the whole 20 s seed-000 run (20 001 steps at dt = 1 ms) and
//! the 10 s seed-001 run; the time per run divided into the simulated time is the real-time
//! factor.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

use skidpad::scenario;
use skidpad::sim::Sim;

fn whole_run(c: &mut Criterion, name: &str, overrides: &[&str], label: &str) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scenario = scenario::load(name, &overrides).expect("built-in scenario");
    let steps = Sim::new(&scenario).total_steps() + 1;
    let mut group = c.benchmark_group("ideal_plants");
    group.throughput(Throughput::Elements(steps));
    group.sample_size(30);
    group.bench_function(label, |b| {
        b.iter(|| {
            let mut sim = Sim::new(&scenario);
            let mut last = 0.0;
            sim.run(|row| last = row.e_pos).expect("no divergence");
            std::hint::black_box(last)
        })
    });
    group.finish();
}

fn plants(c: &mut Criterion) {
    whole_run(c, "seed000_s1", &[], "seed000_s1_geso_20s");
    whole_run(
        c,
        "seed000_s1",
        &["controller.kind=computed_torque"],
        "seed000_s1_computed_torque_20s",
    );
    whole_run(c, "seed001_gamma8", &[], "seed001_gamma8_oscillator_10s");
}

criterion_group!(benches, plants);
criterion_main!(benches);
