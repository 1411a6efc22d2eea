//! Going on from where a least-squares solver stopped: Levenberg-Marquardt restarted from its
//! own end point, and a Gauss-Newton polish.

use faer::linalg::solvers::SolveLstsq;

use crate::counter::Counter;
use crate::error::OptError;
use crate::lm::{LmOptions, LmResult, levenberg_marquardt};
use crate::problem::{Bounds, LeastSquares, sum_sq};
use crate::result::SolverResult;

/// Levenberg-Marquardt from `x0`, restarted from its own end point while a run lowers the
/// value to less than half, at most `max_runs` runs in all, within `opts.max_evaluations`
/// residual evaluations together.
///
/// On a curved, ill-conditioned valley MINPACK's trust region collapses and LM stops on its
/// step tolerance far from the minimum; a fresh trust region goes on from there. The result
/// is the best run's (point, value, stop reason, covariance, Jacobian), with the evaluations,
/// iterations, Jacobian calls and traces of all runs added up.
pub fn lm_restarted(
    p: &impl LeastSquares,
    x0: &[f64],
    bounds: Option<&Bounds>,
    opts: &LmOptions,
    max_runs: usize,
) -> Result<LmResult, OptError> {
    let mut res = levenberg_marquardt(p, x0, bounds, opts)?;
    for _ in 1..max_runs {
        let used = res.solution.evaluations;
        if used >= opts.max_evaluations || res.solution.value == 0.0 {
            break;
        }
        let more = LmOptions {
            max_evaluations: opts.max_evaluations - used,
            ..opts.clone()
        };
        let next = levenberg_marquardt(p, &res.solution.x, bounds, &more)?;
        let improved = next.solution.value < 0.5 * res.solution.value;
        let better = next.solution.value < res.solution.value;
        let mut trace = std::mem::take(&mut res.solution.trace);
        trace.append(&next.solution.trace);
        let evaluations = used + next.solution.evaluations;
        let iterations = res.solution.iterations + next.solution.iterations;
        let jacobian_evaluations = res.jacobian_evaluations + next.jacobian_evaluations;
        if better {
            res = next;
        }
        res.solution.trace = trace;
        res.solution.evaluations = evaluations;
        res.solution.iterations = iterations;
        res.jacobian_evaluations = jacobian_evaluations;
        if !improved {
            break;
        }
    }
    Ok(res)
}

/// At most `max_steps` full Gauss-Newton steps `x <- x - E⁻¹ (J E⁻¹)⁺ r` from the end point of
/// `run` (E the Jacobian's column norms, `(J E⁻¹)⁺ r` by QR with column pivoting), with the
/// problem's analytic Jacobian; stops when the residuals or the Jacobian cannot be computed,
/// a step is not finite, the value reaches 0 or rises twice in a row.
///
/// Returns `run` with the best point seen (its own if no step improves on it, so the polish
/// cannot make the estimate worse), the residual evaluations of the polish added, one trace
/// entry (the value returned) appended and, if the point moved, no covariance; iterations and
/// stop reason stay the run's.
///
/// Where a problem holds parameters seen only through second-order effects, LM's trust region
/// crawls along the curved valley, while the undamped steps, after a first step that may
/// overshoot, converge quadratically.
pub fn gauss_newton_polish(
    p: &impl LeastSquares,
    mut run: SolverResult,
    max_steps: usize,
) -> SolverResult {
    let m = p.residual_count();
    let k = p.dim();
    let mut best = (run.x.clone(), run.value);
    let mut moved = false;
    let mut x = run.x.clone();
    let mut r = vec![0.0; m];
    let mut jac = vec![0.0; m * k];
    // The polish's residual evaluations; no trace (the run gets one entry, the value returned).
    let mut counter = Counter::new(0, false);
    let mut rising = 0;
    let mut last = run.value;
    for _ in 0..max_steps {
        counter.count(1);
        if p.residuals(&x, &mut r).is_err() {
            break;
        }
        let v = sum_sq(&r);
        if !v.is_finite() {
            break;
        }
        if v < best.1 {
            best = (x.clone(), v);
            moved = true;
        }
        rising = if v >= last { rising + 1 } else { 0 };
        last = v;
        if rising >= 2 || v == 0.0 {
            break;
        }
        match p.jacobian(&x, &mut jac) {
            Some(Ok(())) => {}
            _ => break,
        }
        let e: Vec<f64> = (0..k)
            .map(|j| {
                let c = (0..m).map(|i| jac[i * k + j].powi(2)).sum::<f64>().sqrt();
                if c > 0.0 { c } else { 1.0 }
            })
            .collect();
        let a = faer::Mat::<f64>::from_fn(m, k, |i, j| jac[i * k + j] / e[j]);
        let b = faer::Mat::<f64>::from_fn(m, 1, |i, _| -r[i]);
        let z = a.col_piv_qr().solve_lstsq(&b);
        let step: Vec<f64> = (0..k).map(|j| z[(j, 0)] / e[j]).collect();
        if !step.iter().all(|s| s.is_finite()) {
            break;
        }
        for j in 0..k {
            x[j] += step[j];
        }
    }
    (run.x, run.value) = best;
    run.evaluations += counter.evaluations;
    run.trace.push(run.value);
    if moved {
        run.covariance = None;
    }
    run
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::EvalError;
    use crate::result::{StopReason, Trace};

    /// r = (x0 - 1, 10 (x1 - x0²)): Rosenbrock's residuals, minimum 0 at (1, 1).
    struct Rosen;
    impl LeastSquares for Rosen {
        fn dim(&self) -> usize {
            2
        }
        fn residual_count(&self) -> usize {
            2
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
            r[0] = x[0] - 1.0;
            r[1] = 10.0 * (x[1] - x[0] * x[0]);
            Ok(())
        }
        fn jacobian(&self, x: &[f64], jac: &mut [f64]) -> Option<Result<(), EvalError>> {
            jac.copy_from_slice(&[1.0, 0.0, -20.0 * x[0], 10.0]);
            Some(Ok(()))
        }
    }

    fn run_at(x: Vec<f64>, value: f64) -> SolverResult {
        SolverResult {
            x,
            value,
            evaluations: 7,
            iterations: 3,
            stop: StopReason::XtolConverged,
            trace: Trace::default(),
            covariance: None,
        }
    }

    #[test]
    fn gauss_newton_reaches_the_root_of_a_square_system() {
        // From (0.9, 0.8), r = (-0.1, -0.1): the step solving J p = -r with
        // J = [[1, 0], [-18, 10]] is p = (0.1, 0.19), x = (1, 0.99), r = (0, -0.1); the next,
        // with J = [[1, 0], [-20, 10]], is p = (0, 0.01): the root (1, 1), up to rounding.
        let r = gauss_newton_polish(&Rosen, run_at(vec![0.9, 0.8], 0.02), 8);
        assert!(
            (r.x[0] - 1.0).abs() < 1e-14 && (r.x[1] - 1.0).abs() < 1e-14,
            "{:?}",
            r.x
        );
        assert!(r.value < 1e-26, "{}", r.value);
        // Evaluations at the three points at least, at most the 8 steps, beside the run's 7.
        assert!((10..=15).contains(&r.evaluations), "{}", r.evaluations);
        assert_eq!((r.iterations, r.stop), (3, StopReason::XtolConverged));
        assert_eq!(r.trace.evaluated, vec![r.value]);
        assert!(r.covariance.is_none());
    }

    #[test]
    fn gauss_newton_keeps_the_run_when_no_step_improves() {
        // From (0, 0), |r|² = 1: the full step goes to (1, 0) with |r|² = 100 (x1 lags x0²),
        // the second rise in a row (the start's own value counts as not falling), so the
        // polish stops after two evaluations and the run's point stays.
        let r = gauss_newton_polish(&Rosen, run_at(vec![0.0, 0.0], 1.0), 8);
        assert_eq!((r.x, r.value, r.evaluations), (vec![0.0, 0.0], 1.0, 9));
        assert_eq!(r.trace.evaluated, vec![1.0]);
    }

    #[test]
    fn lm_restarted_adds_up_the_runs() {
        let opts = LmOptions::default();
        let one = levenberg_marquardt(&Rosen, &[-1.2, 1.0], None, &opts).unwrap();
        let r = lm_restarted(&Rosen, &[-1.2, 1.0], None, &opts, 12).unwrap();
        assert!(r.solution.value <= one.solution.value);
        assert!(r.solution.evaluations >= one.solution.evaluations);
        assert_eq!(r.solution.trace.len(), r.solution.trace.best.len());
        // A single run allowed is plain LM.
        // (Debug strings compare σ² = NaN, m = n here, as equal.)
        let single = lm_restarted(&Rosen, &[-1.2, 1.0], None, &opts, 1).unwrap();
        assert_eq!(format!("{single:?}"), format!("{one:?}"));
    }
}
