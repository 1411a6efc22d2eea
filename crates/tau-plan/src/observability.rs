//! Observability of a pose set for an error model: singular values of the scaled
//! identification Jacobian and the indices of Borm and Menq and of Nahvi and Hollerbach.
//!
//! The Jacobian is the scaled identification Jacobian at nominal of exact measurements of the
//! poses ([`tau_error::sensitivity`]: every column multiplied by the typical parameter error,
//! 1 mm or 1 mrad, so that a singular value is the residual in metres that a typical error
//! along its singular vector causes), restricted to the identifiable base set of the pose set. With `sigma_1 >= ... >=
//! sigma_n` its singular values (n the base set's size) and M the number of poses:
//!
//! ```text
//! O1 = (sigma_1 sigma_2 ... sigma_n)^(1/n) / sqrt(M)     Borm and Menq 1991 (D-optimality)
//! O2 = sigma_n / sigma_1                                  inverse condition number
//! O3 = sigma_n                                            Nahvi and Hollerbach 1996 (minimum)
//! O4 = sigma_n^2 / sigma_1                                Nahvi and Hollerbach 1996 (noise amplification)
//! ```
//!
//! (Borm and Menq, "Determination of optimal measurement configurations for robot
//! calibration based on observability measure", IJRR 10(1), 1991; Nahvi and Hollerbach, "The
//! noise amplification index for optimal pose selection in robot calibration", ICRA 1996.)

use crate::PlanError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use tau_data::PoseSpec;
use tau_error::FixedParameter;
use tau_error::PathError;
use tau_error::sensitivity::{base_of, scaled_jacobian};
use tau_error::singular_values;
use tau_error::{ErrorModel, ResidualKind};

/// The observability of a pose set (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observability {
    /// The error model.
    pub error_model: String,
    /// Number of poses.
    pub poses: usize,
    /// The identifiable parameters (the base set), in model order.
    pub parameters: Vec<String>,
    /// The others, with the reason.
    pub fixed: Vec<FixedParameter>,
    /// Size of the base set.
    pub rank: usize,
    /// Singular values of the scaled Jacobian of the base set, largest first, metres.
    pub singular_values: Vec<f64>,
    /// `sigma_1 / sigma_n`.
    pub condition_number: f64,
    /// `(prod sigma)^(1/n) / sqrt(M)`, metres.
    pub o1: f64,
    /// `sigma_n / sigma_1`.
    pub o2: f64,
    /// `sigma_n`, metres.
    pub o3: f64,
    /// `sigma_n^2 / sigma_1`, metres.
    pub o4: f64,
}

/// `(O1, O2, O3, O4)` of singular values `sv` (any order) of a Jacobian of `poses` poses.
pub fn indices(sv: &[f64], poses: usize) -> (f64, f64, f64, f64) {
    if sv.is_empty() || poses == 0 {
        return (0.0, 0.0, 0.0, 0.0);
    }
    let max = sv.iter().copied().fold(0.0, f64::max);
    let min = sv.iter().copied().fold(f64::INFINITY, f64::min);
    let mean_log = sv.iter().map(|s| s.ln()).sum::<f64>() / sv.len() as f64;
    let o1 = mean_log.exp() / (poses as f64).sqrt();
    let o2 = if max > 0.0 { min / max } else { 0.0 };
    let o4 = if max > 0.0 { min * min / max } else { 0.0 };
    (o1, o2, min, o4)
}

/// The observability of the base-set columns `free` of the scaled Jacobian `jac`.
pub fn observability_of(
    model: &ErrorModel,
    jac: &DMatrix<f64>,
    free: &[usize],
    fixed: Vec<FixedParameter>,
    poses: usize,
) -> Observability {
    let sub = DMatrix::from_fn(jac.nrows(), free.len(), |i, c| jac[(i, free[c])]);
    let sv = singular_values(&sub).unwrap_or_default();
    let (o1, o2, o3, o4) = indices(&sv, poses);
    let condition_number = if o2 > 0.0 { 1.0 / o2 } else { f64::INFINITY };
    Observability {
        error_model: model.name().to_string(),
        poses,
        parameters: free
            .iter()
            .map(|&i| model.param_names()[i].clone())
            .collect(),
        fixed,
        rank: free.len(),
        singular_values: sv,
        condition_number,
        o1,
        o2,
        o3,
        o4,
    }
}

/// The observability of `poses` for `model` (see the module docs). A pose the nominal machine
/// cannot reach is an error naming it (1-based). Few poses are not an error here: their
/// figures are those of the parameters the poses can identify (`rank`), at most 3 per pose.
pub fn observability(
    model: &ErrorModel,
    poses: &[PoseSpec],
    residual: ResidualKind,
) -> Result<Observability, PlanError> {
    if poses.is_empty() {
        return Err(PlanError::Path(PathError::InvalidCount {
            what: "poses",
            value: 0,
            least: 1,
        }));
    }
    let jac = scaled_jacobian(model, poses, residual)?;
    let (base, fixed) = base_of(model, &jac);
    Ok(observability_of(
        model,
        &jac,
        &base.free,
        fixed,
        poses.len(),
    ))
}
