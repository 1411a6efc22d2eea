//! The skeleton that the Complex family ([`complex`](crate::complex()) and
//! [`complex_rf`](crate::complex_rf())) runs in: the option checks they share, the start
//! complex, the [`Tracker`] that counts and traces the evaluations, the loop with its stop
//! tests, and the [`SolverResult`]. Each method gives only what is its own ([`Method`]): its
//! option checks, its start design, its convergence test and one iteration.
//!
//! The run, in order:
//!
//! 1. checks: the problem against the bounds, `alpha > 0`, the method's own options, the
//!    target; then the start complex (the caller's rows, else the method's design of the
//!    population's size), refused if the budget cannot evaluate it;
//! 2. every start point evaluated in order (a method may stop at the first value at or below
//!    the target, [`Method::STOPS_IN_START`]);
//! 3. before each iteration: target reached, then the method's own test
//!    ([`Method::converged`]), then the budget (`evaluations >= max_evaluations`); otherwise one
//!    iteration ([`Method::iterate`], which may stop inside itself);
//! 4. the result: at the target the best point ever evaluated, else the method's answer
//!    ([`Method::answer`]); `iterations` counts the iterations begun.

use crate::common::{
    Population, Tracker, check_positive, check_problem, check_target, start_population,
};
use crate::error::OptError;
use crate::problem::{Bounds, Objective};
use crate::result::{SolverResult, StopReason};

/// The options every method of the family has.
pub(crate) struct Shared<'a> {
    /// Total objective evaluations, the start complex included.
    pub max_evaluations: usize,
    /// Reflection coefficient (checked > 0).
    pub alpha: f64,
    /// Population size rule (ignored when `initial_population` is given).
    pub population: Population,
    /// Start complex, one row per point.
    pub initial_population: Option<&'a [Vec<f64>]>,
    /// Stop as soon as a value `<= target` is evaluated.
    pub target: Option<f64>,
    /// Record one trace entry per evaluation.
    pub record_trace: bool,
}

/// The complex while a method runs: `k` points of dimension `n` (row-major, row `i` at
/// `pop[i n..(i + 1) n]`), the value the method keeps for each, and the tracker.
pub(crate) struct Points<'a, O: ?Sized> {
    /// Dimension.
    pub n: usize,
    /// Number of points.
    pub k: usize,
    /// The points, row-major.
    pub pop: Vec<f64>,
    /// The value kept for each point (the evaluated one; Complex-RF ages it).
    pub f: Vec<f64>,
    /// Counts and traces the evaluations, keeps the best point ever evaluated.
    pub tr: Tracker<'a, O>,
    max_evaluations: usize,
}

impl<O: Objective + ?Sized> Points<'_, O> {
    /// Point `i`.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.pop[i * self.n..(i + 1) * self.n]
    }

    /// Whether the budget allows another evaluation.
    pub fn budget_left(&self) -> bool {
        self.tr.evaluations() < self.max_evaluations
    }

    /// Point `i` replaced by `x`, with the value `v` kept for it.
    pub fn replace(&mut self, i: usize, x: &[f64], v: f64) {
        let n = self.n;
        self.pop[i * n..(i + 1) * n].copy_from_slice(x);
        self.f[i] = v;
    }
}

/// What a method of the family adds to the skeleton.
pub(crate) trait Method {
    /// Whether a start value at or below the target stops the run at once (the thesis's
    /// listing), rather than after the whole start complex is evaluated (Hopsan).
    const STOPS_IN_START: bool;

    /// The method's own option checks (after the problem's and `alpha`'s, before the target's).
    fn check(&self) -> Result<(), OptError>;

    /// The start design of `size` points, row-major, from `uniform`.
    fn draw(&self, size: usize, bounds: &Bounds, uniform: &mut impl FnMut() -> f64) -> Vec<f64>;

    /// Set-up once the start complex is evaluated (sizes of the scratch, constants of `k`).
    fn start<O: Objective + ?Sized>(&mut self, c: &Points<'_, O>);

    /// The method's stop test before an iteration (after the target's, before the budget's).
    fn converged<O: Objective + ?Sized>(
        &mut self,
        c: &Points<'_, O>,
        bounds: &Bounds,
    ) -> Option<StopReason>;

    /// One iteration; `Some` stops the run inside it.
    fn iterate<O: Objective + ?Sized>(
        &mut self,
        c: &mut Points<'_, O>,
        bounds: &Bounds,
        uniform: &mut impl FnMut() -> f64,
    ) -> Option<StopReason>;

    /// The point and value returned when the run stops other than at the target.
    fn answer<O: Objective + ?Sized>(&self, c: &Points<'_, O>) -> (Vec<f64>, f64);
}

/// Runs `method` on `obj` over `bounds` (see the module docs), with the uniforms in [0, 1)
/// from `uniform`.
pub(crate) fn run<O: Objective + ?Sized, M: Method>(
    obj: &O,
    bounds: &Bounds,
    shared: &Shared<'_>,
    method: &mut M,
    mut uniform: impl FnMut() -> f64,
) -> Result<SolverResult, OptError> {
    let n = obj.dim();
    check_problem(n, bounds)?;
    check_positive("alpha", shared.alpha)?;
    method.check()?;
    check_target(shared.target)?;
    let (pop, k) = start_population(
        shared.initial_population,
        shared.population,
        n,
        bounds,
        shared.max_evaluations,
        |size| method.draw(size, bounds, &mut uniform),
    )?;
    let tracker = Tracker::new(
        obj,
        n,
        shared.max_evaluations,
        shared.record_trace,
        shared.target,
    );
    let mut c = Points {
        n,
        k,
        pop,
        f: Vec::with_capacity(k),
        tr: tracker,
        max_evaluations: shared.max_evaluations,
    };
    let mut iterations = 0;
    let stop = 'run: {
        for i in 0..k {
            let v = c.tr.eval(&c.pop[i * n..(i + 1) * n]);
            c.f.push(v);
            if M::STOPS_IN_START && c.tr.target_reached() {
                break 'run StopReason::TargetReached;
            }
        }
        method.start(&c);
        loop {
            if c.tr.target_reached() {
                break StopReason::TargetReached;
            }
            if let Some(stop) = method.converged(&c, bounds) {
                break stop;
            }
            if !c.budget_left() {
                break StopReason::MaxEvaluations;
            }
            iterations += 1;
            if let Some(stop) = method.iterate(&mut c, bounds, &mut uniform) {
                break stop;
            }
        }
    };
    // At the target, the best point ever evaluated: for a method that stops at the first value
    // at or below the target, the point just evaluated (it improved on every earlier one).
    let (x, value) = if stop == StopReason::TargetReached {
        (c.tr.best_x.clone(), c.tr.best_value)
    } else {
        method.answer(&c)
    };
    Ok(SolverResult {
        x,
        value,
        evaluations: c.tr.counter.evaluations,
        iterations,
        stop,
        trace: c.tr.counter.trace,
        covariance: None,
    })
}
