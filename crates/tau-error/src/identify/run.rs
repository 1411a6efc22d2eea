//! The identification's steps in order (see the module docs of [`super`]): rank at nominal,
//! the first fit, the noise estimate, the prior and the base set at the estimate, the outlier
//! test with re-fits, the statistics.

use super::noise::{self, ENCODER_TO_TRACKER, NoiseEstimate, NoiseSource, Sensitivities};
use super::prior::Prior;
use super::problem::{Problem, fitness};
use super::robust::{self, ALPHA, GrossMeasurement, MAX_OUTLIER_SHARE, OutlierAction};
use super::solve::{Solved, solve};
use super::{
    Calibration, FixedParameter, IdentifyError, IdentifyOptions, MAX_RANK_ROUNDS,
    POLISH_EVALUATIONS, ParameterEstimate, SolverKind, check_options, convention, minimum, rank,
    stats, summary,
};
use crate::measurement::Measurement;
use crate::model::{ErrorModel, ErrorModelKind};
use crate::simulate::Noise;
use nalgebra::DMatrix;
use tau_kin::{Mat3, Vec3};
use tau_opt::{Bounds, LmOptions, StopReason};

/// The tracker's standard deviation the estimation starts from, metres (any scale does: the
/// first fit has no prior and does not depend on it).
const START_SIGMA: f64 = 10e-6;

/// `sum_i |W_i r_i|^2`.
fn weighted_rss(rs: &[Vec3], ws: &[Mat3]) -> f64 {
    rs.iter().zip(ws).map(|(r, w)| (w * r).norm_squared()).sum()
}

/// The whitened view of a fit on its active measurements.
struct Analysis {
    /// `W_i r_i`, active measurements in order.
    whitened: Vec<Vec3>,
    /// Hat blocks `H_ii`, same order.
    hats: Vec<Mat3>,
    /// `(A^T A)^-1` over the free parameters (prior rows included).
    ninv: DMatrix<f64>,
}

/// `N = A^T A` of the free parameters `free` from the triangular factor `r` of the weighted
/// Jacobian of every parameter (`R^T R = J^T W^T W J`, inactive measurements weighted 0),
/// plus the prior's `S^-2` on the diagonal.
fn normal_matrix(r: &DMatrix<f64>, free: &[usize], prior: Option<&Prior>) -> DMatrix<f64> {
    let rf = DMatrix::from_fn(r.nrows(), free.len(), |i, c| r[(i, free[c])]);
    let mut n = rf.transpose() * rf;
    if let Some(p) = prior {
        for (c, &j) in free.iter().enumerate() {
            n[(c, c)] += p.inv_sigma[j] * p.inv_sigma[j];
        }
    }
    n
}

/// One round of variance components: the factors, whether both components were
/// estimable, and their redundancies.
type VceRound = ([f64; 2], bool, [f64; 2]);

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
    solved: Solved,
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

    /// Residuals and weighted Jacobian at `self.x`.
    fn evaluate(&mut self) -> Result<(), IdentifyError> {
        (self.rs, self.jac) = self
            .problem
            .reduced_jacobian(&self.x)
            .map_err(|source| IdentifyError::AtEstimate { source })?;
        Ok(())
    }

    /// LM from the current estimate on the current free set, weights and prior, within the
    /// polish budget.
    fn refit(&mut self) -> Result<(), IdentifyError> {
        self.refit_within(POLISH_EVALUATIONS)
    }

    /// LM from the current estimate within `budget` evaluations (and the options' budget).
    fn refit_within(&mut self, budget: usize) -> Result<(), IdentifyError> {
        self.problem.base = self.x.clone();
        let polish = solve(
            &self.problem,
            self.bounds,
            &IdentifyOptions {
                solver: SolverKind::Lm,
                restarts: 1,
                lm: LmOptions {
                    max_evaluations: self.opts.lm.max_evaluations.min(budget),
                    ..self.opts.lm.clone()
                },
                ..self.opts.clone()
            },
        )?;
        let st = &mut self.solved.stats;
        st.evaluations += polish.stats.evaluations;
        st.iterations += polish.stats.iterations;
        st.stop = polish.stats.stop;
        st.trace.extend_from_slice(&polish.stats.trace);
        self.solved.xf = polish.xf;
        self.x = self.problem.full(&self.solved.xf);
        self.evaluate()
    }

    /// The whitened residuals, hat blocks and normal matrix inverse of the current fit; `None`
    /// when the normal matrix is singular. The hat blocks come from each active pose's
    /// Jacobian block, computed again one pose at a time (no 3M x n Jacobian is kept).
    fn analysis(&self) -> Result<Option<Analysis>, IdentifyError> {
        let free = &self.problem.free;
        let act = self.active_indices();
        let n = normal_matrix(&self.jac, free, self.problem.prior.as_ref());
        let Some(ch) = n.cholesky() else {
            return Ok(None);
        };
        let ninv = ch.inverse();
        let hats = self
            .problem
            .map_blocks(&self.x, &act, free, &self.problem.weights, |_, a| {
                noise::hat_block(a, &ninv)
            })
            .map_err(|source| IdentifyError::AtEstimate { source })?;
        let whitened = act
            .iter()
            .map(|&i| self.problem.weights[i] * self.rs[i])
            .collect();
        Ok(Some(Analysis {
            whitened,
            hats,
            ninv,
        }))
    }

    /// One round of variance components and the re-fit; the factors and whether the encoder
    /// component was estimable.
    fn estimate_noise(&mut self) -> Result<Option<VceRound>, IdentifyError> {
        let Some(an) = self.analysis()? else {
            return Ok(None);
        };
        let act = self.active_indices();
        let (next, lambda, estimable, red) = noise::update(
            &self.noise,
            &self.sens,
            self.problem.measurements,
            &self.problem.weights,
            &act,
            &an.whitened,
            &an.hats,
        );
        self.noise = next;
        self.reweight()?;
        self.refit()?;
        Ok(Some((lambda, estimable, red)))
    }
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
        if mres <= parameters {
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
    let solved = solve(&problem, &bounds, opts)?;
    let first_stop = solved.stats.stop;
    let x = problem.full(&solved.xf);
    let complex = opts.solver == SolverKind::Complex;
    let mut s = State {
        problem,
        opts,
        bounds: &bounds,
        sens,
        active: vec![true; mcount],
        noise: noise0,
        x,
        rs: Vec::new(),
        jac: DMatrix::zeros(0, 0),
        solved,
    };
    s.evaluate()?;
    let mut vce_rounds = 0;
    let mut vce_info: Option<(bool, [f64; 2])> = None;
    // A first noise level for the prior's balance (Complex: its fitness is unweighted, the
    // noise only sets the base set and the standard deviations).
    if estimating && !complex {
        for _ in 0..2 {
            if let Some((_, e, r)) = s.estimate_noise()? {
                vce_rounds += 1;
                vce_info = Some((e, r));
            }
        }
    }
    // The prior, then the base set at the estimate (see `rank`): grown where the estimated
    // machine tells apart what the nominal one cannot. With the prior only the rank decides
    // (the prior holds weakly seen parameters near nominal); without it the predicted
    // standard deviation must also be within `max_std`.
    let with_prior = opts.prior && !complex;
    if with_prior {
        s.problem.prior = Some(Prior::by_class(model.param_names(), &nominal));
        s.refit()?;
    }
    let mut rounds = 1;
    while !complex && rounds < MAX_RANK_ROUNDS {
        let k = base.free.len();
        let rss: f64 = weighted_rss(&s.rs, &s.problem.weights);
        let limit = (!with_prior).then_some(rank::StdLimit {
            sigma: (rss / (mres - k) as f64).sqrt(),
            max_std: opts.max_std,
        });
        let grown = rank::base_set(
            &convention::masked(&s.jac, &conv),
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
        s.refit()?;
    }
    s.solved.stats.rank_rounds = rounds;
    let converge_noise = |s: &mut State<'_>,
                          vce_rounds: &mut usize,
                          vce_info: &mut Option<(bool, [f64; 2])>|
     -> Result<(), IdentifyError> {
        if !estimating {
            return Ok(());
        }
        for _ in 0..noise::VCE_ROUNDS {
            let Some((lambda, e, r)) = s.estimate_noise()? else {
                break;
            };
            *vce_rounds += 1;
            *vce_info = Some((e, r));
            if lambda.iter().all(|l| (l - 1.0).abs() < 0.01) {
                break;
            }
        }
        Ok(())
    };
    converge_noise(&mut s, &mut vce_rounds, &mut vce_info)?;
    // Gross measurements, one at a time (see `robust`).
    let mut found: Vec<(usize, f64, f64)> = Vec::new();
    let mut rms_with_outliers = None;
    if opts.outliers != OutlierAction::Off {
        let rms_all = summary(&s.rs).0;
        let k = base.free.len();
        let most =
            ((MAX_OUTLIER_SHARE * mcount as f64) as usize).min(mcount.saturating_sub(k / 3 + 2));
        while found.len() < most {
            let Some(an) = s.analysis()? else { break };
            let act = s.active_indices();
            let tests = robust::studentized(&an.whitened, &an.hats);
            let worst = (0..act.len())
                .filter(|&a| tests[a].1 < ALPHA)
                .max_by(|&a, &b| tests[a].0.total_cmp(&tests[b].0));
            let Some(a) = worst else { break };
            let i = act[a];
            found.push((i, tests[a].0, tests[a].1));
            s.active[i] = false;
            s.reweight()?;
            if complex {
                s.evaluate()?;
            } else {
                s.refit()?;
                if estimating && let Some((_, e, r)) = s.estimate_noise()? {
                    vce_rounds += 1;
                    vce_info = Some((e, r));
                }
            }
        }
        // Re-admit what the final fit predicts within the test.
        if !found.is_empty() && !complex {
            let full_w = noise::weights(&s.sens, measurements, Some(&s.noise))?;
            if let Some(an) = s.analysis()? {
                let rss: f64 = an.whitened.iter().map(|v| v.norm_squared()).sum();
                let r: f64 = an.hats.iter().map(|h| 3.0 - h.trace()).sum();
                let removed: Vec<usize> = found.iter().map(|f| f.0).collect();
                // Each removed pose's block at full weight, one pose at a time.
                let passes = s
                    .problem
                    .map_blocks(&s.x, &removed, &s.problem.free, &full_w, |a, block| {
                        let v = full_w[removed[a]] * s.rs[removed[a]];
                        robust::predicted(&v, block, &an.ninv, rss / r, r).1 >= ALPHA
                    })
                    .map_err(|source| IdentifyError::AtEstimate { source })?;
                let back: Vec<usize> = removed
                    .iter()
                    .zip(&passes)
                    .filter(|(_, p)| **p)
                    .map(|(&i, _)| i)
                    .collect();
                if !back.is_empty() {
                    for &i in &back {
                        s.active[i] = true;
                    }
                    found.retain(|f| !back.contains(&f.0));
                    s.reweight()?;
                    s.refit()?;
                    converge_noise(&mut s, &mut vce_rounds, &mut vce_info)?;
                }
            }
        }
        if !found.is_empty() {
            rms_with_outliers = Some(rms_all);
            // The noise was first estimated with the gross shots in, and each removal is
            // followed by one round only: converge it on the measurements kept.
            if !complex {
                converge_noise(&mut s, &mut vce_rounds, &mut vce_info)?;
            }
        }
    }
    // Flagged, not removed: back into the fit, with the noise of the others.
    let remove = opts.outliers == OutlierAction::Remove && !complex;
    if !remove && !found.is_empty() {
        s.active = vec![true; mcount];
        s.reweight()?;
        if complex {
            s.evaluate()?;
        }
    }
    // The last fit with the options' whole budget: the grown parameters converge slowly.
    if !complex {
        s.refit_within(usize::MAX)?;
    }
    finish(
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
    )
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
    let mut solver_stats = s.solved.stats.clone();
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
        stats: solver_stats,
        warnings,
    })
}
