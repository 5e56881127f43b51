//! Steps per second of each plant with its controller, and of bare rapier2d for comparison.
//!
//! `cargo bench --bench plants` runs whole scenarios (the 20 s seed-000 runs have 20 001 steps at
//! dt = 1 ms); simulated time divided by the time per run is the real-time factor.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rapier2d_f64::prelude::{ColliderBuilder, PhysicsWorld, RigidBodyBuilder, Vector};

use skidpad::scenario;
use skidpad::sim::Sim;

fn whole_run(c: &mut Criterion, group: &str, name: &str, overrides: &[&str], label: &str) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scenario = scenario::load(name, &overrides).expect("built-in scenario");
    let steps = Sim::new(&scenario).total_steps() + 1;
    let mut group = c.benchmark_group(group);
    group.throughput(Throughput::Elements(steps));
    group.sample_size(20);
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

fn ideal_plants(c: &mut Criterion) {
    let group = "ideal_plants";
    whole_run(c, group, "seed000_s1", &[], "seed000_s1_geso_20s");
    whole_run(
        c,
        group,
        "seed000_s1",
        &["controller.kind=computed_torque"],
        "seed000_s1_computed_torque_20s",
    );
    whole_run(
        c,
        group,
        "seed001_gamma8",
        &[],
        "seed001_gamma8_oscillator_10s",
    );
}

fn rapier_plant(c: &mut Criterion) {
    let group = "rapier_plant";
    whole_run(
        c,
        group,
        "ellipse_ice",
        &["duration=20"],
        "ellipse_ice_geso_20s",
    );
    // The slip law of docs/model.md K against the tanh law of the run above, side by side.
    whole_run(
        c,
        group,
        "ellipse_ice",
        &["duration=20", "terrain.law=slip"],
        "ellipse_ice_geso_20s_slip_law",
    );
    // The peak law of docs/model.md N against the slip law above: the envelope's cost.
    whole_run(
        c,
        group,
        "ellipse_ice",
        &["duration=20", "terrain.law=peak"],
        "ellipse_ice_geso_20s_peak_law",
    );
    // What the two-level GESO with the traction rule (docs/model.md I) costs: the seed GESO on the same run.
    whole_run(
        c,
        group,
        "ellipse_ice",
        &[
            "duration=20",
            "controller.kinematic_level=false",
            "controller.traction_rule=false",
        ],
        "ellipse_ice_seed_geso_20s",
    );
    // What each part of docs/model.md H costs: the same run without it.
    whole_run(
        c,
        group,
        "ellipse_ice",
        &["duration=20", "sensors.kind=ideal"],
        "ellipse_ice_geso_20s_ideal_sensing",
    );
    whole_run(
        c,
        group,
        "ellipse_ice",
        &["duration=20", "terrain.k_rest=100"],
        "ellipse_ice_geso_20s_no_creep_fix",
    );
    whole_run(
        c,
        group,
        "ellipse_ice",
        &[
            "duration=20",
            "robot.free_speed=inf",
            "robot.rolling_resistance=0",
        ],
        "ellipse_ice_geso_20s_no_envelope_no_rolling_resistance",
    );
    whole_run(
        c,
        group,
        "ssmr_rapier_gamma8",
        &[],
        "ssmr_gamma8_oscillator_servo_25s",
    );
}

/// One dynamic body and four walls, stepped at 1 ms with nothing else: rapier's own floor.
fn bare_rapier(c: &mut Criterion) {
    let mut group = c.benchmark_group("bare_rapier");
    group.throughput(Throughput::Elements(20_000));
    group.sample_size(20);
    group.bench_function("one_body_four_walls_20000_steps", |b| {
        b.iter(|| {
            let mut world = PhysicsWorld::new();
            world.gravity = Vector::ZERO;
            world.integration_parameters.dt = 1e-3;
            world.integration_parameters.num_solver_iterations = 1;
            let body = RigidBodyBuilder::dynamic()
                .linvel(Vector::new(1.0, 0.5))
                .can_sleep(false);
            let (handle, _) = world.insert(body, ColliderBuilder::cuboid(0.3, 0.2));
            for (x, y, hx, hy) in [
                (50.0, 0.0, 1.0, 50.0),
                (-50.0, 0.0, 1.0, 50.0),
                (0.0, 50.0, 50.0, 1.0),
                (0.0, -50.0, 50.0, 1.0),
            ] {
                world.insert(
                    RigidBodyBuilder::fixed(),
                    ColliderBuilder::cuboid(hx, hy).translation(Vector::new(x, y)),
                );
            }
            for _ in 0..20_000 {
                world.step();
            }
            std::hint::black_box(world.bodies[handle].translation())
        })
    });
    group.finish();
}

criterion_group!(benches, ideal_plants, rapier_plant, bare_rapier);
criterion_main!(benches);
