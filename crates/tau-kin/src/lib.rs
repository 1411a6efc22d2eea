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
pub use machine::{Family, Machine, MachineJoints, MachinePose, PLAUSIBLE_SIZES};
pub use thesis::{AngleReading, FkSolution, ThesisGeometry, ThesisModel};

/// A 3-vector of `f64` (positions in metres, or joint values).
pub type Vec3 = nalgebra::Vector3<f64>;
/// A 3x3 matrix of `f64`.
pub type Mat3 = nalgebra::Matrix3<f64>;
