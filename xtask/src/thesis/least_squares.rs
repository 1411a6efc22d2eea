//! The thesis problem as a [`tau_opt::LeastSquares`] problem ([`ThesisLeastSquares`]), for the
//! Levenberg-Marquardt runs of the reproduction.

use super::{Pose, Sentinel, ThesisError, ThesisFitness};
use tau_kin::ThesisModel;
use tau_opt::{EvalError, LeastSquares};

/// The least-squares form of the thesis problem: residuals `z_ij - zhat_ij(x)` (row-major,
/// pose by pose), with the honest exclusion of unreachable poses and the analytic Jacobian of
/// [`ThesisModel::ik_jacobians`].
///
/// `sum r^2 = n (E_1^2 + E_2^2 + E_3^2)`: the same zero set as the thesis fitness, a
/// different weighting away from it.
#[derive(Clone, Debug, PartialEq)]
pub struct ThesisLeastSquares {
    fitness: ThesisFitness,
    nominal: ThesisModel,
}

impl ThesisLeastSquares {
    /// The problem with "measured" `z` from the IK of `nominal` on `poses`; poses it cannot
    /// reach are excluded (see [`ThesisFitness::excluded`]).
    pub fn simulated(
        nominal: &ThesisModel,
        poses: &[Pose],
    ) -> Result<ThesisLeastSquares, ThesisError> {
        Ok(ThesisLeastSquares {
            fitness: ThesisFitness::simulated(nominal, poses, Sentinel::Exclude)?,
            nominal: nominal.clone(),
        })
    }

    /// The fitness in [`Sentinel::Exclude`] mode on the same poses.
    pub fn fitness(&self) -> &ThesisFitness {
        &self.fitness
    }
}

fn infeasible(lengths: &[f64], pose: &Pose, fail: u8) -> EvalError {
    EvalError::Infeasible {
        reason: format!(
            "lengths [{:.6}, {:.6}, {:.6}] cannot reach ({:.3}, {:.3}, {:.3}) (arm mask {fail:03b})",
            lengths[0], lengths[1], lengths[2], pose.tcp.x, pose.tcp.y, pose.tcp.z
        ),
    }
}

impl LeastSquares for ThesisLeastSquares {
    fn dim(&self) -> usize {
        3
    }
    fn residual_count(&self) -> usize {
        3 * self.fitness.len()
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        let l = [x[0], x[1], x[2]];
        let f = &self.fitness;
        let reach_sq = f.terms.reach_sq(l[2]);
        for (i, (p, z)) in f.poses.iter().zip(&f.measured).enumerate() {
            let (q, fail) = f.terms.pose_q(p, &l, reach_sq, false);
            if fail != 0 {
                return Err(infeasible(x, &f.path[f.kept[i]], fail));
            }
            for k in 0..3 {
                r[3 * i + k] = z[k] - q[k];
            }
        }
        Ok(())
    }
    fn jacobian(&self, x: &[f64], jac: &mut [f64]) -> Option<Result<(), EvalError>> {
        let model = self.nominal.with_lengths([x[0], x[1], x[2]]);
        for (i, &index) in self.fitness.kept.iter().enumerate() {
            let pose = &self.fitness.path[index];
            match model.ik_jacobians(&pose.tcp, pose.config) {
                Ok((_, _, jl)) => {
                    for k in 0..3 {
                        for j in 0..3 {
                            jac[(3 * i + k) * 3 + j] = -jl[(k, j)];
                        }
                    }
                }
                Err(e) => {
                    return Some(Err(EvalError::Infeasible {
                        reason: e.to_string(),
                    }));
                }
            }
        }
        Some(Ok(()))
    }
}
