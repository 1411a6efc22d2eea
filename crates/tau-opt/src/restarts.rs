//! Independent seeded runs on rayon, reduced to a result that does not depend on scheduling.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::OptError;
use crate::random::run_seed;
use crate::result::{SolverResult, StopReason, sanitize};

/// One run of [`restarts`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Run index, 0-based.
    pub index: usize,
    /// Seed the run was given ([`run_seed`]).
    pub seed: u64,
    /// Best value of the run.
    pub value: f64,
    /// Evaluations of the run.
    pub evaluations: usize,
    /// Iterations of the run.
    pub iterations: usize,
    /// Why the run stopped.
    pub stop: StopReason,
    /// `value <= target`, if a target was given.
    pub success: Option<bool>,
}

/// What [`restarts`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RestartsResult {
    /// The best run's full result (trace included).
    pub best: SolverResult,
    /// Index of the best run: smallest value, ties to the smallest index.
    pub best_index: usize,
    /// Per-run statistics in index order.
    pub runs: Vec<RunStats>,
    /// Number of runs with `value <= target`, if a target was given.
    pub successes: Option<usize>,
    /// Sum of the runs' evaluations.
    pub total_evaluations: usize,
}

/// Runs `solve(run_seed(master_seed, i))` for i in 0..runs on the current rayon pool (so
/// `RAYON_NUM_THREADS` or an enclosing `ThreadPool::install` decides the threads) and returns
/// the best run and per-run statistics.
///
/// The result is bit-identical for any number of threads: each run depends only on its seed,
/// the results are collected in index order, and the best is chosen by (value, index) with NaN
/// counted as +infinity. If any run fails, the error of the lowest failing index is returned.
pub fn restarts<F>(
    runs: usize,
    master_seed: u64,
    target: Option<f64>,
    solve: F,
) -> Result<RestartsResult, OptError>
where
    F: Fn(u64) -> Result<SolverResult, OptError> + Sync,
{
    if runs == 0 {
        return Err(OptError::NoRuns);
    }
    let results: Vec<Result<SolverResult, OptError>> = (0..runs)
        .into_par_iter()
        .map(|i| solve(run_seed(master_seed, i)))
        .collect();
    let mut ok = Vec::with_capacity(runs);
    for r in results {
        ok.push(r?);
    }
    let mut best_index = 0;
    for (i, r) in ok.iter().enumerate().skip(1) {
        // Strictly smaller only, so ties keep the smaller index.
        if sanitize(r.value) < sanitize(ok[best_index].value) {
            best_index = i;
        }
    }
    let stats: Vec<RunStats> = ok
        .iter()
        .enumerate()
        .map(|(i, r)| RunStats {
            index: i,
            seed: run_seed(master_seed, i),
            value: r.value,
            evaluations: r.evaluations,
            iterations: r.iterations,
            stop: r.stop,
            success: target.map(|t| r.value <= t),
        })
        .collect();
    let successes = target.map(|_| stats.iter().filter(|s| s.success == Some(true)).count());
    let total_evaluations = stats.iter().map(|s| s.evaluations).sum();
    let best = ok.swap_remove(best_index);
    Ok(RestartsResult {
        best,
        best_index,
        runs: stats,
        successes,
        total_evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::result::Trace;

    fn fake(value: f64, evaluations: usize) -> SolverResult {
        SolverResult {
            x: vec![value],
            value,
            evaluations,
            iterations: 1,
            stop: StopReason::MaxEvaluations,
            trace: Trace::default(),
            covariance: None,
        }
    }

    #[test]
    fn best_is_smallest_value_then_smallest_index() {
        // Values by run index: 3, 1, NaN, 1, 2 -> best is run 1 (tie with run 3 keeps 1).
        let values = [3.0, 1.0, f64::NAN, 1.0, 2.0];
        let seeds: Vec<u64> = (0..5).map(|i| run_seed(7, i)).collect();
        let r = restarts(5, 7, Some(1.5), |seed| {
            let i = seeds.iter().position(|&s| s == seed).unwrap();
            Ok(fake(values[i], 10 + i))
        })
        .unwrap();
        assert_eq!(r.best_index, 1);
        assert_eq!(r.best.evaluations, 11);
        assert_eq!(r.successes, Some(2));
        assert_eq!(r.total_evaluations, 10 + 11 + 12 + 13 + 14);
        assert_eq!(r.runs[2].success, Some(false));
        assert_eq!(
            restarts(0, 7, None, |_| Ok(fake(0.0, 1))),
            Err(OptError::NoRuns)
        );
    }
}
