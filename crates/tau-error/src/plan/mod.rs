//! Planning measurements: paths, observability of a pose set, and D-optimal pose selection.
//!
//! - [`paths`]: the thesis's line and circle, a general line, circle and grid, and seeded
//!   random valid poses in a box;
//! - [`observability`](mod@observability): singular values of the scaled identification Jacobian and the
//!   indices O1..O4;
//! - [`select`]: greedy plus exchange on `log det` (O1), one configuration per set;
//! - [`target`]: poses chosen one by one until the predicted TCP error over the workspace is
//!   below a target.

pub mod observability;
pub mod paths;
pub mod select;
pub mod target;

pub use observability::{Observability, TYPICAL_ERROR, indices, observability};
pub use paths::{
    DEFAULT_MAX_CONDITION, Region, circle, grid, keep_valid, line, random, thesis_circle,
    thesis_line,
};
pub use select::{Selection, plan, select_poses};
pub use target::{
    DEFAULT_ENCODER_SIGMA_UM, DEFAULT_TRACKER_SIGMA_UM, TargetPlan, plan_region_to_target,
    plan_to_target,
};

use tau_kin::KinError;

/// Why a path or a plan cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A box with a non-finite or inverted axis.
    #[error("region axis {axis}: min {min} and max {max} must be finite with min <= max")]
    InvalidRegion {
        /// The axis.
        axis: &'static str,
        /// Its lower end, metres.
        min: f64,
        /// Its upper end, metres.
        max: f64,
    },
    /// A count below its least value.
    #[error("{what}: {value} is too few; at least {least} are needed")]
    InvalidCount {
        /// What is counted.
        what: &'static str,
        /// The count given.
        value: usize,
        /// The least allowed.
        least: usize,
    },
    /// An argument that cannot be used.
    #[error("{name} {reason}")]
    InvalidArgument {
        /// The argument.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Random sampling found too few valid poses.
    #[error(
        "only {found} of {wanted} valid poses found in {tried} random draws: the region is \
         mostly out of reach or ill-conditioned"
    )]
    TooFewValid {
        /// Valid poses found.
        found: usize,
        /// Poses wanted.
        wanted: usize,
        /// Draws made.
        tried: usize,
    },
    /// A pose the nominal machine cannot use.
    #[error("pose {index}: {source}")]
    Pose {
        /// The pose, 1-based.
        index: usize,
        /// Why.
        source: KinError,
    },
    /// Not more residuals than identifiable parameters: the calibration of such a set would
    /// be refused (it needs at least one residual more than parameters, as `calibrate` says).
    #[error(
        "{poses} poses give {} residuals, not more than the {parameters} identifiable \
         parameters: at least {} poses are needed (3 residuals each, at least one more \
         residual than identifiable parameters, as calibrating them needs)",
        3 * poses,
        crate::identify::minimum::needed(*parameters)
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
