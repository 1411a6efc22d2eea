//! Identification: the error model's parameters from measurements, with their uncertainty.
//!
//! # Steps
//!
//! 1. Residuals ([`ResidualKind`]) and their analytic Jacobian at the nominal parameters, for
//!    every measurement; a measurement the nominal machine cannot explain (unreachable TCP,
//!    no assembly) is an error naming it.
//! 2. Weights `W_i = sqrt(w_i) L_i^-1` per measurement: `w_i` the file's weight and, with a
//!    noise model ([`IdentifyOptions::noise`]), `L_i L_i^T = Sigma_i` the covariance of the
//!    residual at nominal, `Sigma_i = sigma_t^2 D_t D_t^T + var_q D_e D_e^T` (`D_t`, `D_e` the
//!    residual's sensitivities to the tracker and encoder errors, see
//!    [`crate::model::residual`](mod@crate::model::residual)); without one `L_i = I` (ordinary least squares).
//! 3. The identifiable base set by QR with column pivoting on the column-scaled weighted
//!    Jacobian at nominal ([`rank`]); the other parameters are fixed at nominal, each with its
//!    reason.
//!    Fewer residuals than the model's identifiable parameters at nominal plus one is an
//!    error ([`IdentifyError::TooFewMeasurements`], the same least number of measurements
//!    whatever the number given, [`minimum`]); a fixed parameter of a model other than `full`
//!    is also reported as a warning.
//! 4. The solver ([`SolverKind`]) on the free parameters:
//!    - `lm`: Levenberg-Marquardt on `sum_i |W_i r_i|^2` from nominal, unbounded, analytic
//!      Jacobian; with `restarts > 1` the further runs start from seeded uniform points of
//!      the bounds and the best run is kept (smallest value, then lowest run index);
//!    - `complex`: the thesis's Complex method on the thesis's fitness, the sum over the
//!      three residual components of their weighted RMS over the poses, inside the bounds
//!      (default nominal +- 20 mm; +- 0.02 rad for angles), `restarts` seeded runs (the
//!      thesis's 9e9 sentinel is not used: an unreachable pose gives +infinity);
//!    - `hybrid`: tau-opt's hybrid (Complex-RF restarts then bounded LM) on
//!      `sum_i |W_i r_i|^2`.
//! 5. (`lm`, `hybrid`) The rank again at the estimate: parameters that the nominal machine
//!    cannot tell apart but the estimated one can, and whose predicted standard deviation at
//!    the residual level reached is at most [`IdentifyOptions::max_std`], join the base set
//!    and LM polishes from the estimate; repeated while the set grows (at most 8 rounds).
//! 6. At the estimate: residuals, covariance, correlation, singular values and condition
//!    number ([`stats`]).
//!
//! RMS and max residuals are of the unweighted per-pose residual vectors:
//! `rms = sqrt(sum_i |r_i|^2 / M)`, `max = max_i |r_i|`, metres (of cart position in joint
//! space, of TCP position in Cartesian space); per-axis RMS `sqrt(sum_i r_ia^2 / M)`.

pub mod convention;
pub mod minimum;
mod problem;
pub mod rank;
mod solve;
pub mod stats;

pub use rank::FixedParameter;

use crate::measurement::Measurement;
use crate::model::{ErrorModel, ErrorModelKind, ModelError, ResidualKind};
use crate::simulate::Noise;
use nalgebra::DMatrix;
use problem::{Problem, fitness};
use serde::{Deserialize, Serialize};
use solve::solve;
use std::fmt;
use std::str::FromStr;
use tau_kin::{KinError, Machine, Mat3, Vec3};
use tau_opt::{Bounds, ComplexOptions, EvalError, LmOptions, OptError, StopReason};

/// Why an identification cannot be done.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// No measurements were given.
    #[error("no measurements")]
    NoMeasurements,
    /// The nominal machine cannot explain a measurement.
    #[error("{label}: the nominal machine cannot compute its residual: {source}")]
    Measurement {
        /// The measurement (`measurement 3 (id P7)`).
        label: String,
        /// Why.
        source: KinError,
    },
    /// The noise model gives a residual a singular covariance.
    #[error("{label}: the noise model gives the residual a singular covariance ({detail})")]
    DegenerateNoise {
        /// The measurement.
        label: String,
        /// The covariance's diagonal, m^2.
        detail: String,
    },
    /// Too few residuals for the identifiable parameters.
    #[error(
        "{measurements} measurements give {residuals} residuals, not more than the \
         {parameters} identifiable parameters of `{model}` at nominal: at least {needed} \
         measurements are needed (3 residuals each, at least one more residual than \
         identifiable parameters)"
    )]
    TooFewMeasurements {
        /// The error model.
        model: &'static str,
        /// Measurements given.
        measurements: usize,
        /// Residuals (3 per measurement).
        residuals: usize,
        /// Identifiable parameters of the model at nominal ([`minimum`]).
        parameters: usize,
        /// The smallest number of measurements that would do: `parameters / 3 + 1`.
        needed: usize,
    },
    /// No parameter has an effect on the residuals.
    #[error("no parameter of `{model}` has an effect on the residuals of these measurements")]
    Unidentifiable {
        /// The error model.
        model: &'static str,
    },
    /// An option has a value that cannot be used.
    #[error("invalid option `{name}`: {reason}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The error model rejects a parameter vector.
    #[error(transparent)]
    Model {
        /// The model's error.
        #[from]
        source: ModelError,
    },
    /// The solver refused to run.
    #[error("solver: {source}")]
    Solver {
        /// The solver's error.
        #[from]
        source: OptError,
    },
    /// The residuals cannot be computed at the estimate.
    #[error("at the estimate: {source}")]
    AtEstimate {
        /// Why.
        source: EvalError,
    },
}

/// The solver of the identification.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum SolverKind {
    /// Levenberg-Marquardt from nominal (the default).
    #[default]
    Lm,
    /// The thesis's Complex method on the thesis's fitness, inside the bounds.
    Complex,
    /// Complex-RF restarts then bounded Levenberg-Marquardt.
    Hybrid,
}

impl SolverKind {
    /// The name on the command line and in files: `lm`, `complex` or `hybrid`.
    pub fn as_str(self) -> &'static str {
        match self {
            SolverKind::Lm => "lm",
            SolverKind::Complex => "complex",
            SolverKind::Hybrid => "hybrid",
        }
    }
}

impl fmt::Display for SolverKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for SolverKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "lm" => Ok(SolverKind::Lm),
            "complex" => Ok(SolverKind::Complex),
            "hybrid" => Ok(SolverKind::Hybrid),
            other => Err(format!(
                "unknown solver {other:?}; expected lm, complex or hybrid"
            )),
        }
    }
}

/// Options of [`identify`].
#[derive(Clone, Debug)]
pub struct IdentifyOptions {
    /// Joint or Cartesian residuals (default joint).
    pub residual: ResidualKind,
    /// The solver (default `lm`).
    pub solver: SolverKind,
    /// Independent runs (at least 1; default 1).
    pub restarts: usize,
    /// Master seed of the runs (default 0).
    pub seed: u64,
    /// Bounds over all the model's parameters; `None`: nominal +- `bound_half_width`.
    pub bounds: Option<Bounds>,
    /// Half-width of the default bounds, in parameter units (default 0.02: 20 mm, 20 mrad).
    pub bound_half_width: f64,
    /// The measurement noise, to weight the residuals by their covariance; `None`: unit
    /// weights (times the file's weights).
    pub noise: Option<Noise>,
    /// Relative pivot threshold of the rank analysis (default 1e-8).
    pub rank_rtol: f64,
    /// The largest predicted standard deviation of a parameter added to the base set at the
    /// estimate (parameter units; default 1e-3: 1 mm, 1 mrad; see [`rank`]); an estimated
    /// parameter whose standard deviation exceeds it is reported as a warning.
    pub max_std: f64,
    /// Options of Levenberg-Marquardt (`lm`, and the polish of `hybrid`).
    pub lm: LmOptions,
    /// Options of the Complex method (`complex`; the seed is replaced by each run's).
    pub complex: ComplexOptions,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            residual: ResidualKind::Joint,
            solver: SolverKind::Lm,
            restarts: 1,
            seed: 0,
            bounds: None,
            bound_half_width: 0.02,
            noise: None,
            rank_rtol: 1e-8,
            max_std: 1e-3,
            lm: LmOptions::default(),
            complex: ComplexOptions::default(),
        }
    }
}

/// One parameter of the result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterEstimate {
    /// Name.
    pub name: String,
    /// Unit: `m` or `rad`.
    pub unit: String,
    /// Nominal value.
    pub nominal: f64,
    /// Estimated value (the nominal value when fixed).
    pub estimate: f64,
    /// Standard deviation of the estimate; `None` when fixed or not computable.
    pub std: Option<f64>,
    /// Whether the parameter was held at nominal.
    pub fixed: bool,
}

/// What the solver did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverStats {
    /// The solver.
    pub solver: SolverKind,
    /// What it minimised: `weighted sum of squares` or `thesis fitness`.
    pub objective: String,
    /// Objective value at the estimate (m^2 or m; dimensionless squares with a noise model).
    pub value: f64,
    /// Evaluations of the residuals, all runs together.
    pub evaluations: usize,
    /// Iterations of the best run (LM: Jacobian evaluations; Complex: reflections).
    pub iterations: usize,
    /// Why the best run stopped.
    pub stop: StopReason,
    /// Number of runs.
    pub runs: usize,
    /// Index of the best run.
    pub best_run: usize,
    /// Final value of each run, in run order.
    pub run_values: Vec<f64>,
    /// The objective per evaluation of the best run (hybrid: its global run, then LM; then
    /// the LM polish of each later rank round).
    pub trace: Vec<f64>,
    /// Rounds of rank analysis and solution (1, or more when the base set grew at the
    /// estimate; `complex` always does 1).
    pub rank_rounds: usize,
}

/// The result of an identification.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The error model.
    pub error_model: ErrorModelKind,
    /// The residual used.
    pub residual: ResidualKind,
    /// The solver used.
    pub solver: SolverKind,
    /// Number of measurements.
    pub measurements: usize,
    /// Every parameter, in model order.
    pub parameters: Vec<ParameterEstimate>,
    /// RMS residual at nominal, metres.
    pub rms_before: f64,
    /// Largest residual at nominal, metres.
    pub max_before: f64,
    /// RMS residual at the estimate, metres.
    pub rms_after: f64,
    /// Largest residual at the estimate, metres.
    pub max_after: f64,
    /// Per-component RMS at nominal, metres.
    pub rms_per_axis_before: [f64; 3],
    /// Per-component RMS at the estimate, metres.
    pub rms_per_axis_after: [f64; 3],
    /// Residual of each measurement at nominal, metres.
    pub residuals_before: Vec<[f64; 3]>,
    /// Residual of each measurement at the estimate, metres.
    pub residuals_after: Vec<[f64; 3]>,
    /// Number of identifiable parameters (the size of the base set).
    pub rank: usize,
    /// The parameters held at nominal, with the reason.
    pub fixed: Vec<FixedParameter>,
    /// Condition number of the column-scaled weighted Jacobian of the free parameters at the
    /// estimate.
    pub condition_number: f64,
    /// Singular values of the column-scaled weighted Jacobian of all parameters at the
    /// estimate, largest first (the near-zero ones belong to the fixed parameters).
    pub singular_values: Vec<f64>,
    /// Correlation matrix of all parameters (`None` in the rows and columns of fixed ones).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// Variance factor `|W r|^2 / (3M - rank)` (about 1 when a noise model fits; m^2 without).
    pub sigma2: f64,
    /// `3M - rank`.
    pub degrees_of_freedom: usize,
    /// The noise model used for weighting, if any.
    pub noise: Option<Noise>,
    /// Solver statistics.
    pub stats: SolverStats,
    /// Things the user should know (rank deficiency, poor conditioning, ...).
    pub warnings: Vec<String>,
}

impl Calibration {
    /// The estimated parameter vector, in model order.
    pub fn estimate(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.estimate).collect()
    }

    /// The standard deviations, in model order (`None` for fixed parameters).
    pub fn std(&self) -> Vec<Option<f64>> {
        self.parameters.iter().map(|p| p.std).collect()
    }

    /// The calibrated machine: `model.apply(estimate)`.
    pub fn kinematics(&self, model: &ErrorModel) -> Result<Machine, ModelError> {
        model.apply(&self.estimate())
    }
}

/// `(rms, max, per-axis rms)` of residual vectors (see the module docs).
pub(crate) fn summary(rs: &[Vec3]) -> (f64, f64, [f64; 3]) {
    let m = rs.len().max(1) as f64;
    let rms = (rs.iter().map(|r| r.norm_squared()).sum::<f64>() / m).sqrt();
    let max = rs.iter().map(|r| r.norm()).fold(0.0, f64::max);
    let axis = std::array::from_fn(|a| (rs.iter().map(|r| r[a] * r[a]).sum::<f64>() / m).sqrt());
    (rms, max, axis)
}

/// The residual weights `W_i` (see the module docs).
pub(crate) fn weights(
    model: &ErrorModel,
    kin: &Machine,
    x: &[f64],
    ms: &[Measurement],
    kind: ResidualKind,
    noise: Option<&Noise>,
) -> Result<(Vec<Mat3>, Vec<Vec3>), IdentifyError> {
    let mut ws = Vec::with_capacity(ms.len());
    let mut rs = Vec::with_capacity(ms.len());
    for (i, m) in ms.iter().enumerate() {
        let pj = model.residual_jacobian(kin, x, m, kind).map_err(|source| {
            IdentifyError::Measurement {
                label: m.label(i),
                source,
            }
        })?;
        let (r, dt, de) = (pj.residual, pj.d_tracker, pj.d_encoder);
        rs.push(r);
        let sw = m.weight.sqrt();
        let Some(noise) = noise else {
            ws.push(Mat3::identity() * sw);
            continue;
        };
        let st = noise.tracker_sigma_at(&m.tcp);
        let cov = dt * dt.transpose() * (st * st) + de * de.transpose() * noise.encoder_variance();
        let degenerate = || IdentifyError::DegenerateNoise {
            label: m.label(i),
            detail: format!(
                "diagonal {:.3e}, {:.3e}, {:.3e}",
                cov[(0, 0)],
                cov[(1, 1)],
                cov[(2, 2)]
            ),
        };
        let l = cov.cholesky().ok_or_else(degenerate)?.l();
        let inv = l.try_inverse().ok_or_else(degenerate)?;
        if !inv.iter().all(|v| v.is_finite()) {
            return Err(degenerate());
        }
        ws.push(inv * sw);
    }
    Ok((ws, rs))
}

fn check_options(opts: &IdentifyOptions, model: &ErrorModel) -> Result<Bounds, IdentifyError> {
    let bad = |name, reason: String| IdentifyError::InvalidOption { name, reason };
    if opts.restarts == 0 {
        return Err(bad("restarts", "must be at least 1".to_string()));
    }
    if !(opts.rank_rtol > 0.0 && opts.rank_rtol < 1.0) {
        return Err(bad(
            "rank_rtol",
            format!("must lie in (0, 1), got {}", opts.rank_rtol),
        ));
    }
    if !(opts.max_std.is_finite() && opts.max_std > 0.0) {
        return Err(bad(
            "max_std",
            format!("must be finite and positive, got {}", opts.max_std),
        ));
    }
    if let Some(noise) = &opts.noise {
        noise.validate().map_err(|e| bad("noise", e.to_string()))?;
    }
    let n = model.len();
    match &opts.bounds {
        Some(b) => {
            if b.dim() != n {
                return Err(bad(
                    "bounds",
                    format!("has {} coordinates, the model {n} parameters", b.dim()),
                ));
            }
            Ok(b.clone())
        }
        None => {
            let h = opts.bound_half_width;
            if !(h.is_finite() && h > 0.0) {
                return Err(bad(
                    "bound_half_width",
                    format!("must be finite and positive, got {h}"),
                ));
            }
            let lo = model.nominal().iter().map(|v| v - h).collect();
            let hi = model.nominal().iter().map(|v| v + h).collect();
            Ok(Bounds::new(lo, hi)?)
        }
    }
}

/// Rounds of rank analysis at most (see [`rank`]).
const MAX_RANK_ROUNDS: usize = 8;

/// Evaluation budget of the LM polish of a grown base set: the parameters it adds act
/// through second-order effects, where LM converges slowly; the polish only needs to bring
/// the residuals to the level where the next round can see further parameters.
const POLISH_EVALUATIONS: usize = 400;

/// `sum_i |W_i r_i|^2`.
fn weighted_rss(rs: &[Vec3], ws: &[Mat3]) -> f64 {
    rs.iter().zip(ws).map(|(r, w)| (w * r).norm_squared()).sum()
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
    let nominal = model.nominal().to_vec();
    let kin0 = model.apply(&nominal)?;
    let (ws, rs_before) = weights(
        model,
        &kin0,
        &nominal,
        measurements,
        opts.residual,
        opts.noise.as_ref(),
    )?;
    let mut problem = Problem {
        model,
        measurements,
        kind: opts.residual,
        free: (0..n).collect(),
        base: nominal.clone(),
        weights: ws,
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
    let mut k = base.free.len();
    if k == 0 {
        return Err(IdentifyError::Unidentifiable {
            model: model.name(),
        });
    }
    let mres = 3 * measurements.len();
    // The measurements' own rank is at most 3M: the minimum is the model's (see `minimum`),
    // needed only where 3M might not exceed it.
    if mres <= n {
        let parameters =
            minimum::identifiable_parameters(model, measurements, opts.residual, opts.rank_rtol, k);
        if mres <= parameters {
            return Err(IdentifyError::TooFewMeasurements {
                model: model.name(),
                measurements: measurements.len(),
                residuals: mres,
                parameters,
                needed: minimum::needed(parameters),
            });
        }
    }
    problem.free = base.free.clone();
    let mut solved = solve(&problem, &bounds, opts)?;
    let first_stop = solved.stats.stop;
    let mut x = problem.full(&solved.xf);
    let (mut rs_after, mut jac) = problem
        .reduced_jacobian(&x)
        .map_err(|source| IdentifyError::AtEstimate { source })?;
    // The rank at nominal can be lower than at the estimate (see `rank`): grow the base set
    // there and polish with LM until it no longer grows.
    let mut rounds = 1;
    while opts.solver != SolverKind::Complex && rounds < MAX_RANK_ROUNDS {
        let rss: f64 = weighted_rss(&rs_after, &problem.weights);
        let limit = rank::StdLimit {
            sigma: (rss / (mres - k) as f64).sqrt(),
            max_std: opts.max_std,
        };
        let grown = rank::base_set(
            &convention::masked(&jac, &conv),
            model.param_names(),
            opts.rank_rtol,
            &base.free,
            Some(limit),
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
        k = base.free.len();
        problem.free = base.free.clone();
        problem.base = x.clone();
        let polish = solve(
            &problem,
            &bounds,
            &IdentifyOptions {
                solver: SolverKind::Lm,
                restarts: 1,
                lm: LmOptions {
                    max_evaluations: opts.lm.max_evaluations.min(POLISH_EVALUATIONS),
                    ..opts.lm.clone()
                },
                ..opts.clone()
            },
        )?;
        solved.stats.evaluations += polish.stats.evaluations;
        solved.stats.iterations += polish.stats.iterations;
        solved.stats.stop = polish.stats.stop;
        solved.stats.trace.extend_from_slice(&polish.stats.trace);
        solved.xf = polish.xf;
        x = problem.full(&solved.xf);
        (rs_after, jac) = problem
            .reduced_jacobian(&x)
            .map_err(|source| IdentifyError::AtEstimate { source })?;
    }
    solved.stats.rank_rounds = rounds;
    let mut warnings = Vec::new();
    let fixed: Vec<FixedParameter> = base
        .fixed
        .iter()
        .map(|(i, reason)| FixedParameter {
            name: model.param_names()[*i].clone(),
            value: x[*i],
            reason: if conv.contains(i) {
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
    let jf = DMatrix::from_fn(jac.nrows(), k, |i, c| jac[(i, base.free[c])]);
    let rss = weighted_rss(&rs_after, &problem.weights);
    let st = stats::stats(&jf, mres, rss);
    let condition_number = match (st.singular_values.first(), st.singular_values.last()) {
        (Some(&a), Some(&b)) if b > 0.0 => a / b,
        _ => f64::INFINITY,
    };
    let singular_values = stats::singular_values(&stats::unit_columns(&jac)).unwrap_or_default();
    let mut std: Vec<Option<f64>> = vec![None; n];
    let mut correlation = vec![vec![None; n]; n];
    if let Some(cov) = &st.covariance {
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
    for (i, s) in std.iter().enumerate() {
        if let Some(s) = s
            && *s > opts.max_std
        {
            warnings.push(format!(
                "`{}` is poorly determined: standard deviation {s:.2e} {} exceeds {:.0e}",
                model.param_names()[i],
                model.unit(i),
                opts.max_std
            ));
        }
    }
    let dof = mres - k;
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
    if opts.noise.is_some() && st.sigma2.is_finite() && !(0.25..=4.0).contains(&st.sigma2) {
        warnings.push(format!(
            "the weighted residuals are {:.2} times the stated noise: the error model does \
             not explain the data, or the noise is not as stated",
            st.sigma2.sqrt()
        ));
    }
    if matches!(
        first_stop,
        StopReason::MaxEvaluations | StopReason::EvaluationFailed
    ) && opts.solver != SolverKind::Complex
    {
        warnings.push(format!(
            "the solver stopped without converging ({first_stop:?})"
        ));
    }
    let (rms_before, max_before, axis_before) = summary(&rs_before);
    let (rms_after, max_after, axis_after) = summary(&rs_after);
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
        fitness(&rs_after, measurements)
    } else {
        rss
    };
    let mut solver_stats = solved.stats;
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
        residuals_before: rs_before.iter().map(|r| [r.x, r.y, r.z]).collect(),
        residuals_after: rs_after.iter().map(|r| [r.x, r.y, r.z]).collect(),
        rank: k,
        fixed,
        condition_number,
        singular_values,
        correlation,
        sigma2: st.sigma2,
        degrees_of_freedom: dof,
        noise: opts.noise,
        stats: solver_stats,
        warnings,
    })
}
