//! The thesis's 3-DOF Gantry-Tau model (thesis ch. 3 and the appendix `invkin`).
//!
//! Three links (L1, L2_1, L3_1) join the carts to a platform that turns about y by the angle
//! beta of Eq. 3.26, computed from an auxiliary link of arm 3:
//!
//! ```text
//! L4     = 0.5 sqrt(Dp.z^2 + Ep.z^2 - 2 Dp.z Ep.z cos 120°)            (Eq. 3.21)
//! L5     = sqrt(Dp.z^2 - L4^2)                                          (Eq. 3.22)
//! LauxXZ = sqrt(L3_1^2 - L4^2 - (Y - Db.y)^2)                  (appendix `betafunction`)
//! c      = (Z - Db.z) / (LauxXZ + L5),   beta = acos(c)                 (Eq. 3.26)
//! P      = TCP + RotY(beta) * pin                                (Eq. 3.9, `pinpoint`)
//! q_i    = P_x -/+ sqrt(L_i^2 - (b_y - P_y)^2 - (b_z - P_z)^2)      (Eq. 3.6-3.8, `invkin`)
//! ```
//!
//! The text's Eq. 3.20 (`L_aux = sqrt(L31^2 + L4^2)`) differs from the code; the printed
//! tables follow the code, and so does this module (docs/thesis-findings.md, item 2).
//!
//! The appendix passes the degree value of `acosd` to `cos`/`sin`, which take radians. Both
//! readings are offered ([`AngleReading`]); the thesis's printed tables are reproduced by
//! [`AngleReading::ThesisDegrees`] (docs/thesis-findings.md, item 1).
//!
//! Deviations from the listing, on purpose: where the listing clamps an imaginary `LauxXZ` to
//! its real part (0) and carries on, or returns the sentinel `9e9` for an unreachable arm,
//! [`ThesisModel::ik`] returns a typed [`KinError`]. No printed number depends on either case.
//! [`thesis_invkin`] is the listing's form, sentinel and clamp included, for the reproduction.
//!
//! One file per concern: [`ThesisGeometry`] and its file format (`geometry`), the
//! [`AngleReading`] (`reading`), [`ThesisModel`] (`model`), the IK once in its one-pose and
//! blocked layouts (`ik`: [`ThesisModel::ik`], [`thesis_invkin`], [`PoseBlock`]), its
//! Jacobians (`jacobian`), forward kinematics (`fk`), the two paths and the `optimalpath` rule
//! (`paths`: [`ThesisPath`]), the printed path tables (`printed`) and the branch-free `acos`,
//! `sin`, `cos` of the thesis-degrees reading (`trig`).

mod fk;
mod geometry;
mod ik;
mod jacobian;
mod model;
mod paths;
mod printed;
mod reading;
mod trig;

pub use fk::{FK_TOLERANCE_M, FkSolution};
pub use geometry::{THESIS_GEOMETRY_JSON, ThesisGeometry};
pub use ik::{LANES, ModelTerms, PoseBlock, PoseTerms, SENTINEL_M, lanes, thesis_invkin};
pub use model::ThesisModel;
pub use paths::{PathRow, ThesisPath, optimalpath_row, thesis_circle_points, thesis_line_points};
pub use printed::{
    LINE_POINTS_CALIBRATION, LINE_POINTS_PRINTED, PRINTED_CIRCLE_CONFIG, PRINTED_CIRCLE_TRACKER,
    PRINTED_LINE_CONFIG, PRINTED_LINE_ENC, PRINTED_LINE_TRACKER,
};
pub use reading::AngleReading;

use crate::{KinError, Vec3};

fn check_finite_point(v: &Vec3, what: &'static str) -> Result<(), KinError> {
    for &c in v.iter() {
        if !c.is_finite() {
            return Err(KinError::NotFinite { what, value: c });
        }
    }
    Ok(())
}
