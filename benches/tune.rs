//! What `skidpad tune` costs beyond its simulations (docs/model.md L): a search of 12 candidates
//! over two conditions on one thread, against the same 24 runs alone.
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

fn objective() -> Objective {
    let base = scenario::load("ellipse_ice", &["duration=5".to_string()]).unwrap();
    let space = Space::new(
        vec![Knob::parse("controller.omega_o=5:300:log").unwrap()],
        &base,
    )
    .unwrap();
    let conditions = Conditions::new(vec![Over::parse("terrain.patches.0.mu=0.1,0.3").unwrap()])
        .unwrap()
        .overrides();
    Objective::new(base, space, conditions, Metric::RmsEPos, Aggregate::Max).unwrap()
}

/// The search on `pool`.
fn searched(objective: &Objective, pool: &rayon::ThreadPool) -> Vec<Candidate> {
    pool.install(|| {
        search(
            objective,
            Optimiser::NelderMead,
            BUDGET,
            0,
            &|_| {},
            &|| false,
        )
    })
}

fn overhead(c: &mut Criterion) {
    let objective = objective();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    // The scenarios the search runs, built once: the runs alone are only Sim::new and its steps.
    let candidates = searched(&objective, &one);
    let scenarios: Vec<Scenario> = candidates
        .iter()
        .flat_map(|cand| {
            (0..objective.conditions.len()).map(|i| objective.scenario(&cand.y, i).unwrap())
        })
        .collect();
    let mut group = c.benchmark_group("tune_overhead");
    group.sample_size(10);
    group.bench_function("search_12_candidates_2_conditions_1_thread", |b| {
        b.iter(|| searched(&objective, &one))
    });
    group.bench_function("the_same_24_runs_alone", |b| {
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

criterion_group!(benches, overhead);
criterion_main!(benches);
