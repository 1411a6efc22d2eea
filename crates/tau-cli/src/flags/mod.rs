//! The command line's flags: what was typed, as clap parses it. Nothing here knows the
//! commands; [`crate::values`] turns these into the libraries' values.

mod calibration;
mod compensate;
mod kinematics;
mod parse;
mod planning;
mod session;

pub use calibration::{CalibrateArgs, DemoArgs, ReportArgs, SimulateArgs, ValidateArgs};
pub use compensate::{CompensateArgs, ProgramFormat};
pub use kinematics::{FkArgs, IkArgs};
pub use planning::{ObservabilityArgs, PathArgs, PathKind, PlanArgs};
pub use session::{MeasurementsArgs, MeasurementsCommand, MergeArgs};

use clap::{Parser, Subcommand, ValueEnum};

const EXAMPLES: &str = "\
Examples:
  tau ik 1.4 0.3 1.125 --model thesis --angles thesis-degrees
  tau ik 1.4 0.2 1.1                           (6-link model, built-in nominal geometry)
  tau ik --input poses.csv --output q.csv
  tau fk 0.1852 0.5270 0.5062 --model thesis --near 1.4,0.3,1.1

Any input FILE may be `-`, standard input (one input per command). No output replaces an
input: an output that is one of the command's inputs (however its path is spelt, through a
link too) is refused and nothing is written. Outputs are written whole or not at all; a new
one gets the permissions the umask gives, a replaced one keeps its own.

Lengths are metres unless a file's unit is declared: `--units mm` for the position file of a
command (and what is typed), `--tracker-units` / `--encoder-units` for the two files of
`tau measurements merge`; without the flag, a measurements file, tracker export or controller
log that states its unit (`// units: mm`, `X [mm]`) is read in it. Outputs are metres.

Exit codes: 0 success, 1 the job could not be done (e.g. a pose is out of reach),
2 unusable input or flags.";

/// Gantry-Tau kinematics and calibration.
#[derive(Debug, Parser)]
#[command(name = "tau", version, about, after_help = EXAMPLES)]
pub struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Inverse kinematics: cart positions q1..q3 for TCP positions.
    #[command(after_help = kinematics::IK_EXAMPLES)]
    Ik(IkArgs),
    /// Forward kinematics: TCP positions for cart positions q1..q3.
    #[command(after_help = kinematics::FK_EXAMPLES)]
    Fk(FkArgs),
    /// Simulated measurements of a machine at given poses, with tracker and encoder noise.
    #[command(after_help = calibration::SIMULATE_EXAMPLES)]
    Simulate(SimulateArgs),
    /// Identify the geometry from measurements.
    #[command(after_help = calibration::CALIBRATE_EXAMPLES)]
    Calibrate(CalibrateArgs),
    /// TCP position errors of a geometry on a measurement set.
    #[command(after_help = calibration::VALIDATE_EXAMPLES)]
    Validate(ValidateArgs),
    /// Draw a calibration result as an HTML report with SVG plots.
    #[command(after_help = calibration::REPORT_EXAMPLES)]
    Report(ReportArgs),
    /// The whole job on built-in defaults: measure a perturbed machine, calibrate, validate,
    /// report.
    #[command(after_help = calibration::DEMO_EXAMPLES)]
    Demo(DemoArgs),
    /// Write a path of poses (CSV x,y,z,c1,c2,c3).
    #[command(after_help = planning::PATH_EXAMPLES)]
    Path(PathArgs),
    /// Choose measurement poses that make the error model's parameters observable (D-optimal).
    #[command(after_help = planning::PLAN_EXAMPLES)]
    Plan(PlanArgs),
    /// Observability of a pose set for an error model: singular values, O1..O4.
    #[command(after_help = planning::OBSERVABILITY_EXAMPLES)]
    Observability(ObservabilityArgs),
    /// Measurement files: join a tracker export and a controller log into one.
    Measurements(MeasurementsArgs),
    /// Put a calibration on a controller that keeps its nominal kinematics: a compensated
    /// program (G-code or CSV), cart targets, or a volumetric compensation table.
    #[command(after_help = compensate::COMPENSATE_EXAMPLES)]
    Compensate(CompensateArgs),
}

/// Output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Plain numbers (single pose) or CSV (files).
    Text,
    /// CSV with a header.
    Csv,
    /// JSON.
    Json,
}

/// Output format of a command that prints a summary or a report of figures: there is no CSV
/// of these, so `csv` is not offered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SummaryFormat {
    /// Human-readable text.
    Text,
    /// JSON.
    Json,
}
