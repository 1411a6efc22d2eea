//! The thesis's Complex method, exactly as its appendix `complexmethod` prints it.
//!
//! The thesis maximises a fitness (fitness = -error); this crate minimises f = -fitness, so
//! "worst" is the largest f and "best" the smallest. With `x_c` the centroid of all points but
//! the worst `x_w`, and `x_b` the best:
//!
//! - reflection: `x_new = x_c + alpha (x_c - x_w)`, `alpha = 1.3`, clamped to the bounds;
//! - while `x_new` is still worse than `x_w` (and the budget lasts), with k_r = 1, 2, ...:
//!   `epsilon = (n_r / (n_r + k_r - 1))^((n_r + k_r - 1) / n_r)`, `n_r = 4`, one uniform `R`
//!   per retraction (shared by all coordinates), and
//!   `x_new = (x_new + epsilon x_c + (1 - epsilon) x_b) / 2 + (x_c - x_b)(1 - epsilon)(2R - 1)`,
//!   clamped again; the first retraction (epsilon = 1) is the midpoint of x_new and x_c;
//! - `x_new` replaces `x_w`, whatever its value, and the loop goes on.
//!
//! Source: the thesis's appendix listing `complexmethod` (with the OCR losses restored as in
//! the issue), which this module follows statement by statement; Box (1965), "A new method of
//! constrained optimization and a comparison with other methods", Computer Journal 8(1),
//! 42-52, for the method and alpha = 1.3.
//!
//! ## Evaluation count
//! The listing starts `gen = 1`, adds 1 per evaluation (the initial population included) and
//! evaluates inside the loop only while `gen < gen_max`, so it makes `gen_max - 1` evaluations.
//! Here `max_evaluations = N` is that total: a run makes exactly `N` objective evaluations
//! (`gen_max = N + 1`), unless the target stops it earlier. The thesis's "number of
//! generations 2000" is `gen_max = 2000`, i.e. `max_evaluations = 1999`
//! ([`ComplexOptions::from_generations`]). `N` smaller than the population is refused
//! ([`OptError::BudgetTooSmall`]) instead of silently overrunning the budget as the listing would.
//!
//! ## Deliberate deviations
//! - NaN values are treated as +infinity (MATLAB's `max`/`min` skip NaN, which would keep a NaN
//!   point in the complex forever).
//! - The optional `target` (not in the thesis) stops the run after the first evaluation whose
//!   value is `<= target`.

use serde::{Deserialize, Serialize};

use crate::common::{Population, check_positive, sample_uniform};
use crate::complex_family::{self, Method, Points, Shared};
use crate::error::OptError;
use crate::problem::{Bounds, Objective, clamp1};
use crate::random::Stream;
use crate::result::{SolverResult, StopReason};

/// Options of [`complex`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComplexOptions {
    /// Total objective evaluations, the initial population included (the listing's
    /// `gen_max - 1`).
    pub max_evaluations: usize,
    /// Reflection coefficient (thesis and Box: 1.3).
    pub alpha: f64,
    /// Retraction constant n_r of epsilon (thesis: 4).
    pub n_r: f64,
    /// Population size rule (ignored when `initial_population` is given).
    pub population: Population,
    /// Start complex, one row per point (the listing's `x_start`); drawn uniformly if `None`.
    pub initial_population: Option<Vec<Vec<f64>>>,
    /// Stop as soon as a value `<= target` is evaluated (not in the thesis).
    pub target: Option<f64>,
    /// Seed of the [`Stream::chacha8`] that draws the uniforms.
    pub seed: u64,
    /// Record one trace entry per evaluation.
    pub record_trace: bool,
}

impl Default for ComplexOptions {
    /// The thesis settings: 2000 generations (1999 evaluations), alpha 1.3, n_r 4,
    /// `round(1.5 (n + 1))` points, seed 0, trace on.
    fn default() -> Self {
        Self::from_generations(2000)
    }
}

impl ComplexOptions {
    /// The thesis settings for a run of `gen_max` "generations" (`gen_max - 1` evaluations).
    pub fn from_generations(gen_max: usize) -> Self {
        Self {
            max_evaluations: gen_max.saturating_sub(1),
            alpha: 1.3,
            n_r: 4.0,
            population: Population::ThesisCode,
            initial_population: None,
            target: None,
            seed: 0,
            record_trace: true,
        }
    }
}

/// `epsilon = (n_r / (n_r + k_r - 1))^((n_r + k_r - 1) / n_r)` for retraction `k_r` (1-based).
pub fn retraction_epsilon(n_r: f64, k_r: usize) -> f64 {
    let a = n_r + k_r as f64 - 1.0;
    (n_r / a).powf(a / n_r)
}

/// Minimises `obj` over `bounds` with the thesis's Complex method (see the module docs),
/// drawing uniforms from [`Stream::chacha8`]`(opts.seed)`.
///
/// `iterations` counts reflections; the trace has one entry per evaluation.
pub fn complex(
    obj: &impl Objective,
    bounds: &Bounds,
    opts: &ComplexOptions,
) -> Result<SolverResult, OptError> {
    let mut rng = Stream::chacha8(opts.seed);
    complex_with_uniforms(obj, bounds, opts, || rng.uniform())
}

/// [`complex`] with the uniform random numbers taken from `uniform` instead of the seeded
/// generator: the hook with which tests replay a fixed random stream.
///
/// `uniform` must return values in [0, 1). It is called n_pop * n times for the start complex
/// (unless `initial_population` is given), point by point and coordinate by coordinate, then
/// once per retraction (also for the first, whose random term vanishes, as in the listing).
pub fn complex_with_uniforms(
    obj: &impl Objective,
    bounds: &Bounds,
    opts: &ComplexOptions,
    uniform: impl FnMut() -> f64,
) -> Result<SolverResult, OptError> {
    let shared = Shared {
        max_evaluations: opts.max_evaluations,
        alpha: opts.alpha,
        population: opts.population,
        initial_population: opts.initial_population.as_deref(),
        target: opts.target,
        record_trace: opts.record_trace,
    };
    complex_family::run(obj, bounds, &shared, &mut Listing::new(opts), uniform)
}

/// The listing's own part of a run: one reflection and its retractions per iteration.
///
/// The listing counts `gen` from 1 and evaluates while `gen < gen_max`, `gen_max =
/// max_evaluations + 1`: that is the skeleton's `evaluations < max_evaluations`.
struct Listing {
    alpha: f64,
    n_r: f64,
    centroid: Vec<f64>,
    x_best: Vec<f64>,
    x_new: Vec<f64>,
    /// epsilon depends only on k_r, so each value is computed once (powf is the costliest
    /// operation of a retraction).
    epsilons: Vec<f64>,
}

impl Listing {
    fn new(opts: &ComplexOptions) -> Self {
        Self {
            alpha: opts.alpha,
            n_r: opts.n_r,
            centroid: Vec::new(),
            x_best: Vec::new(),
            x_new: Vec::new(),
            epsilons: Vec::new(),
        }
    }
}

impl Method for Listing {
    // The listing checks the target after every evaluation, the start complex's included.
    const STOPS_IN_START: bool = true;

    fn check(&self) -> Result<(), OptError> {
        check_positive("n_r", self.n_r)
    }

    fn draw(&self, size: usize, bounds: &Bounds, uniform: &mut impl FnMut() -> f64) -> Vec<f64> {
        sample_uniform(size, bounds, uniform)
    }

    fn start<O: Objective + ?Sized>(&mut self, c: &Points<'_, O>) {
        self.centroid = vec![0.0; c.n];
        self.x_best = vec![0.0; c.n];
        self.x_new = vec![0.0; c.n];
    }

    fn converged<O: Objective + ?Sized>(
        &mut self,
        _: &Points<'_, O>,
        _: &Bounds,
    ) -> Option<StopReason> {
        None
    }

    fn iterate<O: Objective + ?Sized>(
        &mut self,
        c: &mut Points<'_, O>,
        bounds: &Bounds,
        uniform: &mut impl FnMut() -> f64,
    ) -> Option<StopReason> {
        let (n, n_pop) = (c.n, c.k);
        let (lo, hi) = (bounds.lower(), bounds.upper());
        let (centroid, x_best, x_new) = (&mut self.centroid, &mut self.x_best, &mut self.x_new);
        let (idx_best, idx_worst) = best_and_worst(&c.f);
        let f_worst = c.f[idx_worst];
        x_best.copy_from_slice(c.point(idx_best));
        // x_centroid = (sum(x_pop) - x_worst) / (n_pop - 1), summed row by row as MATLAB does.
        centroid.fill(0.0);
        for row in c.pop.chunks_exact(n) {
            for (s, &v) in centroid.iter_mut().zip(row) {
                *s += v;
            }
        }
        for j in 0..n {
            centroid[j] = (centroid[j] - c.pop[idx_worst * n + j]) / (n_pop - 1) as f64;
        }
        // x_new = x_centroid + alpha (x_centroid - x_worst), clamped.
        for j in 0..n {
            let m = centroid[j];
            x_new[j] = clamp1(
                m + self.alpha * (m - c.pop[idx_worst * n + j]),
                lo[j],
                hi[j],
            );
        }
        let mut f_new = c.tr.eval(x_new);
        if c.tr.target_reached() {
            return Some(StopReason::TargetReached);
        }
        // fit_new < fit_worst  <=>  f_new > f_worst: still the worst point.
        let mut k_r = 1;
        while f_new > f_worst && c.budget_left() {
            if self.epsilons.len() < k_r {
                self.epsilons.push(retraction_epsilon(self.n_r, k_r));
            }
            let epsilon = self.epsilons[k_r - 1];
            k_r += 1;
            let r = uniform();
            for j in 0..n {
                let (m, b) = (centroid[j], x_best[j]);
                let v = (x_new[j] + epsilon * m + (1.0 - epsilon) * b) / 2.0
                    + (m - b) * (1.0 - epsilon) * (2.0 * r - 1.0);
                x_new[j] = clamp1(v, lo[j], hi[j]);
            }
            f_new = c.tr.eval(x_new);
            if c.tr.target_reached() {
                return Some(StopReason::TargetReached);
            }
        }
        c.replace(idx_worst, x_new, f_new);
        None
    }

    /// `[fit_best idx_best] = max(fit_pop)`: the first point of smallest f in the final complex.
    fn answer<O: Objective + ?Sized>(&self, c: &Points<'_, O>) -> (Vec<f64>, f64) {
        let (idx_best, _) = best_and_worst(&c.f);
        (c.point(idx_best).to_vec(), c.f[idx_best])
    }
}

/// Index of the first smallest and of the first largest value, as MATLAB's `max(fitness)` and
/// `min(fitness)` return them for fitness = -f (the first index on ties).
pub(crate) fn best_and_worst(f: &[f64]) -> (usize, usize) {
    let (mut ib, mut iw) = (0, 0);
    for (i, &v) in f.iter().enumerate().skip(1) {
        if v < f[ib] {
            ib = i;
        }
        if v > f[iw] {
            iw = i;
        }
    }
    (ib, iw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::FnObjective;

    #[test]
    fn epsilon_sequence_matches_the_formula_by_hand() {
        // k_r = 1: (4/4)^(4/4) = 1, so the first retraction has no random term.
        assert_eq!(retraction_epsilon(4.0, 1), 1.0);
        // k_r = 2: (4/5)^(5/4) = 0.8 * 0.8^(1/4) = 0.8 * 0.9457416090031758 = 0.7565932872025406
        assert!((retraction_epsilon(4.0, 2) - 0.756_593_287_202_540_6).abs() < 1e-15);
        // k_r = 5: (4/8)^(8/4) = 0.25
        assert!((retraction_epsilon(4.0, 5) - 0.25).abs() < 1e-15);
    }

    #[test]
    fn best_and_worst_take_the_first_index_on_ties() {
        assert_eq!(best_and_worst(&[2.0, 1.0, 3.0, 1.0, 3.0]), (1, 2));
        assert_eq!(best_and_worst(&[5.0, 5.0]), (0, 0));
    }

    fn sphere() -> FnObjective<impl Fn(&[f64]) -> f64 + Sync> {
        FnObjective::new(2, |x: &[f64]| x[0] * x[0] + x[1] * x[1])
    }

    #[test]
    fn a_run_makes_exactly_max_evaluations_evaluations() {
        let b = Bounds::uniform(2, -1.0, 1.0).unwrap();
        for n_eval in [5, 6, 37, 200] {
            let opts = ComplexOptions {
                max_evaluations: n_eval,
                ..ComplexOptions::default()
            };
            let r = complex(&sphere(), &b, &opts).unwrap();
            assert_eq!(r.evaluations, n_eval);
            assert_eq!(r.trace.len(), n_eval);
            assert_eq!(r.stop, StopReason::MaxEvaluations);
            // The reported value is the smallest value evaluated.
            let min = r
                .trace
                .evaluated
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            assert_eq!(r.value, min);
        }
        // The thesis's 2000 generations are 1999 evaluations.
        let r = complex(&sphere(), &b, &ComplexOptions::default()).unwrap();
        assert_eq!(r.evaluations, 1999);
    }

    #[test]
    fn bad_input_gives_typed_errors() {
        let b = Bounds::uniform(2, -1.0, 1.0).unwrap();
        let small = ComplexOptions {
            max_evaluations: 4,
            ..ComplexOptions::default()
        };
        assert_eq!(
            complex(&sphere(), &b, &small),
            Err(OptError::BudgetTooSmall {
                max_evaluations: 4,
                population: 5
            })
        );
        let b3 = Bounds::uniform(3, -1.0, 1.0).unwrap();
        assert!(matches!(
            complex(&sphere(), &b3, &ComplexOptions::default()),
            Err(OptError::DimensionMismatch { .. })
        ));
        let nan_start = ComplexOptions {
            initial_population: Some(vec![vec![0.0, 0.0], vec![f64::NAN, 0.5]]),
            ..ComplexOptions::default()
        };
        assert!(matches!(
            complex(&sphere(), &b, &nan_start),
            Err(OptError::NonFiniteStart { index: 2, .. })
        ));
        let bad_alpha = ComplexOptions {
            alpha: -1.0,
            ..ComplexOptions::default()
        };
        assert!(matches!(
            complex(&sphere(), &b, &bad_alpha),
            Err(OptError::InvalidOption { name: "alpha", .. })
        ));
    }
}
