//! Global then local: Complex (or Complex-RF) inside the bounds, then Levenberg-Marquardt
//! from the best point found; over restarts ([`hybrid`]) or for one seeded run
//! ([`global_then_local`]).

use serde::{Deserialize, Serialize};

use crate::complex::{ComplexOptions, complex};
use crate::complex_rf::{ComplexRfOptions, complex_rf};
use crate::error::OptError;
use crate::lm::{LmOptions, LmResult, levenberg_marquardt};
use crate::problem::{Bounds, LeastSquares, Objective, SumOfSquares};
use crate::restarts::{RestartsResult, restarts};
use crate::result::SolverResult;

/// Which direct search the hybrid restarts; its `seed` is replaced by each run's seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum GlobalMethod {
    /// The thesis's Complex method.
    Complex(ComplexOptions),
    /// Complex-RF.
    ComplexRf(ComplexRfOptions),
}

impl GlobalMethod {
    /// One run of the direct search on `obj` inside `bounds` with the given seed.
    pub fn run(
        &self,
        obj: &impl Objective,
        bounds: &Bounds,
        seed: u64,
    ) -> Result<SolverResult, OptError> {
        match self {
            GlobalMethod::Complex(o) => complex(obj, bounds, &ComplexOptions { seed, ..o.clone() }),
            GlobalMethod::ComplexRf(o) => {
                complex_rf(obj, bounds, &ComplexRfOptions { seed, ..o.clone() })
            }
        }
    }
}

/// Options of [`hybrid`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HybridOptions {
    /// Direct search and its options.
    pub global: GlobalMethod,
    /// Number of independent direct-search runs.
    pub runs: usize,
    /// Master seed of the runs ([`run_seed`](crate::run_seed)).
    pub master_seed: u64,
    /// Success threshold reported per run (`value <= target`); it does not stop the runs.
    pub target: Option<f64>,
    /// Options of the final Levenberg-Marquardt polish.
    pub lm: LmOptions,
}

impl Default for HybridOptions {
    /// 8 Complex-RF runs with default options, master seed 0, default LM.
    fn default() -> Self {
        Self {
            global: GlobalMethod::ComplexRf(ComplexRfOptions::default()),
            runs: 8,
            master_seed: 0,
            target: None,
            lm: LmOptions::default(),
        }
    }
}

/// What [`hybrid`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HybridResult {
    /// The direct-search restarts.
    pub global: RestartsResult,
    /// Levenberg-Marquardt from the best restart's point, inside the same bounds.
    pub local: LmResult,
}

impl HybridResult {
    /// The restarts with Levenberg-Marquardt continuing the best run
    /// ([`SolverResult::continued_by`]): LM's point, value, iterations, stop reason and
    /// covariance, the best run's trace followed by LM's, and LM's evaluations added to the
    /// best run's and to the total. The per-run statistics are the direct-search runs'.
    pub fn combined(self) -> RestartsResult {
        let local = self.local.solution;
        self.global.refine_best(|best| best.continued_by(local))
    }
}

/// Restarts of the chosen direct search on `sum r_i^2` inside `bounds`, then LM (bounded by the
/// same box) from the best point. Deterministic for any number of rayon threads.
pub fn hybrid(
    p: &impl LeastSquares,
    bounds: &Bounds,
    opts: &HybridOptions,
) -> Result<HybridResult, OptError> {
    let obj = SumOfSquares(p);
    let global = restarts(opts.runs, opts.master_seed, opts.target, |seed| {
        opts.global.run(&obj, bounds, seed)
    })?;
    let local = levenberg_marquardt(p, &global.best.x, Some(bounds), &opts.lm)?;
    Ok(HybridResult { global, local })
}

/// What [`global_then_local`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalLocal {
    /// The direct-search run.
    pub global: SolverResult,
    /// Levenberg-Marquardt from its best point; an error (e.g. residuals that cannot be
    /// computed there) does not discard the global run.
    pub local: Result<LmResult, OptError>,
}

/// One run of `global` on `obj` inside `bounds` with `seed`, then LM on `p` (bounded by the
/// same box) from its best point: the hybrid for a global objective that is not `sum r_i^2`
/// (e.g. one that stays finite where the residuals cannot be computed), run by run.
pub fn global_then_local(
    obj: &impl Objective,
    p: &impl LeastSquares,
    bounds: &Bounds,
    global: &GlobalMethod,
    seed: u64,
    lm: &LmOptions,
) -> Result<GlobalLocal, OptError> {
    let global = global.run(obj, bounds, seed)?;
    let local = levenberg_marquardt(p, &global.x, Some(bounds), lm);
    Ok(GlobalLocal { global, local })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::EvalError;

    /// r = (x0 - 2, x1 + 1, 10 (x2 - x0²)); in the box below the minimum is (2, 0, 4), |r|² = 1.
    struct Three;
    impl LeastSquares for Three {
        fn dim(&self) -> usize {
            3
        }
        fn residual_count(&self) -> usize {
            3
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
            r[0] = x[0] - 2.0;
            r[1] = x[1] + 1.0;
            r[2] = 10.0 * (x[2] - x[0] * x[0]);
            Ok(())
        }
    }

    fn setup() -> (Bounds, GlobalMethod) {
        let b = Bounds::new(vec![-3.0, 0.0, -1.0], vec![3.0, 3.0, 9.0]).unwrap();
        let g = GlobalMethod::Complex(ComplexOptions {
            max_evaluations: 200,
            ..ComplexOptions::default()
        });
        (b, g)
    }

    #[test]
    fn global_then_local_is_one_seeded_run_then_lm_from_its_point() {
        let (b, g) = setup();
        let lm = LmOptions::default();
        let h = global_then_local(&SumOfSquares(&Three), &Three, &b, &g, 17, &lm).unwrap();
        let GlobalMethod::Complex(o) = &g else {
            unreachable!()
        };
        let alone = complex(
            &SumOfSquares(&Three),
            &b,
            &ComplexOptions {
                seed: 17,
                ..o.clone()
            },
        )
        .unwrap();
        assert_eq!(h.global, alone);
        let local = h.local.unwrap();
        let again = levenberg_marquardt(&Three, &alone.x, Some(&b), &lm).unwrap();
        assert_eq!(format!("{local:?}"), format!("{again:?}"));
        assert!((local.solution.value - 1.0).abs() < 1e-14);
    }

    #[test]
    fn combined_hybrid_continues_the_best_run_with_lm() {
        let (b, g) = setup();
        let opts = HybridOptions {
            global: g,
            runs: 3,
            master_seed: 5,
            ..HybridOptions::default()
        };
        let h = hybrid(&Three, &b, &opts).unwrap();
        let (global, local) = (h.global.clone(), h.local.solution.clone());
        let c = h.combined();
        assert_eq!(c.best.x, local.x);
        assert_eq!(c.best.value.to_bits(), local.value.to_bits());
        assert_eq!(
            (c.best.iterations, c.best.stop),
            (local.iterations, local.stop)
        );
        assert_eq!(
            c.total_evaluations,
            global.total_evaluations + local.evaluations
        );
        assert_eq!(
            c.best.evaluations,
            global.best.evaluations + local.evaluations
        );
        let mut trace = global.best.trace.evaluated.clone();
        trace.extend_from_slice(&local.trace.evaluated);
        assert_eq!(c.best.trace.evaluated, trace);
        assert_eq!((c.best_index, c.runs), (global.best_index, global.runs));
    }
}
