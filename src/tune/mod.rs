//! Robust tuning (docs/model.md L): gains that hold across a set of conditions, found by an
//! optimiser that scores each candidate under every condition with the same seeds, aggregated
//! as the mean, the worst case or the CVaR.

mod aggregate;
mod conditions;
mod objective;
mod outcome;
mod search;
mod space;

pub use aggregate::Aggregate;
pub use conditions::{Conditions, Over};
pub use objective::{Candidate, Objective, RunScore};
pub use outcome::{Outcome, Settings};
pub use search::{Optimiser, Progress, Sliced, search};
pub use space::{Knob, Space};

/// Candidates whose score is within this share of the best count as as good (docs/model.md L).
pub const NEAR_BEST: f64 = 0.02;

/// The candidate a tuning run reports: of those within [`NEAR_BEST`] of the best score, the
/// least aggressive (the smallest sum of coordinates: the smallest bandwidths and gains), the
/// earlier on a tie. Returns (the best's index, the chosen one's index); `None` if every
/// candidate diverged.
pub fn choose(candidates: &[Candidate]) -> Option<(usize, usize)> {
    let best = (0..candidates.len())
        .filter(|&i| candidates[i].score.is_finite())
        .min_by(|&a, &b| candidates[a].score.total_cmp(&candidates[b].score))?;
    let limit = candidates[best].score * (1.0 + NEAR_BEST);
    let chosen = (0..candidates.len())
        .filter(|&i| candidates[i].score <= limit)
        .min_by(|&a, &b| {
            Space::aggressiveness(&candidates[a].y)
                .total_cmp(&Space::aggressiveness(&candidates[b].y))
        })
        .unwrap_or(best);
    Some((best, chosen))
}

/// The best score after each candidate, for the convergence chart.
pub fn best_so_far(candidates: &[Candidate]) -> Vec<f64> {
    candidates
        .iter()
        .scan(f64::INFINITY, |best, c| {
            *best = best.min(c.score);
            Some(*best)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn candidate(y: &[f64], score: f64) -> Candidate {
        Candidate {
            y: y.to_vec(),
            values: vec![score],
            score,
            diverged: 0,
            sim_seconds: 0.0,
        }
    }

    #[test]
    fn the_least_aggressive_within_two_per_cent_is_chosen() {
        let all = [
            candidate(&[0.9, 0.9], 1.000),
            candidate(&[0.2, 0.3], 1.015),
            candidate(&[0.1, 0.1], 1.030),
            candidate(&[0.5, 0.5], f64::INFINITY),
        ];
        assert_eq!(choose(&all), Some((0, 1)));
        assert_eq!(best_so_far(&all), [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(choose(&all[3..]), None, "all diverged");
    }
}
