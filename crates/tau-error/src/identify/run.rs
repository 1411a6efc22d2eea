//! The identification's steps in order (see the module docs of [`super`]): rank at nominal,
//! the first fit, then on the model linearised at the estimate ([`super::linear`]) the noise
//! estimate, the prior and the base set, the outlier rounds; Gauss-Newton rounds (re-linearised,
//! LM where the linear model does not hold) until the estimate stands, driven by
//! [`tau_opt::gauss_newton_rounds`] with the noise and outlier rounds between ([`Rounds`]); the
//! statistics.

use super::linear::{LinearFit, Linearization, Spec};
use super::noise::{self, ENCODER_TO_TRACKER, NoiseEstimate, NoiseSource, Sensitivities};
use super::prior::{self, Prior, PriorKind};
use super::problem::{Problem, fitness};
use super::robust::{self, ALPHA, GrossMeasurement, MAX_OUTLIER_SHARE, OutlierAction};
use super::solve::{Solved, solve};
use super::{
    Calibration, FixedParameter, IdentifyError, IdentifyOptions, MAX_RANK_ROUNDS,
    ParameterEstimate, SolverKind, SolverStats, check_options, convention, minimum, rank, stats,
    summary,
};
use crate::model::{ErrorModel, ErrorModelKind};
use crate::simulate::Noise;
use nalgebra::DMatrix;
use tau_data::Measurement;
use tau_kin::{Mat3, Vec3};
use tau_opt::{
    Bounds, GaussNewtonStep, LinearizedProblem, RoundsOptions, SolverResult, StopReason,
    gauss_newton_rounds,
};

/// The largest departure of the model's residuals from the linear model's at the MAP of new
/// prior scales, in standard deviations of the noise, at which the scales are taken (see
/// `State::estimate_prior`).
const LINEAR_EVIDENCE: f64 = 10.0;

/// Alternations of the prior's scales and the noise at most, before the Gauss-Newton rounds.
const PRIOR_ROUNDS: usize = 8;

/// The tracker's standard deviation the estimation starts from, metres (any scale does: the
/// first fit has no prior and does not depend on it).
const START_SIGMA: f64 = 10e-6;

/// `sum_i |W_i r_i|^2`.
fn weighted_rss(rs: &[Vec3], ws: &[Mat3]) -> f64 {
    rs.iter().zip(ws).map(|(r, w)| (w * r).norm_squared()).sum()
}

/// One round of variance components: the factors, whether both components were
/// estimable, and their redundancies.
type VceRound = ([f64; 2], bool, [f64; 2]);

/// Linearisations at most, besides those after an LM polish: the first estimate's, and one
/// per Gauss-Newton round (see [`linear`](super::linear)).
const MAX_LINEARIZATIONS: usize = 6;

/// The Gauss-Newton rounds after the first linearisation's ([`tau_opt::gauss_newton_rounds`]):
/// `MAX_LINEARIZATIONS - 1` of them; LM where the residuals at a linear estimate differ from
/// the linear model's by more than 0.1 in whitened units (standard deviations of the noise);
/// converged when a round that changed nothing moves no parameter by more than 1e-3 of its
/// standard deviation.
const ROUNDS: RoundsOptions = RoundsOptions {
    max_rounds: MAX_LINEARIZATIONS - 1,
    linear_tolerance: 0.1,
    step_tolerance: 1e-3,
};

/// The identification in progress.
struct State<'a> {
    problem: Problem<'a>,
    opts: &'a IdentifyOptions,
    bounds: &'a Bounds,
    sens: Sensitivities,
    active: Vec<bool>,
    noise: Noise,
    x: Vec<f64>,
    rs: Vec<Vec3>,
    /// The triangular factor of the weighted Jacobian of every parameter at `x`
    /// ([`Problem::reduced_jacobian`]; inactive measurements have weight 0).
    jac: DMatrix<f64>,
    /// The residuals and Jacobians the rounds of noise and outliers fit.
    lin: Linearization,
    /// Whether the rounds move the estimate (false for the Complex method, whose estimate
    /// does not depend on the weights).
    step: bool,
    /// The first fit's statistics, with the counts of the LM polishes added after the rounds.
    stats: SolverStats,
    /// Whether estimated prior scales were not taken because the linear model did not hold.
    prior_kept: bool,
}

impl State<'_> {
    fn active_indices(&self) -> Vec<usize> {
        (0..self.active.len()).filter(|&i| self.active[i]).collect()
    }

    /// The weights of the current noise, zero for inactive measurements.
    fn reweight(&mut self) -> Result<(), IdentifyError> {
        let ms = self.problem.measurements;
        let mut ws = noise::weights(&self.sens, ms, Some(&self.noise))?;
        for (w, &a) in ws.iter_mut().zip(&self.active) {
            if !a {
                *w = Mat3::zeros();
            }
        }
        self.problem.weights = ws;
        Ok(())
    }

    /// Residuals and weighted Jacobian at `self.x`. The linearisation is released first:
    /// after an evaluation the rounds linearise again before they fit.
    fn evaluate(&mut self) -> Result<(), IdentifyError> {
        self.lin.release();
        (self.rs, self.jac) = self
            .problem
            .reduced_jacobian(&self.x)
            .map_err(|source| IdentifyError::AtEstimate { source })?;
        Ok(())
    }

    /// The linearisation at `self.x` (one pass of the kinematics).
    fn linearize(&mut self) -> Result<(), IdentifyError> {
        self.lin.release();
        self.lin = Linearization::at(&self.problem, &self.x)
            .map_err(|source| IdentifyError::AtEstimate { source })?;
        self.rs = self.lin.rs.clone();
        Ok(())
    }

    /// The linear model's fit at the current weights, measurements, free set and prior;
    /// `None` when its normal matrix is singular.
    fn fit(&self) -> Option<LinearFit> {
        self.lin.fit(&Spec {
            weights: &self.problem.weights,
            active: &self.active_indices(),
            free: &self.problem.free,
            prior: self.problem.prior.as_ref(),
            step: self.step,
        })
    }

    /// The prior's class scales estimated at the current linearisation (see
    /// `identify/prior.rs`), then the linear fit at them adopted as the estimate; whether a
    /// scale moved by more than 1 %. The evidence is the linear model's, Laplace's
    /// approximation at the MAP when the model is linear between the linearisation point and
    /// the MAP at the new scales: where the model's residuals there leave the linear model's
    /// by more than [`LINEAR_EVIDENCE`] standard deviations of the noise, the scales stay as
    /// they were (noise-free data, where the second-order terms dwarf the noise).
    fn estimate_prior(&mut self) -> Result<bool, IdentifyError> {
        let Some(prior) = self.problem.prior.clone() else {
            return Ok(false);
        };
        let free = self.problem.free.clone();
        let active = self.active_indices();
        let (a, g) = self.lin.normal(&Spec {
            weights: &self.problem.weights,
            active: &active,
            free: &free,
            prior: None,
            step: true,
        });
        // z = B d0 - W r0 with d0 = x0 - nominal: b = B^T z = A d0 - B^T W r0.
        let d0 = nalgebra::DVector::from_iterator(
            free.len(),
            free.iter().map(|&j| self.lin.x[j] - prior.centre[j]),
        );
        let b = &a * d0 - g;
        let names = self.problem.model.param_names();
        let inv = prior::estimate_scales(&a, &b, names, &free, &prior.inv_sigma);
        let moved = free
            .iter()
            .any(|&j| (inv[j] / prior.inv_sigma[j]).ln().abs() > 0.01);
        if let Some(p) = &mut self.problem.prior {
            p.inv_sigma = inv;
        }
        let departure = match self.fit() {
            Some(f) => match self.problem.raw_residuals(&f.x) {
                Ok(raw) => active
                    .iter()
                    .map(|&i| (self.problem.weights[i] * (raw[i] - f.rs[i])).norm())
                    .fold(0.0, f64::max),
                Err(_) => f64::INFINITY,
            },
            None => f64::INFINITY,
        };
        if departure.is_nan() || departure > LINEAR_EVIDENCE {
            self.problem.prior = Some(prior);
            self.prior_kept = true;
            self.settle();
            return Ok(false);
        }
        self.settle();
        Ok(moved)
    }

    /// The linear fit adopted as the estimate; the fit, `None` when singular.
    fn settle(&mut self) -> Option<LinearFit> {
        let fit = self.fit()?;
        self.x.clone_from(&fit.x);
        self.rs.clone_from(&fit.rs);
        Some(fit)
    }

    /// One LM run (the options' LM, restarted from its end, then the Gauss-Newton polish:
    /// [`solve`]) from the current estimate, whose end is the estimate with its residuals and
    /// Jacobian; the run, for the rounds to count.
    fn refit(&mut self) -> Result<SolverResult, IdentifyError> {
        // LM holds its own Jacobian: the linearisation's is not needed beside it.
        self.lin.release();
        self.problem.base = self.x.clone();
        let polish = solve(
            &self.problem,
            self.bounds,
            &IdentifyOptions {
                solver: SolverKind::Lm,
                restarts: 1,
                ..self.opts.clone()
            },
        )?;
        self.x = self.problem.full(&polish.xf);
        self.evaluate()?;
        Ok(polish.best)
    }

    /// One round of variance components at the linear fit of the current weights, and the
    /// new weights unless `keep` says to keep the current ones for these factors; `None`
    /// when the fit is singular.
    fn vce_round(
        &mut self,
        keep: impl Fn(&[f64; 2]) -> bool,
    ) -> Result<Option<VceRound>, IdentifyError> {
        let Some(fit) = self.fit() else {
            return Ok(None);
        };
        let act = self.active_indices();
        let (next, lambda, estimable, red) = noise::update(
            &self.noise,
            &self.sens,
            self.problem.measurements,
            &self.problem.weights,
            &act,
            &fit.whitened,
            &fit.hats,
        );
        if !keep(&lambda) {
            self.noise = next;
            self.reweight()?;
        }
        Ok(Some((lambda, estimable, red)))
    }
}

/// Whether variance factors are within 1 % of 1 (the noise is as assumed).
fn settled(lambda: &[f64; 2]) -> bool {
    lambda.iter().all(|l| (l - 1.0).abs() < 0.01)
}

/// Rounds of variance components at most in one identification: the factors converge
/// geometrically, and each round re-weights the fit, which the polish then follows.
const VCE_BUDGET: usize = 4 * noise::VCE_ROUNDS;

/// The rounds of variance components, counted.
#[derive(Default)]
struct VceLog {
    rounds: usize,
    info: Option<(bool, [f64; 2])>,
}

impl VceLog {
    /// Up to `rounds` rounds of variance components within [`VCE_BUDGET`] (all of them when
    /// `all`, else until the factors are within 1 % of 1, when the noise is kept as it is),
    /// and the estimate at the last weights; whether the weights changed.
    fn run(&mut self, s: &mut State<'_>, rounds: usize, all: bool) -> Result<bool, IdentifyError> {
        let mut changed = false;
        for _ in 0..rounds.min(VCE_BUDGET.saturating_sub(self.rounds)) {
            let Some((lambda, e, r)) = s.vce_round(|l| !all && settled(l))? else {
                break;
            };
            self.rounds += 1;
            self.info = Some((e, r));
            if !all && settled(&lambda) {
                break;
            }
            changed = true;
        }
        s.settle();
        Ok(changed)
    }
}

/// The leverage `tr H_ii` below which a pose moves the fit too little to mask another
/// (`k / M` on average: 12 parameters over 100,000 poses give 1e-4).
const LOW_LEVERAGE: f64 = 0.01;

/// The gross measurements found so far: measurement index, test value, p-value.
type Found = Vec<(usize, f64, f64)>;

/// The outlier rounds on the linear model (see [`robust`]): the worst half of the poses that
/// fail the test removed per round (at least one; all of them where every one has a low
/// leverage), until none fails or `most` are out; then
/// the removed poses the final fit predicts are re-admitted. Returns whether any pose changed
/// side. (The test does not depend on the noise level, which the caller re-estimates after.)
fn outlier_rounds(
    s: &mut State<'_>,
    found: &mut Found,
    most: usize,
) -> Result<bool, IdentifyError> {
    let mut changed = false;
    while found.len() < most {
        let Some(fit) = s.fit() else { break };
        let act = s.active_indices();
        let tests = robust::studentized(&fit.whitened, &fit.hats, ALPHA);
        let mut failing: Vec<usize> = (0..act.len()).filter(|&a| tests[a].1 < ALPHA).collect();
        if failing.is_empty() {
            break;
        }
        failing.sort_by(|&a, &b| tests[b].0.total_cmp(&tests[a].0).then(a.cmp(&b)));
        // Where one pose barely moves the fit (its leverage tr H_ii below LOW_LEVERAGE), a
        // gross one cannot hide another: every failing pose goes at once. Elsewhere the worst
        // half, so that the poses a gross error drags along are tested again without it.
        let low = failing.iter().all(|&a| fit.hats[a].trace() < LOW_LEVERAGE);
        let take = if low {
            failing.len()
        } else {
            (failing.len() / 2).max(1)
        };
        let take = take.min(most - found.len());
        for &a in &failing[..take] {
            found.push((act[a], tests[a].0, tests[a].1));
            s.active[act[a]] = false;
        }
        changed = true;
        s.reweight()?;
    }
    // Re-admit what the final fit predicts within the test.
    if !found.is_empty() && s.step {
        let measurements = s.problem.measurements;
        let full_w = noise::weights(&s.sens, measurements, Some(&s.noise))?;
        if let Some(fit) = s.fit() {
            let rss: f64 = fit.whitened.iter().map(|v| v.norm_squared()).sum();
            let r: f64 = fit.hats.iter().map(|h| 3.0 - h.trace()).sum();
            let back: Vec<usize> = found
                .iter()
                .map(|f| f.0)
                .filter(|&i| {
                    let v = full_w[i] * fit.rs[i];
                    let block = s.lin.block(i, &full_w[i], &s.problem.free);
                    robust::predicted(&v, &block, &fit.ninv, rss / r, r).1 >= ALPHA
                })
                .collect();
            if !back.is_empty() {
                for &i in &back {
                    s.active[i] = true;
                }
                found.retain(|f| !back.contains(&f.0));
                changed = true;
                s.reweight()?;
            }
        }
    }
    Ok(changed)
}

/// The Gauss-Newton rounds after the first linearisation, as [`tau_opt::gauss_newton_rounds`]
/// drives them: the state's linearisation, linear fits and LM polish, and between the step and
/// the convergence test of each round the calibration's own rounds (the noise re-estimated,
/// the outlier test once more in round 1, flagged poses out of both and back in after).
struct Rounds<'s, 'a> {
    s: &'s mut State<'a>,
    vce: &'s mut VceLog,
    found: &'s mut Found,
    /// The residuals the linear model predicts at the estimate (the last linear fit's).
    predicted: Vec<Vec3>,
    /// Gross measurements are removed (not flagged).
    remove: bool,
    /// Gross measurements found at most.
    most: usize,
    /// The noise is estimated (and the estimate moves with the weights).
    estimating_lm: bool,
    /// The outlier test is on.
    outliers: bool,
    /// The prior's class scales are estimated (and follow the noise).
    estimating_prior: bool,
}

impl LinearizedProblem for Rounds<'_, '_> {
    type Error = IdentifyError;

    fn linearize(&mut self) -> Result<(), IdentifyError> {
        self.s.linearize()
    }

    /// `max_i |W_i (r_i - p_i)|`: whitened, so in standard deviations of the noise.
    fn departure(&self) -> f64 {
        let s = &*self.s;
        s.rs.iter()
            .zip(&self.predicted)
            .zip(&s.problem.weights)
            .map(|((r, p), w)| (w * (r - p)).norm())
            .fold(0.0, f64::max)
    }

    /// Gauss-Newton at the estimate, with the weights and measurements it was found with,
    /// over the free parameters, their variances `(N^-1)_jj` (whitened residuals). The
    /// residuals alone cannot tell convergence, as the weakest directions hardly change them.
    fn gauss_newton_step(&self) -> Option<GaussNewtonStep> {
        let s = &*self.s;
        let f = s.fit()?;
        let free = &s.problem.free;
        Some(GaussNewtonStep {
            from: free.iter().map(|&j| s.lin.x[j]).collect(),
            to: free.iter().map(|&j| f.x[j]).collect(),
            variance: (0..free.len()).map(|c| f.ninv[(c, c)]).collect(),
        })
    }

    fn adjust(&mut self, round: usize) -> Result<bool, IdentifyError> {
        let s = &mut *self.s;
        if !self.remove && !self.found.is_empty() {
            // The flagged poses leave the fit again for this round's noise and tests.
            for f in self.found.iter() {
                s.active[f.0] = false;
            }
            s.reweight()?;
        }
        let mut changed = false;
        if self.estimating_lm {
            changed |= self.vce.run(s, noise::VCE_ROUNDS, false)?;
        }
        if self.estimating_prior {
            changed |= s.estimate_prior()?;
        }
        // The outlier test once more at the first re-linearised estimate; after that the
        // set stands (a pose at the test's boundary would otherwise flip from round to
        // round).
        if self.outliers && round == 1 {
            changed |= outlier_rounds(s, self.found, self.most)?;
        }
        if !self.remove && !self.found.is_empty() {
            s.active = vec![true; s.active.len()];
            s.reweight()?;
        }
        Ok(changed)
    }

    /// The estimate stands, with its residuals and Jacobian.
    fn accept(&mut self) -> Result<(), IdentifyError> {
        self.s.x.clone_from(&self.s.lin.x);
        self.s.evaluate()
    }

    /// The noise converged again where the round changed the problem, then the linear
    /// estimate is the next Gauss-Newton iterate, linearised again next round.
    fn advance(&mut self, changed: bool) -> Result<(), IdentifyError> {
        if changed && self.estimating_lm {
            self.vce.run(self.s, noise::VCE_ROUNDS, false)?;
        }
        self.s.settle();
        self.predicted = self.s.rs.clone();
        Ok(())
    }

    fn polish(&mut self) -> Result<SolverResult, IdentifyError> {
        self.s.refit()
    }
}

/// Measurements above which LM's first fit from nominal runs on an evenly spaced subset of
/// this many: the rounds that follow (Gauss-Newton on every measurement, then LM where the
/// linear model does not hold) take the estimate to the optimum of all of them, and the
/// subset's fit costs a fraction of the passes over 100,000 poses that LM needs from nominal.
pub(crate) const FIRST_FIT_MEASUREMENTS: usize = 10_000;

/// The solver's fit from nominal: on every measurement, or for LM above
/// [`FIRST_FIT_MEASUREMENTS`] on every `ceil(M / FIRST_FIT_MEASUREMENTS)`-th one.
fn first_fit(
    problem: &Problem<'_>,
    bounds: &Bounds,
    opts: &IdentifyOptions,
) -> Result<Solved, IdentifyError> {
    let m = problem.measurements.len();
    if opts.solver != SolverKind::Lm || m <= FIRST_FIT_MEASUREMENTS {
        return solve(problem, bounds, opts);
    }
    let stride = m.div_ceil(FIRST_FIT_MEASUREMENTS);
    let subset: Vec<Measurement> = problem
        .measurements
        .iter()
        .step_by(stride)
        .cloned()
        .collect();
    let weights: Vec<Mat3> = problem.weights.iter().step_by(stride).copied().collect();
    let sub = Problem {
        model: problem.model,
        measurements: &subset,
        kind: problem.kind,
        free: problem.free.clone(),
        base: problem.base.clone(),
        weights,
        prior: problem.prior.clone(),
    };
    solve(&sub, bounds, opts)
}

/// The noise of `s.noise` as reported.
fn noise_report(
    s: &State<'_>,
    source: NoiseSource,
    info: Option<(bool, [f64; 2])>,
    rounds: usize,
) -> NoiseEstimate {
    let first = s
        .problem
        .measurements
        .first()
        .map_or(Vec3::zeros(), |m| m.tcp);
    NoiseEstimate {
        source,
        tracker_sigma_um: s.noise.tracker_sigma_at(&first) * 1e6,
        encoder_sigma_um: s.noise.encoder_variance().sqrt() * 1e6,
        encoder_estimated: info.is_some_and(|i| i.0),
        redundancy: info.map(|i| i.1),
        rounds,
    }
}

/// Identifies the parameters of `model` from `measurements` (see the module docs).
pub fn identify(
    model: &ErrorModel,
    measurements: &[Measurement],
    opts: &IdentifyOptions,
) -> Result<Calibration, IdentifyError> {
    if measurements.is_empty() {
        return Err(IdentifyError::NoMeasurements);
    }
    let bounds = check_options(opts, model)?;
    let n = model.len();
    let mcount = measurements.len();
    let nominal = model.nominal().to_vec();
    let kin0 = model.apply(&nominal)?;
    let sens = noise::sensitivities(model, &kin0, &nominal, measurements, opts.residual)?;
    let rs_before = sens.residuals.clone();
    let estimating = opts.noise.is_none();
    let noise0 = opts.noise.unwrap_or(Noise::isotropic(
        START_SIGMA,
        START_SIGMA * ENCODER_TO_TRACKER,
    ));
    let weights = noise::weights(&sens, measurements, Some(&noise0))?;
    let problem = Problem {
        model,
        measurements,
        kind: opts.residual,
        free: (0..n).collect(),
        base: nominal.clone(),
        weights,
        prior: None,
    };
    let (_, jac0) = problem
        .reduced_jacobian(&nominal)
        .map_err(|source| IdentifyError::AtEstimate { source })?;
    // With a measurement frame: the convention's parameters are held at nominal and the
    // frame's parameters come first (see `convention`).
    let conv = convention::frame_convention(model, &jac0, opts.rank_rtol);
    let frame_first: Vec<usize> = model.frame_indices().collect();
    let mut base = rank::base_set(
        &convention::masked(&jac0, &conv),
        model.param_names(),
        opts.rank_rtol,
        &frame_first,
        None,
    );
    // Every parameter held at nominal with the frame may stand for a frame change.
    let held: Vec<usize> = (0..n).filter(|j| !base.free.contains(j)).collect();
    let rigid = convention::rigid_directions(model, &jac0, &held, &base.free);
    if base.free.is_empty() {
        return Err(IdentifyError::Unidentifiable {
            model: model.name(),
        });
    }
    let mres = 3 * mcount;
    // The measurements' own rank is at most 3M: the minimum is the model's (see `minimum`),
    // needed only where 3M might not exceed it.
    if mres <= n {
        let parameters = minimum::identifiable_parameters(
            model,
            measurements,
            opts.residual,
            opts.rank_rtol,
            base.free.len(),
        );
        if mcount < minimum::needed(parameters) {
            return Err(IdentifyError::TooFewMeasurements {
                model: model.name(),
                measurements: mcount,
                residuals: mres,
                parameters,
                needed: minimum::needed(parameters),
            });
        }
    }
    let mut problem = problem;
    problem.free = base.free.clone();
    let solved = first_fit(&problem, &bounds, opts)?;
    let first_stop = solved.stats.stop;
    let x = problem.full(&solved.xf);
    let complex = opts.solver == SolverKind::Complex;
    let lin =
        Linearization::at(&problem, &x).map_err(|source| IdentifyError::AtEstimate { source })?;
    let mut s = State {
        problem,
        opts,
        bounds: &bounds,
        sens,
        active: vec![true; mcount],
        noise: noise0,
        rs: lin.rs.clone(),
        x,
        jac: DMatrix::zeros(0, 0),
        lin,
        step: !complex,
        stats: solved.stats,
        prior_kept: false,
    };
    let mut vce = VceLog::default();
    let estimating_lm = estimating && !complex;
    // A first noise level for the prior's balance (Complex: its fitness is unweighted, the
    // noise only sets the base set and the standard deviations).
    if estimating_lm {
        vce.run(&mut s, 2, true)?;
    }
    // The prior, then the base set at the estimate (see `rank`): grown where the estimated
    // machine tells apart what the nominal one cannot. With the prior only the rank decides
    // (the prior holds weakly seen parameters near nominal); without it the predicted
    // standard deviation must also be within `max_std`.
    let with_prior = opts.prior != PriorKind::Off && !complex;
    let estimating_prior = with_prior && opts.prior == PriorKind::Estimated;
    if with_prior {
        s.problem.prior = Some(Prior::by_class(model.param_names(), &nominal));
        s.settle();
        // The base set is chosen at this estimate's Jacobian.
        s.linearize()?;
    }
    let mut rounds = 1;
    while !complex && rounds < MAX_RANK_ROUNDS {
        let k = base.free.len();
        let rss: f64 = weighted_rss(&s.rs, &s.problem.weights);
        let limit = (!with_prior).then_some(rank::StdLimit {
            sigma: (rss / (mres - k) as f64).sqrt(),
            max_std: opts.max_std,
        });
        let jac = s.lin.reduced(&s.problem.weights, &s.active_indices());
        let grown = rank::base_set(
            &convention::masked(&jac, &conv),
            model.param_names(),
            opts.rank_rtol,
            &base.free,
            limit,
        );
        // Only a strict superset counts: a preferred column that became dependent at the
        // estimate would otherwise make the set oscillate.
        let superset =
            grown.free.len() > base.free.len() && base.free.iter().all(|i| grown.free.contains(i));
        if !superset || grown.free.len() >= mres {
            break;
        }
        rounds += 1;
        base = grown;
        s.problem.free = base.free.clone();
        s.settle();
    }
    s.stats.rank_rounds = rounds;
    // The noise, then gross measurements (see `robust`), on the linear model; the estimate
    // polished by LM, and the rounds repeated at the polished estimate while it leaves the
    // linear model.
    let mut found: Found = Vec::new();
    let mut rms_with_outliers = None;
    let k = base.free.len();
    let most = ((MAX_OUTLIER_SHARE * mcount as f64) as usize).min(mcount.saturating_sub(k / 3 + 2));
    let remove = opts.outliers == OutlierAction::Remove && !complex;
    let mut rms_all = None;
    // Round 0, at the first fit's linearisation: the noise, then the gross measurements.
    if estimating_lm {
        vce.run(&mut s, noise::VCE_ROUNDS, false)?;
    }
    if opts.outliers != OutlierAction::Off {
        rms_all = Some(summary(&s.rs).0);
        let changed = outlier_rounds(&mut s, &mut found, most)?;
        // The noise was first estimated with the gross shots in, and each removal is
        // followed by one round only: converge it on the measurements kept.
        if changed && estimating_lm {
            vce.run(&mut s, noise::VCE_ROUNDS, false)?;
        }
    }
    // The class scales, on the measurements kept at the noise estimated on them (not
    // before: gross shots inflate the noise, and the evidence would take a class they hide
    // for exact); again in every Gauss-Newton round after the noise.
    if estimating_prior {
        // Scales and noise depend on each other (the noise's redundancies are the fit's):
        // alternated until neither moves.
        for _ in 0..PRIOR_ROUNDS {
            let moved = s.estimate_prior()?;
            let reweighted = estimating_lm && vce.run(&mut s, noise::VCE_ROUNDS, false)?;
            if !moved && !reweighted {
                break;
            }
        }
    }
    // Flagged, not removed: back into the fit, with the noise of the others.
    if !remove && !found.is_empty() {
        s.active = vec![true; mcount];
        s.reweight()?;
    }
    s.settle();
    if complex {
        // The Complex method's estimate does not depend on the weights: it stands.
        s.evaluate()?;
    } else {
        // The linear estimate is the first Gauss-Newton iterate; the rounds go on from it.
        let predicted = s.rs.clone();
        let mut gn = Rounds {
            s: &mut s,
            vce: &mut vce,
            found: &mut found,
            predicted,
            remove,
            most,
            estimating_lm,
            outliers: opts.outliers != OutlierAction::Off,
            estimating_prior,
        };
        let r = gauss_newton_rounds(&mut gn, &ROUNDS)?;
        // The LM polishes' work is the solver's: their evaluations, iterations and traces
        // added to the first fit's, the last one's stop reason.
        let st = &mut s.stats;
        st.evaluations += r.evaluations;
        st.iterations += r.iterations;
        if let Some(stop) = r.polish_stop {
            st.stop = stop;
        }
        st.trace.extend_from_slice(&r.trace.evaluated);
    }
    if !found.is_empty() {
        rms_with_outliers = rms_all;
    }
    let vce_rounds = vce.rounds;
    let vce_info = vce.info;
    let mut calibration = finish(
        model,
        measurements,
        opts,
        s,
        FinishInfo {
            base,
            conv,
            rs_before,
            first_stop,
            found,
            remove,
            rms_with_outliers,
            noise: noise_report_parts(estimating, vce_info, vce_rounds),
        },
    )?;
    calibration.identity_test = convention::identity_test(model, &calibration, &rigid);
    Ok(calibration)
}

/// What the statistics need besides the state.
struct FinishInfo {
    base: rank::BaseSet,
    /// The parameters the frame convention holds at nominal ([`convention`]).
    conv: Vec<usize>,
    rs_before: Vec<Vec3>,
    first_stop: StopReason,
    found: Vec<(usize, f64, f64)>,
    remove: bool,
    rms_with_outliers: Option<f64>,
    noise: (NoiseSource, Option<(bool, [f64; 2])>, usize),
}

fn noise_report_parts(
    estimating: bool,
    info: Option<(bool, [f64; 2])>,
    rounds: usize,
) -> (NoiseSource, Option<(bool, [f64; 2])>, usize) {
    if estimating {
        (NoiseSource::Estimated, info, rounds)
    } else {
        (NoiseSource::Given, None, 0)
    }
}

/// The statistics at the estimate and the result (step 6 of the module docs).
fn finish(
    model: &ErrorModel,
    measurements: &[Measurement],
    opts: &IdentifyOptions,
    s: State<'_>,
    info: FinishInfo,
) -> Result<Calibration, IdentifyError> {
    let n = model.len();
    let nominal = model.nominal();
    let x = s.x.clone();
    let base = &info.base;
    let k = base.free.len();
    let act = s.active_indices();
    let mres = 3 * act.len();
    let mut warnings = Vec::new();
    let fixed: Vec<FixedParameter> = base
        .fixed
        .iter()
        .map(|(i, reason)| FixedParameter {
            name: model.param_names()[*i].clone(),
            value: x[*i],
            reason: if info.conv.contains(i) {
                convention::CONVENTION_REASON.to_string()
            } else {
                reason.clone()
            },
        })
        .collect();
    if model.kind() != ErrorModelKind::Full {
        for f in fixed
            .iter()
            .filter(|f| f.reason != convention::CONVENTION_REASON)
        {
            warnings.push(format!(
                "`{}` cannot be identified from these measurements and is held at its nominal \
                 value {}: {}",
                f.name, f.value, f.reason
            ));
        }
    }
    // The triangular factor's rows stand for the active measurements' 3 * act.len()
    // residuals (the others have weight 0): the statistics take that count explicitly.
    let jf = DMatrix::from_fn(s.jac.nrows(), k, |r, c| s.jac[(r, base.free[c])]);
    let rs_act: Vec<Vec3> = act.iter().map(|&i| s.rs[i]).collect();
    let ws_act: Vec<Mat3> = act.iter().map(|&i| s.problem.weights[i]).collect();
    let rss = weighted_rss(&rs_act, &ws_act);
    let st = stats::stats(&jf, mres, rss);
    let dof = mres.saturating_sub(k);
    let sigma2 = st.sigma2;
    // With the prior the covariance is the posterior's, (J^T J + S^-2)^-1 times the
    // variance factor of the data.
    let covariance = match &s.problem.prior {
        None => st.covariance.clone(),
        Some(p) => {
            let rows = jf.nrows();
            let mut a = DMatrix::zeros(rows + k, k);
            a.view_mut((0, 0), (rows, k)).copy_from(&jf);
            for (c, &j) in base.free.iter().enumerate() {
                a[(rows + c, c)] = p.inv_sigma[j];
            }
            // `mres + k` residuals with the prior's: the variance factor stays the data's.
            stats::stats(&a, mres + k, sigma2 * mres as f64).covariance
        }
    };
    let condition_number = match (st.singular_values.first(), st.singular_values.last()) {
        (Some(&a), Some(&b)) if b > 0.0 => a / b,
        _ => f64::INFINITY,
    };
    let singular_values = stats::singular_values(&stats::unit_columns(&s.jac)).unwrap_or_default();
    let mut std: Vec<Option<f64>> = vec![None; n];
    let mut correlation = vec![vec![None; n]; n];
    if let Some(cov) = &covariance {
        for (a, &i) in base.free.iter().enumerate() {
            std[i] = Some(cov[(a, a)].max(0.0).sqrt());
        }
        for (a, &i) in base.free.iter().enumerate() {
            for (b, &j) in base.free.iter().enumerate() {
                let d = cov[(a, a)].sqrt() * cov[(b, b)].sqrt();
                correlation[i][j] = Some(if d > 0.0 { cov[(a, b)] / d } else { 0.0 });
            }
        }
    } else {
        warnings.push(
            "the covariance cannot be computed at the estimate (singular Jacobian)".to_string(),
        );
    }
    for (i, sd) in std.iter().enumerate() {
        if let Some(sd) = sd
            && *sd > opts.max_std
        {
            warnings.push(format!(
                "`{}` is poorly determined: standard deviation {sd:.2e} {} exceeds {:.0e}",
                model.param_names()[i],
                model.unit(i),
                opts.max_std
            ));
        }
    }
    if s.prior_kept {
        warnings.push(
            "the prior's scales were not all estimated from the data: at the scales the \
             evidence chose, the residuals left the linearised model by more than the noise \
             (as with noise-free data); the last scales that held were kept (`prior_scales`)"
                .to_string(),
        );
    }
    if dof < k {
        warnings.push(format!(
            "only {dof} residuals more than identifiable parameters ({k}): the standard \
             deviations are rough; use more measurements"
        ));
    }
    if condition_number > 1e8 {
        warnings.push(format!(
            "the scaled Jacobian has condition number {condition_number:.2e}: some \
             parameters are nearly dependent and poorly determined"
        ));
    }
    if opts.noise.is_some() && sigma2.is_finite() && !(0.25..=4.0).contains(&sigma2) {
        warnings.push(format!(
            "the weighted residuals are {:.2} times the stated noise: the error model does \
             not explain the data, or the noise is not as stated",
            sigma2.sqrt()
        ));
    }
    if matches!(
        info.first_stop,
        StopReason::MaxEvaluations | StopReason::EvaluationFailed
    ) && opts.solver != SolverKind::Complex
    {
        warnings.push(format!(
            "the solver stopped without converging ({:?})",
            info.first_stop
        ));
    }
    let outliers: Vec<GrossMeasurement> = info
        .found
        .iter()
        .map(|&(i, f, p)| GrossMeasurement {
            measurement: i + 1,
            id: measurements[i].id.clone(),
            residual_um: s.rs[i].norm() * 1e6,
            test: f,
            p_value: p,
            action: if info.remove { "removed" } else { "flagged" }.to_string(),
        })
        .collect();
    let (rms_before, max_before, axis_before) = summary(&info.rs_before);
    let (rms_after, max_after, axis_after) = summary(&rs_act);
    let is_fixed = |i: usize| base.fixed.iter().any(|f| f.0 == i);
    let parameters = (0..n)
        .map(|i| ParameterEstimate {
            name: model.param_names()[i].clone(),
            unit: model.unit(i).to_string(),
            nominal: nominal[i],
            estimate: x[i],
            std: std[i],
            fixed: is_fixed(i),
        })
        .collect();
    let stats_value = if opts.solver == SolverKind::Complex {
        fitness(&s.rs, measurements)
    } else {
        rss + s.problem.prior.as_ref().map_or(0.0, |p| {
            base.free.iter().map(|&j| p.residual(j, x[j]).powi(2)).sum()
        })
    };
    let (source, vinfo, rounds) = info.noise;
    let noise_estimate = noise_report(&s, source, vinfo, rounds);
    let prior_scales = s
        .problem
        .prior
        .as_ref()
        .map_or_else(Vec::new, |p| p.scales(model.param_names(), &base.free));
    let mut solver_stats = s.stats.clone();
    solver_stats.value = stats_value;
    Ok(Calibration {
        error_model: model.kind(),
        residual: opts.residual,
        solver: opts.solver,
        measurements: measurements.len(),
        parameters,
        rms_before,
        max_before,
        rms_after,
        max_after,
        rms_per_axis_before: axis_before,
        rms_per_axis_after: axis_after,
        residuals_before: info.rs_before.iter().map(|r| [r.x, r.y, r.z]).collect(),
        residuals_after: s.rs.iter().map(|r| [r.x, r.y, r.z]).collect(),
        rank: k,
        fixed,
        condition_number,
        singular_values,
        correlation,
        sigma2,
        degrees_of_freedom: dof,
        noise: Some(s.noise),
        noise_estimate: Some(noise_estimate),
        measurements_used: act.len(),
        outliers,
        outlier_action: opts.outliers,
        rms_with_outliers: info.rms_with_outliers,
        prior: s.problem.prior.is_some(),
        prior_kind: Some(if s.problem.prior.is_some() {
            opts.prior
        } else {
            PriorKind::Off
        }),
        prior_scales,
        stats: solver_stats,
        warnings,
        identity_test: None,
    })
}
