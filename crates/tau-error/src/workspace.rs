//! Poses in the workspace: the thesis's line and circle, a general line, circle and grid, and
//! seeded random sampling of valid poses in a box; the poses that identification, planning
//! and prediction draw.

use serde::{Deserialize, Serialize};
use tau_data::PoseSpec;
use tau_kin::thesis::ThesisPath;
use tau_kin::{Config, KinError, Machine, ThesisModel, Vec3};
use tau_opt::Stream;

/// Why a set of poses cannot be drawn.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    /// A box with a non-finite or inverted axis.
    #[error("region axis {axis}: min {min} and max {max} must be finite with min <= max")]
    InvalidRegion {
        /// The axis.
        axis: &'static str,
        /// Its lower end, metres.
        min: f64,
        /// Its upper end, metres.
        max: f64,
    },
    /// A count below its least value.
    #[error("{what}: {value} is too few; at least {least} are needed")]
    InvalidCount {
        /// What is counted.
        what: &'static str,
        /// The count given.
        value: usize,
        /// The least allowed.
        least: usize,
    },
    /// A count above the most poses a path holds ([`MAX_PATH_POSES`]).
    #[error("{what}: {value} is too many; at most {limit} are drawn")]
    TooMany {
        /// What is counted.
        what: &'static str,
        /// The count given (for a grid, the product of its counts).
        value: u128,
        /// The most allowed.
        limit: usize,
    },
    /// An argument that cannot be used.
    #[error("{name} {reason}")]
    InvalidArgument {
        /// The argument.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Random sampling found too few valid poses.
    #[error(
        "only {found} of {wanted} valid poses found in {tried} random draws: the region is \
         mostly out of reach or ill-conditioned"
    )]
    TooFewValid {
        /// Valid poses found.
        found: usize,
        /// Poses wanted.
        wanted: usize,
        /// Draws made.
        tried: usize,
    },
    /// A pose the nominal machine cannot use.
    #[error("pose {index}: {source}")]
    Pose {
        /// The pose, 1-based.
        index: usize,
        /// Why.
        source: KinError,
    },
}

/// The condition number of `dq/dt` above which planning rejects a pose by default.
pub const DEFAULT_MAX_CONDITION: f64 = 100.0;

/// An axis-aligned box of TCP positions, metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
}

impl Region {
    /// A box from its corners; every coordinate finite and `min <= max`.
    pub fn new(min: [f64; 3], max: [f64; 3]) -> Result<Region, PathError> {
        for a in 0..3 {
            if !(min[a].is_finite() && max[a].is_finite() && min[a] <= max[a]) {
                return Err(PathError::InvalidRegion {
                    axis: ["x", "y", "z"][a],
                    min: min[a],
                    max: max[a],
                });
            }
        }
        Ok(Region { min, max })
    }

    /// The workspace box of the nominal 6-link machine used by the tests and as the CLI's
    /// default: x 0.9..1.9, y -0.1..0.4, z 0.9..1.4 m (reachable in configuration 1,1,1).
    pub fn links_default() -> Region {
        Region {
            min: [0.9, -0.1, 0.9],
            max: [1.9, 0.4, 1.4],
        }
    }

    /// The point at fractions `f` (0 at `min`, 1 at `max`) of each axis.
    pub fn at(&self, f: [f64; 3]) -> Vec3 {
        Vec3::from_fn(|a, _| self.min[a] + (self.max[a] - self.min[a]) * f[a])
    }
}

/// The most poses one path holds: the paths are built in memory, and ten million poses is
/// far beyond any measuring campaign.
pub const MAX_PATH_POSES: usize = 10_000_000;

fn count(what: &'static str, n: usize, least: usize) -> Result<(), PathError> {
    if n < least {
        return Err(PathError::InvalidCount {
            what,
            value: n,
            least,
        });
    }
    if n > MAX_PATH_POSES {
        return Err(PathError::TooMany {
            what,
            value: n as u128,
            limit: MAX_PATH_POSES,
        });
    }
    Ok(())
}

fn finite(name: &'static str, v: &Vec3) -> Result<(), PathError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(PathError::InvalidArgument {
            name,
            reason: format!("must be finite, got ({}, {}, {})", v.x, v.y, v.z),
        })
    }
}

/// The thesis's line path (appendix `optimalpath`): `n` points of
/// [`thesis_line_points`](tau_kin::thesis::thesis_line_points), each in the configuration of
/// the thesis's rule ([`ThesisModel::thesis_configuration`]) for `model`, from tau-kin's path
/// builder ([`ThesisPath`]). A point the model cannot reach is an error naming it.
pub fn thesis_line(model: &ThesisModel, n: usize) -> Result<Vec<PoseSpec>, PathError> {
    count("points", n, 1)?;
    ThesisPath::Line { points: n }
        .poses(model)
        .into_iter()
        .enumerate()
        .map(|(i, (t, config))| {
            let config = config.map_err(|source| PathError::Pose {
                index: i + 1,
                source,
            })?;
            Ok(PoseSpec::new(t, config))
        })
        .collect()
}

/// The thesis's circle path (Eq. 5.4-5.5): the four points of
/// [`thesis_circle_points`](tau_kin::thesis::thesis_circle_points), each in configuration
/// 1,1,1 ([`ThesisPath::CIRCLE_CONFIG`]).
pub fn thesis_circle() -> Vec<PoseSpec> {
    ThesisPath::Circle
        .points()
        .into_iter()
        .map(|t| PoseSpec::new(t, ThesisPath::CIRCLE_CONFIG))
        .collect()
}

/// `n >= 2` points evenly spaced from `a` to `b`, both ends included:
/// `p_i = a + (b - a) i / (n - 1)`.
pub fn line(a: Vec3, b: Vec3, n: usize, config: Config) -> Result<Vec<PoseSpec>, PathError> {
    count("points", n, 2)?;
    finite("start", &a)?;
    finite("end", &b)?;
    // A span beyond f64 (ends near +-1e308) would give infinite and NaN points.
    finite("end minus start", &(b - a))?;
    Ok((0..n)
        .map(|i| PoseSpec::new(a + (b - a) * (i as f64 / (n - 1) as f64), config))
        .collect())
}

/// `n >= 3` points evenly spaced on the circle of `radius` about `center` in the plane
/// normal to `normal`: `p_i = c + r (cos phi_i e1 + sin phi_i e2)`, `phi_i = 2 pi i / n`, with
/// `e1` the world axis least aligned with the normal (first of x, y, z on ties) made
/// perpendicular to it and `e2 = n x e1` (n the unit normal).
pub fn circle(
    center: Vec3,
    radius: f64,
    normal: Vec3,
    n: usize,
    config: Config,
) -> Result<Vec<PoseSpec>, PathError> {
    count("points", n, 3)?;
    finite("center", &center)?;
    finite("normal", &normal)?;
    if !(radius.is_finite() && radius > 0.0) {
        return Err(PathError::InvalidArgument {
            name: "radius",
            reason: format!("must be positive and finite, got {radius}"),
        });
    }
    // Scaled before its norm is taken: a normal of huge finite components is a direction.
    let Some(u) = tau_kin::unit_direction(&normal) else {
        return Err(PathError::InvalidArgument {
            name: "normal",
            reason: format!(
                "must be non-zero, got ({}, {}, {})",
                normal.x, normal.y, normal.z
            ),
        });
    };
    let axes = [Vec3::x(), Vec3::y(), Vec3::z()];
    let mut h = axes[0];
    for ax in axes {
        if ax.dot(&u).abs() < h.dot(&u).abs() {
            h = ax;
        }
    }
    let e1 = (h - h.dot(&u) * u).normalize();
    let e2 = u.cross(&e1);
    Ok((0..n)
        .map(|i| {
            let phi = std::f64::consts::TAU * i as f64 / n as f64;
            PoseSpec::new(center + radius * (phi.cos() * e1 + phi.sin() * e2), config)
        })
        .collect())
}

/// A grid of `counts[0] x counts[1] x counts[2]` points over `region`, x varying fastest, then
/// y, then z; along an axis with `k > 1` points `min + (max - min) i / (k - 1)`, with one
/// point the middle of the axis.
pub fn grid(
    region: &Region,
    counts: [usize; 3],
    config: Config,
) -> Result<Vec<PoseSpec>, PathError> {
    for c in counts {
        count("grid points per axis", c, 1)?;
    }
    let frac = |i: usize, k: usize| {
        if k == 1 {
            0.5
        } else {
            i as f64 / (k - 1) as f64
        }
    };
    let nodes: u128 = counts.iter().map(|&c| c as u128).product();
    if nodes > MAX_PATH_POSES as u128 {
        return Err(PathError::TooMany {
            what: "grid points",
            value: nodes,
            limit: MAX_PATH_POSES,
        });
    }
    let mut out = Vec::with_capacity(nodes as usize);
    for iz in 0..counts[2] {
        for iy in 0..counts[1] {
            for ix in 0..counts[0] {
                let f = [
                    frac(ix, counts[0]),
                    frac(iy, counts[1]),
                    frac(iz, counts[2]),
                ];
                out.push(PoseSpec::new(region.at(f), config));
            }
        }
    }
    Ok(out)
}

/// The poses that pass `kin.check_pose` (reachable, inside the track ranges, condition number
/// of `dq/dt` at most `max_condition`), and the rejected ones with their 0-based index and
/// reason.
pub fn keep_valid(
    kin: &Machine,
    poses: &[PoseSpec],
    max_condition: f64,
) -> (Vec<PoseSpec>, Vec<(usize, KinError)>) {
    let mut kept = Vec::new();
    let mut rejected = Vec::new();
    for (i, p) in poses.iter().enumerate() {
        match kin.check_pose(&p.tcp, p.config, max_condition) {
            Ok(_) => kept.push(*p),
            Err(e) => rejected.push((i, e)),
        }
    }
    (kept, rejected)
}

/// `n` seeded random valid poses in `region` in configuration `config`: points uniform in the
/// box ([`tau_opt::Stream::chacha8`]`(seed)`, three uniforms per point, x, y, z), kept when
/// `kin.check_pose(t, config, max_condition)` accepts them, until `n` are kept;
/// `TooFewValid` after `100 n + 1000` draws.
pub fn random(
    kin: &Machine,
    region: &Region,
    n: usize,
    config: Config,
    max_condition: f64,
    seed: u64,
) -> Result<Vec<PoseSpec>, PathError> {
    count("poses", n, 1)?;
    if max_condition.is_nan() {
        return Err(PathError::InvalidArgument {
            name: "max_condition",
            reason: "is NaN".to_string(),
        });
    }
    let mut rng = Stream::chacha8(seed);
    let budget = 100 * n + 1000;
    let mut out = Vec::with_capacity(n);
    let mut tried = 0;
    while out.len() < n {
        if tried == budget {
            return Err(PathError::TooFewValid {
                found: out.len(),
                wanted: n,
                tried,
            });
        }
        tried += 1;
        let f: [f64; 3] = std::array::from_fn(|_| rng.uniform());
        let t = region.at(f);
        if kin.check_pose(&t, config, max_condition).is_ok() {
            out.push(PoseSpec::new(t, config));
        }
    }
    Ok(out)
}
