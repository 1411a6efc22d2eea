//! The solvers of the identification on the free parameters: LM (restarted, with a
//! Gauss-Newton polish), the thesis's Complex method on its fitness, and the hybrid.

use super::problem::{Problem, ThesisFitness};
use super::{IdentifyError, IdentifyOptions, SolverKind, SolverStats};
use faer::linalg::solvers::SolveLstsq;
use rayon::prelude::*;
use tau_opt::{
    Bounds, ComplexOptions, HybridOptions, LeastSquares, LmOptions, LmResult, OptError, Stream,
    complex, hybrid, levenberg_marquardt, restarts, run_seed,
};

/// The solver's answer: the free parameters and its statistics.
pub(super) struct Solved {
    pub xf: Vec<f64>,
    pub stats: SolverStats,
}

/// LM runs from the end of the previous one at most (see [`lm_restarted`]).
const LM_RESTARTS: usize = 12;

/// LM from `x0`, restarted from its own end point while a run lowers the value to less than
/// half: on a curved, ill-conditioned valley MINPACK's trust region collapses and LM stops on
/// its step tolerance far from the minimum, and a fresh trust region goes on from there.
/// Evaluations and traces of all runs are added up in the result.
fn lm_restarted(problem: &Problem<'_>, x0: &[f64], opts: &LmOptions) -> Result<LmResult, OptError> {
    let mut res = levenberg_marquardt(problem, x0, None, opts)?;
    for _ in 1..LM_RESTARTS {
        let used = res.solution.evaluations;
        if used >= opts.max_evaluations || res.solution.value == 0.0 {
            break;
        }
        let more = LmOptions {
            max_evaluations: opts.max_evaluations - used,
            ..opts.clone()
        };
        let next = levenberg_marquardt(problem, &res.solution.x, None, &more)?;
        let improved = next.solution.value < 0.5 * res.solution.value;
        let better = next.solution.value < res.solution.value;
        let mut trace = std::mem::take(&mut res.solution.trace);
        trace
            .evaluated
            .extend_from_slice(&next.solution.trace.evaluated);
        trace.best.extend_from_slice(&next.solution.trace.best);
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

/// Gauss-Newton steps after LM, at most this many.
const GN_STEPS: usize = 8;

/// Full Gauss-Newton steps `x <- x - (J E^-1)^+ r / E` from `xf` (E the column norms), keeping
/// the best point seen: returns it, its `|W r|^2` and the residual evaluations used.
///
/// Where a grown base set holds parameters seen only through second-order effects, LM's trust
/// region crawls along the curved valley, while the undamped steps, after a first step that
/// may overshoot, converge quadratically; only an improvement on LM's point is kept, so the
/// polish cannot make the estimate worse.
fn gauss_newton_polish(problem: &Problem<'_>, xf: &[f64], value: f64) -> (Vec<f64>, f64, usize) {
    let m = problem.residual_count();
    let k = problem.dim();
    let mut best = (xf.to_vec(), value);
    let mut x = xf.to_vec();
    let mut r = vec![0.0; m];
    let mut jac = vec![0.0; m * k];
    let mut evaluations = 0;
    let mut rising = 0;
    let mut last = value;
    for _ in 0..GN_STEPS {
        evaluations += 1;
        if problem.residuals(&x, &mut r).is_err() {
            break;
        }
        let v: f64 = r.iter().map(|a| a * a).sum();
        if !v.is_finite() {
            break;
        }
        if v < best.1 {
            best = (x.clone(), v);
        }
        rising = if v >= last { rising + 1 } else { 0 };
        last = v;
        if rising >= 2 || v == 0.0 {
            break;
        }
        match problem.jacobian(&x, &mut jac) {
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
    (best.0, best.1, evaluations)
}

fn best_index(values: &[f64]) -> usize {
    let key = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if key(v) < key(values[best]) {
            best = i;
        }
    }
    best
}

pub(super) fn solve(
    problem: &Problem<'_>,
    bounds: &Bounds,
    opts: &IdentifyOptions,
) -> Result<Solved, IdentifyError> {
    let x0: Vec<f64> = problem.free.iter().map(|&i| problem.base[i]).collect();
    match opts.solver {
        SolverKind::Lm => {
            // A random start where the residuals cannot be computed (a pose out of reach of
            // the trial machine) is a failed run of value +infinity; the run from nominal
            // must start.
            let runs: Vec<Result<LmResult, OptError>> = (0..opts.restarts)
                .into_par_iter()
                .map(|run| {
                    let start = if run == 0 {
                        x0.clone()
                    } else {
                        let mut u = Stream::chacha8(run_seed(opts.seed, run));
                        problem
                            .free
                            .iter()
                            .map(|&j| u.uniform_in(bounds.lower()[j], bounds.upper()[j]))
                            .collect()
                    };
                    lm_restarted(problem, &start, &opts.lm)
                })
                .collect();
            let mut ok: Vec<Option<LmResult>> = Vec::with_capacity(runs.len());
            for (run, r) in runs.into_iter().enumerate() {
                match r {
                    Ok(r) => ok.push(Some(r)),
                    Err(OptError::StartNotEvaluable { .. }) if run > 0 => ok.push(None),
                    Err(e) => return Err(e.into()),
                }
            }
            let values: Vec<f64> = ok
                .iter()
                .map(|r| r.as_ref().map_or(f64::INFINITY, |r| r.solution.value))
                .collect();
            let best = best_index(&values);
            let Some(best_run) = &ok[best] else {
                // Run 0 always has a result and ties go to the lowest index, so this is not
                // reached; it is an error rather than a panic all the same.
                return Err(IdentifyError::AtEstimate {
                    source: tau_opt::EvalError::Infeasible {
                        reason: "no Levenberg-Marquardt run could start".to_string(),
                    },
                });
            };
            let evaluations: usize = ok.iter().flatten().map(|r| r.solution.evaluations).sum();
            let s = &best_run.solution;
            let (xf, value, gn_evaluations) = gauss_newton_polish(problem, &s.x, s.value);
            let mut trace = s.trace.evaluated.clone();
            trace.push(value);
            Ok(Solved {
                xf,
                stats: SolverStats {
                    solver: SolverKind::Lm,
                    objective: "weighted sum of squares".to_string(),
                    value,
                    evaluations: evaluations + gn_evaluations,
                    iterations: s.iterations,
                    stop: s.stop,
                    runs: ok.len(),
                    best_run: best,
                    run_values: values,
                    trace,
                    rank_rounds: 1,
                },
            })
        }
        SolverKind::Complex => {
            let free_bounds = sub_bounds(bounds, &problem.free)?;
            let obj = ThesisFitness(problem);
            let r = restarts(opts.restarts, opts.seed, None, |seed| {
                complex(
                    &obj,
                    &free_bounds,
                    &ComplexOptions {
                        seed,
                        ..opts.complex.clone()
                    },
                )
            })?;
            Ok(Solved {
                xf: r.best.x.clone(),
                stats: SolverStats {
                    solver: SolverKind::Complex,
                    objective: "thesis fitness".to_string(),
                    value: r.best.value,
                    evaluations: r.total_evaluations,
                    iterations: r.best.iterations,
                    stop: r.best.stop,
                    runs: r.runs.len(),
                    best_run: r.best_index,
                    run_values: r.runs.iter().map(|s| s.value).collect(),
                    trace: r.best.trace.evaluated.clone(),
                    rank_rounds: 1,
                },
            })
        }
        SolverKind::Hybrid => {
            let free_bounds = sub_bounds(bounds, &problem.free)?;
            let h = hybrid(
                problem,
                &free_bounds,
                &HybridOptions {
                    runs: opts.restarts,
                    master_seed: opts.seed,
                    lm: opts.lm.clone(),
                    ..HybridOptions::default()
                },
            )?;
            let s = &h.local.solution;
            let mut trace = h.global.best.trace.evaluated.clone();
            trace.extend_from_slice(&s.trace.evaluated);
            Ok(Solved {
                xf: s.x.clone(),
                stats: SolverStats {
                    solver: SolverKind::Hybrid,
                    objective: "weighted sum of squares".to_string(),
                    value: s.value,
                    evaluations: h.global.total_evaluations + s.evaluations,
                    iterations: s.iterations,
                    stop: s.stop,
                    runs: h.global.runs.len(),
                    best_run: h.global.best_index,
                    run_values: h.global.runs.iter().map(|r| r.value).collect(),
                    trace,
                    rank_rounds: 1,
                },
            })
        }
    }
}

fn sub_bounds(b: &Bounds, free: &[usize]) -> Result<Bounds, OptError> {
    Bounds::new(
        free.iter().map(|&i| b.lower()[i]).collect(),
        free.iter().map(|&i| b.upper()[i]).collect(),
    )
}
