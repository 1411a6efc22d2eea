//! The frame of a validation set fitted to a fixed machine (`tau validate --register`): the
//! registration of its shots ([`register_measurements`]) with the covariance of the frame's
//! six corrections.

use serde::{Deserialize, Serialize};
use tau_data::{FrameError, FrameFile, Measurement, machine_points, register_measurements};
use tau_kin::{Machine, Vec3};

/// The frame of a validation set fitted to a fixed machine ([`fit_frame`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameFit {
    /// The frame and the covariance of its six corrections.
    pub frame: FrameFile,
    /// Degrees of freedom the fit used: 6.
    pub dof_used: usize,
    /// Residual degrees of freedom: `3M - 6`.
    pub dof_left: usize,
    /// `sqrt(3 sum_i |e_i|^2 / (3M - 6))`, micrometres: the TCP error RMS corrected for the
    /// six degrees of freedom the frame took from the residuals.
    pub rms_dof_um: f64,
}

/// Fits the frame of a validation set to the fixed machine `kin` (`tau validate --register`):
/// the registration of the measured TCPs onto the forward kinematics of their readings
/// ([`register_measurements`], the exact least-squares frame, since the forward kinematics
/// does not depend on the frame), with the covariance of its six corrections
/// `sigma^2 (J^T J)^-1`, `J = d(R p_i + t)/d(x, y, z, rx, ry, rz)` stacked over the poses and
/// `sigma^2 = sum_i |e_i|^2 / (3M - 6)`.
pub fn fit_frame(kin: &Machine, ms: &[Measurement]) -> Result<FrameFit, FrameError> {
    if ms.len() < 3 {
        return Err(FrameError::Degenerate {
            reason: format!(
                "{} measurements; registering a frame takes at least 3 (6 degrees of freedom)",
                ms.len()
            ),
        });
    }
    let frame = register_measurements(kin, ms)?;
    let tracker: Vec<Vec3> = ms.iter().map(|m| m.tcp).collect();
    let near: Vec<Vec3> = tracker.iter().map(|p| frame.to_machine(p)).collect();
    let fk = machine_points(kin, ms, Some(&near))?;
    let c = [
        frame.translation.x,
        frame.translation.y,
        frame.translation.z,
        0.0,
        0.0,
        0.0,
    ];
    let m3 = 3 * ms.len();
    let mut jac = vec![0.0; m3 * 6];
    let mut rss = 0.0;
    for (i, p) in tracker.iter().enumerate() {
        let e = fk[i] - frame.to_machine(p);
        rss += e.norm_squared();
        let j = frame.corrected_jacobian(&c, p);
        for r in 0..3 {
            for k in 0..6 {
                jac[(3 * i + r) * 6 + k] = j[(r, k)];
            }
        }
    }
    let cov = tau_opt::covariance(&jac, m3, 6, rss, 1e-12);
    let covariance = cov
        .matrix
        .map(|v| std::array::from_fn(|a| std::array::from_fn(|b| v[a * 6 + b])));
    let dof_left = m3 - 6;
    Ok(FrameFit {
        frame: FrameFile::new(&frame, covariance),
        dof_used: 6,
        dof_left,
        rms_dof_um: (3.0 * rss / dof_left as f64).sqrt() * 1e6,
    })
}
