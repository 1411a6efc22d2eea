//! The thesis's calibration paths (Eq. 5.1-5.5) and the path tables of the reproduction, all
//! from tau-kin's one path builder ([`ThesisPath`]).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use tau_kin::thesis::{LINE_POINTS_CALIBRATION, LINE_POINTS_PRINTED, PathRow, ThesisPath};
use tau_kin::{AngleReading, Config, ThesisModel, Vec3};

/// The two calibration paths of chapter 5.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathKind {
    /// Eq. 5.1: the first 8 points of the 10-point appendix line (docs/thesis-findings.md, item 7).
    Line,
    /// Eq. 5.4: four points of a circle of radius 0.5 m in the x-z plane.
    Circle,
}

impl PathKind {
    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        match self {
            PathKind::Line => "line",
            PathKind::Circle => "circle",
        }
    }

    /// The path in tau-kin's builder: the printed 10-point line, or the circle.
    pub fn path(self) -> ThesisPath {
        match self {
            PathKind::Line => ThesisPath::Line {
                points: LINE_POINTS_PRINTED,
            },
            PathKind::Circle => ThesisPath::Circle,
        }
    }

    /// The poses used for calibration, all in configuration `1,1,1` (Eq. 5.3, 5.5): on the line
    /// the first [`LINE_POINTS_CALIBRATION`] points.
    pub fn poses(self) -> Vec<Pose> {
        let points = self.path().points();
        let (points, config) = match self {
            PathKind::Line => (&points[..LINE_POINTS_CALIBRATION], Config::THESIS_DEFAULT),
            PathKind::Circle => (&points[..], ThesisPath::CIRCLE_CONFIG),
        };
        points.iter().map(|&tcp| Pose { tcp, config }).collect()
    }
}

impl fmt::Display for PathKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for PathKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "line" => Ok(PathKind::Line),
            "circle" => Ok(PathKind::Circle),
            other => Err(format!("unknown path {other:?}; expected line or circle")),
        }
    }
}

/// One pose of a calibration path: TCP position (metres) and configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// TCP position, metres.
    pub tcp: Vec3,
    /// Configuration of the three arms.
    pub config: Config,
}

/// The line path table (appendix `optimalpath`, N = `n` points): for each point start from
/// `1,1,1` and, arm by arm, set the bit to 0 and solve again where that arm's `q` is negative.
/// With n = 10 in the thesis-degrees reading this is the printed `op.tracker`, `op.enc`, `op.C`.
pub fn line_table(angles: AngleReading, n: usize) -> Vec<PathRow> {
    ThesisPath::Line { points: n }.rows(&ThesisModel::thesis(angles))
}

/// The circle path table (Eq. 5.4-5.5) in configuration `1,1,1`, as printed and as used for
/// calibration. (The `optimalpath` rule, [`optimalpath_row`](tau_kin::thesis::optimalpath_row),
/// would pick other configurations at two of the four points: the printed 1,1,1 did not come
/// from it.)
pub fn circle_table(angles: AngleReading) -> Vec<PathRow> {
    ThesisPath::Circle.rows(&ThesisModel::thesis(angles))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_print() {
        for p in [PathKind::Line, PathKind::Circle] {
            assert_eq!(p.as_str().parse::<PathKind>().unwrap(), p);
        }
    }
}
