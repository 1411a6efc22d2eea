//! Flags of `tau path`, `tau plan` and `tau observability`.

use super::SummaryFormat;
use super::parse::{
    ErrorModelName, config, counts3, pose_count, positive, residual, sigma_um, triple,
};
use clap::{Args, Subcommand};
use std::path::PathBuf;
use tau_data::LengthUnit;
use tau_error::{ErrorModelKind, ResidualKind};
use tau_kin::{AngleReading, Config};

pub(super) const PATH_EXAMPLES: &str = "\
Examples:
  tau path line --from 1.0,0.0,1.0 --to 1.8,0.3,1.3 --count 10
  tau path circle --center 1.4,0.15,1.15 --radius 0.2 --normal 0,0,1 --count 12
  tau path grid --min 0.9,-0.1,0.9 --max 1.9,0.4,1.4 --counts 4,3,3
  tau path random --count 60 --seed 1 --output poses.csv
  tau path thesis-line --count 10 --angles thesis-degrees
  tau path thesis-circle";

pub(super) const PLAN_EXAMPLES: &str = "\
Examples:
  tau plan --error-model full --candidates 400 --count 40 --seed 1 --output poses.csv
  tau plan --geometry nominal.json --error-model link6 --candidates 200 --count 20 --seed 3

  tau plan --error-model link6 --target-um 5 --tracker-sigma-um 10 --encoder-sigma-um 1 \
      --output poses.csv

Candidates are random valid poses in the box (--min, --max); the chosen set maximises O1
(D-optimality) by greedy choice plus exchange. The observability figures go to stderr; they
are those `tau observability --poses` prints for the chosen poses.

With --target-um T, poses are chosen one by one (instead of --count) until the predicted RMS
TCP error over the workspace grid (5 x 5 x 5 points over the box, the reachable ones) is at
most T micrometres: the estimation part, for a calibration weighted by the stated noise
(--tracker-sigma-um, default 10; --encoder-sigma-um, default 1). If all the candidates
together cannot reach T, nothing is written and the exit code is 1, with what they reach.";

pub(super) const OBSERVABILITY_EXAMPLES: &str = "\
Examples:
  tau observability --poses poses.csv --error-model full
  tau observability --poses poses.csv --error-model link6 --format json

O1 = (prod sigma)^(1/n)/sqrt(poses), O2 = sigma_min/sigma_max, O3 = sigma_min,
O4 = sigma_min^2/sigma_max, of the scaled identification Jacobian's base set.";

/// Flags of `tau path`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct PathArgs {
    /// The kind of path.
    #[command(subcommand)]
    pub kind: PathKind,
    /// Configuration bits of every pose (not for thesis-line, whose rule picks them, nor
    /// thesis-circle, printed in 1,1,1).
    #[arg(long, value_name = "C1,C2,C3", value_parser = config, global = true)]
    pub config: Option<Config>,
    /// Write the poses to FILE instead of standard output.
    #[arg(long, value_name = "FILE", global = true)]
    pub output: Option<PathBuf>,
}

/// The paths `tau path` writes.
#[derive(Debug, Subcommand)]
pub enum PathKind {
    /// `count` equally spaced points from `from` to `to`.
    Line {
        /// Start, metres.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
        from: [f64; 3],
        /// End, metres.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
        to: [f64; 3],
        /// Number of points (at least 2, at most 1,000,000).
        #[arg(long, default_value_t = 10, value_parser = pose_count)]
        count: usize,
    },
    /// `count` points on a circle.
    Circle {
        /// Centre, metres.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
        center: [f64; 3],
        /// Radius, metres.
        #[arg(long, value_parser = positive)]
        radius: f64,
        /// Normal of the circle's plane.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true, default_value = "0,0,1")]
        normal: [f64; 3],
        /// Number of points (at least 3, at most 1,000,000).
        #[arg(long, default_value_t = 12, value_parser = pose_count)]
        count: usize,
    },
    /// A grid over a box.
    Grid {
        /// Lower corner, metres.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
        min: [f64; 3],
        /// Upper corner, metres.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
        max: [f64; 3],
        /// Points per axis (at most 10,000,000 nodes in all).
        #[arg(long, value_name = "NX,NY,NZ", value_parser = counts3)]
        counts: [usize; 3],
    },
    /// Seeded random poses in a box, kept where the machine reaches them well conditioned.
    Random {
        /// Lower corner, metres.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true, default_value = "0.9,-0.1,0.9")]
        min: [f64; 3],
        /// Upper corner, metres.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true, default_value = "1.9,0.4,1.4")]
        max: [f64; 3],
        /// Number of poses (at most 1,000,000).
        #[arg(long, default_value_t = 60, value_parser = pose_count)]
        count: usize,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Largest condition number of the kinematic Jacobian kept.
        #[arg(long, default_value_t = 100.0, value_parser = positive)]
        max_condition: f64,
        /// Geometry (JSON; `-`: standard input) the poses must be valid for; default: the
        /// built-in nominal.
        #[arg(long, value_name = "FILE")]
        geometry: Option<PathBuf>,
    },
    /// The thesis's line path (appendix `optimalpath`), configurations by its rule.
    ThesisLine {
        /// Number of points (the printed path has 10; at most 1,000,000).
        #[arg(long, default_value_t = 10, value_parser = pose_count)]
        count: usize,
        /// Angle reading of the thesis model.
        #[arg(long, value_parser = super::parse::angles(), default_value = "thesis-degrees")]
        angles: AngleReading,
    },
    /// The thesis's circle path (Eq. 5.4), configuration 1,1,1 as printed.
    ThesisCircle,
}

/// Flags of `tau plan`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct PlanArgs {
    /// Nominal geometry (JSON; `-`: standard input); default: the built-in nominal 6-link
    /// geometry.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Error model whose parameters the poses must make observable (default: link6, or
    /// thesis3 for a thesis geometry).
    #[arg(long, value_parser = ErrorModelName)]
    pub error_model: Option<ErrorModelKind>,
    /// Number of random candidate poses (at most 1,000,000).
    #[arg(long, default_value_t = 400, value_parser = pose_count)]
    pub candidates: usize,
    /// Number of poses to choose (not with --target-um, which chooses the number; at most
    /// 1,000,000).
    #[arg(long, default_value_t = 40, value_parser = pose_count)]
    pub count: usize,
    /// Choose poses until the predicted RMS TCP error over the workspace grid is at most this,
    /// micrometres (the estimation part).
    #[arg(long, value_parser = positive, conflicts_with = "count")]
    pub target_um: Option<f64>,
    /// Tracker noise the calibration will be weighted with, standard deviation per axis,
    /// micrometres (default 10); only with --target-um.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, value_parser = sigma_um, requires = "target_um")]
    pub tracker_sigma_um: Option<f64>,
    /// Encoder noise the calibration will be weighted with, micrometres (default 1); only
    /// with --target-um.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, value_parser = sigma_um, requires = "target_um")]
    pub encoder_sigma_um: Option<f64>,
    /// Seed of the candidates.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Lower corner of the candidates' box, metres.
    #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true, default_value = "0.9,-0.1,0.9")]
    pub min: [f64; 3],
    /// Upper corner of the candidates' box, metres.
    #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true, default_value = "1.9,0.4,1.4")]
    pub max: [f64; 3],
    /// Configuration of every pose.
    #[arg(long, value_name = "C1,C2,C3", value_parser = config)]
    pub config: Option<Config>,
    /// Largest condition number of the kinematic Jacobian kept.
    #[arg(long, default_value_t = 100.0, value_parser = positive)]
    pub max_condition: f64,
    /// Residuals the identification will use.
    #[arg(long, default_value = "joint", value_parser = residual)]
    pub residual: ResidualKind,
    /// Write the chosen poses to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// No progress spinner.
    #[arg(long)]
    pub quiet: bool,
}

/// Flags of `tau observability`.
#[derive(Debug, Args)]
pub struct ObservabilityArgs {
    /// Poses CSV (header `x,y,z[,c1,c2,c3]`; `-`: standard input).
    #[arg(long, value_name = "FILE")]
    pub poses: PathBuf,
    /// Unit of length of the --poses file (outputs are metres).
    #[arg(long, value_parser = super::parse::unit(), default_value = "m")]
    pub units: LengthUnit,
    /// Nominal geometry (JSON; `-`: standard input); default: the built-in nominal 6-link
    /// geometry.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Error model (default: link6, or thesis3 for a thesis geometry).
    #[arg(long, value_parser = ErrorModelName)]
    pub error_model: Option<ErrorModelKind>,
    /// Residuals the identification will use.
    #[arg(long, default_value = "joint", value_parser = residual)]
    pub residual: ResidualKind,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    pub format: SummaryFormat,
}
