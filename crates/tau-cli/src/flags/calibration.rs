//! Flags of `tau simulate`, `tau calibrate`, `tau validate`, `tau report` and `tau demo`.

use super::SummaryFormat;
use super::parse::{
    ErrorModelName, demo_poses, demo_validation_poses, outliers, positive, prior, residual,
    restarts, sigma_um, solver,
};
use clap::Args;
use std::path::PathBuf;
use tau_data::{ColumnMap, LengthUnit};
use tau_error::{ErrorModelKind, OutlierAction, PriorKind, ResidualKind, SolverKind, TrackerMpe};
use tau_kin::AngleReading;
use tau_pipeline::FrameMode;

pub(super) const DEMO_EXAMPLES: &str = "\
Examples:
  tau demo
  tau demo --out demo-run --seed 7 --force

Writes into DIR: true-geometry.json, poses.csv; each measurement set as a tracker session
writes it, a tracker export and a controller log in millimetres (tracker-export.csv,
controller-log.csv; validation-tracker-export.csv, validation-controller-log.csv), merged by
id as `tau measurements merge` does into measurements.csv and validation.csv (metres, with the
ids), from which it calibrates; result-link6.json, result-full.json, calibrated-link6.json,
calibrated-full.json and report/report.html (the full model's report); and what deploys the full
model's calibration on a controller that keeps the nominal kinematics: sample.nc (a short
G-code program), sample-compensated.nc (it compensated, as `tau compensate` writes it) and
table-full.csv (a volumetric compensation table, 25 mm spacing, millimetres).";

/// Flags of `tau demo`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct DemoArgs {
    /// Folder for the demo's files and report (created if missing).
    #[arg(long, value_name = "DIR", default_value = "tau-demo")]
    pub out: PathBuf,
    /// Seed of the machine's errors, the poses and the noise.
    #[arg(long, default_value_t = 2026)]
    pub seed: u64,
    /// Number of calibration poses (10 to 1,000,000).
    #[arg(long, default_value_t = 60, value_parser = demo_poses)]
    pub poses: usize,
    /// Number of validation poses (1 to 1,000,000).
    #[arg(long, default_value_t = 40, value_parser = demo_validation_poses)]
    pub validation_poses: usize,
    /// Tracker noise, standard deviation per axis, micrometres.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, default_value_t = 10.0, value_parser = sigma_um)]
    pub tracker_sigma_um: f64,
    /// Encoder noise, standard deviation, micrometres.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, default_value_t = 1.0, value_parser = sigma_um)]
    pub encoder_sigma_um: f64,
    /// The accuracy the machine must reach: RMS of the validated TCP error, micrometres; the
    /// report says whether it meets it (from the 95 % interval of the RMS). Default 50 um, which
    /// the report names as a default.
    /// Limits: above 0, at most 1e6 um.
    #[arg(long, value_parser = super::parse::tolerance_um)]
    pub tolerance_um: Option<f64>,
    /// Replace files in DIR the demo writes (without it, a run that would replace any is
    /// refused).
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print the summary as text or as JSON.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    pub format: SummaryFormat,
}

pub(super) const SIMULATE_EXAMPLES: &str = "\
Examples:
  tau simulate --geometry true.json --poses poses.csv --output m.csv
  tau simulate --poses poses.csv --tracker-sigma-um 10 --encoder-sigma-um 1 --seed 7 --output m.csv
  tau simulate --poses poses.csv --tracker-frame frame.json --output tracker.csv

Output CSV: x,y,z,q1,q2,q3,c1,c2,c3 (metres; q are encoder readings).";

pub(super) const CALIBRATE_EXAMPLES: &str = "\
Examples:
  tau calibrate --measurements m.csv
  tau calibrate --measurements m.csv --error-model full --validation v.csv --report out/
  tau calibrate --measurements tracker.csv --error-model full --output-frame frame.json
  tau calibrate --measurements m.csv --frame machine
  tau calibrate --measurements m.csv --solver hybrid --restarts 8 --seed 1 --output result.json \\
      --output-geometry calibrated.json

Bounds file (--bounds): CSV with header name,lower,upper (metres or radians), one row per
parameter; parameters not named get nominal +- --bound-half-width-mm.
Measurements outside a track's range on the nominal geometry are used and named on stderr
(and in result.json, `measurements_out_of_range`).";

pub(super) const VALIDATE_EXAMPLES: &str = "\
Examples:
  tau validate --geometry calibrated.json --measurements v.csv
  tau validate --measurements v.csv --format json
  tau validate --geometry calibrated.json --measurements v.csv --frame frame.json
  tau validate --geometry calibrated.json --measurements v.csv --register

Prints rms_um (sqrt of the mean of |e|^2, e the 3-D TCP error of a pose), max_um and the
per-axis figures, in micrometres, of all poses. A pose whose error exceeds
max(median + 5 robust sigmas (1.4826 x MAD), 100 um) is an outlier: named on stderr, listed in
the JSON's `outliers` ([] when none), and the figures without the outliers follow
(`without_outliers`). Measurements outside a track's range are named on stderr. With
--register the frame takes 6 degrees of freedom from the 3M residuals: rms_dof_um =
sqrt(3 sum |e|^2 / (3M - 6)) is printed beside rms_um.

A geometry written by `tau calibrate --output-geometry` carries the covariance of its
estimated parameters; validate then also prints the predicted RMS beside the measured one
(JSON: predicted_rms_um beside rms_um), with its estimation part (the calibration's
uncertainty) and its noise part (the validation shots' tracker and encoder noise: from
--tracker-sigma-um / --encoder-sigma-um, else the noise the calibration was weighted with; no
noise part is predicted when neither is known). With --frame or --register the frame takes up
the machine's rigid placement, so the estimation part is what no rigid motion of the shots
explains.";

pub(super) const REPORT_EXAMPLES: &str = "\
Examples:
  tau report result.json --out report/
  tau report --compare before.json after.json --out comparison/

Writes report/report.html (self-contained, opens from disk, no script) and one SVG per figure:
first the verdict with its badge and rule, the validated accuracy before and after against the
prediction and the noise floor, and the validation errors per pose; then the predicted error
over the workspace, the trust section, the advice (rules in docs/report.md) and an appendix.
--compare writes DIR/compare.html: the parameters both estimate, their change, the combined
standard deviation and the changes above 3 sigma (also printed), and each calibration's
accuracy on the other's validation set.";

/// Flags of `tau simulate`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct SimulateArgs {
    /// The true machine's geometry (JSON; `-`: standard input); default: the built-in nominal
    /// 6-link geometry.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Angle reading of a thesis geometry (default radians; refused for a 6-link geometry).
    #[arg(long, value_parser = super::parse::angles())]
    pub angles: Option<AngleReading>,
    /// Poses CSV (header `x,y,z[,c1,c2,c3]`; `-`: standard input).
    #[arg(long, value_name = "FILE")]
    pub poses: PathBuf,
    /// Unit of length of the --poses file (outputs are metres).
    #[arg(long, value_parser = super::parse::unit(), default_value = "m")]
    pub units: LengthUnit,
    /// Tracker noise, standard deviation per axis, micrometres.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, default_value_t = 10.0, value_parser = sigma_um)]
    pub tracker_sigma_um: f64,
    /// Tracker noise from a data sheet instead, `A um + B um/m` (sigma = MPE / 2 per axis at
    /// the distance from the tracker, which stands at the origin of --tracker-frame).
    #[arg(long, conflicts_with = "tracker_sigma_um", requires = "tracker_frame")]
    pub tracker_mpe: Option<TrackerMpe>,
    /// Encoder noise, standard deviation, micrometres.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, default_value_t = 1.0, value_parser = sigma_um)]
    pub encoder_sigma_um: f64,
    /// Encoder resolution the readings are rounded to, micrometres (0: none).
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, default_value_t = 0.0, value_parser = sigma_um)]
    pub encoder_resolution_um: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the measured TCPs in this tracker frame (a frame file, machine = R tracker + t):
    /// tracker = R^T (machine - t); the readings stay as they are.
    #[arg(long, value_name = "FILE")]
    pub tracker_frame: Option<PathBuf>,
    /// Write the measurements to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Flags of `tau calibrate`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CalibrateArgs {
    /// Measurements CSV (header `x,y,z,q1,q2,q3,c1,c2,c3[,id][,weight]`; `-`: standard input).
    #[arg(long, value_name = "FILE")]
    pub measurements: PathBuf,
    /// Unit of length of the --measurements and --validation files (positions and encoder
    /// readings) (outputs are metres); default: the unit a file states (a `// units: mm`
    /// comment, `X [mm]` columns), else m. A file that states another unit is refused.
    #[arg(long, value_parser = super::parse::unit())]
    pub units: Option<LengthUnit>,
    /// Column map of the --measurements and --validation files, `COLUMN=HEADER,...`
    /// (e.g. `id="Point Name",x=X,q1=Axis1`): the header column each of tau's columns is read
    /// from, before names and aliases.
    #[arg(long, value_name = "MAP", value_parser = super::parse::column_map)]
    pub columns: Option<ColumnMap>,
    /// Refuse columns tau does not read, instead of passing them over with a note.
    #[arg(long)]
    pub strict: bool,
    /// Nominal geometry (JSON; `-`: standard input); default: the built-in nominal 6-link
    /// geometry.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Angle reading of a thesis geometry (default radians; refused for a 6-link geometry).
    #[arg(long, value_parser = super::parse::angles())]
    pub angles: Option<AngleReading>,
    /// Error model (default: link6, or thesis3 for a thesis geometry).
    #[arg(long, value_parser = ErrorModelName)]
    pub error_model: Option<ErrorModelKind>,
    /// The measured TCPs' frame: `auto` (the default for 6-link models: a tracker's frame,
    /// its 6 parameters estimated with the geometry from a closed-form registration, then
    /// held at the identity, as `machine`, when the data cannot tell it from the identity:
    /// Wald statistic below twice its free parameters), `estimate` (always estimated) or
    /// `machine` (already in the machine frame; the default, and the only choice, for
    /// thesis3).
    #[arg(long, value_parser = super::parse::frame())]
    pub frame: Option<FrameMode>,
    /// Write the estimated frame (rotation, translation, covariance of its 6 parameters) to
    /// FILE, for `tau validate --frame`; needs the frame estimated or given by reference
    /// points.
    #[arg(long, value_name = "FILE")]
    pub output_frame: Option<PathBuf>,
    /// Reference points: CSV `id,x,y,z`, the nests' positions in the machine frame (in
    /// --units). With --reference-shots the tracker frame is computed from the nests and the
    /// calibration runs in the machine frame they define (not with --frame auto or estimate).
    #[arg(long, value_name = "FILE", requires = "reference_shots")]
    pub reference_points: Option<PathBuf>,
    /// Reference shots: CSV `id,x,y,z`, the tracker's shots of the reference points in this
    /// session's tracker frame (in --units).
    #[arg(long, value_name = "FILE", requires = "reference_points")]
    pub reference_shots: Option<PathBuf>,
    /// Noise of a reference shot, standard deviation per axis, micrometres (default 10): the
    /// frame's standard deviations scale with it, and a nest farther than 6 of it from where
    /// the other nests put it is left out.
    #[arg(long, value_parser = positive, requires = "reference_shots")]
    pub reference_sigma_um: Option<f64>,
    /// Solver.
    #[arg(long, default_value = "lm", value_parser = solver)]
    pub solver: SolverKind,
    /// Residuals: joint (measured q minus IK of the measured TCP) or cartesian.
    #[arg(long, default_value = "joint", value_parser = residual)]
    pub residual: ResidualKind,
    /// Independent runs: of the global solver (complex, hybrid); for lm, runs 2..N start from
    /// seeded uniform points of the bounds (1 to 10,000).
    #[arg(long, default_value_t = 1, value_parser = restarts)]
    pub restarts: usize,
    /// Master seed of the runs (default 0); not for lm with one run, which uses no seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Bounds file (CSV name,lower,upper; `-`: standard input) for complex and hybrid, and for
    /// the starts of lm's runs 2..N; not for lm with one run, which is unbounded.
    #[arg(long, value_name = "FILE")]
    pub bounds: Option<PathBuf>,
    /// Half-width of the default bounds around nominal, millimetres (milliradians) (default
    /// 20); as --bounds, not for lm with one run.
    #[arg(long, value_parser = positive)]
    pub bound_half_width_mm: Option<f64>,
    /// Weight the residuals by this tracker noise (micrometres); default: the tracker and
    /// encoder noise are estimated from the residuals (variance components). For complex,
    /// whose thesis fitness is unweighted, the noise sets the base set and the standard
    /// deviations.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, value_parser = sigma_um)]
    pub tracker_sigma_um: Option<f64>,
    /// Weight the residuals by the tracker's data-sheet error instead, `A um + B um/m`
    /// (`15um+6um/m`: the maximum permissible error at distance d from the tracker, which
    /// stands at the origin of its own frame; sigma = MPE / 2 per axis); not with
    /// --tracker-sigma-um or --frame machine.
    #[arg(long)]
    pub tracker_mpe: Option<TrackerMpe>,
    /// Encoder noise for the weighting, micrometres (default 0); only with --tracker-sigma-um
    /// or --tracker-mpe (give --tracker-sigma-um 0 for encoder noise alone).
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, value_parser = sigma_um)]
    pub encoder_sigma_um: Option<f64>,
    /// Gross measurements (a test on each pose's whitened residual, one removed at a time and
    /// re-fitted): off, flag (report, keep in the fit) or remove (report, leave out of the
    /// fit). Default: remove; flag with complex, which refuses remove.
    #[arg(long, value_parser = outliers)]
    pub outliers: Option<OutlierAction>,
    /// The prior on the machine's parameters, per class (lengths, base and platform joints,
    /// track origins, track directions, encoder offsets; the tracker frame has none):
    /// documented (each class at its documented tolerance, 2 mm lengths, 1 mm, 1 mrad),
    /// estimated (each class's scale from the data, at most the documented one) or off
    /// (least squares on the base set identifiable by rank). Default: estimated; off with
    /// complex, which refuses the others.
    #[arg(long, value_parser = prior)]
    pub prior: Option<PriorKind>,
    /// A separate measurement set to validate the result on (`-`: standard input).
    #[arg(long, value_name = "FILE")]
    pub validation: Option<PathBuf>,
    /// Write the result as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write the calibrated geometry (6-link format, encoder offsets included) to FILE.
    #[arg(long, value_name = "FILE")]
    pub output_geometry: Option<PathBuf>,
    /// Write an HTML report with SVG plots into folder DIR.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// The accuracy the machine must reach: RMS of the validated TCP error, micrometres; the
    /// report says whether it meets it (from the 95 % interval of the RMS). Default 50 um, which
    /// the report names as a default.
    /// Limits: above 0, at most 1e6 um.
    #[arg(long, value_parser = super::parse::tolerance_um)]
    pub tolerance_um: Option<f64>,
    /// Replace files in the --report folder the report writes (without it, a run that would
    /// replace any is refused).
    #[arg(long, requires = "report")]
    pub force: bool,
    /// Print the summary as text or the whole result as JSON.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    pub format: SummaryFormat,
    /// No progress spinner.
    #[arg(long)]
    pub quiet: bool,
}

/// Flags of `tau validate`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct ValidateArgs {
    /// Geometry to validate (JSON; `-`: standard input); default: the built-in nominal 6-link
    /// geometry.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Angle reading of a thesis geometry (default radians; refused for a 6-link geometry).
    #[arg(long, value_parser = super::parse::angles())]
    pub angles: Option<AngleReading>,
    /// Measurements CSV (`-`: standard input).
    #[arg(long, value_name = "FILE")]
    pub measurements: PathBuf,
    /// Tracker noise of the validation shots for the predicted RMS, standard deviation per
    /// axis, micrometres (default: the noise the calibration was weighted with, as the
    /// geometry's covariance records it); only for a geometry with a covariance.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, value_parser = sigma_um)]
    pub tracker_sigma_um: Option<f64>,
    /// Encoder noise of the validation shots, micrometres (default 0); only with
    /// --tracker-sigma-um.
    /// Limits: 0, or 1e-6 to 1e6 um.
    #[arg(long, value_parser = sigma_um)]
    pub encoder_sigma_um: Option<f64>,
    /// The measurements are in the tracker frame of this frame file (`tau calibrate
    /// --output-frame`: the same tracker set-up); they are mapped into the machine frame.
    #[arg(long, value_name = "FILE", conflicts_with = "register")]
    pub frame: Option<PathBuf>,
    /// Reference points: CSV `id,x,y,z`, nests in the machine frame (in --units); with
    /// --reference-shots the measurements are mapped into the machine frame by the frame the
    /// nests give (this set-up's tracker frame).
    #[arg(long, value_name = "FILE", requires = "reference_shots", conflicts_with_all = ["frame", "register"])]
    pub reference_points: Option<PathBuf>,
    /// Reference shots: CSV `id,x,y,z`, this set-up's tracker shots of the reference points
    /// (in --units).
    #[arg(long, value_name = "FILE", requires = "reference_points")]
    pub reference_shots: Option<PathBuf>,
    /// Noise of a reference shot, standard deviation per axis, micrometres (default 10).
    #[arg(long, value_parser = positive, requires = "reference_shots")]
    pub reference_sigma_um: Option<f64>,
    /// The measurements are in an unknown tracker frame (the tracker was moved): fit the
    /// frame's 6 parameters to them with the geometry fixed and report it.
    #[arg(long)]
    pub register: bool,
    /// Unit of length of the --measurements file (positions and encoder readings) (outputs
    /// are metres); default: the unit the file states (a `// units: mm` comment, `X [mm]`
    /// columns), else m. A file that states another unit is refused.
    #[arg(long, value_parser = super::parse::unit())]
    pub units: Option<LengthUnit>,
    /// Column map of the --measurements file, `COLUMN=HEADER,...` (e.g.
    /// `id="Point Name",x=X`): the header column each of tau's columns is read from.
    #[arg(long, value_name = "MAP", value_parser = super::parse::column_map)]
    pub columns: Option<ColumnMap>,
    /// Refuse columns tau does not read, instead of passing them over with a note.
    #[arg(long)]
    pub strict: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    pub format: SummaryFormat,
    /// Write the figures to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Flags of `tau report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A result file written by `tau calibrate --output` (`-`: standard input).
    #[arg(required_unless_present = "compare", conflicts_with = "compare")]
    pub result: Option<PathBuf>,
    /// Compare two result files of one machine instead (writes DIR/compare.html): parameter
    /// changes with their significance, each on the other's validation set.
    #[arg(long, num_args = 2, value_names = ["A", "B"])]
    pub compare: Option<Vec<PathBuf>>,
    /// Folder to write the report into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The accuracy the machine must reach: RMS of the validated TCP error, micrometres
    /// (default: the one the calibration was given, else 50 um, which the report names as a
    /// default); not with --compare.
    /// Limits: above 0, at most 1e6 um.
    #[arg(long, value_parser = super::parse::tolerance_um, conflicts_with = "compare")]
    pub tolerance_um: Option<f64>,
    /// Replace files in the --out folder the report writes (without it, a run that would
    /// replace any is refused).
    #[arg(long)]
    pub force: bool,
}
