//! The identification's sensitivity to the parameters at nominal, before any measurement: the
//! scaled Jacobian of exact measurements of planned poses and its identifiable base set. The
//! one place that identification (the least number of poses, [`crate::identify`]), planning
//! and prediction take it from.
//!
//! The Jacobian is the identification Jacobian at the nominal machine of exact measurements
//! of the poses (joint or Cartesian residuals, unit weights), with every column multiplied by
//! the typical parameter error [`TYPICAL_ERROR`] (1 mm for lengths, coordinates and offsets,
//! 1 mrad for direction angles), so that a singular value is the residual (metres) that a
//! typical error along its singular vector causes, and sets of different sizes and models
//! compare. Its base set is found by QR with column pivoting, as the identification does
//! (`rank.rs`).

use crate::model::{ErrorModel, ResidualKind};
use crate::rank::{BaseSet, FixedParameter, base_set};
use crate::workspace::PathError;
use nalgebra::DMatrix;
use tau_data::{Measurement, PoseSpec};

/// The typical parameter error that scales the Jacobian's columns (metres or radians).
pub const TYPICAL_ERROR: f64 = 1e-3;

/// Relative pivot threshold of the base set of a pose set (as the identification's default).
pub const RANK_RTOL: f64 = 1e-8;

/// Exact measurements of `poses` by the model's nominal machine, with the pose's 1-based
/// index on failure (out of reach, or a cart outside its track's range).
pub fn nominal_measurements(
    model: &ErrorModel,
    poses: &[PoseSpec],
) -> Result<Vec<Measurement>, PathError> {
    let kin = model.nominal_kinematics();
    poses
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let q = kin
                .ik(&p.tcp, p.config)
                .and_then(|q| kin.check_range(&q, &p.tcp).map(|()| q))
                .map_err(|source| PathError::Pose {
                    index: i + 1,
                    source,
                })?;
            Ok(Measurement::new(p.tcp, kin.encoder_readings(&q), p.config))
        })
        .collect()
}

/// The scaled identification Jacobian (3M x n, all parameters) of `poses` at nominal.
pub fn scaled_jacobian(
    model: &ErrorModel,
    poses: &[PoseSpec],
    residual: ResidualKind,
) -> Result<DMatrix<f64>, PathError> {
    let ms = nominal_measurements(model, poses)?;
    let x = model.nominal();
    let kin = model.nominal_kinematics();
    let n = model.len();
    let mut jac = DMatrix::zeros(3 * ms.len(), n);
    for (i, m) in ms.iter().enumerate() {
        let pj = model
            .residual_jacobian(kin, x, m, residual)
            .map_err(|source| PathError::Pose {
                index: i + 1,
                source,
            })?;
        jac.view_mut((3 * i, 0), (3, n))
            .copy_from(&(pj.jacobian * TYPICAL_ERROR));
    }
    Ok(jac)
}

/// The base set of a scaled Jacobian and the fixed parameters with their reasons.
pub fn base_of(model: &ErrorModel, jac: &DMatrix<f64>) -> (BaseSet, Vec<FixedParameter>) {
    let base = base_set(jac, model.param_names(), RANK_RTOL, &[], None);
    let fixed = base
        .fixed
        .iter()
        .map(|(i, reason)| FixedParameter {
            name: model.param_names()[*i].clone(),
            value: model.nominal()[*i],
            reason: reason.clone(),
        })
        .collect();
    (base, fixed)
}
