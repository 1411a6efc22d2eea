//! The thesis's two paths (chapter 5 and the appendix `optimalpath`): their points, the
//! configuration rule of `optimalpath`, and their tables as the appendix computes them.
//!
//! [`ThesisPath`] is the one builder: the CLI's `tau path thesis-line|thesis-circle` (through
//! `tau_error::plan`), the calibration paths of `tau_error::thesis` and the reproduction's
//! path tables all take their points and configurations from it.

use super::{ThesisModel, thesis_invkin};
use crate::{Config, KinError, Vec3};
use serde::{Deserialize, Serialize};
use std::convert::Infallible;

/// The thesis's line path (appendix `optimalpath`): `n` points from (2.1, 0, 1.45), stepping
/// x by -(2.1 - 0.7)/n, y by 0.6/n and z by -(1.45 - 0.8)/n. The printed path has n = 10
/// (docs/thesis-findings.md, item 7).
pub fn thesis_line_points(n: usize) -> Vec<Vec3> {
    let mut pts = Vec::with_capacity(n);
    let (x0, y0, z0) = (2.1, 0.0, 1.45);
    let (mut x, mut y, mut z) = (x0, y0, z0);
    let nf = n as f64;
    for i in 0..n {
        if i > 0 {
            // The same recurrence as the listing, so rounding matches it.
            x -= (x0 - 0.7) / nf;
            y += 0.6 / nf;
            z -= (z0 - 0.8) / nf;
        }
        pts.push(Vec3::new(x, y, z));
    }
    pts
}

/// The thesis's circle path (Eq. 5.4): four points of a circle of radius 0.5 m about
/// (1.2, 0, 0.8) in the x-z plane, each in configuration `1,1,1` (Eq. 5.5).
pub fn thesis_circle_points() -> Vec<Vec3> {
    vec![
        Vec3::new(0.7, 0.0, 0.8),
        Vec3::new(1.2, 0.0, 1.3),
        Vec3::new(1.7, 0.0, 0.8),
        Vec3::new(1.2, 0.0, 0.3),
    ]
}

/// One of the thesis's two paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ThesisPath {
    /// The appendix line, `points` points of [`thesis_line_points`]; configurations by the
    /// `optimalpath` rule.
    Line {
        /// Number of points (the printed path has 10).
        points: usize,
    },
    /// The circle of Eq. 5.4, [`thesis_circle_points`], in [`ThesisPath::CIRCLE_CONFIG`].
    Circle,
}

impl ThesisPath {
    /// The configuration of every circle point, as printed (Eq. 5.5). The `optimalpath` rule
    /// would pick others at two of the four points: the printed 1,1,1 did not come from it.
    pub const CIRCLE_CONFIG: Config = Config::THESIS_DEFAULT;

    /// The TCP points, metres.
    pub fn points(self) -> Vec<Vec3> {
        match self {
            ThesisPath::Line { points } => thesis_line_points(points),
            ThesisPath::Circle => thesis_circle_points(),
        }
    }

    /// Each point with its configuration on `model`: by the `optimalpath` rule on the line
    /// ([`ThesisModel::thesis_configuration`]; an error where `model` cannot reach the point),
    /// [`Self::CIRCLE_CONFIG`] on the circle (no IK: the printed circle keeps a point arm 2
    /// cannot reach).
    pub fn poses(self, model: &ThesisModel) -> Vec<(Vec3, Result<Config, KinError>)> {
        self.points()
            .into_iter()
            .map(|t| {
                let config = match self {
                    ThesisPath::Line { .. } => model.thesis_configuration(&t).map(|(c, _)| c),
                    ThesisPath::Circle => Ok(Self::CIRCLE_CONFIG),
                };
                (t, config)
            })
            .collect()
    }

    /// The path table as the appendix computes it: per point the cart positions of the
    /// listing's `invkin` ([`thesis_invkin`], the sentinel where not real), in the
    /// configuration of the `optimalpath` rule ([`optimalpath_row`]) on the line and in
    /// [`Self::CIRCLE_CONFIG`] on the circle. The 10-point line in the thesis-degrees reading
    /// is the printed `op.tracker`, `op.enc`, `op.C`.
    pub fn rows(self, model: &ThesisModel) -> Vec<PathRow> {
        self.points()
            .iter()
            .map(|p| match self {
                ThesisPath::Line { .. } => optimalpath_row(model, p),
                ThesisPath::Circle => PathRow::new(
                    p,
                    Self::CIRCLE_CONFIG,
                    thesis_invkin(model, p, Self::CIRCLE_CONFIG),
                ),
            })
            .collect()
    }
}

/// One row of a path table: TCP, cart positions as the appendix `invkin` returns them (`9e9`
/// where not real) and the configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathRow {
    /// TCP position, metres.
    pub tcp: [f64; 3],
    /// Cart positions `q1, q2, q3`, metres; [`SENTINEL_M`](super::SENTINEL_M) where not real.
    pub q: [f64; 3],
    /// Configuration bits `C1, C2, C3`.
    pub config: [u8; 3],
    /// Which of the three `q` are not real (the sentinel stands there).
    pub not_real: [bool; 3],
}

impl PathRow {
    fn new(tcp: &Vec3, config: Config, (q, not_real): ([f64; 3], [bool; 3])) -> PathRow {
        PathRow {
            tcp: [tcp.x, tcp.y, tcp.z],
            q,
            config: config.bits(),
            not_real,
        }
    }
}

/// The appendix `optimalpath` rule over an IK `solve` (configuration -> solution, `q` of a
/// solution by `q`): start from `1,1,1`; for each arm in order, where its q is negative, set
/// its bit to 0 and solve again.
fn optimalpath<T, E>(
    mut solve: impl FnMut(Config) -> Result<T, E>,
    q: impl Fn(&T) -> [f64; 3],
) -> Result<(Config, T), E> {
    let mut config = Config::THESIS_DEFAULT;
    let mut solution = solve(config)?;
    for arm in 0..3 {
        if q(&solution)[arm] < 0.0 {
            config = config
                .with_bit(arm, 0)
                .expect("0 is a valid configuration bit");
            solution = solve(config)?;
        }
    }
    Ok((config, solution))
}

/// One row by the appendix `optimalpath` rule on the listing's `invkin` ([`thesis_invkin`]):
/// the sentinel is not negative, so a q that is not real keeps its bit.
pub fn optimalpath_row(model: &ThesisModel, tcp: &Vec3) -> PathRow {
    let solve = |config| Ok::<_, Infallible>(thesis_invkin(model, tcp, config));
    let Ok((config, solution)) = optimalpath(solve, |s| s.0);
    PathRow::new(tcp, config, solution)
}

impl ThesisModel {
    /// The thesis's configuration rule (appendix `optimalpath`): start from `1,1,1`; for each
    /// arm in order, where its q is negative, set its bit to 0 and solve again. Returns the
    /// configuration and q; an error where the model cannot reach `tcp`.
    pub fn thesis_configuration(&self, tcp: &Vec3) -> Result<(Config, Vec3), KinError> {
        optimalpath(|config| self.ik(tcp, config), |q| [q.x, q.y, q.z])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_points_match_the_listing_recurrence() {
        let p = thesis_line_points(10);
        assert_eq!(p.len(), 10);
        assert!((p[9] - Vec3::new(0.84, 0.54, 0.865)).amax() < 1e-12);
    }
}
