//! The search of `skidpad tune` (docs/model.md L): argmin's Nelder–Mead with restarts, or its
//! particle swarm, in the box's normalised coordinates, spending a budget of candidates. Every
//! candidate is kept, so that the least aggressive one near the best can be chosen afterwards.

use std::collections::HashMap;
use std::sync::Mutex;

use argmin::core::{CostFunction, Error, Executor, SendAlias, SyncAlias};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::{Rng, SeedableRng, rngs::StdRng};

use super::objective::{Candidate, Objective, RunScore};

/// The optimisers on offer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Optimiser {
    /// Nelder–Mead from the scenario's own gains, restarted from seeded random points.
    #[value(name = "nelder-mead")]
    NelderMead,
    /// A particle swarm over the whole box, seeded.
    #[value(name = "particle-swarm")]
    ParticleSwarm,
}

impl Optimiser {
    /// The name `--optimiser` takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::NelderMead => "nelder-mead",
            Self::ParticleSwarm => "particle-swarm",
        }
    }
}

/// Where a search stands, for a progress bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Candidates scored so far.
    pub evaluations: usize,
    /// The budget.
    pub budget: usize,
    /// The best score so far.
    pub best: f64,
}

/// Scores above this count as this for the optimisers, so that a diverged candidate (+∞) leaves
/// their arithmetic finite.
const CEILING: f64 = 1e100;

/// Nelder–Mead's first simplex: this far from its start along each coordinate.
const SIMPLEX_STEP: f64 = 0.25;

/// The log of a search: every candidate in order, and a memo of the coordinates seen.
#[derive(Debug, Default)]
struct Log {
    candidates: Vec<Candidate>,
    seen: HashMap<Vec<u64>, usize>,
}

/// The cost function argmin calls: clamps into the box, answers a repeat from the memo, and
/// scores new candidates while the budget lasts.
struct Tracker<'a> {
    objective: &'a Objective,
    budget: usize,
    log: Mutex<Log>,
    on_progress: &'a (dyn Fn(Progress) + Sync),
    stop: &'a (dyn Fn() -> bool + Sync),
    /// Where the search runs a slice at a time ([`Sliced`]): the runs it may still make.
    slice: Option<Mutex<Slice>>,
}

/// The runs of a [`Sliced`] search: those made in earlier slices, and how many more this one may
/// make.
#[derive(Debug, Default)]
struct Slice {
    runs: HashMap<(Vec<u64>, usize), RunScore>,
    allowance: usize,
    /// A run was wanted after the allowance was spent: the search did not reach its end.
    ran_out: bool,
}

impl Slice {
    /// The candidate at `y` (memo key `key`), if its runs are known or the allowance makes them.
    fn candidate(&mut self, objective: &Objective, y: &[f64], key: &[u64]) -> Option<Candidate> {
        let mut runs = Vec::with_capacity(objective.conditions.len());
        for c in 0..objective.conditions.len() {
            let memo = (key.to_vec(), c);
            let run = match self.runs.get(&memo) {
                Some(run) => *run,
                None if self.allowance > 0 => {
                    self.allowance -= 1;
                    let run = objective.run_of(y, c);
                    self.runs.insert(memo, run);
                    run
                }
                None => {
                    self.ran_out = true;
                    return None;
                }
            };
            runs.push(run);
        }
        Some(objective.candidate(y, &runs))
    }
}

impl Tracker<'_> {
    fn log(&self) -> std::sync::MutexGuard<'_, Log> {
        self.log.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The score of `y`.
    fn score(&self, y: &[f64]) -> f64 {
        self.score_all(&[y.to_vec()])[0]
    }

    /// The scores of `ys`, in order. A point seen before is answered from the memo; the new
    /// ones, as many as the budget leaves, are scored together, all their runs in parallel, and
    /// logged in the order given, so that the log is the one scoring them one by one makes.
    /// Spent or stopped, a new point scores [`CEILING`]: the optimiser sees a wall and runs out
    /// its few iterations (argmin unwraps the cost of its first points, so this is no error).
    fn score_all(&self, ys: &[Vec<f64>]) -> Vec<f64> {
        let ys: Vec<Vec<f64>> = ys
            .iter()
            .map(|y| y.iter().map(|v| v.clamp(0.0, 1.0)).collect())
            .collect();
        let keys: Vec<Vec<u64>> = ys
            .iter()
            .map(|y| y.iter().map(|v| v.to_bits()).collect())
            .collect();
        let fresh: Vec<usize> = {
            let log = self.log();
            // The start is always scored.
            let stopped = !log.candidates.is_empty() && (self.stop)();
            let left = if stopped {
                0
            } else {
                self.budget.saturating_sub(log.candidates.len())
            };
            let mut fresh: Vec<usize> = Vec::new();
            for (i, key) in keys.iter().enumerate() {
                let known = log.seen.contains_key(key) || fresh.iter().any(|&j| keys[j] == *key);
                if !known && fresh.len() < left {
                    fresh.push(i);
                }
            }
            fresh
        };
        let scored = match &self.slice {
            None => {
                let points: Vec<Vec<f64>> = fresh.iter().map(|&i| ys[i].clone()).collect();
                self.objective.evaluate_all(&points)
            }
            // Those whose runs the slice's allowance covers; the rest wait for the next slice.
            Some(slice) => {
                let mut slice = slice.lock().unwrap_or_else(|e| e.into_inner());
                fresh
                    .iter()
                    .map_while(|&i| slice.candidate(self.objective, &ys[i], &keys[i]))
                    .collect()
            }
        };
        let mut log = self.log();
        for (candidate, &i) in scored.into_iter().zip(&fresh) {
            let index = log.candidates.len();
            log.candidates.push(candidate);
            log.seen.insert(keys[i].clone(), index);
            let best = log
                .candidates
                .iter()
                .map(|c| c.score)
                .fold(f64::INFINITY, f64::min);
            (self.on_progress)(Progress {
                evaluations: log.candidates.len(),
                budget: self.budget,
                best,
            });
        }
        keys.iter()
            .map(|key| {
                log.seen
                    .get(key)
                    .map_or(CEILING, |&i| log.candidates[i].score.min(CEILING))
            })
            .collect()
    }

    /// The budget is spent, or a stop was asked for (the start is always scored), or a slice's
    /// allowance ran out.
    fn spent(&self) -> bool {
        let ran_out = self
            .slice
            .as_ref()
            .is_some_and(|s| s.lock().unwrap_or_else(|e| e.into_inner()).ran_out);
        let log = self.log();
        ran_out
            || log.candidates.len() >= self.budget
            || (!log.candidates.is_empty() && (self.stop)())
    }
}

/// argmin's view of the tracker. Its bulk cost (a swarm's particles) scores the points
/// together, so that their runs share the cores.
struct Problem<'a, 'b>(&'a Tracker<'b>);

impl CostFunction for Problem<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, y: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.0.score(y))
    }

    fn bulk_cost<P>(&self, ys: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + SyncAlias,
        f64: SendAlias,
        Self: SyncAlias,
    {
        let ys: Vec<Vec<f64>> = ys.iter().map(|y| y.borrow().clone()).collect();
        Ok(self.0.score_all(&ys))
    }
}

/// Runs `optimiser` on `objective` for at most `budget` candidates, the first of them the
/// scenario's own gains; `stop` ends it early. Returns every candidate in the order scored.
pub fn search(
    objective: &Objective,
    optimiser: Optimiser,
    budget: usize,
    seed: u64,
    on_progress: &(dyn Fn(Progress) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Vec<Candidate> {
    let tracker = Tracker {
        objective,
        budget,
        log: Mutex::new(Log::default()),
        on_progress,
        stop,
        slice: None,
    };
    drive(&tracker, optimiser, seed);
    tracker
        .log
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .candidates
}

/// The search itself: the start, then the optimiser, seeded.
fn drive(tracker: &Tracker, optimiser: Optimiser, seed: u64) {
    let start = tracker.objective.space.start();
    // The start gains are always scored first: the report compares against them.
    tracker.score(&start);
    let mut rng = StdRng::seed_from_u64(seed);
    match optimiser {
        Optimiser::NelderMead => nelder_mead(tracker, start, &mut rng),
        Optimiser::ParticleSwarm => particle_swarm(tracker, &mut rng),
    }
}

/// [`search`] a slice at a time, where there are no threads to run it beside the window (the web
/// build): each [`Sliced::slice`] makes at most a given number of runs and returns.
///
/// A slice runs the whole search again from its start. Every run made in an earlier slice is
/// answered from the memo, so the optimiser, which is deterministic for its seed, takes the same
/// path up to where the last slice stopped, and goes on from there. The candidates, in order, are
/// those of [`search`] with the same arguments (only their `sim_seconds` differ).
pub struct Sliced {
    objective: Objective,
    optimiser: Optimiser,
    budget: usize,
    seed: u64,
    log: Log,
    runs: HashMap<(Vec<u64>, usize), RunScore>,
    finished: bool,
}

impl Sliced {
    /// A search that has not started.
    pub fn new(objective: Objective, optimiser: Optimiser, budget: usize, seed: u64) -> Self {
        Self {
            objective,
            optimiser,
            budget,
            seed,
            log: Log::default(),
            runs: HashMap::new(),
            finished: false,
        }
    }

    /// Makes at most `runs` new runs (at least one), and says where the search stands.
    pub fn slice(&mut self, runs: usize) -> Progress {
        if !self.finished {
            let tracker = Tracker {
                objective: &self.objective,
                budget: self.budget,
                log: Mutex::new(std::mem::take(&mut self.log)),
                on_progress: &|_| {},
                stop: &|| false,
                slice: Some(Mutex::new(Slice {
                    runs: std::mem::take(&mut self.runs),
                    allowance: runs.max(1),
                    ran_out: false,
                })),
            };
            drive(&tracker, self.optimiser, self.seed);
            let slice = tracker
                .slice
                .map(|s| s.into_inner().unwrap_or_else(|e| e.into_inner()));
            let slice = slice.unwrap_or_default();
            self.finished = !slice.ran_out;
            self.runs = slice.runs;
            self.log = tracker.log.into_inner().unwrap_or_else(|e| e.into_inner());
        }
        Progress {
            evaluations: self.log.candidates.len(),
            budget: self.budget,
            best: self
                .log
                .candidates
                .iter()
                .map(|c| c.score)
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// True once the search has reached its end (the budget, or the optimiser's own).
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// What it searched, and every candidate scored so far, in order: the result once
    /// [`Self::finished`], or what a stop keeps.
    pub fn into_parts(self) -> (Objective, Vec<Candidate>) {
        (self.objective, self.log.candidates)
    }
}

/// Nelder–Mead from `start`, then from seeded random points, until the budget is spent.
fn nelder_mead(tracker: &Tracker, start: Vec<f64>, rng: &mut StdRng) {
    let dim = start.len();
    let mut from = start;
    while !tracker.spent() {
        let simplex: Vec<Vec<f64>> = std::iter::once(from.clone())
            .chain((0..dim).map(|i| {
                let mut corner = from.clone();
                corner[i] = if corner[i] + SIMPLEX_STEP <= 1.0 {
                    corner[i] + SIMPLEX_STEP
                } else {
                    corner[i] - SIMPLEX_STEP
                };
                corner
            }))
            .collect();
        // Its corners are scored together (argmin then finds them in the memo).
        tracker.score_all(&simplex);
        // Converged when the simplex's scores agree to a thousandth of a per cent of the start.
        let scale = tracker.score(&from).min(1.0);
        let Ok(solver) = NelderMead::new(simplex).with_sd_tolerance(1e-5 * scale.max(1e-12)) else {
            return;
        };
        let iterations = 30 * (dim as u64 + 1);
        let _ = Executor::new(Problem(tracker), solver)
            .configure(|state| state.max_iters(iterations))
            .run();
        from = (0..dim).map(|_| rng.random::<f64>()).collect();
    }
}

/// A particle swarm over the box until the budget is spent.
fn particle_swarm(tracker: &Tracker, rng: &mut StdRng) {
    let dim = tracker.objective.space.dim();
    let particles = 4 + 2 * dim;
    let solver = ParticleSwarm::new((vec![0.0; dim], vec![1.0; dim]), particles)
        .with_rng_generator(StdRng::seed_from_u64(rng.random()));
    // Each iteration moves every particle once: enough iterations to spend the budget.
    let iterations = (tracker.budget / particles + 1) as u64;
    let _ = Executor::new(Problem(tracker), solver)
        .configure(|state| state.max_iters(iterations))
        .run();
}
