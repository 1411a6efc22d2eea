//! The errors of the kinematic models.

use std::fmt;

/// A TCP or joint position printed with three decimals, for messages.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point(pub [f64; 3]);

impl fmt::Display for Point {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Fixed notation, but for magnitudes whose digits would fill the screen (1e308 has
        // 309 of them).
        let c = |v: f64| {
            if v.abs() < 1e9 {
                format!("{v:.3}")
            } else {
                format!("{v:.3e}")
            }
        };
        let [x, y, z] = self.0;
        write!(f, "({}, {}, {})", c(x), c(y), c(z))
    }
}

/// A distance for a message: `1234.5`, or `1.235e308` where fixed notation would run to
/// hundreds of digits, `inf` beyond f64 (a distance of finite coordinates can overflow).
pub fn distance(m: f64) -> String {
    if m.abs() < 1e9 {
        format!("{m:.1}")
    } else if m.is_finite() {
        format!("{m:.3e}")
    } else {
        format!("over {:.3e}", f64::MAX)
    }
}

/// Why a kinematic computation has no answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinError {
    /// The link of an arm is too short for the pose, whatever the cart position.
    #[error("arm {arm} cannot reach {tcp}: needs {needed_m:.4} m, link is {length_m:.4} m")]
    Unreachable {
        /// Arm (1, 2 or 3).
        arm: usize,
        /// The TCP position asked for, metres.
        tcp: Point,
        /// The shortest link that would reach: the distance from the platform joint to the
        /// track line, metres.
        needed_m: f64,
        /// The link length of the model, metres.
        length_m: f64,
    },
    /// The thesis model's platform angle is undefined: `cos(beta)` falls outside [-1, 1].
    #[error(
        "arm 3 cannot set the platform angle at {tcp}: cos(beta) = {cos_beta:.6} is outside [-1, 1]"
    )]
    PlatformAngle {
        /// The TCP position asked for, metres.
        tcp: Point,
        /// The value whose arc cosine was asked for.
        cos_beta: f64,
    },
    /// The thesis model's auxiliary link cannot reach in y.
    #[error(
        "arm 3 cannot reach {tcp}: |y - Db.y| = {dy_m:.4} m exceeds the auxiliary link {reach_m:.4} m"
    )]
    AuxiliaryLink {
        /// The TCP position asked for, metres.
        tcp: Point,
        /// The distance in y from the arm-3 cart joint, metres.
        dy_m: f64,
        /// `sqrt(L3_1^2 - L4^2)`, metres.
        reach_m: f64,
    },
    /// An iterative solver stopped before its tolerance was met.
    #[error("{solver} did not converge in {iterations} iterations: residual {residual_m:.3e} m")]
    NotConverged {
        /// The solver's name ("forward kinematics", ...).
        solver: &'static str,
        /// Iterations done.
        iterations: usize,
        /// The largest residual left, metres.
        residual_m: f64,
    },
    /// A Jacobian needed by a solver is singular at the current point.
    #[error("{solver}: singular Jacobian at {at} (condition number {condition:.3e})")]
    Singular {
        /// The solver's name.
        solver: &'static str,
        /// Where it became singular (TCP or joint positions, metres).
        at: Point,
        /// Ratio of largest to smallest singular value.
        condition: f64,
    },
    /// A geometry is unusable.
    #[error("geometry field `{field}`: {reason}")]
    InvalidGeometry {
        /// The field that is wrong, e.g. `L2_1` or `links[3].length`.
        field: String,
        /// What is wrong with it, with the value.
        reason: String,
    },
    /// A configuration bit other than 0 or 1.
    #[error("configuration bit of arm {arm} is {value}; it must be 0 or 1")]
    InvalidConfig {
        /// Arm (1, 2 or 3).
        arm: usize,
        /// The value given.
        value: String,
    },
    /// A number that must be finite is not.
    #[error("{what} is not finite: {value}")]
    NotFinite {
        /// What the number is.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// The links cannot be assembled at the given cart positions: the three cluster spheres
    /// of the forward kinematics do not meet.
    #[error("no assembly at cart positions {q}: the link spheres miss each other by {gap_m:.4} m")]
    NoAssembly {
        /// The cart positions asked for, metres.
        q: Point,
        /// How far the radical centre of the three spheres lies outside the first sphere,
        /// metres (0 when they just touch).
        gap_m: f64,
    },
    /// Solutions exist, but none in the configuration asked for.
    #[error("{solver} at {at}: no solution in configuration {config} ({detail})")]
    WrongConfiguration {
        /// The solver's name.
        solver: &'static str,
        /// The TCP position or cart positions asked for, metres.
        at: Point,
        /// The configuration asked for, e.g. `1,1,1`.
        config: String,
        /// What the solutions found are instead.
        detail: String,
    },
    /// A cart position lies outside the range of its track.
    #[error(
        "arm {arm} at {at}: cart position {q_m:.4} m is outside the track range [{min_m:.4}, {max_m:.4}] m"
    )]
    OutOfRange {
        /// Arm (1, 2 or 3).
        arm: usize,
        /// The TCP position asked for (inverse kinematics), or the cart positions given
        /// (forward kinematics, measurements), metres.
        at: Point,
        /// The cart position the pose needs, metres.
        q_m: f64,
        /// Lower end of the track range, metres.
        min_m: f64,
        /// Upper end of the track range, metres.
        max_m: f64,
    },
    /// A position so far from the machine that it cannot be metres: millimetres where a
    /// thousandth of it is a position of the machine, or no position at all (see
    /// [`Machine::check_plausible_tcp`](crate::Machine::check_plausible_tcp)).
    #[error(
        "{what} {value} is {} m from the machine, more than {factor} times its size \
         ({size_m:.3} m): {}",
        distance(*.distance_m),
        if *.millimetres {
            "it looks like millimetres; tau reads metres"
        } else {
            "no position of this machine, in metres or in millimetres; check the values"
        }
    )]
    Implausible {
        /// What the position is (`TCP position`, `cart position of arm 2`).
        what: String,
        /// The position as given, metres.
        value: String,
        /// Its distance from the machine's centre, metres.
        distance_m: f64,
        /// The machine's size, metres.
        size_m: f64,
        /// How many sizes away a position may lie.
        factor: f64,
        /// Whether the position read as millimetres is one of the machine's: the likely fix.
        millimetres: bool,
    },
    /// A pose is reachable but too close to a singularity.
    #[error(
        "pose {tcp} is near-singular: condition number {condition:.3e} exceeds the limit {limit:.3e}"
    )]
    IllConditioned {
        /// The TCP position asked for, metres.
        tcp: Point,
        /// Condition number of the kinematic Jacobian at the pose.
        condition: f64,
        /// The largest condition number allowed.
        limit: f64,
    },
}

/// A number for a message: as Rust prints it, but in exponent form beyond a million (or
/// below a millionth) so an absurd value reads `1e308`, not its 309 digits.
pub fn shown(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
