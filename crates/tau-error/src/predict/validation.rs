//! The predicted validation RMS: its estimation part and the noise of the validation shots,
//! stated separately (see the [module docs](super)).

use super::PredictError;
use super::covariance::{CovarianceBlock, ParameterCovariance};
use super::tcp::tcp_sensitivity;
use crate::measurement::Measurement;
use crate::model::ErrorModel;
use crate::simulate::Noise;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_kin::Machine;

/// The predicted RMS TCP error of a validation set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidationPrediction {
    /// `sqrt(estimation^2 + noise^2)`, micrometres; `None` when the noise is not known.
    pub predicted_rms_um: Option<f64>,
    /// `sqrt(mean_i trace(A_i C A_i^T))`, micrometres: the estimate's part.
    pub predicted_estimation_rms_um: f64,
    /// `sqrt(mean_i (3 sigma_t^2 + var_q |G_i|_F^2))`, micrometres: the validation shots'
    /// noise; `None` when the noise is not known.
    pub predicted_noise_rms_um: Option<f64>,
    /// Parameters of the covariance left out: not parameters of the machine.
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub predicted_left_out: Vec<String>,
}

/// The noise of the validation shots when none is given: the noise the calibration was
/// weighted with, as its covariance records it: the one stated to it, or else the one it
/// estimated from its residuals by variance components
/// ([`crate::identify::noise`], [`crate::Calibration::noise_estimate`] says which).
pub fn calibration_noise(covariance: &ParameterCovariance) -> Option<Noise> {
    covariance.noise
}

/// The predicted validation RMS `tau validate` reports beside the measured one: the
/// calibrated `machine` on `measurements` (machine frame) with the `covariance` its
/// calibrated geometry carries: its error model built on `machine`, evaluated at its
/// nominal (`machine` itself), the machine parameters' block of the covariance, and the
/// validation shots' noise `noise`, else the one the calibration recorded
/// ([`calibration_noise`]).
pub fn predict_calibrated_validation(
    machine: &Machine,
    covariance: &ParameterCovariance,
    measurements: &[Measurement],
    noise: Option<&Noise>,
) -> Result<ValidationPrediction, PredictError> {
    let model = ErrorModel::new(covariance.error_model, machine)?;
    let x = model.nominal().to_vec();
    let block = covariance.block(&model, &x)?;
    let noise = noise.copied().or_else(|| calibration_noise(covariance));
    predict_validation(&model, &x, &block, measurements, noise.as_ref())
}

/// The predicted RMS TCP error of `model.apply(x)` on `measurements` with the covariance
/// `block` and the validation shots' noise `noise` (see the [module docs](super)).
pub fn predict_validation(
    model: &ErrorModel,
    x: &[f64],
    block: &CovarianceBlock,
    measurements: &[Measurement],
    noise: Option<&Noise>,
) -> Result<ValidationPrediction, PredictError> {
    if measurements.is_empty() {
        return Err(PredictError::NoPoses);
    }
    let kin = model.apply(x)?;
    let parts: Vec<(f64, f64)> = measurements
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let s = tcp_sensitivity(model, &kin, x, m).map_err(|source| PredictError::Pose {
                label: m.label(i),
                source,
            })?;
            let estimation = s.covariance(block).trace();
            let shot = noise.map_or(0.0, |n| {
                let st = n.tracker_sigma_at(&m.tcp);
                3.0 * st * st + n.encoder_variance() * s.dt_dq.norm_squared()
            });
            Ok((estimation, shot))
        })
        .collect::<Result<_, PredictError>>()?;
    let n = parts.len() as f64;
    let estimation = (parts.iter().map(|p| p.0).sum::<f64>() / n).max(0.0).sqrt();
    let shots = (parts.iter().map(|p| p.1).sum::<f64>() / n).sqrt();
    Ok(ValidationPrediction {
        predicted_rms_um: noise.map(|_| estimation.hypot(shots) * 1e6),
        predicted_estimation_rms_um: estimation * 1e6,
        predicted_noise_rms_um: noise.map(|_| shots * 1e6),
        predicted_left_out: block.left_out.clone(),
    })
}
