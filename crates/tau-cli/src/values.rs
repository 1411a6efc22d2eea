//! Flags become values once: the machine, the error model, the identification options, the
//! measurements and the settings each command runs with, read and checked here. The commands
//! take these values and see no flag. [`files`] lists what each command reads and writes, so
//! that one check keeps every output off every input before anything is read.

mod kinematics;
mod planning;

pub use kinematics::{FkJob, FkRow, IkInput, IkJob};
pub use planning::{ObservabilityJob, PathJob, PathSpec, PlanJob};

use crate::flags::{
    CalibrateArgs, Command, CompensateArgs, DemoArgs, MeasurementsCommand, MergeArgs, PathKind,
    ProgramFormat, ReportArgs, SimulateArgs, SummaryFormat, ValidateArgs,
};
use crate::output::demo_files;
use crate::output::report::{compare_files, list_files, report_files};
use crate::output::{JobFailed, by_fault};
use anyhow::Context;
use std::path::{Path, PathBuf};
use tau_compensate::{CsvOptions, GcodeOptions, LengthUnit as ProgramUnit, OnUnreachable};
use tau_data::{
    ColumnMap, DEFAULT_NEST_SIGMA_UM, Declared, Dialect, Frame, IdRule, LengthUnit, Measurement,
    MergeOptions, NestFrame, PoseRows, TrackerForm, UnitFlag, check_measurement_units,
    check_pose_units, input_name, is_stdin, read_frame, read_input_text, read_measurements_as,
    read_pose_rows_in, read_reference_points_in, register_nests, sha256_hex,
};
use tau_error::{ErrorModel, ErrorModelKind, IdentifyOptions, Noise};
use tau_kin::{AngleReading, Family, Machine, ThesisModel};
use tau_pipeline::fault::{self, Fault};
use tau_pipeline::{
    CalibrateSettings, FrameMode, FramedModel, MachineMap, ResultFile, Source, Sources,
    Verification, default_error_model, default_nominal, default_table_box,
};
use tau_plan::Placement;
use tau_plan::{GeometryFile, ParameterCovariance, parse_geometry};

/// Reads a geometry file (either format) or the built-in 6-link nominal geometry. `--angles`
/// is refused unless the geometry is a thesis geometry, the only one it applies to.
pub fn machine(path: Option<&Path>, angles: Option<AngleReading>) -> anyhow::Result<Machine> {
    Ok(geometry(path, angles)?.machine)
}

/// Reads a geometry file (either format) with the covariance a calibrated geometry carries,
/// or the built-in 6-link nominal geometry (no covariance); `--angles` as [`machine`].
pub fn geometry(path: Option<&Path>, angles: Option<AngleReading>) -> anyhow::Result<GeometryFile> {
    let reading = angles.unwrap_or(AngleReading::Radians);
    let file = match path {
        None => GeometryFile {
            machine: Machine::links_nominal(),
            covariance: None,
        },
        Some(p) => {
            let text = read_input_text(p)?;
            parse_geometry(&text, reading)
                .with_context(|| format!("{}: unusable geometry", input_name(p)))?
        }
    };
    let machine = &file.machine;
    if angles.is_some() && !matches!(machine, Machine::Thesis(_)) {
        let what = path_or(path, "the built-in nominal geometry");
        anyhow::bail!("--angles applies to a thesis geometry only; {what} is a 6-link geometry");
    }
    Ok(file)
}

/// The machine of `tau ik` and `tau fk`: the family `--model` names (default links), from
/// `--geometry` (either format, read as [`geometry`] reads it, refused if it is of the other
/// family) or the family's built-in geometry; `--angles` only with `--model thesis`.
pub fn model_machine(
    family: Family,
    path: Option<&Path>,
    angles: Option<AngleReading>,
) -> anyhow::Result<Machine> {
    if angles.is_some() && family != Family::Thesis {
        anyhow::bail!("--angles applies to the thesis model only; add --model thesis");
    }
    let machine = match (family, path) {
        (Family::Thesis, None) => {
            Machine::Thesis(ThesisModel::thesis(angles.unwrap_or(AngleReading::Radians)))
        }
        (Family::Links, None) => Machine::links_nominal(),
        (_, Some(_)) => geometry(path, angles)?.machine,
    };
    if machine.family() != family {
        let what = path_or(path, "the built-in geometry");
        let other = match machine.family() {
            Family::Thesis => "a thesis",
            Family::Links => "a 6-link",
        };
        anyhow::bail!(
            "{what} is {other} geometry; --model {family} needs a {family} geometry (add \
             --model {})",
            machine.family()
        );
    }
    Ok(machine)
}

/// The error model `kind`, or the machine's default, on `machine`.
pub fn error_model(kind: Option<ErrorModelKind>, machine: &Machine) -> anyhow::Result<ErrorModel> {
    let kind = kind.unwrap_or_else(|| default_error_model(machine));
    Ok(ErrorModel::new(kind, machine)?)
}

/// The unit `--units` declares for a command's position file (and what is typed).
pub fn declared(unit: LengthUnit) -> Declared {
    Declared::new(unit, "--units")
}

fn no_rows(path: &Path) -> anyhow::Error {
    anyhow::anyhow!("{}: 0 data rows, at least 1 needed", input_name(path))
}

/// How a command reads its measurement files: the unit flag, the column map and `--strict`.
pub struct MeasurementReading {
    /// The unit `--units` gives, if any.
    pub unit: UnitFlag,
    /// The column map and `--strict`.
    pub dialect: Dialect,
}

impl MeasurementReading {
    /// The reading of `--units`, `--columns` and `--strict`.
    pub fn new(units: Option<LengthUnit>, columns: Option<&ColumnMap>, strict: bool) -> Self {
        MeasurementReading {
            unit: UnitFlag::new(units, "--units"),
            dialect: Dialect {
                columns: columns.cloned().unwrap_or_default(),
                strict,
                flag: "--columns",
            },
        }
    }
}

/// Prints the notes of a reader on stderr, one a line.
pub fn print_notes(notes: &[String]) {
    for n in notes {
        eprintln!("note: {n}");
    }
}

/// Reads a measurement file that must have at least one row, in the unit `reading` gives
/// (the flag's, else the file's own, else metres), its header read as other software writes
/// it, checked for `machine` (a value the unit cannot explain is refused,
/// [`check_measurement_units`]); its notes go to stderr.
pub fn measurements(
    path: &Path,
    machine: &Machine,
    reading: &MeasurementReading,
) -> anyhow::Result<Vec<Measurement>> {
    let read = read_measurements_as(path, reading.unit, &reading.dialect)?;
    if read.rows.is_empty() {
        return Err(no_rows(path));
    }
    check_measurement_units(machine, &read.rows, &read.declared)?;
    print_notes(&read.notes);
    Ok(read.rows)
}

/// Reads a poses file that must have at least one row, in the declared unit, checked for
/// `machine` ([`check_pose_units`]), with the line of each pose.
pub fn poses(path: &Path, machine: &Machine, declared: &Declared) -> anyhow::Result<PoseRows> {
    let rows = read_pose_rows_in(path, declared.unit)?;
    if rows.poses.is_empty() {
        return Err(no_rows(path));
    }
    check_pose_units(machine, &rows, declared)?;
    Ok(rows)
}

/// The noise of the flags, micrometres on the command line, metres inside.
pub fn noise_from_um(tracker_sigma_um: f64, encoder_sigma_um: f64, resolution_um: f64) -> Noise {
    Noise::from_um(tracker_sigma_um, encoder_sigma_um, resolution_um)
}

/// A path for the inputs of a result (`<stdin>` for `-`), or `default`.
fn path_or(p: Option<&Path>, default: &str) -> String {
    p.map(input_name).unwrap_or_else(|| default.to_string())
}

/// `tau simulate`: the machine, the poses, the noise and where the measurements go.
pub struct SimulateJob {
    /// The true machine.
    pub truth: Machine,
    /// What the machine is, for the message (its file or the built-in geometry).
    pub truth_label: String,
    /// The poses to measure, with their lines.
    pub poses: PoseRows,
    /// The noise, metres.
    pub noise: Noise,
    /// The tracker's noise as given, for the message.
    pub tracker: String,
    /// The encoder sigma as given, micrometres, for the message.
    pub encoder_sigma_um: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// The tracker frame the measured TCPs are written in (machine = R tracker + t), if given.
    pub tracker_frame: Option<Frame>,
    /// The measurements file, or standard output.
    pub output: Option<PathBuf>,
}

impl SimulateJob {
    /// Reads the machine and the poses the flags name.
    pub fn new(a: &SimulateArgs) -> anyhow::Result<SimulateJob> {
        let truth = machine(a.geometry.as_deref(), a.angles)?;
        let poses = poses(&a.poses, &truth, &declared(a.units))?;
        let tracker_frame = match &a.tracker_frame {
            Some(p) => Some(read_frame(p)?.frame()),
            None => None,
        };
        let mut noise = noise_from_um(
            a.tracker_sigma_um,
            a.encoder_sigma_um,
            a.encoder_resolution_um,
        );
        let mut tracker = format!("tracker sigma {} um", a.tracker_sigma_um);
        if let (Some(mpe), Some(f)) = (&a.tracker_mpe, &tracker_frame) {
            // The tracker stands at its frame's origin: the frame's translation in the
            // machine frame, where the poses are simulated.
            noise.tracker = mpe.tracker_at(&f.translation);
            tracker = format!("tracker MPE {mpe}");
        }
        Ok(SimulateJob {
            truth,
            truth_label: path_or(a.geometry.as_deref(), "the built-in nominal geometry"),
            poses,
            noise,
            tracker,
            encoder_sigma_um: a.encoder_sigma_um,
            seed: a.seed,
            tracker_frame,
            output: a.output.clone(),
        })
    }
}

/// `tau calibrate`: the error model on its nominal machine, the options, the measurements and
/// the outputs.
pub struct CalibrateJob {
    /// The error model (it holds the nominal machine) with the frame of the measured TCPs
    /// (`--frame`).
    pub model: FramedModel,
    /// The identification's options.
    pub options: IdentifyOptions,
    /// The calibration measurements.
    pub measurements: Vec<Measurement>,
    /// The separate validation set, if given.
    pub validation: Option<Vec<Measurement>>,
    /// The inputs that repeat the run (for the result file): label and value.
    pub inputs: Vec<(String, String)>,
    /// Where the result JSON goes, if anywhere.
    pub output: Option<PathBuf>,
    /// Where the calibrated geometry goes, if anywhere.
    pub output_geometry: Option<PathBuf>,
    /// Where the estimated frame goes, if anywhere.
    pub output_frame: Option<PathBuf>,
    /// The report's folder, if a report is wanted.
    pub report: Option<PathBuf>,
    /// The tolerance the report holds the accuracy against, micrometres (`None`: default).
    pub tolerance_um: Option<f64>,
    /// Overwrite an existing report.
    pub force: bool,
    /// Summary as text or the result as JSON.
    pub format: SummaryFormat,
    /// No progress spinner.
    pub quiet: bool,
    /// The tracker frame given by reference nests, when given: the measurements and the
    /// validation set are already mapped into the machine frame by it.
    pub nests: Option<NestFrame>,
}

/// The tracker frame of `--reference-points` and `--reference-shots` (both in `unit`), with
/// the shots' noise `sigma_um` (default [`DEFAULT_NEST_SIGMA_UM`]); `None` without the flags.
pub fn nest_frame(
    points: Option<&Path>,
    shots: Option<&Path>,
    unit: LengthUnit,
    sigma_um: Option<f64>,
) -> anyhow::Result<Option<NestFrame>> {
    let (Some(points), Some(shots)) = (points, shots) else {
        return Ok(None);
    };
    let known = read_reference_points_in(points, unit)?;
    let shot = read_reference_points_in(shots, unit)?;
    let sigma = sigma_um.unwrap_or(DEFAULT_NEST_SIGMA_UM) * 1e-6;
    let nests = register_nests(&known, &shot, sigma)
        .map_err(|e| anyhow::anyhow!("{} and {}: {e}", input_name(points), input_name(shots)))?;
    Ok(Some(nests))
}

impl CalibrateJob {
    /// Reads the nominal machine, the bounds and the measurements the flags name.
    pub fn new(a: &CalibrateArgs) -> anyhow::Result<CalibrateJob> {
        // A flag is honoured or refused: the tolerance goes into the report or the result.
        if a.tolerance_um.is_some()
            && a.report.is_none()
            && a.output.is_none()
            && a.format != SummaryFormat::Json
        {
            anyhow::bail!(
                "--tolerance-um is what the report holds the validated accuracy against: give \
                 --report DIR, or --output FILE (or --format json) for tau report to read it"
            );
        }
        let settings = calibrate_settings(a);
        settings.check()?;
        let nominal = machine(a.geometry.as_deref(), a.angles)?;
        let model = settings.error_model(&nominal)?;
        let nests = nest_frame(
            a.reference_points.as_deref(),
            a.reference_shots.as_deref(),
            a.units.unwrap_or_default(),
            a.reference_sigma_um,
        )?;
        let frame = settings.frame_mode_for(&model, nests.is_some())?;
        let reading = MeasurementReading::new(a.units, a.columns.as_ref(), a.strict);
        let mut measurements = measurements(&a.measurements, model.nominal_kinematics(), &reading)?;
        let mut validation = match &a.validation {
            Some(p) => Some(self::measurements(p, model.nominal_kinematics(), &reading)?),
            None => None,
        };
        if let Some(n) = &nests {
            // The nests' frame maps this session's shots into the machine frame; the
            // validation set is taken in the same tracker frame.
            let f = n.frame();
            measurements = f.map_measurements(&measurements);
            validation = validation.map(|v| f.map_measurements(&v));
        }
        let framed = FramedModel::new(model, frame, &measurements).map_err(|e| {
            // A measurement's label names its file and line already: the file once.
            let name = input_name(&a.measurements);
            let text = e.to_string();
            let message = if text.starts_with(&format!("{name}:")) {
                text
            } else {
                format!("{name}: {text}")
            };
            match fault::frame_fault(&e) {
                Fault::Job => anyhow::Error::new(JobFailed(message)),
                Fault::Input => anyhow::anyhow!(message),
            }
        })?;
        let options = settings.identify_options(framed.model())?;
        let sources = Sources {
            measurements: Source::File(&a.measurements),
            geometry: a.geometry.as_deref().map(Source::File),
            validation: a.validation.as_deref().map(Source::File),
        };
        let mut inputs = settings.inputs(&sources, framed.model(), frame);
        if nests.is_some() {
            for (k, v) in inputs.iter_mut() {
                if k == "frame" {
                    *v = "machine (the tracker frame from reference points)".to_string();
                }
            }
            let files = [
                ("reference points", a.reference_points.as_deref()),
                ("reference shots", a.reference_shots.as_deref()),
            ];
            for (label, p) in files {
                inputs.push((label.to_string(), path_or(p, "")));
            }
            inputs.push((
                "reference sigma".to_string(),
                format!(
                    "{} µm",
                    a.reference_sigma_um.unwrap_or(DEFAULT_NEST_SIGMA_UM)
                ),
            ));
            inputs.extend(checksums(&files));
        }
        // The command as typed (the program named `tau`), so the report can say what made the
        // files it names.
        for (k, v) in inputs.iter_mut() {
            if k == "command" {
                *v = command_line();
            }
        }
        Ok(CalibrateJob {
            model: framed,
            options,
            measurements,
            validation,
            inputs,
            output: a.output.clone(),
            output_geometry: a.output_geometry.clone(),
            output_frame: a.output_frame.clone(),
            report: a.report.clone(),
            tolerance_um: a.tolerance_um,
            force: a.force,
            format: a.format,
            quiet: a.quiet,
            nests,
        })
    }
}

/// The settings of `tau calibrate` as its flags state them.
fn calibrate_settings(a: &CalibrateArgs) -> CalibrateSettings {
    CalibrateSettings {
        error_model: a.error_model,
        frame: a.frame,
        output_frame: a.output_frame.is_some(),
        solver: a.solver,
        residual: a.residual,
        restarts: a.restarts,
        seed: a.seed,
        bounds: a.bounds.clone(),
        bound_half_width_mm: a.bound_half_width_mm,
        tracker_sigma_um: a.tracker_sigma_um,
        tracker_mpe: a.tracker_mpe,
        encoder_sigma_um: a.encoder_sigma_um,
        outliers: a.outliers,
        prior: a.prior,
    }
}

/// The command line as typed, the program named `tau`, each argument that holds a space or
/// a quote in single quotes.
pub fn command_line() -> String {
    std::iter::once("tau".to_string())
        .chain(std::env::args().skip(1).map(|a| {
            if a.is_empty() || a.contains([' ', '\'', '"', '\t']) {
                format!("'{}'", a.replace('\'', "'\\''"))
            } else {
                a
            }
        }))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `LABEL sha256` and the SHA-256 of each file given (not standard input), for the inputs of
/// a result ([`tau_pipeline::checksums`]).
pub fn checksums(files: &[(&str, Option<&Path>)]) -> Vec<(String, String)> {
    tau_pipeline::checksums(files)
}

/// `tau validate`: the machine, the measurements and where the figures go.
pub struct ValidateJob {
    /// The machine to validate.
    pub machine: Machine,
    /// The covariance of its calibration, if the geometry file carries one: the TCP error
    /// is then predicted beside the measured one.
    pub covariance: Option<ParameterCovariance>,
    /// The geometry's name in messages: its file, or the built-in one.
    pub geometry: String,
    /// The noise of the validation shots for the prediction, the flags'; `None`: the one the
    /// calibration recorded ([`tau_plan::predict_calibrated_validation`]).
    pub noise: Option<Noise>,
    /// The measurements (in the machine frame, or in the tracker frame with `register`).
    pub measurements: Vec<Measurement>,
    /// Fit the frame to the measurements before validating (`--register`).
    pub register: bool,
    /// Where the measurements' frame comes from, for the prediction: the machine frame or the
    /// session's frame file (`--frame`); with `register`, the registration's, made when it is
    /// fitted.
    pub placement: Placement,
    /// Text or JSON.
    pub format: SummaryFormat,
    /// The figures' file, or standard output.
    pub output: Option<PathBuf>,
    /// The tracker frame given by reference nests, when given (the measurements are mapped
    /// by it).
    pub nests: Option<NestFrame>,
}

impl ValidateJob {
    /// Reads the machine and the measurements the flags name.
    pub fn new(a: &ValidateArgs) -> anyhow::Result<ValidateJob> {
        if a.encoder_sigma_um.is_some() && a.tracker_sigma_um.is_none() {
            anyhow::bail!(
                "--encoder-sigma-um needs --tracker-sigma-um: the validation shots' noise is \
                 given by both (give --tracker-sigma-um 0 for encoder noise alone)"
            );
        }
        let file = geometry(a.geometry.as_deref(), a.angles)?;
        if file.covariance.is_none()
            && let Some(flag) = [
                (a.tracker_sigma_um.is_some(), "--tracker-sigma-um"),
                (a.encoder_sigma_um.is_some(), "--encoder-sigma-um"),
            ]
            .iter()
            .find_map(|(given, flag)| given.then_some(*flag))
        {
            anyhow::bail!(
                "{flag} sets the noise of the predicted validation RMS, but {} carries no \
                 covariance to predict from (a geometry written by tau calibrate \
                 --output-geometry does)",
                path_or(a.geometry.as_deref(), "the built-in nominal geometry")
            );
        }
        let noise = a
            .tracker_sigma_um
            .map(|s| noise_from_um(s, a.encoder_sigma_um.unwrap_or(0.0), 0.0));
        let nests = nest_frame(
            a.reference_points.as_deref(),
            a.reference_shots.as_deref(),
            a.units.unwrap_or_default(),
            a.reference_sigma_um,
        )?;
        let frame = match (&a.frame, &nests) {
            (Some(p), _) => Some(validate_frame_file(p)?.frame()),
            (None, Some(n)) => Some(n.frame()),
            (None, None) => None,
        };
        let reading = MeasurementReading::new(a.units, a.columns.as_ref(), a.strict);
        let mut measurements = measurements(&a.measurements, &file.machine, &reading)?;
        if let Some(f) = frame {
            measurements = f.map_measurements(&measurements);
        }
        Ok(ValidateJob {
            machine: file.machine,
            covariance: file.covariance,
            geometry: path_or(a.geometry.as_deref(), "the built-in nominal geometry"),
            noise,
            measurements,
            register: a.register,
            placement: match frame {
                Some(f) => Placement::Frame {
                    tracker: f.translation,
                },
                None => Placement::Machine,
            },
            format: a.format,
            output: a.output.clone(),
            nests,
        })
    }
}

/// The frame file of `tau validate --frame`: a frame choice of `tau calibrate` (`machine`,
/// `auto`, `estimate`) that is not a file is refused with what `--frame` means here.
fn validate_frame_file(p: &Path) -> anyhow::Result<tau_data::FrameFile> {
    let name = p.to_string_lossy();
    if !p.exists() && FrameMode::ALL.iter().any(|m| m.as_str() == name) {
        anyhow::bail!(
            "--frame {name}: tau validate's --frame takes a frame file (machine = R tracker +              t, as tau calibrate --output-frame writes it), not a frame choice; shots already              in the machine frame need no --frame, shots of an unknown tracker set-up take              --register, and shots of a set-up with reference nests take --reference-points              and --reference-shots"
        );
    }
    Ok(read_frame(p)?)
}

/// What `tau report` draws: one result, or two compared.
pub enum ReportInput {
    /// One result: the file and its document (for the lists it carries that the result type
    /// does not read, such as the identification's outliers).
    One(Box<ResultFile>, serde_json::Value),
    /// Two results and how the texts name them.
    Compare(Box<[(ResultFile, String); 2]>),
}

/// `tau report`: the result document(s) and the report's folder.
pub struct ReportJob {
    /// The result, or the two compared.
    pub input: ReportInput,
    /// The report's folder.
    pub out: PathBuf,
    /// The tolerance given (`--tolerance-um`), micrometres.
    pub tolerance_um: Option<f64>,
    /// Overwrite an existing report.
    pub force: bool,
}

/// Reads a result file and its JSON document.
fn result_file(path: &Path) -> anyhow::Result<(ResultFile, serde_json::Value)> {
    let text = read_input_text(path)?;
    let bad = |e: serde_json::Error| {
        anyhow::anyhow!(
            "{}:{}: not a calibration result: {e}",
            input_name(path),
            e.line()
        )
    };
    tau_kin::json_keys::unique_keys(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}:{}: not a calibration result: `{}` is given twice; a key is given once",
            input_name(path),
            e.line,
            e.path
        )
    })?;
    let mut result = ResultFile::from_json_str(&text).map_err(bad)?;
    let document = serde_json::from_str(&text).map_err(bad)?;
    if let Some(name) = result.residuals_file.clone() {
        // The per-pose residuals of a large calibration, in their file beside the document.
        let csv = path.with_file_name(&name);
        let shown = input_name(&csv);
        let text = std::fs::read_to_string(&csv)
            .map_err(|e| anyhow::anyhow!("{shown}: cannot read the per-pose residuals: {e}"))?;
        result
            .join_per_pose(&text, &shown)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok((result, document))
}

impl ReportJob {
    /// Reads the result file(s) the flags name.
    pub fn new(a: &ReportArgs) -> anyhow::Result<ReportJob> {
        let input = match (&a.compare, &a.result) {
            (Some(pair), _) => {
                let [pa, pb] = pair.as_slice() else {
                    anyhow::bail!("--compare takes two result files");
                };
                let (ra, _) = result_file(pa)?;
                let (rb, _) = result_file(pb)?;
                ReportInput::Compare(Box::new([(ra, input_name(pa)), (rb, input_name(pb))]))
            }
            (None, Some(p)) => {
                let (r, d) = result_file(p)?;
                ReportInput::One(Box::new(r), d)
            }
            (None, None) => anyhow::bail!("give a result file, or --compare A B"),
        };
        Ok(ReportJob {
            input,
            out: a.out.clone(),
            tolerance_um: a.tolerance_um,
            force: a.force,
        })
    }
}

/// `tau demo`: its folder, seed, pose counts and noise.
pub struct DemoJob {
    /// The folder of the demo's files.
    pub dir: PathBuf,
    /// Seed of the machine's errors, the poses and the noise.
    pub seed: u64,
    /// Number of calibration poses.
    pub poses: usize,
    /// Number of validation poses.
    pub validation_poses: usize,
    /// The noise, metres.
    pub noise: Noise,
    /// The noise as given, micrometres: tracker and encoder sigma, for the texts.
    pub sigma_um: (f64, f64),
    /// The tolerance the report holds the accuracy against, micrometres (`None`: default).
    pub tolerance_um: Option<f64>,
    /// Overwrite an existing demo.
    pub force: bool,
    /// No progress bar.
    pub quiet: bool,
    /// Summary as text or JSON.
    pub format: SummaryFormat,
}

impl DemoJob {
    /// The demo's settings from the flags.
    pub fn new(a: &DemoArgs) -> DemoJob {
        DemoJob {
            dir: a.out.clone(),
            seed: a.seed,
            poses: a.poses,
            validation_poses: a.validation_poses,
            noise: noise_from_um(a.tracker_sigma_um, a.encoder_sigma_um, 0.0),
            sigma_um: (a.tracker_sigma_um, a.encoder_sigma_um),
            tolerance_um: a.tolerance_um,
            force: a.force,
            quiet: a.quiet,
            format: a.format,
        }
    }
}

/// `tau measurements merge`: the machine the units are checked on, the two files of a
/// session with their unit flags and column maps, how ids are joined, and where the
/// measurements go.
pub struct MergeJob {
    /// The machine of `--geometry` (or the built-in nominal one).
    pub machine: Machine,
    /// The tracker export and its unit flag (`--tracker-units`).
    pub tracker: (PathBuf, UnitFlag),
    /// The controller log and its unit flag (`--encoder-units`).
    pub encoders: (PathBuf, UnitFlag),
    /// How the tracker export's header is read (`--tracker-columns`, `--strict`).
    pub tracker_dialect: Dialect,
    /// How the controller log's header is read (`--encoder-columns`, `--strict`).
    pub encoder_dialect: Dialect,
    /// The tracker export's form and the id rule.
    pub options: MergeOptions,
    /// The measurements file, or standard output.
    pub output: Option<PathBuf>,
}

impl MergeJob {
    /// Reads the geometry and compiles the id pattern; the files are read by the command.
    pub fn new(a: &MergeArgs) -> anyhow::Result<MergeJob> {
        let ids = match &a.id_pattern {
            Some(p) => IdRule::pattern(p).map_err(|e| anyhow::anyhow!(e))?,
            None => IdRule::exact(),
        };
        let dialect = |columns: &Option<ColumnMap>, flag| Dialect {
            columns: columns.clone().unwrap_or_default(),
            strict: a.strict,
            flag,
        };
        Ok(MergeJob {
            machine: machine(a.geometry.as_deref(), None)?,
            tracker: (
                a.tracker.clone(),
                UnitFlag::new(a.tracker_units, "--tracker-units"),
            ),
            encoders: (
                a.encoders.clone(),
                UnitFlag::new(a.encoder_units, "--encoder-units"),
            ),
            tracker_dialect: dialect(&a.tracker_columns, "--tracker-columns"),
            encoder_dialect: dialect(&a.encoder_columns, "--encoder-columns"),
            options: MergeOptions {
                tracker_form: TrackerForm {
                    format: a.tracker_format,
                    weigh: !a.ignore_uncertainty,
                },
                ids,
            },
            output: a.output.clone(),
        })
    }
}

/// `tau compensate`: the calibrated machine on its controller's nominal kinematics, and what
/// to make of it: a program rewritten or a volumetric table.
pub struct CompensateJob {
    /// The map from a target to the controller's command.
    pub map: MachineMap,
    /// How messages name the calibrated geometry (its file).
    pub geometry: String,
    /// How messages name the controller's nominal geometry.
    pub nominal: String,
    /// `sha256:` and the SHA-256 of the calibrated geometry file, for the table.
    pub checksum: String,
    /// A note for stderr where the nominal's tool point is not the calibrated geometry's.
    pub tool_note: Option<String>,
    /// What to make.
    pub task: CompensateTask,
}

/// What `tau compensate` makes.
pub enum CompensateTask {
    /// A program rewritten (boxed: it holds the machines of the check against a truth).
    Program(Box<ProgramTask>),
    /// A volumetric compensation table.
    Table(TableTask),
}

/// A program and how it is rewritten.
pub enum ProgramKind {
    /// G-code.
    Gcode(GcodeOptions),
    /// CSV of targets.
    Csv(CsvOptions),
}

/// `tau compensate --program`: the program, its rewrite and the check against a true machine.
pub struct ProgramTask {
    /// The program file.
    pub input: PathBuf,
    /// The compensated program's file.
    pub output: PathBuf,
    /// Its kind, with the rewrite's options (unit, unreachable targets, positions or carts).
    pub kind: ProgramKind,
    /// The check against a known true machine (`--verify`), with how messages name it.
    pub verify: Option<(Verification, String)>,
}

/// `tau compensate --table`: the box, the spacing or the bound, and the file.
pub struct TableTask {
    /// Lower corner of the box, metres.
    pub min: [f64; 3],
    /// Upper corner of the box, metres.
    pub max: [f64; 3],
    /// Whether the box is the default one (no --min/--max).
    pub default_box: bool,
    /// The spacing, metres (`--spacing-mm`), if given.
    pub spacing_m: Option<f64>,
    /// The largest interpolation error, micrometres (`--max-interpolation-um`), if given.
    pub bound_um: Option<f64>,
    /// The table's file.
    pub output: PathBuf,
    /// JSON (`.json`) or CSV (`.csv`).
    pub json: bool,
    /// The unit of the file.
    pub unit: ProgramUnit,
}

/// The unit of `--units` as tau-compensate names it.
fn program_unit(u: LengthUnit) -> ProgramUnit {
    match u {
        LengthUnit::Metre => ProgramUnit::Metre,
        LengthUnit::Millimetre => ProgramUnit::Millimetre,
    }
}

/// The extension of `path`, lower case.
fn extension(path: &Path) -> Option<String> {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}

/// The program's format: `--format`, else by the extension of the file.
fn program_format(path: &Path, format: Option<ProgramFormat>) -> anyhow::Result<ProgramFormat> {
    if let Some(f) = format {
        return Ok(f);
    }
    match extension(path).as_deref() {
        Some("nc" | "gcode" | "ngc" | "tap") => Ok(ProgramFormat::Gcode),
        Some("csv") => Ok(ProgramFormat::Csv),
        other => anyhow::bail!(
            "--program {}: cannot tell the program's format from {}: G-code is read from .nc, \
             .gcode, .ngc or .tap, CSV from .csv; give --format gcode or --format csv",
            path.display(),
            match other {
                Some(e) => format!("its extension `.{e}`"),
                None => "a name without an extension".to_string(),
            }
        ),
    }
}

/// Refuses a flag given with `--table` or a program where it means nothing.
fn refuse(given: bool, message: &str) -> anyhow::Result<()> {
    if given {
        anyhow::bail!("{message}");
    }
    Ok(())
}

impl CompensateJob {
    /// Reads the geometries the flags name and checks the flags that go together.
    pub fn new(a: &CompensateArgs) -> anyhow::Result<CompensateJob> {
        if !a.table
            && let Some(flag) = [
                (a.spacing_mm.is_some(), "--spacing-mm"),
                (a.max_interpolation_um.is_some(), "--max-interpolation-um"),
                (a.min.is_some(), "--min"),
                (a.max.is_some(), "--max"),
            ]
            .iter()
            .find_map(|(given, flag)| given.then_some(*flag))
        {
            anyhow::bail!(
                "{flag} applies to a volumetric table only: add --table (and leave --program \
                 out), or drop {flag}"
            );
        }
        if a.min.is_some() != a.max.is_some() {
            anyhow::bail!("--min and --max go together: give both corners of the table's box");
        }
        let text = read_input_text(&a.geometry)?;
        let geometry = input_name(&a.geometry);
        let calibrated = tau_plan::parse_geometry(&text, AngleReading::Radians)
            .with_context(|| format!("{geometry}: unusable geometry"))?
            .machine;
        let checksum = format!("sha256:{}", sha256_hex(text.as_bytes()));
        let needs_nominal = !a.cart_targets || a.verify.is_some();
        refuse(
            a.nominal.is_some() && !needs_nominal,
            "--nominal has no effect with --cart-targets: cart targets are the calibrated \
             machine's encoder readings, which no nominal geometry changes (it is used with \
             --verify, for the error before compensation); drop --nominal",
        )?;
        let (nominal_machine, nominal) = match &a.nominal {
            Some(p) => (machine(Some(p), None)?, input_name(p)),
            None => (
                default_nominal(&calibrated).map_err(|e| by_fault(fault::map_fault(&e), e))?,
                match calibrated.tool_offset() {
                    Some(_) => "the built-in nominal geometry with the calibrated tool".into(),
                    None => "the built-in nominal geometry".into(),
                },
            ),
        };
        let tool_note = (needs_nominal
            && nominal_machine.tool_offset() != calibrated.tool_offset())
        .then(|| {
            let show = |t: Option<tau_kin::Vec3>| match t {
                Some(t) => format!("tool ({}, {}, {}) m", t[0], t[1], t[2]),
                None => "no tool (the TCP)".to_string(),
            };
            format!(
                "note: {nominal} has {}, {geometry} has {}: each machine's own tool point \
                     is used, so the commands are for the controller's tool point",
                show(nominal_machine.tool_offset()),
                show(calibrated.tool_offset())
            )
        });
        let map = MachineMap::new(calibrated, nominal_machine)
            .map_err(|e| by_fault(fault::map_fault(&e), e))?;
        let task = if a.table {
            CompensateTask::Table(table_task(a, &map)?)
        } else {
            CompensateTask::Program(Box::new(program_task(a, &map)?))
        };
        Ok(CompensateJob {
            map,
            geometry,
            nominal,
            checksum,
            tool_note,
            task,
        })
    }
}

/// The program's rewrite from the flags.
fn program_task(a: &CompensateArgs, map: &MachineMap) -> anyhow::Result<ProgramTask> {
    let input = a.program.clone().expect("clap: --program without --table");
    if is_stdin(&input) {
        anyhow::bail!(
            "--program `-`: a program is read from a file (it is read twice, for its syntax \
             and units, then compensated, so that nothing is written for a bad line at its \
             end); name the file"
        );
    }
    let format = program_format(&input, a.format)?;
    let on_unreachable = if a.skip_unreachable {
        OnUnreachable::Skip
    } else {
        OnUnreachable::Stop
    };
    let output = if a.cart_targets {
        tau_compensate::Output::Carts
    } else {
        tau_compensate::Output::Position
    };
    let kind = match format {
        ProgramFormat::Gcode => {
            if a.units == Some(LengthUnit::Metre) {
                anyhow::bail!(
                    "--units m: G-code has no metre unit; its unit is G21 (millimetres) or G20 \
                     (inches), millimetres before the program's first G20/G21"
                );
            }
            ProgramKind::Gcode(GcodeOptions {
                initial_unit: Some(ProgramUnit::Millimetre),
                on_unreachable,
                output,
                min_decimals: a.decimals.unwrap_or(3),
                ..GcodeOptions::default()
            })
        }
        ProgramFormat::Csv => {
            let unit = program_unit(a.units.unwrap_or(LengthUnit::Metre));
            // A micrometre: a target written as `1.4` (metres) would otherwise be compensated
            // to the nearest 0.1 m.
            let micrometre = match unit {
                ProgramUnit::Metre => 6,
                _ => 3,
            };
            ProgramKind::Csv(CsvOptions {
                unit,
                on_unreachable,
                output,
                min_decimals: a.decimals.unwrap_or(micrometre),
                ..CsvOptions::default()
            })
        }
    };
    let verify = match &a.verify {
        Some(p) => {
            let truth = machine(Some(p), None)?;
            let check = Verification::new(truth, map.nominal().clone())
                .map_err(|e| by_fault(fault::map_fault(&e), e))?;
            Some((check, input_name(p)))
        }
        None => None,
    };
    Ok(ProgramTask {
        input,
        output: a.output.clone(),
        kind,
        verify,
    })
}

/// The table's box, spacing and file from the flags.
fn table_task(a: &CompensateArgs, map: &MachineMap) -> anyhow::Result<TableTask> {
    let json = match extension(&a.output).as_deref() {
        Some("csv") => false,
        Some("json") => true,
        _ => anyhow::bail!(
            "--output {}: a table is written as CSV (.csv) or JSON (.json), by the extension",
            a.output.display()
        ),
    };
    if a.spacing_mm.is_none() && a.max_interpolation_um.is_none() {
        anyhow::bail!(
            "--table needs --spacing-mm S (the grid's spacing) or --max-interpolation-um E (the \
             coarsest spacing whose interpolation error meets E)"
        );
    }
    let units = a.units.unwrap_or(LengthUnit::Metre);
    let unit = program_unit(units);
    let calibrated = map.calibrated();
    let (min, max, default_box) = match (a.min, a.max) {
        (Some(lo), Some(hi)) => {
            let lo = lo.map(|v| unit.to_metres(v));
            let hi = hi.map(|v| unit.to_metres(v));
            for (flag, corner) in [("--min", lo), ("--max", hi)] {
                calibrated
                    .check_plausible_tcp(&tau_kin::Vec3::from(corner))
                    .with_context(|| format!("{flag} (in --units {})", unit.symbol()))?;
            }
            (lo, hi, false)
        }
        _ => match default_table_box(calibrated) {
            Some((lo, hi)) => (lo, hi, true),
            None => anyhow::bail!(
                "{} is a thesis geometry, which has no default box of the tool point: give \
                 --min X,Y,Z and --max X,Y,Z",
                input_name(&a.geometry)
            ),
        },
    };
    Ok(TableTask {
        min,
        max,
        default_box,
        spacing_m: a.spacing_mm.map(|s| s / 1000.0),
        bound_um: a.max_interpolation_um,
        output: a.output.clone(),
        json,
        unit,
    })
}

/// A file a command reads, by the flag that names it.
struct Input {
    flag: &'static str,
    path: PathBuf,
}

/// A file a command writes, by the flag that names it (a report folder names several).
struct Output {
    flag: &'static str,
    given: PathBuf,
    file: PathBuf,
    /// Whether an existing file is replaced only with `--force` (a folder's files).
    guarded: bool,
}

impl Output {
    /// How a message names the output: `--output r.json`, or `--report out (out/report.html)`.
    fn label(&self) -> String {
        if self.given == self.file {
            format!("{} {}", self.flag, self.given.display())
        } else {
            format!(
                "{} {} (its {})",
                self.flag,
                self.given.display(),
                self.file.display()
            )
        }
    }
}

/// What a command reads and writes: every input, by flag, and every file it writes.
#[derive(Default)]
pub struct Files {
    inputs: Vec<Input>,
    outputs: Vec<Output>,
    /// `--force`: a folder's existing files may be replaced.
    force: bool,
}

impl Files {
    fn input(mut self, flag: &'static str, path: Option<&Path>) -> Files {
        if let Some(p) = path {
            self.inputs.push(Input {
                flag,
                path: p.to_path_buf(),
            });
        }
        self
    }

    fn output(mut self, flag: &'static str, path: Option<&Path>) -> Files {
        if let Some(p) = path {
            self.outputs.push(Output {
                flag,
                given: p.to_path_buf(),
                file: p.to_path_buf(),
                guarded: false,
            });
        }
        self
    }

    /// The files `files` written into the folder `dir` named by `flag`, guarded by `--force`.
    fn folder(mut self, flag: &'static str, dir: &Path, files: Vec<PathBuf>) -> Files {
        for file in files {
            self.outputs.push(Output {
                flag,
                given: dir.to_path_buf(),
                file,
                guarded: true,
            });
        }
        self
    }

    fn report(self, flag: &'static str, dir: Option<&Path>) -> Files {
        match dir {
            Some(d) => self.folder(flag, d, report_files(d)),
            None => self,
        }
    }

    fn compare(self, flag: &'static str, dir: &Path) -> Files {
        self.folder(flag, dir, compare_files(dir))
    }

    fn force(mut self, force: bool) -> Files {
        self.force = force;
        self
    }

    /// Refuses (exit 2, before anything is read or written) two inputs on standard input, an
    /// output that is one of the inputs, two outputs that are one file (a file is the same
    /// however its path is spelt: relative or absolute, through a symbolic or a hard link),
    /// and, without `--force`, a folder output (a report, the demo) that would replace any
    /// existing file, naming every such file; and an output `write_atomic` would refuse (a
    /// read-only file, but for a folder's with `--force`; a block device or a socket).
    pub fn check(&self) -> anyhow::Result<()> {
        let stdin: Vec<&Input> = self.inputs.iter().filter(|i| is_stdin(&i.path)).collect();
        if let [first, second, ..] = stdin.as_slice() {
            anyhow::bail!(
                "{} and {} both read standard input (`-`); at most one input can",
                first.flag,
                second.flag
            );
        }
        for o in &self.outputs {
            if is_stdin(&o.given) {
                anyhow::bail!(
                    "{} names `-`, which tau reads as standard input and never writes to: \
                     leave the flag out to print to standard output, or name a file; nothing \
                     was written",
                    o.label()
                );
            }
            for i in &self.inputs {
                let read = if is_stdin(&i.path) {
                    // Standard input redirected from a file is that file.
                    Path::new("/dev/stdin")
                } else {
                    &i.path
                };
                if std::fs::metadata(read).is_ok_and(|m| m.is_file()) && same_file(read, &o.file) {
                    anyhow::bail!(
                        "{} is the input {} {}: writing it would replace the input; nothing was \
                         written, choose another output",
                        o.label(),
                        i.flag,
                        input_name(&i.path)
                    );
                }
            }
        }
        for (k, a) in self.outputs.iter().enumerate() {
            if let Some(b) = self.outputs[k + 1..]
                .iter()
                .find(|b| same_file(&a.file, &b.file))
            {
                anyhow::bail!(
                    "{} and {} are the same file: one would replace the other; nothing was \
                     written, choose another output",
                    a.label(),
                    b.label()
                );
            }
        }
        if !self.force {
            let mut taken: Vec<(&Output, Vec<PathBuf>)> = Vec::new();
            for o in self.outputs.iter().filter(|o| o.guarded) {
                let exists = std::fs::symlink_metadata(&o.file).is_ok();
                match taken
                    .iter_mut()
                    .find(|(t, _)| t.flag == o.flag && t.given == o.given)
                {
                    Some((_, files)) if exists => files.push(o.file.clone()),
                    Some(_) => {}
                    None => taken.push((o, if exists { vec![o.file.clone()] } else { vec![] })),
                }
            }
            if let Some((o, files)) = taken.iter().find(|(_, files)| !files.is_empty()) {
                anyhow::bail!(
                    "{} {} holds {} this would replace: {}; nothing was written, add --force to \
                     replace {}",
                    o.flag,
                    o.given.display(),
                    if files.len() == 1 { "a file" } else { "files" },
                    list_files(files),
                    if files.len() == 1 { "it" } else { "them" },
                );
            }
        }
        for o in &self.outputs {
            let options = tau_data::WriteOptions {
                replace_read_only: o.guarded && self.force,
            };
            tau_data::check_output(&o.file, &options).with_context(|| o.label())?;
        }
        Ok(())
    }
}

/// Whether `a` and `b` name one file: the same (device, inode) where both exist, or the same
/// path once made absolute with symbolic links resolved.
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b))
            && (ma.dev(), ma.ino()) == (mb.dev(), mb.ino())
        {
            return true;
        }
    }
    matches!((resolved(a), resolved(b)), (Some(x), Some(y)) if x == y)
}

/// `p` absolute with symbolic links resolved; for a file that does not exist yet, its folder
/// resolved and its name. `None` where not even the folder exists.
fn resolved(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(c);
    }
    let name = p.file_name()?;
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(dir).ok()?.join(name))
}

/// The files the command reads and writes (`tau demo` reads none and writes many).
pub(crate) fn files(command: &Command) -> Files {
    let f = Files::default();
    match command {
        Command::Ik(a) => f
            .input("--geometry", a.model.geometry.as_deref())
            .input("--input", a.input.as_deref())
            .output("--output", a.output.as_deref()),
        Command::Fk(a) => f
            .input("--geometry", a.model.geometry.as_deref())
            .input("--input", a.input.as_deref())
            .output("--output", a.output.as_deref()),
        Command::Simulate(a) => f
            .input("--geometry", a.geometry.as_deref())
            .input("--poses", Some(&a.poses))
            .input("--tracker-frame", a.tracker_frame.as_deref())
            .output("--output", a.output.as_deref()),
        Command::Calibrate(a) => f
            .input("--measurements", Some(&a.measurements))
            .input("--geometry", a.geometry.as_deref())
            .input("--bounds", a.bounds.as_deref())
            .input("--validation", a.validation.as_deref())
            .input("--reference-points", a.reference_points.as_deref())
            .input("--reference-shots", a.reference_shots.as_deref())
            .output("--output", a.output.as_deref())
            .output(
                "--output (its per-pose residuals file)",
                a.output
                    .as_deref()
                    .map(tau_pipeline::per_pose_path)
                    .as_deref(),
            )
            .output("--output-geometry", a.output_geometry.as_deref())
            .output("--output-frame", a.output_frame.as_deref())
            .report("--report", a.report.as_deref())
            .force(a.force),
        Command::Validate(a) => f
            .input("--geometry", a.geometry.as_deref())
            .input("--measurements", Some(&a.measurements))
            .input("--frame", a.frame.as_deref())
            .input("--reference-points", a.reference_points.as_deref())
            .input("--reference-shots", a.reference_shots.as_deref())
            .output("--output", a.output.as_deref()),
        Command::Report(a) => match &a.compare {
            Some(pair) => f
                .input("--compare", pair.first().map(PathBuf::as_path))
                .input("--compare", pair.get(1).map(PathBuf::as_path))
                .compare("--out", &a.out)
                .force(a.force),
            None => f
                .input("RESULT", a.result.as_deref())
                .report("--out", Some(&a.out))
                .force(a.force),
        },
        Command::Demo(a) => f.folder("--out", &a.out, demo_files(&a.out)).force(a.force),
        Command::Path(a) => {
            let geometry = match &a.kind {
                PathKind::Random { geometry, .. } => geometry.as_deref(),
                _ => None,
            };
            f.input("--geometry", geometry)
                .output("--output", a.output.as_deref())
        }
        Command::Plan(a) => f
            .input("--geometry", a.geometry.as_deref())
            .output("--output", a.output.as_deref()),
        Command::Observability(a) => f
            .input("--poses", Some(&a.poses))
            .input("--geometry", a.geometry.as_deref()),
        Command::Measurements(m) => match &m.command {
            MeasurementsCommand::Merge(a) => f
                .input("--tracker", Some(&a.tracker))
                .input("--encoders", Some(&a.encoders))
                .input("--geometry", a.geometry.as_deref())
                .output("--output", a.output.as_deref()),
        },
        Command::Compensate(a) => f
            .input("--geometry", Some(&a.geometry))
            .input("--nominal", a.nominal.as_deref())
            .input("--program", a.program.as_deref())
            .input("--verify", a.verify.as_deref())
            .output("--output", Some(&a.output)),
    }
}
