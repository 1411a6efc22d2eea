//! 6-link inverse kinematics: TCP position -> cart positions and platform orientation.

use super::model::LinkModel;
use super::solve::newton;
use super::{N_LINKS, Pose};
use crate::{Config, KinError, Point, Vec3};
use nalgebra::{Matrix6, Rotation3, Vector6};

pub(super) fn check_finite(what: &'static str, v: &Vec3) -> Result<(), KinError> {
    match v.iter().find(|c| !c.is_finite()) {
        Some(&value) => Err(KinError::NotFinite { what, value }),
        None => Ok(()),
    }
}

impl LinkModel {
    /// Inverse kinematics: the true cart positions `q` (metres) and the platform pose for TCP
    /// position `t` in configuration `config`.
    ///
    /// Solves `|o_a + q_a u_a + b_j - t - R p_j| - L_j = 0`, j = 1..6, for `(q, R)` by Newton
    /// in `(q, delta)` with `R <- exp([delta]x) R`, started from the cluster closed form
    /// ([`ClusterModel::ik`](super::ClusterModel::ik), `R = I`), to a largest residual of
    /// [`NEWTON_TOL_M`](super::NEWTON_TOL_M). Errors: `Unreachable` when a link cannot reach
    /// its platform joint at `R = I` from any cart position (`needed_m` = distance of the
    /// platform joint from the track line through the base offset), `Singular`,
    /// `NotConverged`, and `WrongConfiguration` if the solution left the configuration.
    pub fn ik(&self, t: &Vec3, config: Config) -> Result<(Vec3, Pose), KinError> {
        check_finite("TCP position", t)?;
        let g = &self.geometry;
        for j in 0..N_LINKS {
            let a = self.arm[j];
            let w = t + g.links[j].platform - g.tracks[a].origin - g.links[j].base;
            let perp = w - self.unit[a].dot(&w) * self.unit[a];
            let needed = perp.norm();
            if needed > g.links[j].length {
                return Err(KinError::Unreachable {
                    arm: a + 1,
                    tcp: Point::from(t),
                    needed_m: needed,
                    length_m: g.links[j].length,
                });
            }
        }
        let q0 = self.cluster.ik(t, config)?;
        let mut state = (q0, Rotation3::identity());
        newton(
            "inverse kinematics",
            Point::from(t),
            &mut state,
            |(q, r)| {
                let s = self.state(&Pose::new(*t, *r), q);
                let (_, jd, jq) = self.jacobian_blocks(&s);
                let res = Vector6::from_fn(|j, _| s.len[j] - g.links[j].length);
                let mut m = Matrix6::zeros();
                m.fixed_view_mut::<6, 3>(0, 0).copy_from(&jq);
                m.fixed_view_mut::<6, 3>(0, 3).copy_from(&jd);
                Ok((res, m))
            },
            |(q, r), step| {
                *q += step.fixed_rows::<3>(0);
                *r = Rotation3::new(step.fixed_rows::<3>(3).into_owned()) * *r;
            },
        )?;
        let (q, r) = state;
        let pose = Pose::new(*t, r);
        let found = self.config_of(&pose, &q);
        if found != Some(config) {
            return Err(KinError::WrongConfiguration {
                solver: "inverse kinematics",
                at: Point::from(t),
                config: config.to_string(),
                detail: format!(
                    "Newton converged to {}",
                    found.map_or("a pose with a link across its track".to_string(), |c| {
                        format!("configuration {c}")
                    })
                ),
            });
        }
        Ok((q, pose))
    }
}
