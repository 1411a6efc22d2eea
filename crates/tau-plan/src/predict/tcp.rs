//! The TCP's sensitivity to the parameters at a pose, and the predicted TCP error at poses
//! and over the workspace (see the module docs of `predict/mod.rs`).

use super::PredictError;
use crate::CovarianceBlock;
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_data::{Measurement, PoseSpec};
use tau_error::{ErrorModel, ResidualKind};
use tau_kin::{KinError, Machine, Mat3, Vec3};

/// The TCP's derivatives at one pose of a machine `model.apply(x)`.
#[derive(Clone, Debug, PartialEq)]
pub struct TcpSensitivity {
    /// The model's TCP at the readings, metres.
    pub tcp: Vec3,
    /// `dt/dx` at fixed encoder readings (3 x n, m per parameter unit).
    pub dt_dx: DMatrix<f64>,
    /// `dt/dq`, the TCP's change per change of the readings (m/m).
    pub dt_dq: Mat3,
}

/// The TCP's sensitivities of `kin = model.apply(x)` at measurement `m`'s readings, the FK
/// solution nearest its TCP: from the Cartesian residual's Jacobian, `dt/dx = -dr/dx` and
/// `dt/dq = -dr/d(encoder error)`.
pub fn tcp_sensitivity(
    model: &ErrorModel,
    kin: &Machine,
    x: &[f64],
    m: &Measurement,
) -> Result<TcpSensitivity, KinError> {
    let pj = model.residual_jacobian(kin, x, m, ResidualKind::Cartesian)?;
    Ok(TcpSensitivity {
        tcp: m.tcp - pj.residual,
        dt_dx: -pj.jacobian,
        dt_dq: -pj.d_encoder,
    })
}

/// The TCP's sensitivities of `kin = model.apply(x)` at a commanded pose: at the readings of
/// its IK solution on `kin`.
pub fn pose_sensitivity(
    model: &ErrorModel,
    kin: &Machine,
    x: &[f64],
    pose: &PoseSpec,
) -> Result<TcpSensitivity, KinError> {
    let q = kin.ik(&pose.tcp, pose.config)?;
    if model.frame_indices().is_empty() {
        let m = Measurement::new(pose.tcp, kin.encoder_readings(&q), pose.config);
        return tcp_sensitivity(model, kin, x, &m);
    }
    // With a measurement frame: the shot the calibration's tracker set-up would take there,
    // so the frame's columns are those of that shot's error.
    let seen = model.frame(x).to_tracker(&pose.tcp);
    let m = Measurement::new(seen, kin.encoder_readings(&q), pose.config);
    let mut s = tcp_sensitivity(model, kin, x, &m)?;
    s.tcp = pose.tcp;
    Ok(s)
}

impl TcpSensitivity {
    /// `A C A^T` over the block's parameters, m^2.
    pub fn covariance(&self, block: &CovarianceBlock) -> Mat3 {
        let k = block.indices.len();
        let a = DMatrix::from_fn(3, k, |r, c| self.dt_dx[(r, block.indices[c])]);
        let s = &a * &block.matrix * a.transpose();
        Mat3::from_fn(|r, c| s[(r, c)])
    }
}

/// The predicted TCP error at one pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TcpPrediction {
    /// The TCP position, metres.
    pub tcp: [f64; 3],
    /// `sqrt(trace S)`: the RMS of the 3-D TCP error, micrometres.
    pub std_um: f64,
    /// `sqrt(S_aa)` per axis x, y, z, micrometres.
    pub per_axis_std_um: [f64; 3],
}

impl TcpPrediction {
    /// The prediction of a TCP error covariance `s` (m^2) at `tcp`.
    pub fn from_covariance(tcp: &Vec3, s: &Mat3) -> TcpPrediction {
        TcpPrediction {
            tcp: [tcp.x, tcp.y, tcp.z],
            std_um: s.trace().max(0.0).sqrt() * 1e6,
            per_axis_std_um: std::array::from_fn(|a| s[(a, a)].max(0.0).sqrt() * 1e6),
        }
    }
}

/// The predicted TCP error over a set of poses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkspacePrediction {
    /// Number of poses.
    pub poses: usize,
    /// `sqrt(mean trace S)`, micrometres.
    pub rms_um: f64,
    /// The largest `sqrt(trace S)`, micrometres.
    pub max_um: f64,
    /// The prediction at each pose, in pose order.
    pub per_pose: Vec<TcpPrediction>,
}

/// The predicted TCP error of `model.apply(x)` at `poses` with the covariance `block` (see
/// the module docs of `predict/mod.rs`). The poses are computed in parallel, the sums in pose order.
pub fn predict_workspace(
    model: &ErrorModel,
    x: &[f64],
    block: &CovarianceBlock,
    poses: &[PoseSpec],
) -> Result<WorkspacePrediction, PredictError> {
    if poses.is_empty() {
        return Err(PredictError::NoPoses);
    }
    let kin = model.apply(x)?;
    let per_pose: Vec<TcpPrediction> = poses
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let s = pose_sensitivity(model, &kin, x, p).map_err(|source| PredictError::Pose {
                label: format!("pose {}", i + 1),
                source,
            })?;
            Ok(TcpPrediction::from_covariance(&p.tcp, &s.covariance(block)))
        })
        .collect::<Result<_, PredictError>>()?;
    let n = per_pose.len() as f64;
    let rms_um = (per_pose.iter().map(|p| p.std_um * p.std_um).sum::<f64>() / n).sqrt();
    let max_um = per_pose.iter().map(|p| p.std_um).fold(0.0, f64::max);
    if !(rms_um.is_finite() && per_pose.iter().all(|p| p.std_um.is_finite())) {
        return Err(super::overflow(block).into());
    }
    Ok(WorkspacePrediction {
        poses: per_pose.len(),
        rms_um,
        max_um,
        per_pose,
    })
}
