//! Complex-RF: the Complex method with randomisation (R) and a forgetting factor (F).
//!
//! Sources: Box (1965), Computer Journal 8(1), for the method; Krus and Ölvander,
//! "Performance index and meta-optimization of a direct search optimization method",
//! Engineering Optimization 45(10), 2013, for the Complex-RF refinements (randomisation and a
//! forgetting factor, beta = gamma = 0.3); the public Hopsan optimiser (`Ops` library,
//! `WorkerComplexRF`) for the exact update rules, which are re-implemented here from that
//! description. Each rule below names its source.
//!
//! One iteration, with k points, widths `w_j = upper_j - lower_j` and the largest normalised
//! spread `s = max_j (max_i x_ij - min_i x_ij) / w_j` of the complex:
//!
//! 1. Stop if `s < spread_tolerance` (Hopsan `checkForConvergence`).
//! 2. Forgetting (Hopsan `applyForgettingFactor`, `initialize`): every stored value
//!    is raised by `(f_max - f_min) K_f` with `K_f = 1 - (alpha / 2)^(gamma / k)`, so a point
//!    grows worse the longer it stays and old points age out of the complex.
//! 3. Reflection of the worst point `x_w` through the centroid `x_c` of the others, plus a
//!    random term scaled by the spread (Hopsan `reflect`):
//!    `x_j = x_cj + alpha (x_cj - x_wj) + beta w_j s (r_j - 1/2)`, clamped; it replaces `x_w`.
//! 4. While the new point is still the worst, retraction number m = 0, 1, ... toward the
//!    centroid and, increasingly, the best `x_b` (Hopsan `retract`):
//!    `a1 = 1 - exp(-m / 5)`,
//!    `x_j = ((1 - a1) x_cj + a1 x_bj + x_j) / 2 + beta w_j s_m (r_j - 1/2)` with
//!    `s_m = s 10 / (9 + m)` (the random term shrinks with m, as in Hopsan), clamped; the spread
//!    test of step 1 is repeated after every retraction.
//!
//! Best and worst follow Hopsan's `calculateBestAndWorstId`: the first index of the largest
//! (worst) and of the smallest (best) stored value; if they coincide (all values equal),
//! worst = 0 and best = 1. Evaluations count every objective call, start complex included;
//! the run stops before an evaluation that would exceed `max_evaluations`. The result is the
//! best point ever evaluated (by true, un-aged value): forgetting may remove it from the complex.
//!
//! The noise rule of steps 3 and 4 is Hopsan's by default ([`NoiseScale::LargestSpread`]).
//! [`NoiseScale::CoordinateSpread`], this crate's option, scales the noise of coordinate j by
//! the complex's own range in j instead: with a bound active at the optimum, Hopsan's rule
//! keeps kicking the bounded coordinate off its bound by the spread of the other coordinates
//! and stalls (f - f* ≈ 1.6e-3 after 50 000 evaluations on the bounded test problem of
//! `tests/direct_search.rs`), where the per-coordinate rule converges in ~2 000-4 000; it also
//! reaches 4-D Rosenbrock about 5 times faster.
//!
//! Random stream: the start design (see [`Sampling`]) first, then n uniforms per reflection and
//! per retraction, in coordinate order.

use serde::{Deserialize, Serialize};

use crate::common::{Population, Sampling, sample_latin_hypercube, sample_uniform};
use crate::complex_family::{self, Method, Points, Shared};
use crate::error::OptError;
use crate::problem::{Bounds, Objective, clamp1};
use crate::random::Stream;
use crate::result::{SolverResult, StopReason};

/// Options of [`complex_rf`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComplexRfOptions {
    /// Total objective evaluations, the start complex included.
    pub max_evaluations: usize,
    /// Reflection coefficient (Box: 1.3).
    pub alpha: f64,
    /// Random factor beta of the reflection and retraction noise (Krus and Ölvander: 0.3).
    pub beta: f64,
    /// Forgetting factor gamma (Krus and Ölvander: 0.3); 0 switches forgetting off.
    pub gamma: f64,
    /// Population size rule (ignored when `initial_population` is given); default 2n.
    pub population: Population,
    /// Start design when no initial population is given.
    pub sampling: Sampling,
    /// How the random term is scaled by the spread of the complex.
    pub noise: NoiseScale,
    /// Start complex, one row per point.
    pub initial_population: Option<Vec<Vec<f64>>>,
    /// Stop when the largest normalised spread of the complex falls below this.
    pub spread_tolerance: f64,
    /// Stop as soon as a value `<= target` is evaluated.
    pub target: Option<f64>,
    /// Seed of the [`Stream::chacha8`] that draws the uniforms.
    pub seed: u64,
    /// Record one trace entry per evaluation.
    pub record_trace: bool,
}

impl Default for ComplexRfOptions {
    /// alpha 1.3, beta 0.3, gamma 0.3, 2n points, Latin hypercube start, spread tolerance
    /// 1e-6, 5000 evaluations, seed 0, trace on.
    fn default() -> Self {
        Self {
            max_evaluations: 5000,
            alpha: 1.3,
            beta: 0.3,
            gamma: 0.3,
            population: Population::TwiceDimension,
            sampling: Sampling::LatinHypercube,
            noise: NoiseScale::LargestSpread,
            initial_population: None,
            spread_tolerance: 1e-6,
            target: None,
            seed: 0,
            record_trace: true,
        }
    }
}

/// Scale of the random term `beta * scale_j * (r_j - 1/2)` in coordinate j.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[non_exhaustive]
pub enum NoiseScale {
    /// Hopsan's rule: `scale_j = w_j * s`, the width of coordinate j times the largest
    /// normalised spread s of the complex (all coordinates get noise of the same relative size).
    #[default]
    LargestSpread,
    /// `scale_j = max_i x_ij - min_i x_ij`, the complex's own spread in coordinate j, so a
    /// coordinate on which the complex has collapsed (e.g. onto a bound) gets no noise.
    CoordinateSpread,
}

/// The forgetting constant `K_f = 1 - (alpha / 2)^(gamma / k)` for k points.
pub fn forgetting_constant(alpha: f64, gamma: f64, k: usize) -> f64 {
    1.0 - (alpha / 2.0).powf(gamma / k as f64)
}

/// Minimises `obj` over `bounds` with Complex-RF (see the module docs), drawing uniforms from
/// [`Stream::chacha8`]`(opts.seed)`. `iterations` counts reflections.
pub fn complex_rf(
    obj: &impl Objective,
    bounds: &Bounds,
    opts: &ComplexRfOptions,
) -> Result<SolverResult, OptError> {
    let mut rng = Stream::chacha8(opts.seed);
    complex_rf_with_uniforms(obj, bounds, opts, || rng.uniform())
}

/// [`complex_rf`] with the uniforms in [0, 1) taken from `uniform` (a test hook).
pub fn complex_rf_with_uniforms(
    obj: &impl Objective,
    bounds: &Bounds,
    opts: &ComplexRfOptions,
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
    complex_family::run(obj, bounds, &shared, &mut Rf::new(opts), uniform)
}

/// Complex-RF's own part of a run: forgetting, one reflection and its retractions per
/// iteration, the spread test.
struct Rf<'a> {
    opts: &'a ComplexRfOptions,
    /// The forgetting constant `K_f` of the complex's size.
    kf: f64,
    /// The spread of the complex at the last test, which scales the next noise term.
    spread: f64,
    centroid: Vec<f64>,
    x_new: Vec<f64>,
}

impl<'a> Rf<'a> {
    fn new(opts: &'a ComplexRfOptions) -> Self {
        Self {
            opts,
            kf: 0.0,
            spread: 0.0,
            centroid: Vec::new(),
            x_new: Vec::new(),
        }
    }
}

impl Method for Rf<'_> {
    // Hopsan evaluates the whole start complex before its first test.
    const STOPS_IN_START: bool = false;

    fn check(&self) -> Result<(), OptError> {
        check_nonnegative("beta", self.opts.beta)?;
        check_nonnegative("gamma", self.opts.gamma)?;
        check_nonnegative("spread_tolerance", self.opts.spread_tolerance)
    }

    fn draw(&self, size: usize, bounds: &Bounds, uniform: &mut impl FnMut() -> f64) -> Vec<f64> {
        match self.opts.sampling {
            Sampling::Uniform => sample_uniform(size, bounds, uniform),
            Sampling::LatinHypercube => sample_latin_hypercube(size, bounds, uniform),
        }
    }

    fn start<O: Objective + ?Sized>(&mut self, c: &Points<'_, O>) {
        self.kf = forgetting_constant(self.opts.alpha, self.opts.gamma, c.k);
        self.centroid = vec![0.0; c.n];
        self.x_new = vec![0.0; c.n];
    }

    fn converged<O: Objective + ?Sized>(
        &mut self,
        c: &Points<'_, O>,
        bounds: &Bounds,
    ) -> Option<StopReason> {
        self.spread = max_normalised_spread(&c.pop, bounds);
        (self.spread < self.opts.spread_tolerance).then_some(StopReason::SpreadBelowTolerance)
    }

    fn iterate<O: Objective + ?Sized>(
        &mut self,
        c: &mut Points<'_, O>,
        bounds: &Bounds,
        uniform: &mut impl FnMut() -> f64,
    ) -> Option<StopReason> {
        let opts = self.opts;
        let (n, k) = (c.n, c.k);
        let (lo, hi) = (bounds.lower(), bounds.upper());
        let (centroid, x_new) = (&mut self.centroid, &mut self.x_new);
        // Forgetting: raise every stored value by (f_max - f_min) K_f.
        let (fmin, fmax) =
            c.f.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
        let raise = (fmax - fmin) * self.kf;
        if raise.is_finite() {
            for v in &mut c.f {
                *v += raise;
            }
        }
        let (_, idx_worst) = hopsan_best_and_worst(&c.f);
        centroid.fill(0.0);
        for (i, row) in c.pop.chunks_exact(n).enumerate() {
            if i != idx_worst {
                for (m, &v) in centroid.iter_mut().zip(row) {
                    *m += v;
                }
            }
        }
        for m in centroid.iter_mut() {
            *m /= (k - 1) as f64;
        }
        for j in 0..n {
            let m = centroid[j];
            let noise = opts.beta
                * noise_scale(opts.noise, &c.pop, bounds, j, self.spread)
                * (uniform() - 0.5);
            x_new[j] = clamp1(
                m + opts.alpha * (m - c.pop[idx_worst * n + j]) + noise,
                lo[j],
                hi[j],
            );
        }
        let v = c.tr.eval(x_new);
        c.replace(idx_worst, x_new, v);

        let mut retraction = 0usize;
        loop {
            if c.tr.target_reached() {
                return Some(StopReason::TargetReached);
            }
            let (idx_best, w) = hopsan_best_and_worst(&c.f);
            if w != idx_worst {
                return None;
            }
            self.spread = max_normalised_spread(&c.pop, bounds);
            if self.spread < opts.spread_tolerance {
                return Some(StopReason::SpreadBelowTolerance);
            }
            if !c.budget_left() {
                return Some(StopReason::MaxEvaluations);
            }
            let a1 = 1.0 - (-(retraction as f64) / 5.0).exp();
            for j in 0..n {
                let b = c.pop[idx_best * n + j];
                let noise = opts.beta
                    * noise_scale(opts.noise, &c.pop, bounds, j, self.spread)
                    * (10.0 / (9.0 + retraction as f64))
                    * (uniform() - 0.5);
                x_new[j] = clamp1(
                    ((1.0 - a1) * centroid[j] + a1 * b + x_new[j]) / 2.0 + noise,
                    lo[j],
                    hi[j],
                );
            }
            retraction += 1;
            let v = c.tr.eval(x_new);
            c.replace(idx_worst, x_new, v);
        }
    }

    /// The best point ever evaluated, by its true value (forgetting may have removed it from
    /// the complex).
    fn answer<O: Objective + ?Sized>(&self, c: &Points<'_, O>) -> (Vec<f64>, f64) {
        (c.tr.best_x.clone(), c.tr.best_value)
    }
}

fn check_nonnegative(name: &'static str, v: f64) -> Result<(), OptError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(OptError::InvalidOption {
            name,
            reason: format!("must be finite and >= 0, got {v}"),
        })
    }
}

/// `w_j s` or the complex's range in coordinate j, see [`NoiseScale`].
fn noise_scale(rule: NoiseScale, pop: &[f64], bounds: &Bounds, j: usize, spread: f64) -> f64 {
    match rule {
        NoiseScale::LargestSpread => bounds.width(j) * spread,
        NoiseScale::CoordinateSpread => {
            let n = bounds.dim();
            let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
            for row in pop.chunks_exact(n) {
                a = a.min(row[j]);
                b = b.max(row[j]);
            }
            b - a
        }
    }
}

/// `max_j (max_i x_ij - min_i x_ij) / (upper_j - lower_j)` over coordinates that are not fixed
/// (0 if all are fixed).
pub(crate) fn max_normalised_spread(pop: &[f64], bounds: &Bounds) -> f64 {
    let n = bounds.dim();
    let mut spread: f64 = 0.0;
    for j in 0..n {
        let w = bounds.width(j);
        if w == 0.0 {
            continue;
        }
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for row in pop.chunks_exact(n) {
            a = a.min(row[j]);
            b = b.max(row[j]);
        }
        spread = spread.max((b - a) / w);
    }
    spread
}

/// Hopsan's rule: first index of the smallest (best) and of the largest (worst) value; when
/// they coincide, best = 1 and worst = 0.
pub(crate) fn hopsan_best_and_worst(f: &[f64]) -> (usize, usize) {
    let (mut ib, mut iw) = (0, 0);
    for (i, &v) in f.iter().enumerate().skip(1) {
        if v > f[iw] {
            iw = i;
        }
        if v < f[ib] {
            ib = i;
        }
    }
    if ib == iw { (1, 0) } else { (ib, iw) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::FnObjective;

    #[test]
    fn forgetting_constant_matches_hand_value() {
        // K_f = 1 - 0.65^(0.3/4); ln 0.65 = -0.4307829161, * 0.075 = -0.0323087187,
        // exp(..) = 0.9682076, so K_f = 0.0317924.
        let kf = forgetting_constant(1.3, 0.3, 4);
        assert!((kf - 0.031_792_4).abs() < 1e-7, "{kf}");
        assert_eq!(forgetting_constant(1.3, 0.0, 4), 0.0);
    }

    #[test]
    fn spread_is_the_largest_range_over_width() {
        let b = Bounds::new(vec![0.0, 0.0, 5.0], vec![10.0, 1.0, 5.0]).unwrap();
        // ranges: 4/10, 0.5/1, fixed coordinate skipped
        let pop = [1.0, 0.25, 5.0, 5.0, 0.75, 5.0, 3.0, 0.5, 5.0];
        assert_eq!(max_normalised_spread(&pop, &b), 0.5);
    }

    #[test]
    fn hopsan_tie_rule() {
        assert_eq!(hopsan_best_and_worst(&[1.0, 1.0, 1.0]), (1, 0));
        assert_eq!(hopsan_best_and_worst(&[2.0, 0.0, 3.0, 3.0]), (1, 2));
    }

    #[test]
    fn without_randomness_a_collapsed_complex_stops_on_spread() {
        // beta = 0 and every start point equal: spread 0 -> stop before any reflection.
        let f = FnObjective::new(2, |x: &[f64]| x[0] + x[1]);
        let b = Bounds::uniform(2, 0.0, 1.0).unwrap();
        let opts = ComplexRfOptions {
            initial_population: Some(vec![vec![0.5, 0.5]; 4]),
            ..ComplexRfOptions::default()
        };
        let r = complex_rf(&f, &b, &opts).unwrap();
        assert_eq!(r.stop, StopReason::SpreadBelowTolerance);
        assert_eq!(r.evaluations, 4);
        assert_eq!(r.iterations, 0);
        assert_eq!(r.value, 1.0);
    }

    #[test]
    fn evaluations_never_exceed_the_budget() {
        let f = FnObjective::new(3, |x: &[f64]| x.iter().map(|v| v * v).sum());
        let b = Bounds::uniform(3, -1.0, 2.0).unwrap();
        for budget in [6, 7, 50, 333] {
            let opts = ComplexRfOptions {
                max_evaluations: budget,
                spread_tolerance: 0.0,
                ..ComplexRfOptions::default()
            };
            let r = complex_rf(&f, &b, &opts).unwrap();
            assert_eq!(r.evaluations, budget);
            assert_eq!(r.stop, StopReason::MaxEvaluations);
            let min = r
                .trace
                .evaluated
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            assert_eq!(r.value, min);
        }
    }
}
