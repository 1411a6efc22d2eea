//! Planning to a target: poses chosen one by one from the candidates until the predicted RMS
//! TCP error over the workspace (its estimation part) is at most a target.
//!
//! Before anything is measured, the covariance of the estimate from a pose set `S` is the
//! one of the weighted identification at nominal with the noise as stated (`s^2 = 1`):
//!
//! ```text
//! B_c  = W_c J_c                    weighted residual Jacobian of candidate c (3 x k)
//! F(S) = sum_{c in S} B_c^T B_c,    C(S) = F(S)^-1
//! f(S) = mean_g trace(A_g C(S) A_g^T) = trace(C(S) M),   M = mean_g A_g^T A_g
//! ```
//!
//! with `W_c` the identification's weight of the pose under that noise
//! ([`tau_error::identify`](mod@tau_error::identify)), `J_c` its residual's Jacobian over the base set of all the
//! candidates (the identification's rank analysis), and `A_g` the TCP sensitivity at grid
//! pose `g` over the same parameters (zero for parameters that do not change the machine, see
//! [`crate::predict`]); `sqrt(f)` is the predicted RMS TCP error over the grid.
//!
//! - If all the candidates together give `sqrt(f) > target`, no subset can do better (adding a
//!   pose never raises `f`): `TargetUnreachable`, with what they reach.
//! - Otherwise greedy: from `F = eps I` (`eps = 1e-9 trace F(all) / k`, so that the first
//!   choices are defined) add the candidate with the largest reduction of `trace(F^-1 M)`,
//!   which by the Woodbury identity, with `P = F^-1 B_c^T`, is
//!   `trace((I_3 + B_c P)^-1 P^T M P)`; ties go to the lowest candidate index. After each
//!   pose, once the set has at least one residual more than base parameters, `f(S)` (without
//!   `eps`) is compared with the target; the search stops at the first set at or below it.
//!
//! [`plan_region_to_target`] is the whole of `tau plan --target-um`: the seeded random
//! candidates in a box, the workspace grid of [`crate::predict::workspace_grid`] over the same
//! box, and [`plan_to_target`] on them.

use crate::PlanError;
use crate::machine_parameters;
use crate::observability::{Observability, observability_of};
use crate::predict::{DEFAULT_GRID_COUNTS, pose_sensitivity, workspace_grid};
use nalgebra::{DMatrix, Matrix3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tau_data::PoseSpec;
use tau_error::Noise;
use tau_error::PathError;
use tau_error::sensitivity::{base_of, nominal_measurements, scaled_jacobian};
use tau_error::weights;
use tau_error::workspace::{Region, random};
use tau_error::{ErrorModel, ResidualKind};
use tau_kin::Config;

/// Tracker noise a plan to a target assumes unless told, micrometres (one sigma per axis).
pub const DEFAULT_TRACKER_SIGMA_UM: f64 = 10.0;
/// Encoder noise a plan to a target assumes unless told, micrometres (one sigma).
pub const DEFAULT_ENCODER_SIGMA_UM: f64 = 1.0;

/// A pose set planned to a target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TargetPlan {
    /// The chosen poses, in candidate order.
    pub poses: Vec<[f64; 3]>,
    /// Their indices among the candidates (0-based), ascending.
    pub indices: Vec<usize>,
    /// Their configuration bits.
    pub config: [u8; 3],
    /// The target, micrometres.
    pub target_um: f64,
    /// The predicted RMS TCP error over the grid with the chosen poses, micrometres.
    pub predicted_rms_um: f64,
    /// The same with all the candidates, micrometres.
    pub all_candidates_rms_um: f64,
    /// Poses of the grid.
    pub grid_poses: usize,
    /// The noise the prediction assumes.
    pub noise: Noise,
    /// The predicted RMS over the grid after each chosen pose, micrometres (`None` while the
    /// set has too few residuals).
    pub trace_um: Vec<Option<f64>>,
    /// The set's observability, as [`super::observability()`] gives it for these poses.
    pub observability: Observability,
}

impl TargetPlan {
    /// The chosen poses with their configuration.
    pub fn pose_specs(&self) -> Vec<PoseSpec> {
        let config = Config::new(self.config).unwrap_or_default();
        self.poses
            .iter()
            .map(|p| PoseSpec::new((*p).into(), config))
            .collect()
    }
}

/// `trace(F^-1 M)`, `None` when `F` is not positive definite.
fn objective(f: &DMatrix<f64>, m: &DMatrix<f64>) -> Option<f64> {
    let inv = f.clone().cholesky()?.inverse();
    Some((inv * m).trace())
}

/// Chooses poses of `candidates` one by one until the predicted RMS TCP error over `grid`
/// is at most `target_um` (see the module docs), for an identification of `model` with
/// `residual` residuals weighted by `noise`.
pub fn plan_to_target(
    model: &ErrorModel,
    candidates: &[PoseSpec],
    grid: &[PoseSpec],
    residual: ResidualKind,
    noise: &Noise,
    target_um: f64,
) -> Result<TargetPlan, PlanError> {
    if !(target_um.is_finite() && target_um > 0.0) {
        return Err(PlanError::Path(PathError::InvalidArgument {
            name: "target",
            reason: format!("must be finite and positive, got {target_um} um"),
        }));
    }
    if candidates.is_empty() || grid.is_empty() {
        return Err(PlanError::Path(PathError::InvalidCount {
            what: if candidates.is_empty() {
                "candidates"
            } else {
                "grid poses"
            },
            value: 0,
            least: 1,
        }));
    }
    let config = candidates[0].config;
    if candidates.iter().any(|p| p.config != config) {
        return Err(PlanError::Path(PathError::InvalidArgument {
            name: "candidates",
            reason: "mix configurations; a set never does".to_string(),
        }));
    }
    let kin = model.nominal_kinematics();
    let x = model.nominal();
    let ms = nominal_measurements(model, candidates)?;
    let (ws, _) = weights(model, kin, x, &ms, residual, Some(noise)).map_err(|e| {
        PlanError::Path(PathError::InvalidArgument {
            name: "noise",
            reason: e.to_string(),
        })
    })?;
    let n = model.len();
    let rows: Vec<DMatrix<f64>> = ms
        .par_iter()
        .zip(&ws)
        .enumerate()
        .map(|(i, (m, w))| {
            let pj = model
                .residual_jacobian(kin, x, m, residual)
                .map_err(|source| {
                    PlanError::Path(PathError::Pose {
                        index: i + 1,
                        source,
                    })
                })?;
            Ok(DMatrix::from_fn(3, n, |r, c| {
                (0..3).map(|l| w[(r, l)] * pj.jacobian[(l, c)]).sum()
            }))
        })
        .collect::<Result<_, PlanError>>()?;
    let mut all = DMatrix::zeros(3 * rows.len(), n);
    for (i, b) in rows.iter().enumerate() {
        all.view_mut((3 * i, 0), (3, n)).copy_from(b);
    }
    let base = base_of(model, &all).0.free;
    let k = base.len();
    let blocks: Vec<DMatrix<f64>> = rows
        .iter()
        .map(|b| DMatrix::from_fn(3, k, |r, c| b[(r, base[c])]))
        .collect();
    let machine = machine_parameters(model, x);
    let mut m = DMatrix::zeros(k, k);
    for (g, p) in grid.iter().enumerate() {
        let s = pose_sensitivity(model, kin, x, p).map_err(|e| {
            PlanError::Path(PathError::InvalidArgument {
                name: "grid",
                reason: format!("pose {}: {e}", g + 1),
            })
        })?;
        let a = DMatrix::from_fn(3, k, |r, c| {
            if machine.contains(&base[c]) {
                s.dt_dx[(r, base[c])]
            } else {
                0.0
            }
        });
        m += a.transpose() * a;
    }
    m /= grid.len() as f64;
    let information = |set: &[usize]| {
        let mut f = DMatrix::zeros(k, k);
        for &c in set {
            f += blocks[c].transpose() * &blocks[c];
        }
        f
    };
    let everything: Vec<usize> = (0..blocks.len()).collect();
    let f_all = information(&everything);
    let reached = objective(&f_all, &m).map(|v| v.max(0.0).sqrt() * 1e6);
    let all_um = match reached {
        Some(v) if candidates.len() >= tau_error::measurements_needed(k) => v,
        _ => {
            return Err(PlanError::TooFewPoses {
                poses: candidates.len(),
                parameters: k,
            });
        }
    };
    if all_um > target_um {
        return Err(PlanError::TargetUnreachable {
            target_um,
            reached_um: all_um,
            candidates: candidates.len(),
            grid: grid.len(),
        });
    }
    let eps = 1e-9 * f_all.trace() / k as f64;
    let mut f = DMatrix::identity(k, k) * eps;
    let mut chosen: Vec<usize> = Vec::new();
    let mut trace_um = Vec::new();
    let predicted = loop {
        // eps I plus positive semidefinite blocks is positive definite but for rounding.
        let Some(inv) = f.clone().cholesky().map(|c| c.inverse()) else {
            return Err(PlanError::Path(PathError::InvalidArgument {
                name: "candidates",
                reason: "give an information matrix that is not positive definite".to_string(),
            }));
        };
        let gains: Vec<f64> = (0..blocks.len())
            .into_par_iter()
            .map(|c| {
                if chosen.contains(&c) {
                    return f64::NEG_INFINITY;
                }
                let b = &blocks[c];
                let p = &inv * b.transpose();
                let bp = b * &p;
                let kk = Matrix3::<f64>::identity() + Matrix3::from_fn(|r, s| bp[(r, s)]);
                let t = p.transpose() * &m * &p;
                match kk.try_inverse() {
                    Some(ki) => (ki * Matrix3::from_fn(|r, s| t[(r, s)])).trace(),
                    None => f64::NEG_INFINITY,
                }
            })
            .collect();
        let mut best = (f64::NEG_INFINITY, usize::MAX);
        for (c, &g) in gains.iter().enumerate() {
            if g > best.0 {
                best = (g, c);
            }
        }
        if best.1 == usize::MAX {
            // Every candidate chosen: the set of all of them reaches the target (checked).
            break all_um;
        }
        f += blocks[best.1].transpose() * &blocks[best.1];
        chosen.push(best.1);
        let now = if 3 * chosen.len() > k {
            objective(&information(&chosen), &m).map(|v| v.max(0.0).sqrt() * 1e6)
        } else {
            None
        };
        trace_um.push(now);
        if let Some(v) = now
            && v <= target_um
        {
            break v;
        }
    };
    chosen.sort_unstable();
    let poses: Vec<PoseSpec> = chosen.iter().map(|&c| candidates[c]).collect();
    let jac = scaled_jacobian(model, &poses, residual)?;
    let (chosen_base, fixed) = base_of(model, &jac);
    let observability = observability_of(model, &jac, &chosen_base.free, fixed, poses.len());
    Ok(TargetPlan {
        poses: poses.iter().map(|p| [p.tcp.x, p.tcp.y, p.tcp.z]).collect(),
        indices: chosen,
        config: config.bits(),
        target_um,
        predicted_rms_um: predicted,
        all_candidates_rms_um: all_um,
        grid_poses: grid.len(),
        noise: *noise,
        trace_um,
        observability,
    })
}

/// `tau plan --target-um`: `candidates` seeded random valid poses in `region` (as
/// [`random`] draws them), the workspace grid over the same region
/// ([`workspace_grid`] with [`DEFAULT_GRID_COUNTS`]), and [`plan_to_target`] on them.
#[allow(clippy::too_many_arguments)]
pub fn plan_region_to_target(
    model: &ErrorModel,
    region: &Region,
    candidates: usize,
    config: Config,
    max_condition: f64,
    seed: u64,
    residual: ResidualKind,
    noise: &Noise,
    target_um: f64,
) -> Result<TargetPlan, PlanError> {
    let kin = model.nominal_kinematics();
    let candidates = random(kin, region, candidates, config, max_condition, seed)?;
    let grid = workspace_grid(kin, region, DEFAULT_GRID_COUNTS, config, max_condition)?;
    plan_to_target(model, &candidates, &grid, residual, noise, target_um)
}
