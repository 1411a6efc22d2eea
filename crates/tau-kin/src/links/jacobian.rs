//! Analytic Jacobians of the link equations, conditioning, and the pose validity check.

use super::Pose;
use super::geometry::{N_LINKS, N_PARAMS, TRACK_PARAMS_START};
use super::ik::check_finite;
use super::model::{LinkModel, LinkState};
use super::solve::SINGULAR_CONDITION;
use crate::linalg::{condition3, solve6};
use crate::{Config, KinError, Mat3, Point, Vec3};
use nalgebra::{Matrix6, SMatrix};

/// Derivatives of the six residuals `r_j = |d_j| - L_j` ([`LinkModel::residuals`]) at a pose.
///
/// With `n_j = d_j / |d_j|` and `a = a(j)`:
/// `dr_j/dt = -n_j`, `dr_j/ddelta = n_j × (R p_j)` (for `R <- exp([delta]x) R`),
/// `dr_j/dq_a = n_j·u_a`, `dr_j/dL_j = -1`, `dr_j/db_j = n_j`, `dr_j/dp_j = -R^T n_j`,
/// `dr_j/do_a = n_j`, `dr_j/dv_a = q_a (I - u_a u_a^T) n_j / |v_a|` (raw direction `v_a`),
/// `dr_j/d(encoder_offset) = 0` (the kinematics take the true `q`).
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintJacobians {
    /// The residuals themselves, metres.
    pub residuals: [f64; N_LINKS],
    /// `dr/d(t, delta)`: columns `t.x, t.y, t.z` (m/m) then `delta.x, delta.y, delta.z`
    /// (m/rad).
    pub pose: Matrix6<f64>,
    /// `dr/dq`, 6x3 (m/m).
    pub q: SMatrix<f64, 6, 3>,
    /// `dr/dp` for the flat geometry parameters, 6x63, columns in the order of
    /// [`LinkGeometry::param_names`](super::LinkGeometry::param_names).
    pub params: SMatrix<f64, 6, N_PARAMS>,
}

impl LinkModel {
    /// `(dr/dt, dr/ddelta, dr/dq)`, each 6x3.
    pub(super) fn jacobian_blocks(
        &self,
        s: &LinkState,
    ) -> (SMatrix<f64, 6, 3>, SMatrix<f64, 6, 3>, SMatrix<f64, 6, 3>) {
        let mut jt = SMatrix::<f64, 6, 3>::zeros();
        let mut jd = SMatrix::<f64, 6, 3>::zeros();
        let mut jq = SMatrix::<f64, 6, 3>::zeros();
        for j in 0..N_LINKS {
            let n = s.n[j];
            let c = n.cross(&s.rp[j]);
            for k in 0..3 {
                jt[(j, k)] = -n[k];
                jd[(j, k)] = c[k];
            }
            let a = self.arm[j];
            jq[(j, a)] = n.dot(&self.unit[a]);
        }
        (jt, jd, jq)
    }

    /// The analytic Jacobians of the six link residuals at `pose` and true cart positions `q`
    /// (see [`ConstraintJacobians`] for the formulas).
    pub fn jacobians(&self, pose: &Pose, q: &Vec3) -> ConstraintJacobians {
        let s = self.state(pose, q);
        let (jt, jd, jq) = self.jacobian_blocks(&s);
        let mut jp = Matrix6::zeros();
        jp.fixed_view_mut::<6, 3>(0, 0).copy_from(&jt);
        jp.fixed_view_mut::<6, 3>(0, 3).copy_from(&jd);
        let mut params = SMatrix::<f64, 6, N_PARAMS>::zeros();
        let rt = pose.r.inverse();
        for j in 0..N_LINKS {
            let n = s.n[j];
            let a = self.arm[j];
            let col = 7 * j;
            params[(j, col)] = -1.0;
            let dp = -(rt * n);
            for k in 0..3 {
                params[(j, col + 1 + k)] = n[k];
                params[(j, col + 4 + k)] = dp[k];
            }
            let u = self.unit[a];
            let dv = q[a] * (n - u.dot(&n) * u) / self.dir_norm[a];
            let tc = TRACK_PARAMS_START + 7 * a;
            for k in 0..3 {
                params[(j, tc + k)] = n[k];
                params[(j, tc + 3 + k)] = dv[k];
            }
            // Column tc + 6 (encoder offset) stays zero.
        }
        ConstraintJacobians {
            residuals: std::array::from_fn(|j| s.len[j] - self.geometry.links[j].length),
            pose: jp,
            q: jq,
            params,
        }
    }

    /// The derivatives of the machine's motion along the solution manifold with respect to
    /// the TCP position: rows 0..3 `dq/dt`, rows 3..6 `ddelta/dt` (rad/m). From the implicit
    /// function theorem on `r(t, delta, q) = 0`:
    /// `[dr/dq | dr/ddelta] [dq; ddelta] = -dr/dt dt`.
    /// `Singular` when `[dr/dq | dr/ddelta]` is (the IK singularity).
    pub fn motion_jacobian(&self, pose: &Pose, q: &Vec3) -> Result<SMatrix<f64, 6, 3>, KinError> {
        let s = self.state(pose, q);
        let (jt, jd, jq) = self.jacobian_blocks(&s);
        let mut a = Matrix6::zeros();
        a.fixed_view_mut::<6, 3>(0, 0).copy_from(&jq);
        a.fixed_view_mut::<6, 3>(0, 3).copy_from(&jd);
        solve6(&a, &(-jt), SINGULAR_CONDITION).map_err(|condition| KinError::Singular {
            solver: "kinematic Jacobian",
            at: Point::from(&pose.t),
            condition,
        })
    }

    /// The kinematic Jacobian `dq/dt` (m/m) of the 3-DOF machine motion, the rotation
    /// eliminated through the implicit function theorem (rows 0..3 of
    /// [`LinkModel::motion_jacobian`]).
    pub fn kinematic_jacobian(&self, pose: &Pose, q: &Vec3) -> Result<Mat3, KinError> {
        Ok(self
            .motion_jacobian(pose, q)?
            .fixed_rows::<3>(0)
            .into_owned())
    }

    /// The conditioning of TCP position `t` in configuration `config`: the condition number
    /// `sigma_max / sigma_min` of the kinematic Jacobian `dq/dt` at the IK solution
    /// (1 is ideal; infinite at a singularity of either kind).
    pub fn condition(&self, t: &Vec3, config: Config) -> Result<f64, KinError> {
        let (q, pose) = self.ik(t, config)?;
        self.condition_at(&pose, &q)
    }

    fn condition_at(&self, pose: &Pose, q: &Vec3) -> Result<f64, KinError> {
        match self.kinematic_jacobian(pose, q) {
            Ok(j) => Ok(condition3(&j)),
            Err(KinError::Singular { .. }) => Ok(f64::INFINITY),
            Err(e) => Err(e),
        }
    }

    /// The validity check of path planning: the IK solution of `t` in `config`, provided it
    /// exists (`Unreachable`, ...), every cart position lies inside its track range when one is
    /// set (`OutOfRange`), and the condition number ([`LinkModel::condition`]) does not exceed
    /// `max_condition` (`IllConditioned`; pass `f64::INFINITY` for no limit).
    pub fn check_pose(
        &self,
        t: &Vec3,
        config: Config,
        max_condition: f64,
    ) -> Result<(Vec3, Pose), KinError> {
        if max_condition.is_nan() {
            return Err(KinError::NotFinite {
                what: "condition limit",
                value: max_condition,
            });
        }
        check_finite("TCP position", t)?;
        let (q, pose) = self.ik(t, config)?;
        self.check_range(&q, t)?;
        let condition = self.condition_at(&pose, &q)?;
        if condition.is_nan() || condition > max_condition {
            return Err(KinError::IllConditioned {
                tcp: Point::from(t),
                condition,
                limit: max_condition,
            });
        }
        Ok((q, pose))
    }
}
