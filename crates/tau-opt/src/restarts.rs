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
    /// Index of the best run ([`best_index`]: smallest value, ties to the smallest index).
    pub best_index: usize,
    /// Per-run statistics in index order.
    pub runs: Vec<RunStats>,
    /// Number of runs with `value <= target`, if a target was given.
    pub successes: Option<usize>,
    /// Sum of the runs' evaluations.
    pub total_evaluations: usize,
}

/// Runs `job(i)` for i in 0..n on the current rayon pool and returns the results in index
/// order, so the result does not depend on the number of threads when each job depends only
/// on its index.
pub fn par_indexed<T, F>(n: usize, job: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync + Send,
{
    (0..n).into_par_iter().map(job).collect()
}

/// The best of several runs' values: the smallest, NaN counted as +infinity, ties to the lowest
/// index; `None` for no values. Every best-of-runs choice in the workspace uses this rule.
pub fn best_index(values: &[f64]) -> Option<usize> {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        // Strictly smaller only, so ties keep the smaller index.
        if sanitize(v) < sanitize(values[best]) {
            best = i;
        }
    }
    (!values.is_empty()).then_some(best)
}

/// Runs `solve(run_seed(master_seed, i))` for i in 0..runs on the current rayon pool (so
/// `RAYON_NUM_THREADS` or an enclosing `ThreadPool::install` decides the threads) and returns
/// the best run and per-run statistics.
///
/// The result is bit-identical for any number of threads: each run depends only on its seed,
/// the results are collected in index order, and the best is chosen by [`best_index`]. If any
/// run fails, the error of the lowest failing index is returned.
pub fn restarts<F>(
    runs: usize,
    master_seed: u64,
    target: Option<f64>,
    solve: F,
) -> Result<RestartsResult, OptError>
where
    F: Fn(u64) -> Result<SolverResult, OptError> + Sync,
{
    restarts_indexed(runs, master_seed, target, |_, seed| solve(seed))
}

/// [`restarts`] with the run index passed to `solve` beside its seed, for runs that differ by
/// more than their seed (e.g. run 0 from a given start, the others from random ones). A run
/// that should count as failed rather than stop the restarts returns
/// [`SolverResult::not_started`].
pub fn restarts_indexed<F>(
    runs: usize,
    master_seed: u64,
    target: Option<f64>,
    solve: F,
) -> Result<RestartsResult, OptError>
where
    F: Fn(usize, u64) -> Result<SolverResult, OptError> + Sync,
{
    if runs == 0 {
        return Err(OptError::NoRuns);
    }
    let results = par_indexed(runs, |i| solve(i, run_seed(master_seed, i)));
    let mut ok = Vec::with_capacity(runs);
    for r in results {
        ok.push(r?);
    }
    let values: Vec<f64> = ok.iter().map(|r| r.value).collect();
    let best_index = best_index(&values).ok_or(OptError::NoRuns)?;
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

impl RestartsResult {
    /// The best run replaced by `refine(best)`, a stage that continues it (a polish, a local
    /// solver from its point) and counts the best run's evaluations with its own: those
    /// replace the best run's in `total_evaluations`. The per-run statistics stay those the
    /// runs ended with.
    pub fn refine_best(mut self, refine: impl FnOnce(SolverResult) -> SolverResult) -> Self {
        let others = self.total_evaluations - self.best.evaluations;
        self.best = refine(self.best);
        self.total_evaluations = others + self.best.evaluations;
        self
    }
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

    #[test]
    fn best_index_counts_nan_as_infinity_and_keeps_the_first_tie() {
        assert_eq!(best_index(&[]), None);
        assert_eq!(best_index(&[f64::NAN]), Some(0));
        assert_eq!(best_index(&[f64::NAN, f64::INFINITY]), Some(0));
        assert_eq!(best_index(&[f64::INFINITY, f64::NAN, 5.0]), Some(2));
        assert_eq!(best_index(&[2.0, -1.0, 0.0, -1.0]), Some(1));
    }

    #[test]
    fn par_indexed_keeps_index_order() {
        assert_eq!(
            par_indexed(100, |i| i * i),
            (0..100).map(|i| i * i).collect::<Vec<_>>()
        );
        assert!(par_indexed(0, |i| i).is_empty());
    }

    #[test]
    fn indexed_restarts_keep_failed_starts_and_refine_the_best() {
        // Run 1 cannot start; run 2 is best; refining it adds 5 evaluations to it and the total.
        let r = restarts_indexed(3, 1, None, |i, _| {
            Ok(match i {
                1 => SolverResult::not_started(vec![9.0]),
                _ => fake(3.0 - i as f64, 10),
            })
        })
        .unwrap();
        assert_eq!(r.best_index, 2);
        assert_eq!(r.runs[1].value, f64::INFINITY);
        assert_eq!(r.runs[1].stop, StopReason::StartNotEvaluable);
        assert_eq!(r.total_evaluations, 20);
        let r = r.refine_best(|mut b| {
            b.value = 0.5;
            b.evaluations += 5;
            b
        });
        assert_eq!((r.best.value, r.best.evaluations), (0.5, 15));
        assert_eq!(r.total_evaluations, 25);
        assert_eq!(r.runs[2].value, 1.0);
    }
}
