//! The one result type that every solver returns.

use serde::{Deserialize, Serialize};

use crate::covariance::Covariance;

/// Why a solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[non_exhaustive]
pub enum StopReason {
    /// The evaluation budget is used up.
    MaxEvaluations,
    /// The best value reached the caller's target (`value <= target`).
    TargetReached,
    /// Complex-RF: the largest normalised spread of the complex fell below the tolerance.
    SpreadBelowTolerance,
    /// LM: both the actual and the predicted relative reduction of `|r|^2` are at most `ftol`.
    FtolConverged,
    /// LM: the trust-region radius is at most `xtol * |D x|`.
    XtolConverged,
    /// LM: the cosine between the residual and every free Jacobian column is at most `gtol`.
    GtolConverged,
    /// LM: the tolerances are too small for floating point to make further progress.
    NoFurtherProgress,
    /// LM: the Jacobian could not be computed at the current point.
    EvaluationFailed,
    /// LM: the singular value decomposition of the Jacobian did not converge.
    LinearAlgebraFailure,
    /// The run could not start: the problem cannot be evaluated at its start point
    /// ([`SolverResult::not_started`]).
    StartNotEvaluable,
    /// Gauss-Newton rounds: a round that changed nothing moved no parameter by more than the
    /// step tolerance, in standard deviations ([`gauss_newton_rounds`](crate::gauss_newton_rounds)).
    StepBelowTolerance,
    /// Gauss-Newton rounds: the rounds are used up without converging; Levenberg-Marquardt
    /// finished from the last iterate.
    MaxRounds,
}

/// Per-evaluation history: what was evaluated and the best value so far.
///
/// Both vectors have one entry per traced evaluation (see each solver for which evaluations
/// are traced); they are empty when the caller switched tracing off. A failed evaluation is
/// +infinity, which `serde_json` writes as `null`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// The objective value just evaluated (+infinity where it could not be computed).
    pub evaluated: Vec<f64>,
    /// The smallest value evaluated up to and including this entry.
    pub best: Vec<f64>,
}

impl Trace {
    /// An empty trace with room for `capacity` entries.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            evaluated: Vec::with_capacity(capacity),
            best: Vec::with_capacity(capacity),
        }
    }

    /// Appends `value` and the running minimum.
    pub fn push(&mut self, value: f64) {
        let best = match self.best.last() {
            Some(&b) if b <= value => b,
            _ => value,
        };
        self.evaluated.push(value);
        self.best.push(best);
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.evaluated.len()
    }

    /// Whether nothing was traced.
    pub fn is_empty(&self) -> bool {
        self.evaluated.is_empty()
    }

    /// Appends the values evaluated in `other` (a later stage of the same run), keeping the
    /// running minimum over both.
    pub fn append(&mut self, other: &Trace) {
        for &v in &other.evaluated {
            self.push(v);
        }
    }
}

/// What every solver returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverResult {
    /// Best point found.
    pub x: Vec<f64>,
    /// Objective value at `x` (for least squares: `sum r_i^2`).
    pub value: f64,
    /// Objective (or residual-vector) evaluations used, as defined by each solver.
    pub evaluations: usize,
    /// Iterations, as defined by each solver (reflections for the Complex methods, Jacobian
    /// evaluations for Levenberg-Marquardt).
    pub iterations: usize,
    /// Why the solver stopped.
    pub stop: StopReason,
    /// Per-evaluation history for plots.
    pub trace: Trace,
    /// Least squares: the uncertainty at `x` ([`levenberg_marquardt`](crate::levenberg_marquardt)
    /// fills it); `None` for the direct searches.
    pub covariance: Option<Covariance>,
}

impl SolverResult {
    /// A run that could not start at `x` (its problem cannot be evaluated there): value
    /// +infinity, no evaluations counted, [`StopReason::StartNotEvaluable`]. Restarts keep it as
    /// a failed run instead of failing as a whole.
    pub fn not_started(x: Vec<f64>) -> SolverResult {
        SolverResult {
            x,
            value: f64::INFINITY,
            evaluations: 0,
            iterations: 0,
            stop: StopReason::StartNotEvaluable,
            trace: Trace::default(),
            covariance: None,
        }
    }

    /// This run continued by `next`, a solver started at this run's point: `next`'s point,
    /// value, iterations, stop reason and covariance, the evaluations of both, and this run's
    /// trace followed by `next`'s.
    pub fn continued_by(mut self, next: SolverResult) -> SolverResult {
        self.trace.append(&next.trace);
        SolverResult {
            evaluations: self.evaluations + next.evaluations,
            trace: self.trace,
            ..next
        }
    }
}

/// Maps NaN to +infinity so that an undefined value always counts as the worst.
#[inline]
pub(crate) fn sanitize(v: f64) -> f64 {
    if v.is_nan() { f64::INFINITY } else { v }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trace_keeps_the_running_minimum() {
        let mut t = Trace::default();
        for v in [3.0, 5.0, 1.0, f64::INFINITY, 2.0] {
            t.push(v);
        }
        assert_eq!(t.evaluated, vec![3.0, 5.0, 1.0, f64::INFINITY, 2.0]);
        assert_eq!(t.best, vec![3.0, 3.0, 1.0, 1.0, 1.0]);
        let mut later = Trace::default();
        for v in [4.0, 0.5] {
            later.push(v);
        }
        t.append(&later);
        assert_eq!(
            t.evaluated,
            vec![3.0, 5.0, 1.0, f64::INFINITY, 2.0, 4.0, 0.5]
        );
        assert_eq!(t.best, vec![3.0, 3.0, 1.0, 1.0, 1.0, 1.0, 0.5]);
    }

    #[test]
    fn a_continued_run_adds_evaluations_and_traces() {
        let mut first = SolverResult::not_started(vec![0.0]);
        first.value = 2.0;
        first.evaluations = 10;
        first.iterations = 4;
        first.trace.push(2.0);
        let mut next = SolverResult::not_started(vec![1.0]);
        next.value = 1.0;
        next.evaluations = 3;
        next.iterations = 2;
        next.stop = StopReason::FtolConverged;
        next.trace.push(1.5);
        next.trace.push(1.0);
        let r = first.continued_by(next);
        assert_eq!((r.x, r.value), (vec![1.0], 1.0));
        assert_eq!((r.evaluations, r.iterations), (13, 2));
        assert_eq!(r.stop, StopReason::FtolConverged);
        assert_eq!(r.trace.evaluated, vec![2.0, 1.5, 1.0]);
    }
}
