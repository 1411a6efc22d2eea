//! TCP accuracy predicted from the covariance of a calibration's estimated parameters.
//!
//! # The TCP error of a pose
//!
//! At encoder readings `q_r` the model's TCP is `t = FK(q_r - e; x)`. An error `dx` of the
//! estimated parameters moves it by `A dx`, `A = dt/dx` (3 x n, at fixed readings), the
//! Cartesian residual's Jacobian with its sign changed (`r = t_measured - FK`, so
//! `dr/dx = -dt/dx`, see [`tau_error::residual`]). With `C`
//! the covariance of the estimated parameters the TCP error's covariance and its RMS are
//!
//! ```text
//! S = A C A^T                     3 x 3, m^2
//! std = sqrt(trace S)             RMS of the 3-D TCP error, sqrt(E|dt|^2), metres
//! std_a = sqrt(S_aa)              per axis
//! ```
//!
//! `C` is the identification's `s^2 (J^T W J)^-1` (tau-error's statistics of an identification): the
//! weighted Jacobian's inverse normal matrix scaled by the variance factor, so it is in m^2
//! (m rad, rad^2) whatever the weighting: with unit weights `s^2` is the mean squared
//! residual, with a noise model about 1. Only parameters that change the machine enter `A`
//! and `C` ([`machine_parameters`]): the covariance is carried by parameter name, and any
//! other estimated parameter (a measurement frame's) is left out, its block of `C` dropped
//! (the marginal covariance of the machine's parameters). Parameters the identification held
//! at nominal have no covariance and add nothing: the prediction is of the estimation error
//! of the error model, not of errors the model does not have.
//!
//! # Over the workspace
//!
//! [`workspace_grid`]: a lattice of `5 x 5 x 5` points ([`DEFAULT_GRID_COUNTS`]) over a box
//! (by default [`Region::links_default`](tau_error::Region::links_default), the box the
//! planner draws its candidates from), x fastest, kept where the machine reaches them with a
//! condition number of `dq/dt` at most 100 ([`tau_error::workspace::keep_valid`]). Its figure is
//!
//! ```text
//! rms = sqrt( mean_g trace S_g ),   max = max_g sqrt(trace S_g)
//! ```
//!
//! # The validation RMS
//!
//! A validation shot `i` measures `t_i + n_t` (tracker noise, `sigma_t` per axis) and reads
//! `q_i + e + n_q` (encoder noise, variance `var_q`); its error under the calibrated model is
//! `e_i = A_i dx + G_i n_q - n_t`, `G_i = dt/dq`. The estimate does not depend on the
//! validation set's noise, so
//!
//! ```text
//! E|e_i|^2 = trace(A_i C A_i^T)  +  3 sigma_t(t_i)^2 + var_q |G_i|_F^2
//! estimation part = sqrt( mean_i trace(A_i C A_i^T) )
//! noise part      = sqrt( mean_i (3 sigma_t(t_i)^2 + var_q |G_i|_F^2) )
//! predicted RMS   = sqrt( estimation^2 + noise^2 )
//! ```
//!
//! with `A_i`, `G_i` at the measured TCP and readings.
//!
//! Shots in a tracker's frame are mapped by a frame that was estimated with the geometry
//! (`tau validate --frame`) or is fitted to them (`--register`), [`Placement`]. That frame
//! takes up any rigid motion of the machine: the marginal covariance of the geometry, whose
//! placement against its datum is weakly determined when the frame was estimated, would
//! predict errors the validation never sees (70 times the measured RMS for `full` on the
//! demo). Only what no rigid motion explains counts: with `B_i = [I, -[t_i]x]` the rigid
//! motion's derivative at the TCP, `H = sum B_i^T A_i`, `K = sum B_i^T B_i`,
//!
//! ```text
//! estimation part = sqrt( (sum_i trace(A_i C A_i^T) - trace(C H^T K^-1 H)) / M )
//! ```
//!
//! (the projection of the errors `A dx` off the rigid motions over the shots). With
//! `--register` the fit also takes 6 of the `3M` degrees of freedom of the shots' noise: its
//! part is multiplied by `sqrt((3M - 6) / 3M)`, to compare with the RMS after the fit.
//!
//! The noise of the validation shots is the
//! one given (`tau validate --tracker-sigma-um`), else [`calibration_noise`]: the noise the
//! calibration was weighted with, as the geometry file records it.

mod grid;
mod tcp;
mod validation;

pub use grid::{DEFAULT_GRID_COUNTS, workspace_grid};
pub use tcp::{
    TcpPrediction, TcpSensitivity, WorkspacePrediction, pose_sensitivity, predict_workspace,
    tcp_sensitivity,
};
pub use validation::{
    Placement, ValidationPrediction, calibration_noise, predict_calibrated_validation,
    predict_calibrated_validation_in, predict_validation, predict_validation_in,
};

use crate::CovarianceError;
use tau_error::ModelError;
use tau_kin::KinError;

/// The error of a prediction that overflows, naming the block's largest variance.
pub(crate) fn overflow(block: &crate::CovarianceBlock) -> crate::CovarianceError {
    let n = block.matrix.nrows();
    let largest = (0..n).map(|a| block.matrix[(a, a)]).fold(0.0_f64, f64::max);
    crate::CovarianceError {
        field: "covariance.matrix".into(),
        reason: format!(
            "has variances so large that the predicted RMS overflows (the largest is {largest:e}); \
             a calibration's covariance is many orders of magnitude smaller"
        ),
    }
}

/// Why a prediction cannot be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PredictError {
    /// No poses to predict at.
    #[error("no poses to predict the TCP error at")]
    NoPoses,
    /// The machine cannot compute a pose's sensitivity.
    #[error("{label}: no TCP sensitivity: {source}")]
    Pose {
        /// The pose (`pose 3`, `measurement 3 (id P7)`).
        label: String,
        /// Why.
        source: KinError,
    },
    /// The covariance does not fit the machine or its error model.
    #[error(transparent)]
    Covariance(#[from] CovarianceError),
    /// The error model of the covariance cannot be built on the machine.
    #[error(transparent)]
    Model(#[from] ModelError),
}
