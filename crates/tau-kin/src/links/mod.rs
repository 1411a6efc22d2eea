//! The 6-link Gantry-Tau model: three tracks, six links in a 3-2-1 arrangement, and a platform
//! pose with orientation.
//!
//! # Model
//!
//! Cart `a` sits at `o_a + q_a u_a` (`u_a = direction_a / |direction_a|`). Link `j` of arm
//! `a(j)` joins the base joint `o_a + q_a u_a + b_j` to the platform joint `t + R p_j`:
//!
//! ```text
//! d_j = o_a + q_a u_a + b_j - t - R p_j          (base joint - platform joint, metres)
//! r_j = |d_j| - L_j = 0,   j = 1..6              (the six link equations)
//! ```
//!
//! Links are numbered as the thesis appendix: 1 = L1 (arm 1), 2 = L2_1, 3 = L2_2 (arm 2),
//! 4 = L3_1, 5 = L3_2, 6 = L3_3 (arm 3). On nominal geometry the links of a cluster are
//! parallel and equal, so the platform keeps `R = I`; with geometry errors the cluster
//! parallelograms are skewed and `R != I` is solved for.
//!
//! Configuration bit of arm `a` (as in the thesis model): bit 0 means
//! `u_a · d_j > 0` for every link of the arm (cart ahead of the platform joint along `u_a`,
//! the `+sqrt` root of `q_a = u_a·w ± sqrt(L^2 - |w_perp|^2)`), bit 1 means `< 0`.
//!
//! Orientation increments are applied on the left, in the world frame:
//! `R <- exp([delta]x) R`; orientations are reported as rotation vectors (axis times angle,
//! radians). Units are metres and radians throughout.
//!
//! # Solvers
//!
//! - [`LinkModel::ik`]: Newton on the six equations in `(q, delta)`, started from the cluster
//!   closed form ([`ClusterModel::ik`], `R = I`).
//! - [`LinkModel::fk`]: Newton on the six equations in `(t, delta)`, started from both roots of
//!   the cluster three-sphere intersection ([`ClusterModel::fk_roots`], `R = I`).
//! - [`LinkModel::jacobians`]: analytic derivatives of `r` with respect to the pose, `q` and the
//!   63 geometry parameters ([`LinkGeometry::param_names`]).
//! - [`LinkModel::kinematic_jacobian`], [`LinkModel::condition`], [`LinkModel::check_pose`]:
//!   conditioning and the validity check used by path planning.
//!
//! # Deviations from the API brief
//!
//! None in the names and signatures of the brief. Additions: [`ClusterModel::fk_roots`],
//! [`ClusterModel::fk_all`], [`ClusterModel::from_geometry`], [`ClusterModel::config_of`],
//! [`LinkModel::nominal`], [`LinkModel::fk_roots`] (every root with its configuration),
//! [`LinkModel::config_of`], [`LinkModel::motion_jacobian`] (`dq/dt` and `ddelta/dt`),
//! [`LinkModel::cluster`], [`LinkModel::unit_direction`], [`LinkModel::base_joints`],
//! [`LinkModel::platform_joints`], [`Pose::translation`], [`Pose::from_rotation_vector`],
//! [`Pose::tilt`], [`Pose::perturbed`], [`rotation_vector`], [`NEWTON_TOL_M`],
//! [`LinkGeometry::encoder_readings`], [`LinkGeometry::positions_from_readings`],
//! [`LinkGeometry::links_of_arm`], [`ConstraintJacobians::residuals`], and the [`KinError`]
//! variants `NoAssembly`, `WrongConfiguration`, `OutOfRange`, `IllConditioned`.
//! [`ConstraintJacobians`] holds fixed-size matrices (`pose` 6x6, `q` 6x3, `params` 6x63).
//! [`LinkModel::fk_all`] also starts Newton from `near` (at `R = I`) when the closed-form
//! starts give no root of the configuration within 1 cm of it.
//! In [`LinkModel::fk_all`] the distance is `NaN` when `near` is `None`. Track ranges apply to
//! the true cart position `q` (not the encoder reading).
//!
//! [`KinError`]: crate::KinError

mod cluster;
mod fk;
mod geometry;
mod ik;
mod jacobian;
mod json;
mod model;
mod solve;
mod tool;

pub use cluster::ClusterModel;
pub use geometry::{
    Link, LinkGeometry, N_ARMS, N_LINKS, N_PARAMS, NOMINAL_LINKS_JSON, TRACK_PARAMS_START, Track,
};
pub use jacobian::ConstraintJacobians;
pub use model::LinkModel;

use crate::Vec3;
use nalgebra::Rotation3;

/// Convergence tolerance of the Newton solvers: the largest link residual, metres.
pub const NEWTON_TOL_M: f64 = 1e-12;

/// A platform pose: TCP position `t` (metres) and orientation `r` (platform to world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// TCP position, metres.
    pub t: Vec3,
    /// Orientation of the platform.
    pub r: Rotation3<f64>,
}

impl Pose {
    /// A pose from a position and an orientation.
    pub fn new(t: Vec3, r: Rotation3<f64>) -> Pose {
        Pose { t, r }
    }

    /// A pose with the nominal orientation `R = I`.
    pub fn translation(t: Vec3) -> Pose {
        Pose {
            t,
            r: Rotation3::identity(),
        }
    }

    /// A pose from a position and a rotation vector `theta` (axis times angle, radians):
    /// `R = exp([theta]x)`.
    pub fn from_rotation_vector(t: Vec3, theta: Vec3) -> Pose {
        Pose {
            t,
            r: Rotation3::new(theta),
        }
    }

    /// The orientation as a rotation vector (axis times angle, radians, angle in [0, pi]).
    pub fn rotation_vector(&self) -> Vec3 {
        rotation_vector(&self.r)
    }

    /// The rotation angle of the platform from `R = I`, radians (`|rotation_vector|`).
    pub fn tilt(&self) -> f64 {
        self.rotation_vector().norm()
    }

    /// The pose moved by `dt` (metres) and turned by `delta` (radians) on the left:
    /// `t + dt`, `exp([delta]x) R` — the increment the Jacobians are taken with respect to.
    pub fn perturbed(&self, dt: &Vec3, delta: &Vec3) -> Pose {
        Pose {
            t: self.t + dt,
            r: Rotation3::new(*delta) * self.r,
        }
    }
}

/// The rotation vector `theta` of `R = exp([theta]x)`, radians, accurate to rounding also for
/// small angles (where `acos((tr R - 1) / 2)` would lose half the digits): through the unit
/// quaternion `(w, v)`, `theta = 2 atan2(|v|, w) v / |v|`.
pub fn rotation_vector(r: &Rotation3<f64>) -> Vec3 {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(r);
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        // q and -q are the same rotation; w >= 0 picks the angle in [0, pi].
        w = -w;
        v = -v;
    }
    let s = v.norm();
    if s == 0.0 {
        return Vec3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}
