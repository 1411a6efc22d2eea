//! Flags of `tau ik` and `tau fk`, and the choice of kinematic model.

use super::Format;
use super::parse::{config, finite, triple};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use tau_kin::{AngleReading, Config};

pub(super) const IK_EXAMPLES: &str = "\
Examples:
  tau ik 1.2 -0.1 0.9 --config 1,1,1
  tau ik --input poses.csv --output q.csv     (header x,y,z[,c1,c2,c3])

Output CSV: x,y,z,c1,c2,c3,q1,q2,q3[,rx,ry,rz],status (metres; rx..rz, the platform
orientation as a rotation vector in radians, for --model links). For the 6-link model q are
encoder readings: cart position plus the track's encoder_offset. status is `ok` or the reason
(out of reach; or a cart outside its track's `range`: \"... is outside the track range ...\").
Exit code 1 if any row could not be solved; 2 for a position that can only be millimetres
(tau reads metres).";

pub(super) const FK_EXAMPLES: &str = "\
Examples:
  tau fk 0.1852 0.5270 0.5062 --model thesis --near 1.4,0.3,1.1
  tau fk 0.4357 0.2118 0.8090 --model thesis --angles thesis-degrees --all
  tau fk --input q.csv          (header q1,q2,q3[,c1,c2,c3][,near_x,near_y,near_z])

Output CSV: q1,q2,q3,c1,c2,c3,x,y,z[,rx,ry,rz][,distance],status (metres, radians). In a
batch, each row starts from the previous row's solution unless it has near_x..near_z.
Readings that put a cart outside its track's `range` fail (exit 1, or the row's status).";

/// Which kinematic model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelKind {
    /// The thesis's 3-DOF model (three links, platform turning about y).
    Thesis,
    /// The 6-link model (three tracks, six links, platform position and orientation).
    Links,
}

/// How beta reaches cos/sin in the thesis model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AngleArg {
    /// beta in radians (geometrically consistent).
    Radians,
    /// The degree value used as radians, as the thesis code does (reproduces its tables).
    ThesisDegrees,
}

impl From<AngleArg> for AngleReading {
    fn from(a: AngleArg) -> Self {
        match a {
            AngleArg::Radians => AngleReading::Radians,
            AngleArg::ThesisDegrees => AngleReading::ThesisDegrees,
        }
    }
}

/// Flags that choose the model.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// Kinematic model.
    #[arg(long, value_enum, default_value_t = ModelKind::Links)]
    pub model: ModelKind,
    /// Geometry file (JSON; `-`: standard input); default: the built-in geometry of the model.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Angle reading of the thesis model (default radians; only with --model thesis).
    #[arg(long, value_enum)]
    pub angles: Option<AngleArg>,
}

/// Flags of `tau ik`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct IkArgs {
    /// TCP position X Y Z, metres.
    #[arg(num_args = 3, value_names = ["X", "Y", "Z"], value_parser = finite,
          required_unless_present = "input", conflicts_with = "input")]
    pub tcp: Vec<f64>,
    /// Configuration bits, one per arm (0: + root, 1: - root).
    #[arg(long, value_name = "C1,C2,C3", value_parser = config, conflicts_with = "input")]
    pub config: Option<Config>,
    /// CSV file of poses (header `x,y,z[,c1,c2,c3]`; `-`: standard input).
    #[arg(long, value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Write the results to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Flags of `tau fk`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct FkArgs {
    /// Cart positions Q1 Q2 Q3, metres.
    #[arg(num_args = 3, value_names = ["Q1", "Q2", "Q3"], value_parser = finite,
          required_unless_present = "input", conflicts_with = "input")]
    pub q: Vec<f64>,
    /// Configuration bits, one per arm (0: + root, 1: - root).
    #[arg(long, value_name = "C1,C2,C3", value_parser = config, conflicts_with = "input")]
    pub config: Option<Config>,
    /// Starting guess of the TCP, metres (default: the middle of the workspace); with --input,
    /// of the rows (refused for a file with near_x..near_z columns).
    #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
    pub near: Option<[f64; 3]>,
    /// List every solution found from a documented set of starts, nearest to the guess first.
    #[arg(long)]
    pub all: bool,
    /// CSV file of cart positions (header `q1,q2,q3[,c1,c2,c3][,near_x,near_y,near_z]`; `-`:
    /// standard input).
    #[arg(long, value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Write the results to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    #[command(flatten)]
    pub model: ModelArgs,
}
