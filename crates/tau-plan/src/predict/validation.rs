//! The predicted validation RMS: its estimation part and the noise of the validation shots,
//! stated separately (see the module docs of `predict/mod.rs`).

use super::PredictError;
use super::tcp::tcp_sensitivity;
use crate::{CovarianceBlock, ParameterCovariance};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_data::Measurement;
use tau_error::ErrorModel;
use tau_error::Noise;
use tau_kin::{Machine, Vec3};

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
/// (tau-error's noise estimate; [`tau_error::Calibration::noise_estimate`] says which).
pub fn calibration_noise(covariance: &ParameterCovariance) -> Option<Noise> {
    covariance.noise
}

/// Where the frame of the validation shots comes from: it decides which part of the
/// estimate's uncertainty reaches the validated errors (see the module docs of `predict/mod.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Placement {
    /// The shots are in the machine frame: every direction of the covariance counts.
    Machine,
    /// The shots are mapped by the session's frame, estimated with the geometry (`tau
    /// validate --frame`): an error of the machine's rigid placement is taken up by that
    /// frame, so only the part of the TCP errors that no rigid motion of the shots explains
    /// counts (the frame's own estimation noise, which the marginal covariance does not
    /// carry, is left out). `tracker` is the frame's translation, where the tracker stood in
    /// the machine frame: a distance-dependent tracker noise is placed there.
    Frame {
        /// The origin of the shots' frame in the machine frame, metres.
        tracker: Vec3,
    },
    /// The frame is fitted to the shots themselves (`tau validate --register`): as `Frame`,
    /// and the fit's 6 degrees of freedom take their share of the shots' noise, a factor
    /// `(3M - 6) / 3M` on its mean square.
    Registered {
        /// The origin of the shots' frame in the machine frame, metres.
        tracker: Vec3,
    },
}

impl Placement {
    /// Where the tracker stood in the machine frame, when the shots were mapped from its
    /// frame.
    pub fn tracker(self) -> Option<Vec3> {
        match self {
            Placement::Machine => None,
            Placement::Frame { tracker } | Placement::Registered { tracker } => Some(tracker),
        }
    }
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
    predict_calibrated_validation_in(machine, covariance, measurements, noise, Placement::Machine)
}

/// [`predict_calibrated_validation`] for shots whose frame comes from `placement`.
pub fn predict_calibrated_validation_in(
    machine: &Machine,
    covariance: &ParameterCovariance,
    measurements: &[Measurement],
    noise: Option<&Noise>,
    placement: Placement,
) -> Result<ValidationPrediction, PredictError> {
    let model = ErrorModel::new(covariance.error_model, machine)?;
    let x = model.nominal().to_vec();
    let block = covariance.block(&model, &x)?;
    let noise = noise.copied().or_else(|| calibration_noise(covariance));
    predict_validation_in(&model, &x, &block, measurements, noise.as_ref(), placement)
}

/// The predicted RMS TCP error of `model.apply(x)` on `measurements` with the covariance
/// `block` and the validation shots' noise `noise` (see the module docs of `predict/mod.rs`).
pub fn predict_validation(
    model: &ErrorModel,
    x: &[f64],
    block: &CovarianceBlock,
    measurements: &[Measurement],
    noise: Option<&Noise>,
) -> Result<ValidationPrediction, PredictError> {
    predict_validation_in(model, x, block, measurements, noise, Placement::Machine)
}

/// Poses per partial sum of the rigid-motion terms: fixed, so that the sums are the same on
/// any number of threads.
const CHUNK: usize = 256;

/// The rigid motion's 3 x 6 derivative at a TCP `t` (machine frame): a translation `d`
/// and a small rotation `w` move it by `d + w x t`.
fn rigid(t: &tau_kin::Vec3) -> DMatrix<f64> {
    DMatrix::from_row_slice(
        3,
        6,
        &[
            1.0, 0.0, 0.0, 0.0, t.z, -t.y, //
            0.0, 1.0, 0.0, -t.z, 0.0, t.x, //
            0.0, 0.0, 1.0, t.y, -t.x, 0.0,
        ],
    )
}

/// [`predict_validation`] for shots whose frame comes from `placement` (a distance-dependent
/// tracker noise placed at its tracker).
pub fn predict_validation_in(
    model: &ErrorModel,
    x: &[f64],
    block: &CovarianceBlock,
    measurements: &[Measurement],
    noise: Option<&Noise>,
    placement: Placement,
) -> Result<ValidationPrediction, PredictError> {
    if measurements.is_empty() {
        return Err(PredictError::NoPoses);
    }
    let kin = model.apply(x)?;
    let k = block.indices.len();
    let placed = noise.map(|n| placement.tracker().map_or(*n, |p| n.with_tracker_at(&p)));
    let noise = placed.as_ref();
    let rigid_part = placement != Placement::Machine;
    // Per pose trace(A C A^T) and the shot's noise, summed in pose order below; per chunk
    // of poses (for a frame) the sums of B^T A and B^T B, B the rigid motion's derivative at
    // each TCP.
    type Chunk = (Vec<(f64, f64)>, Option<(DMatrix<f64>, DMatrix<f64>)>);
    let chunks: Vec<Chunk> = measurements
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let mut parts = Vec::with_capacity(chunk.len());
            let mut rigid_sums =
                rigid_part.then(|| (DMatrix::zeros(6, k), DMatrix::<f64>::zeros(6, 6)));
            for (j, m) in chunk.iter().enumerate() {
                let s =
                    tcp_sensitivity(model, &kin, x, m).map_err(|source| PredictError::Pose {
                        label: m.label(c * CHUNK + j),
                        source,
                    })?;
                let shot = noise.map_or(0.0, |n| {
                    let st = n.tracker_sigma_at(&m.tcp);
                    3.0 * st * st + n.encoder_variance() * s.dt_dq.norm_squared()
                });
                parts.push((s.covariance(block).trace(), shot));
                if let Some((h, kk)) = &mut rigid_sums {
                    let a = DMatrix::from_fn(3, k, |r, col| s.dt_dx[(r, block.indices[col])]);
                    let b = rigid(&s.tcp);
                    *h += b.transpose() * a;
                    *kk += b.transpose() * &b;
                }
            }
            Ok((parts, rigid_sums))
        })
        .collect::<Result<_, PredictError>>()?;
    let parts = || chunks.iter().flat_map(|c| c.0.iter());
    let mut total = parts().map(|p| p.0).sum::<f64>();
    let mut noise_total = parts().map(|p| p.1).sum::<f64>();
    let count = measurements.len() as f64;
    if rigid_part {
        // The rigid motion that best explains the TCP errors A dx over the shots is taken
        // up by the frame: E|(I - P) A dx|^2 = trace(C A^T A) - trace(C H^T K^-1 H), with
        // H = sum B_i^T A_i, K = sum B_i^T B_i (P the projection onto the rigid motions).
        let mut h = DMatrix::<f64>::zeros(6, k);
        let mut kk = DMatrix::<f64>::zeros(6, 6);
        for (hc, kc) in chunks.iter().filter_map(|c| c.1.as_ref()) {
            h += hc;
            kk += kc;
        }
        if let Some(kinv) = kk.try_inverse() {
            total -= (&h.transpose() * kinv * &h * &block.matrix).trace();
        }
    }
    if matches!(placement, Placement::Registered { .. }) {
        let residuals = 3.0 * count;
        noise_total *= ((residuals - 6.0) / residuals).max(0.0);
    }
    let estimation = (total / count).max(0.0).sqrt();
    // A variance near f64's largest overflows the sums (to inf, or to NaN where an inf is
    // taken from an inf, which `max(0.0)` would turn into 0): the covariance is unusable.
    if !(total.is_finite() && (estimation * 1e6).is_finite()) {
        return Err(super::overflow(block).into());
    }
    let shots = (noise_total / count).sqrt();
    Ok(ValidationPrediction {
        predicted_rms_um: noise.map(|_| estimation.hypot(shots) * 1e6),
        predicted_estimation_rms_um: estimation * 1e6,
        predicted_noise_rms_um: noise.map(|_| shots * 1e6),
        predicted_left_out: block.left_out.clone(),
    })
}
