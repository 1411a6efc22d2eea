//! The least number of measurements of an identification: one number per error model and
//! nominal machine, whatever the number of measurements given.
//!
//! An identification estimates the `P` identifiable parameters of the model at nominal (the
//! base set, [`super::rank`]) from 3 residuals per measurement, and needs at least one residual
//! more than parameters, so that the variance factor `|W r|^2 / (3M - P)` has a degree of
//! freedom:
//!
//! ```text
//! 3 M >= P + 1,   M_min = floor(P / 3) + 1
//! ```
//!
//! M measurements show at most `3M` identifiable parameters, so the base set of a set that is
//! too small cannot give `P`. `P` is instead the rank at nominal of a reference set: the
//! larger of [`MIN_REFERENCE_POSES`] and the model's number of parameters, seeded random
//! valid poses ([`crate::workspace::random`], seed 0, configuration 1,1,1, condition number at most
//! [`crate::workspace::DEFAULT_MAX_CONDITION`]) in the box of half-widths 0.5, 0.25, 0.25 m about
//! the machine's default forward-kinematics start (for the built-in 6-link machine the
//! planning's default box); where that box has too few valid poses, the box of half-width
//! 0.05 m about the first measurement's TCP in its configuration. For `full` on the nominal
//! 6-link machine `P = 27` and `M_min = 10`.

use super::rank::base_set;
use crate::model::{ErrorModel, ResidualKind};
use crate::sensitivity::scaled_jacobian;
use crate::workspace::{DEFAULT_MAX_CONDITION, Region, random};
use tau_data::{Measurement, PoseSpec};
use tau_kin::{Config, Vec3};

/// The fewest poses of the reference set.
pub const MIN_REFERENCE_POSES: usize = 10;

/// The least number of measurements for `parameters` identifiable parameters (see the module
/// docs).
pub fn needed(parameters: usize) -> usize {
    parameters / 3 + 1
}

/// The poses of the reference set in the box of `half` about `centre` (see the module docs).
fn reference_poses(
    model: &ErrorModel,
    centre: Vec3,
    half: [f64; 3],
    config: Config,
) -> Option<Vec<PoseSpec>> {
    let region = Region::new(
        std::array::from_fn(|a| centre[a] - half[a]),
        std::array::from_fn(|a| centre[a] + half[a]),
    )
    .ok()?;
    let n = model.len().max(MIN_REFERENCE_POSES);
    let kin = model.nominal_kinematics();
    random(kin, &region, n, config, DEFAULT_MAX_CONDITION, 0).ok()
}

/// The number of identifiable parameters of `model` at nominal (see the module docs), at least
/// `seen`, the base set's size of the measurements given.
pub fn identifiable_parameters(
    model: &ErrorModel,
    measurements: &[Measurement],
    residual: ResidualKind,
    rank_rtol: f64,
    seen: usize,
) -> usize {
    let start = model.nominal_kinematics().default_fk_start();
    let poses =
        reference_poses(model, start, [0.5, 0.25, 0.25], Config::THESIS_DEFAULT).or_else(|| {
            let m = measurements.first()?;
            reference_poses(model, m.tcp, [0.05; 3], m.config)
        });
    let reference = poses
        .and_then(|p| scaled_jacobian(model, &p, residual).ok())
        .map(|jac| {
            base_set(&jac, model.param_names(), rank_rtol, &[], None)
                .free
                .len()
        })
        .unwrap_or(0);
    reference.max(seen)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ErrorModelKind;
    use tau_kin::{AngleReading, Machine};

    /// The ranks at nominal that docs/calibration.md states (27 of 60 for `full`), and the
    /// thesis model's three lengths.
    #[test]
    fn the_reference_rank_is_the_documented_one() {
        let links = Machine::links_nominal();
        for (kind, p) in [
            (ErrorModelKind::Full, 27),
            (ErrorModelKind::Link6, 6),
            (ErrorModelKind::Link6Enc, 9),
            (ErrorModelKind::Arm3, 3),
        ] {
            let model = ErrorModel::new(kind, &links).unwrap();
            for residual in [ResidualKind::Joint, ResidualKind::Cartesian] {
                assert_eq!(
                    identifiable_parameters(&model, &[], residual, 1e-8, 0),
                    p,
                    "{kind}"
                );
            }
        }
        let thesis = Machine::thesis(AngleReading::Radians);
        let model = ErrorModel::new(ErrorModelKind::Thesis3, &thesis).unwrap();
        assert_eq!(
            identifiable_parameters(&model, &[], ResidualKind::Joint, 1e-8, 0),
            3
        );
        assert_eq!(needed(27), 10);
        assert_eq!(needed(6), 3);
    }
}
