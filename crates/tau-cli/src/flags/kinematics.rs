//! Flags of `tau ik` and `tau fk`, and the choice of kinematic model.

use super::Format;
use super::parse::{config, finite, triple};
use clap::Args;
use std::path::PathBuf;
use tau_data::LengthUnit;
use tau_kin::{AngleReading, Config, Family};

pub(super) const IK_EXAMPLES: &str = "\
Examples:
  tau ik 1.2 -0.1 0.9 --config 1,1,1
  tau ik --input poses.csv --output q.csv     (header x,y,z[,c1,c2,c3])

Output CSV: x,y,z,c1,c2,c3,q1,q2,q3[,rx,ry,rz],status (metres; rx..rz, the platform
orientation as a rotation vector in radians, for --model links). For the 6-link model q are
encoder readings: cart position plus the track's encoder_offset. status is `ok` or the reason
(out of reach; or a cart outside its track's `range`: \"... is outside the track range ...\").
Exit code 1 if any row could not be solved; 2 for a position the declared unit (--units,
default m) cannot explain.

The point: the TCP (the reflector's centre, the point calibration works on), or, where the
6-link geometry has a `tool` offset, the tool point t + R tool.";

pub(super) const FK_EXAMPLES: &str = "\
Examples:
  tau fk 0.1852 0.5270 0.5062 --model thesis --near 1.4,0.3,1.1
  tau fk 0.4357 0.2118 0.8090 --model thesis --angles thesis-degrees --all
  tau fk --input q.csv          (header q1,q2,q3[,c1,c2,c3][,near_x,near_y,near_z])

Output CSV: q1,q2,q3,c1,c2,c3,x,y,z[,rx,ry,rz][,distance],status (metres, radians). In a
batch, each row starts from the previous row's solution unless it has near_x..near_z.
Readings that put a cart outside its track's `range` fail (exit 1, or the row's status).
x,y,z is the TCP (the reflector's centre), or, where the 6-link geometry has a `tool` offset,
the tool point t + R tool.";

/// Flags that choose the model.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// Kinematic model.
    #[arg(long, value_parser = super::parse::family(), default_value = "links")]
    pub model: Family,
    /// Geometry file (JSON; `-`: standard input); default: the built-in geometry of the model.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Angle reading of the thesis model (default radians; only with --model thesis).
    #[arg(long, value_parser = super::parse::angles())]
    pub angles: Option<AngleReading>,
}

/// Flags of `tau ik`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct IkArgs {
    /// TCP position X Y Z (the tool point where the geometry has a `tool`), metres (see
    /// --units).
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
    /// Unit of length of X Y Z and the --input file (outputs are metres).
    #[arg(long, value_parser = super::parse::unit(), default_value = "m")]
    pub units: LengthUnit,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Flags of `tau fk`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct FkArgs {
    /// Encoder readings Q1 Q2 Q3, metres (see --units).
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
    /// Unit of length of Q1 Q2 Q3, --near and the --input file (outputs are metres).
    #[arg(long, value_parser = super::parse::unit(), default_value = "m")]
    pub units: LengthUnit,
    #[command(flatten)]
    pub model: ModelArgs,
}
