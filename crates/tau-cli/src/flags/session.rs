//! Flags of `tau measurements`: the files of a tracker session.

use clap::{Args, Subcommand};
use std::path::PathBuf;
use tau_data::LengthUnit;

pub(super) const MERGE_EXAMPLES: &str = "\
Examples:
  tau measurements merge --tracker T.csv --encoders E.csv --tracker-units mm --output M.csv

The tracker export has header id,x,y,z and may have further columns (time, temperature, ...),
which are ignored; x,y,z is the reflector's centre. The controller log has header
id,q1,q2,q3[,c1,c2,c3] (encoder readings). Rows are joined by id, in any order; the output is
a measurements file (metres) in the controller log's order with the id column. An id in one
file only, an id on two rows, an empty id and an unparsable field are errors naming the file,
line and value (exit 2); nothing is written then.";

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
    /// Unit of length of the tracker export.
    #[arg(long, value_parser = super::parse::unit(), default_value = "m")]
    pub tracker_units: LengthUnit,
    /// Unit of length of the controller log's encoder readings.
    #[arg(long, value_parser = super::parse::unit(), default_value = "m")]
    pub encoder_units: LengthUnit,
    /// Geometry (JSON; `-`: standard input) the units are checked against; default: the
    /// built-in nominal 6-link geometry.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Write the measurements (metres) to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}
