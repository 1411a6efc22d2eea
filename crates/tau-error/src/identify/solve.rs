//! The solvers of the identification on the free parameters, composed from tau-opt's
//! combinators: LM (restarted from its end, then a Gauss-Newton polish), the thesis's Complex
//! method on its fitness, and the hybrid.

use super::problem::{Problem, ThesisFitness};
use super::{IdentifyError, IdentifyOptions, SolverKind, SolverStats};
use tau_opt::{
    Bounds, ComplexOptions, HybridOptions, OptError, RestartsResult, SolverResult, Stream, complex,
    gauss_newton_polish, hybrid, lm_restarted, restarts, restarts_indexed,
};

/// The solver's answer: the free parameters, its statistics and the best run as tau-opt
/// reports it.
pub(super) struct Solved {
    pub xf: Vec<f64>,
    pub stats: SolverStats,
    pub best: SolverResult,
}

/// LM runs from the end of the previous one at most ([`lm_restarted`]): enough for the
/// trust region to recover on the curved valleys of grown base sets.
const LM_RESTARTS: usize = 12;

/// Gauss-Newton steps after LM, at most this many ([`gauss_newton_polish`]).
const GN_STEPS: usize = 8;

/// The statistics of a solution from the combinator's result: the best run's value,
/// iterations, stop reason and trace, the evaluations of all runs, every run's final value.
fn solver_stats(solver: SolverKind, objective: &str, r: &RestartsResult) -> SolverStats {
    SolverStats {
        solver,
        objective: objective.to_string(),
        value: r.best.value,
        evaluations: r.total_evaluations,
        iterations: r.best.iterations,
        stop: r.best.stop,
        runs: r.runs.len(),
        best_run: r.best_index,
        run_values: r.runs.iter().map(|s| s.value).collect(),
        trace: r.best.trace.evaluated.clone(),
        rank_rounds: 1,
    }
}

/// `opts.restarts` LM runs, restarted from their ends, on `sum |W r|^2`: run 0 from the
/// current parameters `x0`, the others from seeded uniform points of the bounds; then the
/// Gauss-Newton polish of the best run.
///
/// A random start where the residuals cannot be computed (a pose out of reach of the trial
/// machine) is a failed run of value +infinity; the run from `x0` must start.
fn lm_runs(
    problem: &Problem<'_>,
    bounds: &Bounds,
    x0: &[f64],
    opts: &IdentifyOptions,
) -> Result<RestartsResult, OptError> {
    let runs = restarts_indexed(opts.restarts, opts.seed, None, |run, seed| {
        let start: Vec<f64> = if run == 0 {
            x0.to_vec()
        } else {
            let mut u = Stream::chacha8(seed);
            problem
                .free
                .iter()
                .map(|&j| u.uniform_in(bounds.lower()[j], bounds.upper()[j]))
                .collect()
        };
        match lm_restarted(problem, &start, None, &opts.lm, LM_RESTARTS) {
            Ok(r) => Ok(r.solution),
            Err(OptError::StartNotEvaluable { .. }) if run > 0 => {
                Ok(SolverResult::not_started(start))
            }
            Err(e) => Err(e),
        }
    })?;
    Ok(runs.refine_best(|best| gauss_newton_polish(problem, best, GN_STEPS)))
}

pub(super) fn solve(
    problem: &Problem<'_>,
    bounds: &Bounds,
    opts: &IdentifyOptions,
) -> Result<Solved, IdentifyError> {
    let x0: Vec<f64> = problem.free.iter().map(|&i| problem.base[i]).collect();
    let (objective, r) = match opts.solver {
        SolverKind::Lm => (
            "weighted sum of squares",
            lm_runs(problem, bounds, &x0, opts)?,
        ),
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
            ("thesis fitness", r)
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
            ("weighted sum of squares", h.combined())
        }
    };
    let stats = solver_stats(opts.solver, objective, &r);
    Ok(Solved {
        xf: r.best.x.clone(),
        stats,
        best: r.best,
    })
}

fn sub_bounds(b: &Bounds, free: &[usize]) -> Result<Bounds, OptError> {
    Bounds::new(
        free.iter().map(|&i| b.lower()[i]).collect(),
        free.iter().map(|&i| b.upper()[i]).collect(),
    )
}
