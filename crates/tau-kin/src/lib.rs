#![doc = include_str!("../README.md")]

pub mod branch;
pub mod error;
pub mod json_keys;
pub mod linalg;
pub mod links;
mod machine;
pub mod thesis;
mod tool;

pub use branch::Config;

/// The largest coordinate or length a geometry file may give, metres: a machine of a
/// kilometre is a unit error, and beyond it the kinematics leave `f64`'s useful range.
pub const MAX_GEOMETRY_M: f64 = 1000.0;
pub use error::{KinError, Point};

/// The unit vector of direction `v`, or `None` where a component is not finite or the norm
/// is at most 1e-12 (below it the unit vector would be dominated by rounding: the geometry's
/// rule). The norm is taken of `v` scaled by its largest component, so that a direction of
/// finite but huge components (`[1e308, 1e308, 0]`, whose norm overflows) is the direction it
/// is, not zero nor infinite.
pub fn unit_direction(v: &Vec3) -> Option<Vec3> {
    // The plain quotient where the norm is finite: the same bits as `v / |v|` everywhere a
    // direction was normalised before.
    let plain = v.norm();
    if plain.is_finite() {
        return (plain > 1e-12).then(|| v / plain);
    }
    let scale = v.amax();
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let w = v / scale;
    let n = w.norm();
    (n * scale > 1e-12).then(|| w / n)
}
pub use machine::{Family, Machine, MachineJoints, MachinePose, PLAUSIBLE_SIZES};
pub use thesis::{AngleReading, FkSolution, ThesisGeometry, ThesisModel};

/// A 3-vector of `f64` (positions in metres, or joint values).
pub type Vec3 = nalgebra::Vector3<f64>;
/// A 3x3 matrix of `f64`.
pub type Mat3 = nalgebra::Matrix3<f64>;
