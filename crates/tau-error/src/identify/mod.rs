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
//!    [`crate::model::residual`](mod@crate::model::residual)). Without a stated noise the
//!    two sigmas are estimated from the residuals by variance components (`identify/noise.rs`),
//!    after a first fit that does not depend on their scale.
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
//!    With the class prior ([`prior`], the default for `lm` and `hybrid`) the fit is the
//!    maximum a posteriori one and the set grows by the rank alone (no `max_std` test).
//! 6. Gross measurements ([`robust`], unless [`OutlierAction::Off`]): the worst poses failing
//!    the studentised test are removed and the fit repeated (noise re-estimated after) until
//!    none fails; removed poses the final fit predicts are re-admitted; `flag` puts them back.
//!    The noise rounds of step 5 and the rounds of step 6 fit the model linearised at the
//!    estimate (the `linear` module): one pass of the kinematics, then linear fits only.
//!    Gauss-Newton rounds re-linearise (LM where the residuals leave the linear model by a
//!    tenth of the noise) until a round moves no parameter by more than 1e-3 of its standard
//!    deviation ([`tau_opt::gauss_newton_rounds`] runs them). Above 10,000 measurements LM's first fit from nominal runs on an evenly
//!    spaced subset of 10,000 of them; the rounds take it to the optimum of all.
//! 7. At the estimate: residuals, covariance (the posterior's with the prior), correlation,
//!    singular values and condition number ([`stats`]), over the measurements used.
//!
//! RMS and max residuals are of the unweighted per-pose residual vectors:
//! `rms = sqrt(sum_i |r_i|^2 / M)`, `max = max_i |r_i|`, metres (of cart position in joint
//! space, of TCP position in Cartesian space); per-axis RMS `sqrt(sum_i r_ia^2 / M)`.

pub mod convention;
mod linear;
pub mod minimum;
pub mod noise;
pub mod prior;
mod problem;
use crate::rank;
pub mod robust;
mod run;
mod solve;
pub mod stats;

pub use crate::rank::FixedParameter;
pub use noise::{NoiseEstimate, NoiseSource};
pub use prior::{PriorClass, PriorKind, PriorScale};
pub use robust::{GrossMeasurement, OutlierAction};
pub use run::identify;

use crate::model::{ErrorModel, ErrorModelKind, ModelError, Renames, ResidualKind};
use crate::simulate::Noise;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use tau_kin::{KinError, Machine, Vec3};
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
        /// Identifiable parameters of the model at nominal (see `identify/minimum.rs`).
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
    /// The measurement noise, to weight the residuals by their covariance; `None` (the
    /// default): estimated from the residuals (`identify/noise.rs`).
    pub noise: Option<Noise>,
    /// What to do with gross measurements (`identify/robust.rs`; default remove; `complex` only flags).
    pub outliers: OutlierAction,
    /// The class prior that shrinks the parameters towards nominal (`identify/prior.rs`):
    /// scales estimated from the data within the documented ones (the default), the
    /// documented scales, or none (`lm` and `hybrid` only; `complex` has none).
    pub prior: PriorKind,
    /// Relative pivot threshold of the rank analysis (default 1e-8).
    pub rank_rtol: f64,
    /// The largest predicted standard deviation of a parameter added to the base set at the
    /// estimate (parameter units; default 1e-3: 1 mm, 1 mrad; see `rank.rs`); an estimated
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
            outliers: OutlierAction::Remove,
            prior: PriorKind::default(),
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
    #[serde(with = "tau_data::json_number")]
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
    #[serde(with = "tau_data::json_number::vec")]
    pub run_values: Vec<f64>,
    /// The objective per evaluation of the best run (hybrid: its global run, then LM; then
    /// the LM polish of each later rank round); an evaluation that failed is infinite
    /// (written `"inf"`).
    #[serde(with = "tau_data::json_number::vec")]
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
    #[serde(with = "tau_data::json_number")]
    pub condition_number: f64,
    /// Singular values of the column-scaled weighted Jacobian of all parameters at the
    /// estimate, largest first (the near-zero ones belong to the fixed parameters).
    pub singular_values: Vec<f64>,
    /// Correlation matrix of all parameters (`None` in the rows and columns of fixed ones).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// Variance factor `|W r|^2 / (3M - rank)` (about 1 when a noise model fits; m^2 without).
    #[serde(with = "tau_data::json_number")]
    pub sigma2: f64,
    /// `3M - rank`.
    pub degrees_of_freedom: usize,
    /// The noise model used for weighting: the stated one, or the one estimated from the
    /// residuals ([`Calibration::noise_estimate`] says which).
    pub noise: Option<Noise>,
    /// The noise used for weighting and whether it was given or estimated.
    #[serde(default)]
    pub noise_estimate: Option<NoiseEstimate>,
    /// Measurements in the fit (all but the removed outliers).
    #[serde(default)]
    pub measurements_used: usize,
    /// The measurements the outlier test found gross, in the order found (empty when none
    /// or when the test is off).
    #[serde(default)]
    pub outliers: Vec<GrossMeasurement>,
    /// The outlier action used.
    #[serde(default)]
    pub outlier_action: OutlierAction,
    /// RMS residual over every measurement of the fit that kept them all, metres (only when
    /// outliers were found: the accuracy with them, beside `rms_after` without).
    #[serde(default)]
    pub rms_with_outliers: Option<f64>,
    /// Whether the class prior shrank the parameters towards nominal (`identify/prior.rs`).
    #[serde(default)]
    pub prior: bool,
    /// Which prior was used (`off` when none); `None` in files written before it was
    /// recorded ([`Calibration::prior_used`] reads those from `prior`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior_kind: Option<PriorKind>,
    /// The scale of each class of the prior over the free parameters (documented or
    /// estimated; empty without a prior, and in files written before the scales were
    /// recorded).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub prior_scales: Vec<PriorScale>,
    /// Solver statistics.
    pub stats: SolverStats,
    /// Things the user should know (rank deficiency, poor conditioning, ...).
    pub warnings: Vec<String>,
    /// The test of the estimated measurement frame against the identity
    /// ([`tau_data::IdentityTest`], modulo the frame changes the machine's own parameters
    /// can make), when the model has a frame and some frame change is not one of those; left
    /// out otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identity_test: Option<tau_data::IdentityTest>,
}

impl Calibration {
    /// The prior used: `prior_kind`, or for files without it `documented` when `prior` holds
    /// and `off` when not.
    pub fn prior_used(&self) -> PriorKind {
        self.prior_kind.unwrap_or(if self.prior {
            PriorKind::Documented
        } else {
            PriorKind::Off
        })
    }

    /// The prior in one line for a summary or report: `off (least squares)`, or the kind
    /// and each class's scale used beside its documented one, micrometres (microradians for
    /// track directions): `estimated: length 1520 um (documented 2000), ...`, with `micro`
    /// written for the prefix (`u` in a terminal, `µ` on a page); `None` for a file without
    /// the scales that had a prior.
    pub fn prior_description(&self, micro: &str) -> Option<String> {
        let kind = self.prior_used();
        if kind == PriorKind::Off {
            return Some("off (least squares on the base set)".to_string());
        }
        if self.prior_scales.is_empty() {
            return None;
        }
        let classes: Vec<String> = self
            .prior_scales
            .iter()
            .map(|s| {
                let unit = if s.unit == "rad" { "rad" } else { "m" };
                format!(
                    "{} {:.3} {micro}{unit} (documented {})",
                    s.class,
                    s.used * 1e6,
                    s.documented * 1e6
                )
            })
            .collect();
        Some(format!("{kind}: {}", classes.join(", ")))
    }

    /// The estimated parameter vector, in model order.
    pub fn estimate(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.estimate).collect()
    }

    /// The standard deviations, in model order (`None` for fixed parameters).
    pub fn std(&self) -> Vec<Option<f64>> {
        self.parameters.iter().map(|p| p.std).collect()
    }

    /// The covariance of the parameters `indices` (model order): `std_i^2` on the diagonal,
    /// `corr_ij std_i std_j` off it; `None` when one of them has no standard deviation or a
    /// correlation is missing.
    pub fn covariance(&self, indices: &[usize]) -> Option<nalgebra::DMatrix<f64>> {
        let std = indices
            .iter()
            .map(|&i| self.parameters.get(i)?.std)
            .collect::<Option<Vec<f64>>>()?;
        let mut c = nalgebra::DMatrix::zeros(indices.len(), indices.len());
        for (a, &i) in indices.iter().enumerate() {
            for (b, &j) in indices.iter().enumerate() {
                c[(a, b)] = if a == b {
                    std[a] * std[a]
                } else {
                    let r = self.correlation.get(i)?.get(j).copied().flatten()?;
                    r * std[a] * std[b]
                };
            }
        }
        Some(c)
    }

    /// A calibration read from a file under the current parameter names
    /// ([`crate::renamed`]) for the machine `machine` (the nominal 6-link machine's
    /// link arrangement when `None`): its parameters, its fixed parameters and their reasons,
    /// and the names in its warnings; whether a name changed.
    pub fn rename_old_parameters(&mut self, machine: Option<&Machine>) -> bool {
        let renames = Renames::new(self.error_model, machine);
        let mut changed = false;
        for p in &mut self.parameters {
            changed |= renames.rename(&mut p.name);
        }
        for f in &mut self.fixed {
            changed |= renames.rename(&mut f.name);
            changed |= renames.rename_in_text(&mut f.reason);
        }
        for w in &mut self.warnings {
            changed |= renames.rename_in_text(w);
        }
        changed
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

/// The residual weights `W_i` and the residuals of `ms` under `kin = model.apply(x)` (see
/// the module docs and `identify/noise.rs`); `noise` `None`: the file's weights alone.
pub fn weights(
    model: &ErrorModel,
    kin: &Machine,
    x: &[f64],
    ms: &[tau_data::Measurement],
    kind: ResidualKind,
    noise: Option<&Noise>,
) -> Result<(Vec<tau_kin::Mat3>, Vec<Vec3>), IdentifyError> {
    let s = noise::sensitivities(model, kin, x, ms, kind)?;
    let ws = noise::weights(&s, ms, noise)?;
    Ok((ws, s.residuals))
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

/// Rounds of rank analysis at most (see `rank.rs`).
const MAX_RANK_ROUNDS: usize = 8;
