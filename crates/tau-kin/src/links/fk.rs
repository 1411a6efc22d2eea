//! 6-link forward kinematics: cart positions -> platform pose.

use super::ik::check_finite;
use super::model::LinkModel;
use super::solve::newton;
use super::{Pose, rotation_vector};
use crate::{Config, KinError, Point, Vec3};
use nalgebra::{Matrix6, Rotation3, Vector6};

/// A closed-form root whose cluster-level distance along a track has the wrong sign by more
/// than this (metres) cannot become a root of the configuration through the millimetre-size
/// differences between the reduced and the 6-link model, so `fk` does not refine it.
const SKIP_MARGIN_M: f64 = 0.01;

/// Cluster spheres missing each other by less than this (metres) still start the 6-link FK:
/// the reduced model's averaging moves the spheres by about the geometry errors.
const START_SLACK_M: f64 = 0.01;

/// Where the closed-form starts lead to no root of the configuration within this distance
/// (metres) of the caller's guess, the guess itself starts a further Newton run: in
/// ill-conditioned poses the 6-link equations have roots that the cluster starts miss.
const NEAR_RESTART_M: f64 = 0.01;

/// Two refined roots closer than this (metres, and radians of relative rotation) are one.
const SAME_ROOT: f64 = 1e-9;

impl LinkModel {
    /// Newton in `(t, delta)` on the six link equations at cart positions `q`, from `start`.
    fn fk_refine(&self, q: &Vec3, start: &Vec3) -> Result<Pose, KinError> {
        let g = &self.geometry;
        let mut pose = Pose::translation(*start);
        newton(
            "forward kinematics",
            Point::from(q),
            &mut pose,
            |p| {
                let s = self.state(p, q);
                let (jt, jd, _) = self.jacobian_blocks(&s);
                let res = Vector6::from_fn(|j, _| s.len[j] - g.links[j].length);
                let mut m = Matrix6::zeros();
                m.fixed_view_mut::<6, 3>(0, 0).copy_from(&jt);
                m.fixed_view_mut::<6, 3>(0, 3).copy_from(&jd);
                Ok((res, m))
            },
            |p, step| {
                p.t += step.fixed_rows::<3>(0);
                p.r = Rotation3::new(step.fixed_rows::<3>(3).into_owned()) * p.r;
            },
        )?;
        Ok(pose)
    }

    /// Every root of the 6-link equations at true cart positions `q` reached from the two
    /// closed-form cluster roots ([`ClusterModel::fk_roots`](super::ClusterModel::fk_roots)),
    /// each refined by Newton in `(t, delta)` from `R = I`, with the configuration it is in
    /// (`None` where an arm's links disagree). Duplicates are removed. Errors only when no
    /// root converges (the first root's error).
    pub fn fk_roots(&self, q: &Vec3) -> Result<Vec<(Pose, Option<Config>)>, KinError> {
        self.refine_roots(q, None, None)
    }

    /// Adds the refinement of `start` to `out` unless it fails (kept in `first_err`) or is
    /// already there.
    fn add_root(
        &self,
        q: &Vec3,
        start: &Vec3,
        out: &mut Vec<(Pose, Option<Config>)>,
        first_err: &mut Option<KinError>,
    ) {
        match self.fk_refine(q, start) {
            Ok(p) => {
                let duplicate = out.iter().any(|(o, _)| {
                    (o.t - p.t).norm() < SAME_ROOT
                        && rotation_vector(&(o.r.inverse() * p.r)).norm() < SAME_ROOT
                });
                if !duplicate {
                    let s = self.state(&p, q);
                    out.push((p, self.config_of_state(&s)));
                }
            }
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }

    /// Refines the closed-form roots; with `config`, roots clearly outside it are skipped
    /// unless no other root is in it; with `near`, `near` itself is a further start when no
    /// root in `config` lies within [`NEAR_RESTART_M`] of it.
    fn refine_roots(
        &self,
        q: &Vec3,
        config: Option<Config>,
        near: Option<&Vec3>,
    ) -> Result<Vec<(Pose, Option<Config>)>, KinError> {
        check_finite("cart position", q)?;
        let mut out: Vec<(Pose, Option<Config>)> = Vec::with_capacity(3);
        let mut first_err = None;
        let starts = match (self.cluster.fk_starts(q, START_SLACK_M), near) {
            (Ok(s), _) => s.to_vec(),
            (Err(e), Some(_)) => {
                first_err = Some(e);
                Vec::new()
            }
            (Err(e), None) => return Err(e),
        };
        let plausible = |t: &Vec3| match config {
            None => true,
            Some(c) => (0..3).all(|a| c.sign(a) * self.cluster.along(a, t, q) > -SKIP_MARGIN_M),
        };
        for pass in 0..2 {
            for t0 in starts.iter().filter(|t| plausible(t) == (pass == 0)) {
                self.add_root(q, t0, &mut out, &mut first_err);
            }
            // The skipped roots are needed only when none of the plausible ones is in the
            // configuration asked for.
            if config.is_none() || out.iter().any(|(_, c)| *c == config) {
                break;
            }
        }
        if let Some(n) = near {
            let close = out
                .iter()
                .any(|(p, c)| *c == config && (p.t - n).norm() <= NEAR_RESTART_M);
            if !close {
                self.add_root(q, n, &mut out, &mut first_err);
            }
        }
        match (out.is_empty(), first_err) {
            (true, Some(e)) => Err(e),
            _ => Ok(out),
        }
    }

    /// Forward kinematics, every solution in configuration `config`, with its distance from
    /// `near` (metres, nearest first; `NaN` and closed-form root order without `near`).
    /// Solutions are those of [`LinkModel::fk_roots`], plus the Newton solution started at
    /// `near` (`R = I`) when none of those in `config` lies within 1 cm of `near`;
    /// `WrongConfiguration` when none is in `config`.
    pub fn fk_all(
        &self,
        q: &Vec3,
        config: Config,
        near: Option<&Vec3>,
    ) -> Result<Vec<(Pose, f64)>, KinError> {
        if let Some(n) = near {
            check_finite("FK guess", n)?;
        }
        let roots = self.refine_roots(q, Some(config), near)?;
        let mut out: Vec<(Pose, f64)> = roots
            .iter()
            .filter(|(_, c)| *c == Some(config))
            .map(|(p, _)| (*p, near.map_or(f64::NAN, |n| (p.t - n).norm())))
            .collect();
        if near.is_some() {
            out.sort_by(|a, b| a.1.total_cmp(&b.1));
        }
        if out.is_empty() {
            let found: Vec<String> = roots
                .iter()
                .map(|(p, c)| {
                    let t = p.t;
                    let c = c.map_or("none (links of an arm disagree)".to_string(), |c| {
                        c.to_string()
                    });
                    format!("({:.3}, {:.3}, {:.3}) in {c}", t.x, t.y, t.z)
                })
                .collect();
            return Err(KinError::WrongConfiguration {
                solver: "forward kinematics",
                at: Point::from(q),
                config: config.to_string(),
                detail: if found.is_empty() {
                    "no root found".to_string()
                } else {
                    format!("roots found: {}", found.join("; "))
                },
            });
        }
        Ok(out)
    }

    /// Forward kinematics: the platform pose at true cart positions `q` in configuration
    /// `config`.
    ///
    /// Solves `|o_a + q_a u_a + b_j - t - R p_j| - L_j = 0`, j = 1..6, for `(t, R)` by Newton in
    /// `(t, delta)` with `R <- exp([delta]x) R`, started from each root of the cluster
    /// three-sphere intersection with `R = I`, to a largest residual of
    /// [`NEWTON_TOL_M`](super::NEWTON_TOL_M). Of the roots in `config` the one nearest `near`
    /// is returned (without `near`, the first in the order of
    /// [`ClusterModel::fk_roots`](super::ClusterModel::fk_roots)). Errors: `NoAssembly`,
    /// `Singular`, `NotConverged`, `WrongConfiguration`.
    pub fn fk(&self, q: &Vec3, config: Config, near: Option<&Vec3>) -> Result<Pose, KinError> {
        Ok(self.fk_all(q, config, near)?[0].0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_nominal_roots_are_found_and_differ() {
        let m = LinkModel::nominal();
        let t = Vec3::new(1.3, 0.2, 1.1);
        let (q, _) = m.ik(&t, Config::THESIS_DEFAULT).unwrap();
        let roots = m.fk_roots(&q).unwrap();
        assert_eq!(roots.len(), 2);
        assert!((roots[0].0.t - roots[1].0.t).norm() > 0.1);
        assert!(
            roots
                .iter()
                .any(|(p, c)| *c == Some(Config::THESIS_DEFAULT) && (p.t - t).norm() < 1e-12)
        );
    }
}
