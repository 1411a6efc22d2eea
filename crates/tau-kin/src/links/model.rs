//! The 6-link model: precomputed geometry and the link equations.

use super::Pose;
use super::cluster::ClusterModel;
use super::geometry::{LinkGeometry, N_ARMS, N_LINKS};
use crate::{Config, KinError, Point, Vec3};

/// The 6-link kinematic model of a [`LinkGeometry`], with the unit track directions and the
/// reduced cluster model (the solvers' starting point) precomputed.
#[derive(Clone, Debug)]
pub struct LinkModel {
    pub(super) geometry: LinkGeometry,
    /// `u_a = direction_a / |direction_a|`.
    pub(super) unit: [Vec3; N_ARMS],
    /// `|direction_a|`, for the derivative with respect to the raw direction.
    pub(super) dir_norm: [f64; N_ARMS],
    /// Arm of each link, 0-based.
    pub(super) arm: [usize; N_LINKS],
    pub(super) cluster: ClusterModel,
}

/// The link vectors at a pose: everything the residuals and Jacobians are made of.
pub(super) struct LinkState {
    /// `d_j = base joint - platform joint`, metres.
    pub d: [Vec3; N_LINKS],
    /// `|d_j|`, metres.
    pub len: [f64; N_LINKS],
    /// `d_j / |d_j|`.
    pub n: [Vec3; N_LINKS],
    /// `R p_j`, metres.
    pub rp: [Vec3; N_LINKS],
}

impl LinkModel {
    /// A model of a geometry, which is validated first.
    pub fn new(g: LinkGeometry) -> Result<LinkModel, KinError> {
        g.validate()?;
        let dir_norm = std::array::from_fn(|a| g.tracks[a].direction.norm());
        let unit = std::array::from_fn(|a| g.tracks[a].direction / dir_norm[a]);
        let arm = std::array::from_fn(|j| g.links[j].arm - 1);
        let cluster = ClusterModel::from_geometry(&g)?;
        Ok(LinkModel {
            geometry: g,
            unit,
            dir_norm,
            arm,
            cluster,
        })
    }

    /// The nominal model ([`LinkGeometry::nominal`]).
    pub fn nominal() -> LinkModel {
        // The compiled-in geometry is tested to be valid; a failure here is a build defect.
        LinkModel::new(LinkGeometry::nominal()).expect("the nominal 6-link geometry is valid")
    }

    /// The geometry of the model.
    pub fn geometry(&self) -> &LinkGeometry {
        &self.geometry
    }

    /// The reduced 3-link model of the same geometry (each cluster averaged into one link),
    /// which starts the solvers.
    pub fn cluster(&self) -> &ClusterModel {
        &self.cluster
    }

    /// Unit direction `u_a` of track `a` (0-based).
    pub fn unit_direction(&self, a: usize) -> Vec3 {
        self.unit[a]
    }

    /// Base joints `o_a + q_a u_a + b_j` of the six links at true cart positions `q`, metres.
    pub fn base_joints(&self, q: &Vec3) -> [Vec3; N_LINKS] {
        std::array::from_fn(|j| {
            let a = self.arm[j];
            self.geometry.tracks[a].origin + q[a] * self.unit[a] + self.geometry.links[j].base
        })
    }

    /// Platform joints `t + R p_j` of the six links at a pose, metres.
    pub fn platform_joints(&self, pose: &Pose) -> [Vec3; N_LINKS] {
        std::array::from_fn(|j| pose.t + pose.r * self.geometry.links[j].platform)
    }

    pub(super) fn state(&self, pose: &Pose, q: &Vec3) -> LinkState {
        let base = self.base_joints(q);
        let rp: [Vec3; N_LINKS] = std::array::from_fn(|j| pose.r * self.geometry.links[j].platform);
        let d: [Vec3; N_LINKS] = std::array::from_fn(|j| base[j] - pose.t - rp[j]);
        let len: [f64; N_LINKS] = std::array::from_fn(|j| d[j].norm());
        let n = std::array::from_fn(|j| d[j] / len[j]);
        LinkState { d, len, n, rp }
    }

    /// The six link residuals `r_j = |d_j| - L_j`, metres, with
    /// `d_j = o_a + q_a u_a + b_j - t - R p_j` (base joint minus platform joint) and `q` the
    /// true cart positions.
    ///
    /// The distance form (rather than `|d|^2 - L^2`) is used so that a residual is the length
    /// error of the link in metres and its gradient is the unit link direction.
    pub fn residuals(&self, pose: &Pose, q: &Vec3) -> [f64; N_LINKS] {
        let s = self.state(pose, q);
        std::array::from_fn(|j| s.len[j] - self.geometry.links[j].length)
    }

    /// The track-range check, the one place it is made: every true cart position `q_a`
    /// (metres, not the encoder reading) lies in `[q_min, q_max]` of its track where the
    /// geometry sets a range (ends included); otherwise `OutOfRange` for the first arm
    /// outside, naming `at` (the TCP asked for, or the cart positions given).
    pub fn check_range(&self, q: &Vec3, at: &Vec3) -> Result<(), KinError> {
        for (a, tr) in self.geometry.tracks.iter().enumerate() {
            if let Some([lo, hi]) = tr.range
                && !(lo..=hi).contains(&q[a])
            {
                return Err(KinError::OutOfRange {
                    arm: a + 1,
                    at: Point::from(at),
                    q_m: q[a],
                    min_m: lo,
                    max_m: hi,
                });
            }
        }
        Ok(())
    }

    /// The configuration of a pose: per arm, bit 0 if `u_a · d_j > 0` for all its links, bit 1
    /// if `< 0` for all; `None` when an arm's links disagree or one is perpendicular to its
    /// track.
    pub fn config_of(&self, pose: &Pose, q: &Vec3) -> Option<Config> {
        let s = self.state(pose, q);
        self.config_of_state(&s)
    }

    pub(super) fn config_of_state(&self, s: &LinkState) -> Option<Config> {
        let mut bits = [2u8; N_ARMS];
        for j in 0..N_LINKS {
            let a = self.arm[j];
            let along = self.unit[a].dot(&s.d[j]);
            let bit = if along > 0.0 {
                0
            } else if along < 0.0 {
                1
            } else {
                return None;
            };
            if bits[a] == 2 {
                bits[a] = bit;
            } else if bits[a] != bit {
                return None;
            }
        }
        Config::new(bits).ok()
    }
}
