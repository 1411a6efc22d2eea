//! Gauss-Newton rounds on a linearisation that the caller holds, with Levenberg-Marquardt
//! where the linear model does not hold.
//!
//! A caller that fits the linear model `r(x0 + d) = r(x0) + J d` many times at one
//! linearisation `x0` (changing weights or the data used between fits) takes the estimate to
//! the non-linear optimum by rounds of Gauss-Newton: each round re-linearises at the previous
//! round's iterate. The rounds know the problem only through [`LinearizedProblem`]; they hold
//! the loop, its stop rules and the count.
//!
//! Round `r = 1, 2, ..., max_rounds` (round 0, the first linearisation and its first step, is
//! the caller's):
//!
//! 1. linearise at the estimate (the previous round's iterate);
//! 2. if the residuals there depart from those the previous round's linear model predicted by
//!    more than `linear_tolerance` standard deviations of the residuals, the linear model does
//!    not hold over that step: Levenberg-Marquardt from the estimate, and linearise again at
//!    its end;
//! 3. the Gauss-Newton step `d` of the linear fit at the linearisation, in standard deviations
//!    of each parameter: `max_j |d_j| / sqrt(var_j)` ([`GaussNewtonStep::in_std`]); +infinity
//!    when the normal matrix is singular;
//! 4. the caller's own changes of the problem (weights, data used: [`LinearizedProblem::adjust`]);
//! 5. if they changed nothing and the step is at most `step_tolerance`, the estimate stands at
//!    the linearisation point ([`StopReason::StepBelowTolerance`]);
//! 6. otherwise the linear fit's estimate is the next iterate.
//!
//! After `max_rounds` rounds without convergence, Levenberg-Marquardt finishes from the last
//! iterate ([`StopReason::MaxRounds`]). The residuals cannot say when to stop: along the
//! weakest directions a step of many standard deviations hardly changes them, so the test is
//! on the step in standard deviations of the parameters.
//!
//! Counts: every linearisation, and the residual evaluations, iterations and trace of every
//! Levenberg-Marquardt run (as its [`SolverResult`] reports them), through the one
//! [`Counter`](crate::counter::Counter).

use serde::{Deserialize, Serialize};

use crate::counter::Counter;
use crate::error::OptError;
use crate::result::{SolverResult, StopReason, Trace};

/// A least-squares problem that the rounds reach through its caller's linearisation.
///
/// The caller holds the estimate, its linearisation and the residuals its last linear fit
/// predicts; the rounds only ask for these steps, in the order of the module docs.
pub trait LinearizedProblem {
    /// What a step can fail with; it must take the rounds' own refusals ([`OptError`]).
    type Error: From<OptError>;

    /// Linearises at the current estimate: its residuals and Jacobian.
    fn linearize(&mut self) -> Result<(), Self::Error>;

    /// The largest departure of the residuals at the linearisation from those the previous
    /// linear fit predicted for this point, in standard deviations of the residuals.
    fn departure(&self) -> f64;

    /// The Gauss-Newton step of the linear fit at the linearisation over the parameters it
    /// moves; `None` when its normal matrix is singular.
    fn gauss_newton_step(&self) -> Option<GaussNewtonStep>;

    /// The caller's own changes of the problem in round `round` (1-based), after the step is
    /// measured and before the convergence test; whether they changed the problem.
    fn adjust(&mut self, round: usize) -> Result<bool, Self::Error>;

    /// The estimate stands at the linearisation point (the rounds converged).
    fn accept(&mut self) -> Result<(), Self::Error>;

    /// The linear fit becomes the next iterate; `changed` is what [`Self::adjust`] returned in
    /// this round. The caller keeps the residuals the linear model predicts there, for the next
    /// round's [`Self::departure`].
    fn advance(&mut self, changed: bool) -> Result<(), Self::Error>;

    /// Levenberg-Marquardt from the current estimate, which becomes its end point; the run's
    /// result (its evaluations, iterations, stop reason and trace are counted).
    fn polish(&mut self) -> Result<SolverResult, Self::Error>;
}

/// One Gauss-Newton step over the parameters it moves, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussNewtonStep {
    /// The linearisation point.
    pub from: Vec<f64>,
    /// The linear fit's estimate.
    pub to: Vec<f64>,
    /// The variance of each parameter by the linear model (`(N⁻¹)_jj` for whitened residuals).
    pub variance: Vec<f64>,
}

impl GaussNewtonStep {
    /// The largest move in standard deviations, `max_j |to_j - from_j| / sqrt(variance_j)`
    /// (0 for no parameter).
    pub fn in_std(&self) -> f64 {
        self.from
            .iter()
            .zip(&self.to)
            .zip(&self.variance)
            .map(|((a, b), v)| (b - a).abs() / v.sqrt())
            .fold(0.0, f64::max)
    }
}

/// Options of [`gauss_newton_rounds`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundsOptions {
    /// Rounds at most, each one linearisation (two where Levenberg-Marquardt polishes).
    pub max_rounds: usize,
    /// The departure from the linear model, in standard deviations of the residuals, above
    /// which Levenberg-Marquardt polishes (checked finite and >= 0).
    pub linear_tolerance: f64,
    /// The largest step of a converged round, in standard deviations of each parameter
    /// (checked finite and >= 0).
    pub step_tolerance: f64,
}

impl Default for RoundsOptions {
    /// 5 rounds, linear tolerance 0.1, step tolerance 1e-3.
    fn default() -> Self {
        Self {
            max_rounds: 5,
            linear_tolerance: 0.1,
            step_tolerance: 1e-3,
        }
    }
}

/// What [`gauss_newton_rounds`] returns. The estimate is the caller's (the problem holds it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundsResult {
    /// [`StopReason::StepBelowTolerance`] or [`StopReason::MaxRounds`].
    pub stop: StopReason,
    /// Rounds begun.
    pub rounds: usize,
    /// Linearisations ([`LinearizedProblem::linearize`] calls).
    pub linearizations: usize,
    /// Levenberg-Marquardt runs.
    pub polishes: usize,
    /// Residual evaluations of the Levenberg-Marquardt runs, added up.
    pub evaluations: usize,
    /// Iterations of the Levenberg-Marquardt runs, added up.
    pub iterations: usize,
    /// Why the last Levenberg-Marquardt run stopped (`None`: no run).
    pub polish_stop: Option<StopReason>,
    /// The Levenberg-Marquardt runs' traces, one after the other.
    pub trace: Trace,
}

/// The Gauss-Newton rounds on `p` (see the module docs), after the caller's round 0.
pub fn gauss_newton_rounds<P: LinearizedProblem + ?Sized>(
    p: &mut P,
    opts: &RoundsOptions,
) -> Result<RoundsResult, P::Error> {
    for (name, v) in [
        ("linear_tolerance", opts.linear_tolerance),
        ("step_tolerance", opts.step_tolerance),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(OptError::InvalidOption {
                name,
                reason: format!("must be finite and >= 0, got {v}"),
            }
            .into());
        }
    }
    let mut tally = Tally {
        counter: Counter::new(0, true),
        polishes: 0,
        iterations: 0,
        polish_stop: None,
    };
    let mut rounds = 0;
    let mut stop = StopReason::MaxRounds;
    for round in 1..=opts.max_rounds {
        rounds = round;
        tally.linearize(p)?;
        if p.departure() > opts.linear_tolerance {
            tally.polish(p)?;
            tally.linearize(p)?;
        }
        let step = p.gauss_newton_step().map_or(f64::INFINITY, |s| s.in_std());
        let changed = p.adjust(round)?;
        if !changed && step <= opts.step_tolerance {
            p.accept()?;
            stop = StopReason::StepBelowTolerance;
            break;
        }
        p.advance(changed)?;
    }
    if stop == StopReason::MaxRounds {
        tally.polish(p)?;
    }
    Ok(RoundsResult {
        stop,
        rounds,
        linearizations: tally.counter.jacobian_evaluations,
        polishes: tally.polishes,
        evaluations: tally.counter.evaluations,
        iterations: tally.iterations,
        polish_stop: tally.polish_stop,
        trace: tally.counter.trace,
    })
}

/// The rounds' count: linearisations as Jacobian evaluations, the runs' residual evaluations
/// and traces in the [`Counter`], their iterations and last stop beside it.
struct Tally {
    counter: Counter,
    polishes: usize,
    iterations: usize,
    polish_stop: Option<StopReason>,
}

impl Tally {
    fn linearize<P: LinearizedProblem + ?Sized>(&mut self, p: &mut P) -> Result<(), P::Error> {
        self.counter.count_jacobian();
        p.linearize()
    }

    fn polish<P: LinearizedProblem + ?Sized>(&mut self, p: &mut P) -> Result<(), P::Error> {
        let run = p.polish()?;
        self.polishes += 1;
        self.counter.count(run.evaluations);
        for &v in &run.trace.evaluated {
            self.counter.record(v);
        }
        self.iterations += run.iterations;
        self.polish_stop = Some(run.stop);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the rounds asked of the problem, in order.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Call {
        Linearize,
        Polish,
        Adjust(usize),
        Accept,
        Advance(bool),
    }

    /// A problem that answers from a script, per round: the departure after the round's first
    /// linearisation, the step in standard deviations (`None`: singular) and whether the
    /// round's adjustments change anything; each polish is the next of `runs`.
    struct Script {
        departure: Vec<f64>,
        step: Vec<Option<f64>>,
        changed: Vec<bool>,
        runs: Vec<SolverResult>,
        calls: Vec<Call>,
    }

    impl Script {
        /// The round in progress, 0-based: one `advance` ends every round that goes on.
        fn round(&self) -> usize {
            self.calls
                .iter()
                .filter(|c| matches!(c, Call::Advance(_)))
                .count()
        }
    }

    impl LinearizedProblem for Script {
        type Error = OptError;
        fn linearize(&mut self) -> Result<(), OptError> {
            self.calls.push(Call::Linearize);
            Ok(())
        }
        fn departure(&self) -> f64 {
            self.departure[self.round()]
        }
        fn gauss_newton_step(&self) -> Option<GaussNewtonStep> {
            self.step[self.round()].map(|s| GaussNewtonStep {
                // |2 s - 0| / sqrt(4) = s exactly.
                from: vec![0.0],
                to: vec![2.0 * s],
                variance: vec![4.0],
            })
        }
        fn adjust(&mut self, round: usize) -> Result<bool, OptError> {
            self.calls.push(Call::Adjust(round));
            Ok(self.changed[round - 1])
        }
        fn accept(&mut self) -> Result<(), OptError> {
            self.calls.push(Call::Accept);
            Ok(())
        }
        fn advance(&mut self, changed: bool) -> Result<(), OptError> {
            self.calls.push(Call::Advance(changed));
            Ok(())
        }
        fn polish(&mut self) -> Result<SolverResult, OptError> {
            self.calls.push(Call::Polish);
            Ok(self.runs.remove(0))
        }
    }

    /// An LM run of `evaluations` evaluations and `iterations` iterations that traced `trace`.
    fn run(evaluations: usize, iterations: usize, stop: StopReason, trace: &[f64]) -> SolverResult {
        let mut r = SolverResult::not_started(vec![0.0]);
        r.evaluations = evaluations;
        r.iterations = iterations;
        r.stop = stop;
        for &v in trace {
            r.trace.push(v);
        }
        r
    }

    use Call::*;

    #[test]
    fn a_departure_polishes_a_change_blocks_convergence_and_a_small_step_stops() {
        // Round 1: departure 0.5 > 0.1, so LM (7 evaluations, 3 iterations) and a second
        // linearisation; step 2 sd. Round 2: step 5e-4 sd, but the adjustments changed the
        // problem. Round 3: step 1e-4 sd, nothing changed: the estimate stands.
        let mut p = Script {
            departure: vec![0.5, 0.05, 0.0],
            step: vec![Some(2.0), Some(5e-4), Some(1e-4)],
            changed: vec![false, true, false],
            runs: vec![run(7, 3, StopReason::FtolConverged, &[4.0, 2.0])],
            calls: Vec::new(),
        };
        let r = gauss_newton_rounds(&mut p, &RoundsOptions::default()).unwrap();
        assert_eq!(
            p.calls,
            [
                Linearize,
                Polish,
                Linearize,
                Adjust(1),
                Advance(false),
                Linearize,
                Adjust(2),
                Advance(true),
                Linearize,
                Adjust(3),
                Accept
            ]
        );
        assert_eq!(r.stop, StopReason::StepBelowTolerance);
        assert_eq!((r.rounds, r.linearizations, r.polishes), (3, 4, 1));
        assert_eq!((r.evaluations, r.iterations), (7, 3));
        assert_eq!(r.polish_stop, Some(StopReason::FtolConverged));
        assert_eq!(r.trace.evaluated, [4.0, 2.0]);
    }

    #[test]
    fn rounds_used_up_end_with_lm_and_the_runs_add_up() {
        // Two rounds with a singular fit (step +infinity): LM in round 1 (departure 0.2) and
        // after the rounds; 7 + 5 evaluations, 3 + 1 iterations, the second run's stop, the
        // traces one after the other with the running best over both.
        let mut p = Script {
            departure: vec![0.2, 0.0],
            step: vec![None, None],
            changed: vec![false, false],
            runs: vec![
                run(7, 3, StopReason::FtolConverged, &[4.0, 2.0]),
                run(5, 1, StopReason::XtolConverged, &[3.0, 1.0]),
            ],
            calls: Vec::new(),
        };
        let opts = RoundsOptions {
            max_rounds: 2,
            ..RoundsOptions::default()
        };
        let r = gauss_newton_rounds(&mut p, &opts).unwrap();
        assert_eq!(
            p.calls,
            [
                Linearize,
                Polish,
                Linearize,
                Adjust(1),
                Advance(false),
                Linearize,
                Adjust(2),
                Advance(false),
                Polish
            ]
        );
        assert_eq!(r.stop, StopReason::MaxRounds);
        assert_eq!((r.rounds, r.linearizations, r.polishes), (2, 3, 2));
        assert_eq!((r.evaluations, r.iterations), (12, 4));
        assert_eq!(r.polish_stop, Some(StopReason::XtolConverged));
        assert_eq!(r.trace.evaluated, [4.0, 2.0, 3.0, 1.0]);
        assert_eq!(r.trace.best, [4.0, 2.0, 2.0, 1.0]);
    }

    #[test]
    fn the_tolerances_are_inclusive_and_nan_departs_nothing() {
        // A departure equal to the tolerance (or NaN) keeps the linear model; a step equal to
        // the tolerance converges.
        for departure in [0.1, f64::NAN] {
            let mut p = Script {
                departure: vec![departure],
                step: vec![Some(1e-3)],
                changed: vec![false],
                runs: Vec::new(),
                calls: Vec::new(),
            };
            let r = gauss_newton_rounds(&mut p, &RoundsOptions::default()).unwrap();
            assert_eq!(p.calls, [Linearize, Adjust(1), Accept]);
            assert_eq!(r.stop, StopReason::StepBelowTolerance);
            assert_eq!((r.linearizations, r.polishes, r.evaluations), (1, 0, 0));
            assert_eq!(r.polish_stop, None);
        }
    }

    #[test]
    fn no_rounds_is_lm_alone_and_bad_tolerances_are_refused() {
        let mut p = Script {
            departure: Vec::new(),
            step: Vec::new(),
            changed: Vec::new(),
            runs: vec![run(9, 2, StopReason::GtolConverged, &[1.0])],
            calls: Vec::new(),
        };
        let opts = RoundsOptions {
            max_rounds: 0,
            ..RoundsOptions::default()
        };
        let r = gauss_newton_rounds(&mut p, &opts).unwrap();
        assert_eq!(p.calls, [Polish]);
        assert_eq!(
            (r.stop, r.rounds, r.evaluations),
            (StopReason::MaxRounds, 0, 9)
        );
        for (linear_tolerance, step_tolerance) in [(-1.0, 1e-3), (0.1, f64::NAN)] {
            let opts = RoundsOptions {
                linear_tolerance,
                step_tolerance,
                ..RoundsOptions::default()
            };
            assert!(matches!(
                gauss_newton_rounds(&mut p, &opts),
                Err(OptError::InvalidOption { .. })
            ));
        }
        assert_eq!(p.calls, [Polish]);
    }

    #[test]
    fn the_step_is_the_largest_move_in_standard_deviations() {
        // |1.3 - 1| / sqrt(0.09) = 1 and |1.8 - 2| / sqrt(0.01) = 2 (to rounding); a fixed
        // parameter (no move) counts 0, and no parameter gives 0.
        let s = GaussNewtonStep {
            from: vec![1.0, 2.0, 5.0],
            to: vec![1.3, 1.8, 5.0],
            variance: vec![0.09, 0.01, 1.0],
        };
        assert!((s.in_std() - 2.0).abs() < 1e-14, "{}", s.in_std());
        let none = GaussNewtonStep {
            from: Vec::new(),
            to: Vec::new(),
            variance: Vec::new(),
        };
        assert_eq!(none.in_std(), 0.0);
    }
}
