//! Flags of `tau compensate`.

use super::parse::{positive, triple};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use tau_data::LengthUnit;

pub(super) const COMPENSATE_EXAMPLES: &str = "\
Examples:
  tau compensate --geometry calibrated.json --program part.nc --output part-compensated.nc
  tau compensate --geometry calibrated.json --nominal controller.json --program targets.csv \\
      --units mm --output targets-compensated.csv
  tau compensate --geometry calibrated.json --program part.nc --cart-targets --output part-q.nc
  tau compensate --geometry calibrated.json --table --max-interpolation-um 1 --output table.csv
  tau compensate --geometry calibrated.json --table --spacing-mm 50 --min 1.0,0.0,0.8 \\
      --max 1.8,0.3,1.2 --output table.json
  tau compensate --geometry calibrated.json --program part.nc --output out.nc --verify true.json

Every target t becomes the command FK_nominal(IK_calibrated(t)) at the tool point (the TCP
where the geometry has no `tool`): what a controller that keeps the nominal kinematics
(--nominal, default the built-in nominal geometry with the calibrated geometry's tool) must
be given so that the machine, as calibrated, puts its tool point on t. With --cart-targets
the program gets the encoder readings q1..q3 of IK_calibrated(t) instead.

Programs: G-code (.nc, .gcode, .ngc, .tap) or CSV (.csv), or as --format says. G-code: G0/G1
targets in the program's unit (G21 mm, G20 inch; millimetres before either), everything else
kept byte for byte, the coordinates in their written precision (at least --decimals,
default 3: a micrometre in G21); arcs (G2/G3), incremental
mode (G91), G92 and other frame changes, subprograms and expressions are refused with the
line named. The targets are taken in the machine frame (the calibrated geometry's). CSV:
header x,y,z[,c1,c2,c3] and any other columns (kept), --units m (default) or mm, at least
6 decimals in metres, 3 in millimetres; rows without c1..c3 and G-code in configuration
1,1,1.

A target the calibrated machine cannot reach, or only with a cart outside its track's range,
is named with its line and nothing is written (exit 1); --skip-unreachable leaves such lines
as they were, writes the rest and lists them (exit 0). The whole program is read once for
its syntax and units before any target is compensated: a refused line or a target in the
wrong unit (exit 2) is found before the kinematics run.

--table writes a volumetric table (CSV or JSON by --output's extension, format
tau-volumetric/1, docs/formats.md): corrections dx,dy,dz = command - node at every node of a
grid over the box (--min/--max in --units, default the 6-link planning box x 0.9..1.9,
y -0.1..0.4, z 0.9..1.4 m moved by the tool offset), in --units (default m). --spacing-mm
sets the spacing; --max-interpolation-um chooses the coarsest one whose measured trilinear
interpolation error meets it (with --spacing-mm too, the given spacing is checked against it:
exit 1 and nothing written if it misses). The error is measured against the model at every
cell centre, face centre and edge midpoint, and printed: RMS and max, micrometres.

--verify TRUE.json (a study with a known true machine): the true tool-point error at the
program's targets given to the nominal controller as they are and compensated, RMS and max.";

/// The kind of a program file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ProgramFormat {
    /// G-code: G0/G1 moves with X Y Z words.
    Gcode,
    /// CSV of targets: `x,y,z[,c1,c2,c3]` and other columns.
    Csv,
}

/// Flags of `tau compensate`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CompensateArgs {
    /// The calibrated geometry (JSON, as `tau calibrate --output-geometry` writes it; `-`:
    /// standard input).
    #[arg(long, value_name = "FILE")]
    pub geometry: PathBuf,
    /// The controller's nominal geometry (JSON); default: the built-in nominal geometry with
    /// the calibrated geometry's tool.
    #[arg(long, value_name = "FILE")]
    pub nominal: Option<PathBuf>,
    /// The program to compensate: G-code or CSV of targets.
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "table",
        conflicts_with = "table"
    )]
    pub program: Option<PathBuf>,
    /// The compensated program, or the table with --table (never the input).
    #[arg(long, value_name = "FILE")]
    pub output: PathBuf,
    /// The program's format (default: by the extension of --program).
    #[arg(long, value_enum, conflicts_with = "table")]
    pub format: Option<ProgramFormat>,
    /// Unit of a CSV program (default m), of G-code before its first G20/G21 (mm only, the
    /// default), of a table's file and of --min/--max (default m).
    #[arg(long, value_parser = super::parse::unit())]
    pub units: Option<LengthUnit>,
    /// The fewest decimals a rewritten coordinate gets (default 3 in G-code and in a CSV
    /// program in millimetres, 6 in metres: a micrometre); one written with more keeps its
    /// own, and one whose value prints unchanged keeps its bytes.
    #[arg(long, value_name = "N", conflicts_with = "table",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(0..=12))]
    pub decimals: Option<usize>,
    /// Leave the lines of targets the calibrated machine cannot reach as they were, write the
    /// rest and list them (default: name the first and write nothing).
    #[arg(long, conflicts_with_all = ["table", "cart_targets"])]
    pub skip_unreachable: bool,
    /// Write the encoder readings q1..q3 of each target instead of compensated positions (in
    /// G-code on X Y Z, in CSV in columns q1,q2,q3 in place of x,y,z).
    #[arg(long, conflicts_with = "table")]
    pub cart_targets: bool,
    /// A known true machine (JSON): print the true tool-point error at the program's targets
    /// before and after compensation.
    #[arg(long, value_name = "TRUE.json", conflicts_with = "table")]
    pub verify: Option<PathBuf>,
    /// Write a volumetric compensation table instead of compensating a program.
    #[arg(long)]
    pub table: bool,
    /// The table's spacing, millimetres (every axis at most this, the box divided evenly).
    #[arg(long, value_name = "S", value_parser = positive)]
    pub spacing_mm: Option<f64>,
    /// The largest interpolation error of the table, micrometres: chooses the coarsest spacing
    /// that meets it (or checks --spacing-mm against it).
    #[arg(long, value_name = "E", value_parser = positive)]
    pub max_interpolation_um: Option<f64>,
    /// Lower corner of the table's box, in --units (default m).
    #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
    pub min: Option<[f64; 3]>,
    /// Upper corner of the table's box, in --units (default m).
    #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
    pub max: Option<[f64; 3]>,
}
