//! Validation on a separate measurement set: the TCP position error of a machine model.
//!
//! For each measurement the model's TCP is the forward kinematics of the measured encoder
//! readings minus the model's encoder offsets, the solution of the measurement's
//! configuration nearest the measured TCP; the error is
//!
//! ```text
//! e_i = FK(q_measured,i - offset) - t_measured,i                 (3-D, micrometres)
//! rms_um = sqrt( sum_i |e_i|^2 / M ),   max_um = max_i |e_i|
//! per_axis_rms_um[a] = sqrt( sum_i e_ia^2 / M ),   per_axis_max_um[a] = max_i |e_ia|
//! ```

use crate::measurement::Measurement;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_kin::{KinError, Machine, Vec3};

/// Why a validation cannot be done.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ValidateError {
    /// No measurements were given.
    #[error("no measurements to validate with")]
    NoMeasurements,
    /// The model has no forward kinematics solution for a measurement.
    #[error("{label}: no forward kinematics solution: {source}")]
    Measurement {
        /// The measurement (`measurement 3 (id P7)`).
        label: String,
        /// Why.
        source: KinError,
    },
}

/// The TCP position errors of a model on a measurement set (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidationReport {
    /// Number of measurements.
    pub poses: usize,
    /// `sqrt(mean |e|^2)`, micrometres.
    pub rms_um: f64,
    /// `max |e|`, micrometres.
    pub max_um: f64,
    /// Mean of `|e|`, micrometres.
    pub mean_um: f64,
    /// RMS per axis x, y, z, micrometres.
    pub per_axis_rms_um: [f64; 3],
    /// Largest absolute error per axis, micrometres.
    pub per_axis_max_um: [f64; 3],
    /// The error of each measurement, micrometres.
    pub per_pose_um: Vec<[f64; 3]>,
}

/// The validation report of `kin` on `measurements` (see the module docs).
pub fn validate(
    kin: &Machine,
    measurements: &[Measurement],
) -> Result<ValidationReport, ValidateError> {
    if measurements.is_empty() {
        return Err(ValidateError::NoMeasurements);
    }
    // Each measurement's FK in parallel; the sums below stay in measurement order, so the
    // report does not depend on the number of threads.
    let errors: Vec<Result<Vec3, ValidateError>> = measurements
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let q = kin.positions_from_readings(&m.q);
            let t = kin
                .fk(&q, m.config, &m.tcp)
                .map_err(|source| ValidateError::Measurement {
                    label: m.label(i),
                    source,
                })?;
            Ok((t - m.tcp) * 1e6)
        })
        .collect();
    // The first failing measurement is the error, as when validated one by one.
    let errors: Vec<Vec3> = errors.into_iter().collect::<Result<_, _>>()?;
    let n = errors.len() as f64;
    let rms_um = (errors.iter().map(|e| e.norm_squared()).sum::<f64>() / n).sqrt();
    let max_um = errors.iter().map(|e| e.norm()).fold(0.0, f64::max);
    let mean_um = errors.iter().map(|e| e.norm()).sum::<f64>() / n;
    let per_axis_rms_um =
        std::array::from_fn(|a| (errors.iter().map(|e| e[a] * e[a]).sum::<f64>() / n).sqrt());
    let per_axis_max_um =
        std::array::from_fn(|a| errors.iter().map(|e| e[a].abs()).fold(0.0, f64::max));
    Ok(ValidationReport {
        poses: measurements.len(),
        rms_um,
        max_um,
        mean_um,
        per_axis_rms_um,
        per_axis_max_um,
        per_pose_um: errors.iter().map(|e| [e.x, e.y, e.z]).collect(),
    })
}
