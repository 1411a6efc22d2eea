//! Pose selection: `count` poses out of candidates that maximise O1 (D-optimality), by
//! greedy choice followed by exchange, one configuration per set.
//!
//! With `B_c` the 3 x n block of candidate `c` in the scaled Jacobian of the base set
//! ([`super::observability`](mod@super::observability)) and `A(S) = sum_{c in S} B_c^T B_c` the information matrix of a
//! set S, O1 is `det(A)^(1/2n) / sqrt(M)`, so for a fixed size maximising O1 is maximising
//! `log det A` (D-optimality):
//!
//! - greedy: from `A = eps I` (`eps = 1e-9 trace(A(all)) / n`, so that the first choices are
//!   defined), add the candidate with the largest `log det(I_3 + B_c A^-1 B_c^T)` (the gain
//!   of `log det`) until `count` are chosen;
//! - exchange (Fedorov's): for each chosen pose in turn, remove it and add back the
//!   candidate (it included) with the largest gain; a swap is made when it raises `log det A`
//!   by more than 1e-10; passes repeat until one makes no swap (at most 50).
//!
//! Ties go to the lowest candidate index, so the result depends only on the candidates.
//! Candidates are grouped by configuration and a set never mixes configurations (no change of
//! branch within a set): each configuration with at least `count` candidates is planned and
//! the set of highest O1 is returned. The search works on the base set of all the candidates
//! of the configuration; the set's figures ([`Selection::observability`]) are those of the
//! chosen poses alone, with their own base set, exactly as
//! [`observability`](super::observability::observability) gives them for the same poses.

use crate::PlanError;
use crate::observability::{Observability, observability_of};
use nalgebra::{DMatrix, Matrix3};
use serde::{Deserialize, Serialize};
use tau_data::PoseSpec;
use tau_error::PathError;
use tau_error::sensitivity::{base_of, scaled_jacobian};
use tau_error::workspace::{Region, random};
use tau_error::{ErrorModel, ResidualKind};
use tau_kin::Config;

/// A planned pose set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// The chosen poses, in candidate order.
    pub poses: Vec<[f64; 3]>,
    /// Their indices among the candidates (0-based), ascending.
    pub indices: Vec<usize>,
    /// Their configuration bits.
    pub config: [u8; 3],
    /// Swaps made by the exchange passes.
    pub exchanges: usize,
    /// The set's observability, as [`super::observability()`] gives it for these poses.
    pub observability: Observability,
}

impl Selection {
    /// The chosen poses with their configuration.
    pub fn pose_specs(&self) -> Vec<PoseSpec> {
        let config = Config::new(self.config).unwrap_or_default();
        self.poses
            .iter()
            .map(|p| PoseSpec::new((*p).into(), config))
            .collect()
    }
}

/// `log det` of a symmetric positive definite matrix, `None` if it is not.
fn log_det(a: &DMatrix<f64>) -> Option<(f64, DMatrix<f64>)> {
    let ch = a.clone().cholesky()?;
    let l = ch.l();
    let ld = 2.0 * (0..a.nrows()).map(|i| l[(i, i)].ln()).sum::<f64>();
    Some((ld, ch.inverse()))
}

/// The gain `log det(I + B A^-1 B^T)` of adding block `b` to a matrix with inverse `inv`.
fn gain(b: &DMatrix<f64>, inv: &DMatrix<f64>) -> f64 {
    let m = b * inv * b.transpose();
    let s = Matrix3::<f64>::identity() + Matrix3::from_fn(|i, j| m[(i, j)]);
    match s.cholesky() {
        Some(c) => {
            let l = c.l();
            2.0 * (0..3).map(|i| l[(i, i)].ln()).sum::<f64>()
        }
        None => f64::NEG_INFINITY,
    }
}

fn information(blocks: &[DMatrix<f64>], set: &[usize], n: usize) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(n, n);
    for &c in set {
        a += blocks[c].transpose() * &blocks[c];
    }
    a
}

/// Greedy plus exchange over `blocks` (see the module docs): the chosen indices and swaps.
fn d_optimal(blocks: &[DMatrix<f64>], count: usize, n: usize) -> (Vec<usize>, usize) {
    let all: Vec<usize> = (0..blocks.len()).collect();
    let total = information(blocks, &all, n);
    let eps = 1e-9 * total.trace() / n as f64;
    let mut a = DMatrix::identity(n, n) * eps;
    let mut chosen: Vec<usize> = Vec::with_capacity(count);
    while chosen.len() < count {
        let Some((_, inv)) = log_det(&a) else { break };
        let mut best = (f64::NEG_INFINITY, usize::MAX);
        for c in 0..blocks.len() {
            if chosen.contains(&c) {
                continue;
            }
            let g = gain(&blocks[c], &inv);
            if g > best.0 {
                best = (g, c);
            }
        }
        if best.1 == usize::MAX {
            break;
        }
        a += blocks[best.1].transpose() * &blocks[best.1];
        chosen.push(best.1);
    }
    let mut exchanges = 0;
    for _pass in 0..50 {
        let mut swapped = false;
        for pos in 0..chosen.len() {
            let out = chosen[pos];
            let full = information(blocks, &chosen, n);
            let Some((current, _)) = log_det(&full) else {
                break;
            };
            let without = &full - blocks[out].transpose() * &blocks[out];
            let Some((ld_without, inv)) = log_det(&without) else {
                continue;
            };
            let mut best = (f64::NEG_INFINITY, usize::MAX);
            for c in 0..blocks.len() {
                if c != out && chosen.contains(&c) {
                    continue;
                }
                let g = gain(&blocks[c], &inv);
                if g > best.0 {
                    best = (g, c);
                }
            }
            if best.1 != out && best.1 != usize::MAX && ld_without + best.0 > current + 1e-10 {
                chosen[pos] = best.1;
                exchanges += 1;
                swapped = true;
            }
        }
        if !swapped {
            break;
        }
    }
    chosen.sort_unstable();
    (chosen, exchanges)
}

/// Chooses `count` of `candidates` that maximise O1 for `model` (see the module docs).
/// Candidates the nominal machine cannot reach are an error naming them (1-based).
pub fn select_poses(
    model: &ErrorModel,
    candidates: &[PoseSpec],
    count: usize,
    residual: ResidualKind,
) -> Result<Selection, PlanError> {
    if count == 0 {
        return Err(PlanError::Path(PathError::InvalidCount {
            what: "poses to choose",
            value: 0,
            least: 1,
        }));
    }
    let mut configs: Vec<Config> = candidates.iter().map(|p| p.config).collect();
    configs.sort();
    configs.dedup();
    let mut best: Option<Selection> = None;
    let mut largest = 0;
    for config in configs {
        let idx: Vec<usize> = (0..candidates.len())
            .filter(|&i| candidates[i].config == config)
            .collect();
        largest = largest.max(idx.len());
        if idx.len() < count {
            continue;
        }
        let poses: Vec<PoseSpec> = idx.iter().map(|&i| candidates[i]).collect();
        let jac = scaled_jacobian(model, &poses, residual).map_err(|e| match e {
            PathError::Pose { index, source } => PathError::Pose {
                index: idx[index - 1] + 1,
                source,
            },
            other => other,
        })?;
        let (base, _) = base_of(model, &jac);
        let n = base.free.len();
        // The calibration of the chosen poses needs more residuals than parameters: a plan
        // of exactly as many is refused here already.
        if count < tau_error::measurements_needed(n) {
            return Err(PlanError::TooFewPoses {
                poses: count,
                parameters: n,
            });
        }
        let blocks: Vec<DMatrix<f64>> = (0..poses.len())
            .map(|p| DMatrix::from_fn(3, n, |r, c| jac[(3 * p + r, base.free[c])]))
            .collect();
        let (chosen, exchanges) = d_optimal(&blocks, count, n);
        let rows: Vec<usize> = chosen.iter().flat_map(|&c| 3 * c..3 * c + 3).collect();
        let sub = DMatrix::from_fn(rows.len(), jac.ncols(), |i, j| jac[(rows[i], j)]);
        // The figures of the chosen set are those of `observability` for these poses: the
        // base set of the set itself, not of all the candidates (which can pick other
        // columns of a dependent group and so give other singular values).
        let (chosen_base, chosen_fixed) = base_of(model, &sub);
        let obs = observability_of(model, &sub, &chosen_base.free, chosen_fixed, chosen.len());
        let better = best.as_ref().is_none_or(|b| obs.o1 > b.observability.o1);
        if better {
            best = Some(Selection {
                poses: chosen
                    .iter()
                    .map(|&c| {
                        let t = poses[c].tcp;
                        [t.x, t.y, t.z]
                    })
                    .collect(),
                indices: chosen.iter().map(|&c| idx[c]).collect(),
                config: config.bits(),
                exchanges,
                observability: obs,
            });
        }
    }
    best.ok_or(PlanError::NoConfiguration { count, largest })
}

/// Plans `count` poses for `model`: `candidates` seeded random valid poses in `region` in
/// `config` ([`random`]), then [`select_poses`].
#[allow(clippy::too_many_arguments)]
pub fn plan(
    model: &ErrorModel,
    region: &Region,
    candidates: usize,
    count: usize,
    config: Config,
    max_condition: f64,
    seed: u64,
    residual: ResidualKind,
) -> Result<Selection, PlanError> {
    if candidates < count {
        return Err(PlanError::Path(PathError::InvalidCount {
            what: "candidates",
            value: candidates,
            least: count,
        }));
    }
    let pool = random(
        model.nominal_kinematics(),
        region,
        candidates,
        config,
        max_condition,
        seed,
    )?;
    select_poses(model, &pool, count, residual)
}
