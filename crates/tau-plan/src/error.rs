//! Why a plan or a prediction's grid cannot be made.

use tau_error::PathError;

/// Why a path or a plan cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The poses cannot be drawn or a pose cannot be used.
    #[error(transparent)]
    Path(#[from] PathError),
    /// Not more residuals than identifiable parameters: the calibration of such a set would
    /// be refused (it needs at least one residual more than parameters, as `calibrate` says).
    #[error(
        "{poses} poses give {} residuals, not more than the {parameters} identifiable \
         parameters: at least {} poses are needed (3 residuals each, at least one more \
         residual than identifiable parameters, as calibrating them needs)",
        3 * poses,
        tau_error::measurements_needed(*parameters)
    )]
    TooFewPoses {
        /// Poses asked for.
        poses: usize,
        /// Identifiable parameters.
        parameters: usize,
    },
    /// No point of a workspace grid is reachable.
    #[error(
        "none of the {points} points of the workspace grid is reachable well conditioned: the \
         box is out of reach"
    )]
    NoValidGridPoint {
        /// Points of the grid.
        points: usize,
    },
    /// The candidates cannot bring the predicted TCP error down to the target.
    #[error(
        "all {candidates} candidates together predict a TCP error RMS of {reached_um:.3} um over \
         the workspace grid ({grid} poses), above the target {target_um} um: add candidates, \
         widen the box or lower the noise"
    )]
    TargetUnreachable {
        /// The target, micrometres.
        target_um: f64,
        /// What all the candidates reach, micrometres.
        reached_um: f64,
        /// Number of candidates.
        candidates: usize,
        /// Poses of the grid.
        grid: usize,
    },
    /// No configuration has enough candidates.
    #[error(
        "no configuration has {count} candidates (the most in one configuration is {largest}); \
         a set never mixes configurations"
    )]
    NoConfiguration {
        /// Poses asked for.
        count: usize,
        /// Candidates of the best-populated configuration.
        largest: usize,
    },
}
