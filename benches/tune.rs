//! What `skidpad tune` costs beyond its simulations (docs/model.md L), each search against the
//! same runs alone on one thread:
//! - `tune_overhead`: Nelder–Mead, 12 candidates over two conditions, on one thread (the time
//!   outside the simulations);
//! - `tune_parallel`: the particle swarm, 12 candidates over three conditions, on two threads
//!   (how busy the second core is: a swarm's particles share the cores).
//!
//! `cargo bench --bench tune`

use criterion::{Criterion, criterion_group, criterion_main};

use skidpad::scenario::{self, Scenario};
use skidpad::sim::Sim;
use skidpad::sweep::Metric;
use skidpad::tune::{
    Aggregate, Candidate, Conditions, Knob, Objective, Optimiser, Over, Space, search,
};

const BUDGET: usize = 12;

/// ω_o of the GESO on 5 s of `ellipse_ice`, the worst case over the ice μ values `mus`.
fn objective(mus: &str) -> Objective {
    let base = scenario::load("ellipse_ice", &["duration=5".to_string()]).unwrap();
    let space = Space::new(
        vec![Knob::parse("controller.omega_o=5:300:log").unwrap()],
        &base,
    )
    .unwrap();
    let axis = Over::parse(&format!("terrain.patches.0.mu={mus}")).unwrap();
    let conditions = Conditions::new(vec![axis]).unwrap().overrides();
    Objective::new(base, space, conditions, Metric::RmsEPos, Aggregate::Max).unwrap()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// The search on `pool`.
fn searched(
    objective: &Objective,
    optimiser: Optimiser,
    pool: &rayon::ThreadPool,
) -> Vec<Candidate> {
    pool.install(|| search(objective, optimiser, BUDGET, 0, &|_| {}, &|| false))
}

/// The search named `search_name` on `threads` threads, and the runs it makes, one after
/// another on this thread, named `alone_name`.
fn against_its_runs(
    c: &mut Criterion,
    group: &str,
    (search_name, alone_name): (&str, &str),
    objective: &Objective,
    optimiser: Optimiser,
    threads: usize,
) {
    let pool = pool(threads);
    // The scenarios the search runs, built once: the runs alone are only Sim::new and its steps.
    let scenarios: Vec<Scenario> = searched(objective, optimiser, &pool)
        .iter()
        .flat_map(|cand| {
            (0..objective.conditions.len()).map(|i| objective.scenario(&cand.y, i).unwrap())
        })
        .collect();
    let mut group = c.benchmark_group(group);
    group.sample_size(10);
    group.bench_function(search_name, |b| {
        b.iter(|| searched(objective, optimiser, &pool))
    });
    group.bench_function(alone_name, |b| {
        b.iter(|| {
            for s in &scenarios {
                let mut last = 0.0;
                Sim::new(s).run(|row| last = row.e_pos).unwrap();
                std::hint::black_box(last);
            }
        })
    });
    group.finish();
}

fn overhead(c: &mut Criterion) {
    against_its_runs(
        c,
        "tune_overhead",
        (
            "search_12_candidates_2_conditions_1_thread",
            "the_same_24_runs_alone",
        ),
        &objective("0.1,0.3"),
        Optimiser::NelderMead,
        1,
    );
}

fn parallel(c: &mut Criterion) {
    against_its_runs(
        c,
        "tune_parallel",
        (
            "swarm_12_candidates_3_conditions_2_threads",
            "the_same_36_runs_alone_1_thread",
        ),
        &objective("0.08,0.15,0.3"),
        Optimiser::ParticleSwarm,
        2,
    );
}

criterion_group!(benches, overhead, parallel);
criterion_main!(benches);
