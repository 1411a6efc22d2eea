//! The tool point: a point fixed to the platform other than the TCP.
//!
//! The TCP `t` is the point the laser tracker measures (the reflector's centre); the geometry's
//! optional `tool` offset `p_tool` (platform coordinates) places the working point at
//!
//! ```text
//! tool point = t + R p_tool            (metres; R the platform orientation of the pose)
//! ```
//!
//! Forward kinematics of the tool point is the pose's TCP moved by `R p_tool`. Inverse
//! kinematics asks for the TCP `t` with `t + R(t) p_tool = T`; `R` depends on the pose only
//! through the geometry errors (`R = I` on a nominal geometry), so the fixed point
//! `t_{k+1} = T - R(t_k) p_tool` contracts by about `|dR/dt| |p_tool|` per step (10^-3 and
//! less for errors of millimetres) and converges in a few steps.

use super::model::LinkModel;
use super::{NEWTON_TOL_M, Pose};
use crate::{Config, KinError, Vec3};

/// Steps of the tool-point fixed point before it is called not converged.
const TOOL_STEPS: usize = 50;

impl LinkModel {
    /// The tool offset of the geometry, platform coordinates, metres (zero without one).
    pub fn tool_offset(&self) -> Vec3 {
        self.geometry.tool.unwrap_or_else(Vec3::zeros)
    }

    /// The tool point of `pose`: `t + R p_tool`, metres.
    pub fn tool_point(&self, pose: &Pose) -> Vec3 {
        pose.t + pose.r * self.tool_offset()
    }

    /// Inverse kinematics of the tool point `tool` (metres): the true cart positions and the
    /// platform pose whose tool point it is, to [`NEWTON_TOL_M`] (see the module docs). Errors
    /// as [`LinkModel::ik`], and `NotConverged` if the fixed point does not settle.
    pub fn ik_tool(&self, tool: &Vec3, config: Config) -> Result<(Vec3, Pose), KinError> {
        let offset = self.tool_offset();
        let mut t = tool - offset;
        let mut residual_m = f64::INFINITY;
        for _ in 0..TOOL_STEPS {
            let (q, pose) = self.ik(&t, config)?;
            let miss = tool - self.tool_point(&pose);
            residual_m = miss.norm();
            if residual_m <= NEWTON_TOL_M {
                return Ok((q, pose));
            }
            t += miss;
        }
        Err(KinError::NotConverged {
            solver: "inverse kinematics of the tool point",
            iterations: TOOL_STEPS,
            residual_m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::links::LinkGeometry;

    /// The nominal geometry with its links' joints moved by up to `mm` millimetres (seeded),
    /// so that the platform turns, and a tool `offset`.
    fn skewed(seed: u64, mm: f64, offset: Vec3) -> LinkModel {
        let mut g = LinkGeometry::nominal();
        let mut s = seed;
        let mut next = || {
            // SplitMix64, to [-1, 1).
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        for l in g.links.iter_mut() {
            l.base += Vec3::new(next(), next(), next()) * mm * 1e-3;
            l.platform += Vec3::new(next(), next(), next()) * mm * 1e-3;
            l.length += next() * mm * 1e-3;
        }
        g.tool = Some(offset);
        LinkModel::new(g).unwrap()
    }

    #[test]
    fn fk_of_ik_of_a_tool_point_is_the_tool_point() {
        // 20 skewed machines, each with a tool up to 0.17 m off the TCP, at 25 tool points
        // whose TCPs lie in the nominal workspace: fk(ik_tool(T)) + R p_tool = T to 1e-12 m, and the TCP differs from
        // the tool point by R p_tool with R the IK's own orientation.
        let (mut worst, mut max_tilt): (f64, f64) = (0.0, 0.0);
        for seed in 0..20u64 {
            let offset = Vec3::new(0.05, -0.05, -0.15) * ((seed % 4) as f64 / 3.0);
            let m = skewed(seed, 1.0, offset);
            for k in 0..25 {
                let tool = Vec3::new(
                    1.0 + 0.8 * (k % 5) as f64 / 4.0,
                    -0.05 + 0.3 * (k / 5) as f64 / 4.0,
                    0.95 + 0.2 * ((k * 3) % 5) as f64 / 4.0,
                );
                let (q, pose) = m.ik_tool(&tool, Config::default()).unwrap();
                max_tilt = max_tilt.max(pose.tilt());
                let back = m.fk(&q, Config::default(), Some(&pose.t)).unwrap();
                let err = (m.tool_point(&back) - tool).norm();
                worst = worst.max(err);
                assert!((pose.t + pose.r * offset - tool).norm() <= 1e-12);
            }
        }
        assert!(worst < 1e-12, "worst {worst:e} m");
        // The platform does turn: R p_tool is not p_tool, so the test sees the fixed point.
        assert!(max_tilt > 1e-3, "{max_tilt}");
    }

    #[test]
    fn without_a_tool_the_tool_point_is_the_tcp() {
        let m = LinkModel::nominal();
        let t = Vec3::new(1.4, 0.2, 1.1);
        let (q, pose) = m.ik_tool(&t, Config::default()).unwrap();
        assert_eq!((q, pose), m.ik(&t, Config::default()).unwrap());
        assert_eq!(m.tool_point(&pose), pose.t);
        // On the nominal geometry R = I, so the TCP is the tool point minus the offset exactly.
        let mut g = LinkGeometry::nominal();
        g.tool = Some(Vec3::new(0.0, 0.0, -0.25));
        let m = LinkModel::new(g).unwrap();
        let (_, pose) = m.ik_tool(&t, Config::default()).unwrap();
        assert!(
            (pose.t - Vec3::new(1.4, 0.2, 1.35)).norm() < 1e-12,
            "{}",
            pose.t
        );
    }
}
