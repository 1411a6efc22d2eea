//! Flags of `tau measurements`: the files of a tracker session.

use clap::{Args, Subcommand};
use std::path::PathBuf;
use tau_data::{ColumnMap, LengthUnit, TrackerFormat};

pub(super) const MERGE_EXAMPLES: &str = "\
Examples:
  tau measurements merge --tracker T.csv --encoders E.csv --tracker-units mm --output M.csv
  tau measurements merge --tracker points.txt --encoders log.csv --id-pattern '(\\d+)$'
  tau measurements merge --tracker T.csv --encoders E.tsv \\
      --tracker-columns 'id=Point Name,x=East,y=North,z=Up'

The tracker export has header id,x,y,z (x,y,z the reflector's centre), or is the metrology
software's ASCII point export (`Collection::Group::Target x y z [uncertainty] [...]`, `//`
comments naming the units; recognised by its form, or --tracker-format sa-ascii). The
controller log has header id,q1,q2,q3[,c1,c2,c3] (encoder readings). Headers are read in any
case with the common aliases (Point Name, Point ID, Name; Axis1, Cart1, Joint1, rax_1, ...),
`//` and `#` comment lines are skipped (`// units: mm` declares the unit), tabs may separate
fields, and columns tau does not read (time, temperature, ...) are passed over with a note
(--strict refuses them). Rows are joined by id, in any order; ids that differ by a group
prefix (CAL::P002) or zero padding (P2, P002) join when that joins every point one to one.
The output is a measurements file (metres) in the controller log's order with the id column.
An id in one file only, an id on two rows, an empty id and an unparsable field are errors
naming the file, line and value (exit 2); nothing is written then.";

/// Flags of `tau measurements`.
#[derive(Debug, Args)]
pub struct MeasurementsArgs {
    #[command(subcommand)]
    pub(crate) command: MeasurementsCommand,
}

/// What `tau measurements` does.
#[derive(Debug, Subcommand)]
pub enum MeasurementsCommand {
    /// Join a tracker export and a controller log by point id into one measurements file.
    #[command(after_help = MERGE_EXAMPLES)]
    Merge(MergeArgs),
}

/// Flags of `tau measurements merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Tracker export CSV (header `id,x,y,z[,...]`; `-`: standard input).
    #[arg(long, value_name = "FILE")]
    pub tracker: PathBuf,
    /// Controller log CSV (header `id,q1,q2,q3[,c1,c2,c3]`; `-`: standard input).
    #[arg(long, value_name = "FILE")]
    pub encoders: PathBuf,
    /// Unit of length of the tracker export; default: the unit the file states (`// units:
    /// mm`, `// Units: Millimeters`, `X [mm]` columns), else m. A file that states another unit
    /// is refused.
    #[arg(long, value_parser = super::parse::unit())]
    pub tracker_units: Option<LengthUnit>,
    /// Unit of length of the controller log's encoder readings; default: the unit the file
    /// states, else m.
    #[arg(long, value_parser = super::parse::unit())]
    pub encoder_units: Option<LengthUnit>,
    /// The tracker export's form: csv, or sa-ascii (the metrology software's ASCII point
    /// export); default: recognised by the file's form (a first line of a name and three
    /// numbers is a point export).
    #[arg(long, value_parser = super::parse::tracker_format())]
    pub tracker_format: Option<TrackerFormat>,
    /// Pass over a point export's uncertainties: every point weighs 1 (by default each
    /// point's weight is 1/sigma^2 scaled to a mean of 1).
    #[arg(long)]
    pub ignore_uncertainty: bool,
    /// Column map of the tracker export, `COLUMN=HEADER,...` (e.g.
    /// `id="Point Name",x=X,y=Y,z=Z`).
    #[arg(long, value_name = "MAP", value_parser = super::parse::column_map)]
    pub tracker_columns: Option<ColumnMap>,
    /// Column map of the controller log, `COLUMN=HEADER,...` (e.g. `id=Point,q1=Axis1`).
    #[arg(long, value_name = "MAP", value_parser = super::parse::column_map)]
    pub encoder_columns: Option<ColumnMap>,
    /// Refuse columns tau does not read in either file, instead of passing them over with a
    /// note.
    #[arg(long)]
    pub strict: bool,
    /// The point id as a regular expression: the text of capture group 1 (the whole match
    /// without a group) of each file's ids is the key rows are joined by (e.g. `(\d+)$`); an
    /// id it does not match is refused.
    #[arg(long, value_name = "REGEX")]
    pub id_pattern: Option<String>,
    /// Geometry (JSON; `-`: standard input) the units are checked against; default: the
    /// built-in nominal 6-link geometry.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Write the measurements (metres) to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}
