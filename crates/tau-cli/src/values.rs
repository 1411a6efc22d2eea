//! Flags become values once: the machine, the error model, the identification options, the
//! measurements and the settings each command runs with, read and checked here. The commands
//! take these values and see no flag.

use crate::flags::{
    AngleArg, CalibrateArgs, DemoArgs, Format, ReportArgs, SimulateArgs, ValidateArgs,
};
use anyhow::Context;
use std::path::{Path, PathBuf};
use tau_error::{
    ErrorModel, ErrorModelKind, IdentifyOptions, Measurement, Noise, PoseRows, ResultFile,
    check_measurement_units, check_pose_units, default_error_model, read_bounds, read_measurements,
    read_pose_rows,
};
use tau_kin::AngleReading;
use tau_kin::Machine;

/// Reads a geometry file (either format) or the built-in 6-link nominal geometry.
pub fn machine(path: Option<&Path>, angles: Option<AngleArg>) -> anyhow::Result<Machine> {
    let angles: AngleReading = angles.unwrap_or(AngleArg::Radians).into();
    match path {
        None => Ok(Machine::links_nominal()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            Machine::from_json_str(&text, angles)
                .with_context(|| format!("{}: unusable geometry", p.display()))
        }
    }
}

/// The error model `kind`, or the machine's default, on `machine`.
pub fn error_model(kind: Option<ErrorModelKind>, machine: &Machine) -> anyhow::Result<ErrorModel> {
    let kind = kind.unwrap_or_else(|| default_error_model(machine));
    Ok(ErrorModel::new(kind, machine)?)
}

/// Reads a measurement file that must have at least one row, in metres for `machine` (a
/// position that can only be millimetres is refused, [`check_measurement_units`]).
pub fn measurements(path: &Path, machine: &Machine) -> anyhow::Result<Vec<Measurement>> {
    let ms = read_measurements(path)?;
    if ms.is_empty() {
        anyhow::bail!("{}: 0 data rows, at least 1 needed", path.display());
    }
    check_measurement_units(machine, &ms)?;
    Ok(ms)
}

/// Reads a poses file that must have at least one row, in metres for `machine`
/// ([`check_pose_units`]), with the line of each pose.
pub fn poses(path: &Path, machine: &Machine) -> anyhow::Result<PoseRows> {
    let rows = read_pose_rows(path)?;
    if rows.poses.is_empty() {
        anyhow::bail!("{}: 0 data rows, at least 1 needed", path.display());
    }
    check_pose_units(machine, &rows)?;
    Ok(rows)
}

/// The noise of the flags, micrometres on the command line, metres inside.
pub fn noise_from_um(tracker_sigma_um: f64, encoder_sigma_um: f64, resolution_um: f64) -> Noise {
    let mut n = Noise::isotropic(tracker_sigma_um * 1e-6, encoder_sigma_um * 1e-6);
    n.encoder.resolution = resolution_um * 1e-6;
    n
}

/// A path for the inputs of a result, or `default`.
fn path_or(p: Option<&Path>, default: &str) -> String {
    p.map(|p| p.display().to_string())
        .unwrap_or_else(|| default.to_string())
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
    /// The noise as given, micrometres: tracker and encoder sigma, for the message.
    pub sigma_um: (f64, f64),
    /// Seed of the noise.
    pub seed: u64,
    /// The measurements file, or standard output.
    pub output: Option<PathBuf>,
}

impl SimulateJob {
    /// Reads the machine and the poses the flags name.
    pub fn new(a: &SimulateArgs) -> anyhow::Result<SimulateJob> {
        let truth = machine(a.geometry.as_deref(), a.angles)?;
        let poses = poses(&a.poses, &truth)?;
        Ok(SimulateJob {
            truth,
            truth_label: path_or(a.geometry.as_deref(), "the built-in nominal geometry"),
            poses,
            noise: noise_from_um(
                a.tracker_sigma_um,
                a.encoder_sigma_um,
                a.encoder_resolution_um,
            ),
            sigma_um: (a.tracker_sigma_um, a.encoder_sigma_um),
            seed: a.seed,
            output: a.output.clone(),
        })
    }
}

/// `tau calibrate`: the error model on its nominal machine, the options, the measurements and
/// the outputs.
pub struct CalibrateJob {
    /// The error model (it holds the nominal machine).
    pub model: ErrorModel,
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
    /// The report's folder, if a report is wanted.
    pub report: Option<PathBuf>,
    /// Overwrite an existing report.
    pub force: bool,
    /// Summary as text or the result as JSON.
    pub format: Format,
    /// No progress spinner.
    pub quiet: bool,
}

impl CalibrateJob {
    /// Reads the nominal machine, the bounds and the measurements the flags name.
    pub fn new(a: &CalibrateArgs) -> anyhow::Result<CalibrateJob> {
        let nominal = machine(a.geometry.as_deref(), a.angles)?;
        let model = error_model(a.error_model, &nominal)?;
        let options = identify_options(a, &model)?;
        let measurements = measurements(&a.measurements, model.nominal_kinematics())?;
        let validation = match &a.validation {
            Some(p) => Some(self::measurements(p, model.nominal_kinematics())?),
            None => None,
        };
        let inputs = calibrate_inputs(a, &model);
        Ok(CalibrateJob {
            model,
            options,
            measurements,
            validation,
            inputs,
            output: a.output.clone(),
            output_geometry: a.output_geometry.clone(),
            report: a.report.clone(),
            force: a.force,
            format: a.format,
            quiet: a.quiet,
        })
    }
}

/// The options of an identification from the flags (reads the bounds file).
fn identify_options(a: &CalibrateArgs, model: &ErrorModel) -> anyhow::Result<IdentifyOptions> {
    let mut opts = IdentifyOptions {
        residual: a.residual,
        solver: a.solver,
        restarts: a.restarts,
        seed: a.seed,
        bound_half_width: a.bound_half_width_mm * 1e-3,
        ..IdentifyOptions::default()
    };
    if let Some(p) = &a.bounds {
        opts.bounds = Some(read_bounds(p, model, opts.bound_half_width)?);
    }
    if let Some(s) = a.tracker_sigma_um {
        opts.noise = Some(noise_from_um(s, a.encoder_sigma_um.unwrap_or(0.0), 0.0));
    }
    Ok(opts)
}

fn calibrate_inputs(a: &CalibrateArgs, model: &ErrorModel) -> Vec<(String, String)> {
    vec![
        ("command".into(), "tau calibrate".into()),
        ("measurements".into(), a.measurements.display().to_string()),
        (
            "geometry".into(),
            path_or(a.geometry.as_deref(), "built-in nominal 6-link geometry"),
        ),
        (
            "validation".into(),
            path_or(a.validation.as_deref(), "none"),
        ),
        ("error model".into(), model.name().to_string()),
        ("solver".into(), a.solver.to_string()),
        ("residual".into(), a.residual.as_str().to_string()),
        ("restarts".into(), a.restarts.to_string()),
        ("seed".into(), a.seed.to_string()),
        (
            "bounds".into(),
            path_or(
                a.bounds.as_deref(),
                &format!("nominal +- {} mm", a.bound_half_width_mm),
            ),
        ),
        ("tau version".into(), env!("CARGO_PKG_VERSION").to_string()),
    ]
}

/// `tau validate`: the machine, the measurements and where the figures go.
pub struct ValidateJob {
    /// The machine to validate.
    pub machine: Machine,
    /// The measurements.
    pub measurements: Vec<Measurement>,
    /// Text or JSON.
    pub format: Format,
    /// The figures' file, or standard output.
    pub output: Option<PathBuf>,
}

impl ValidateJob {
    /// Reads the machine and the measurements the flags name.
    pub fn new(a: &ValidateArgs) -> anyhow::Result<ValidateJob> {
        let machine = machine(a.geometry.as_deref(), a.angles)?;
        let measurements = measurements(&a.measurements, &machine)?;
        Ok(ValidateJob {
            machine,
            measurements,
            format: a.format,
            output: a.output.clone(),
        })
    }
}

/// `tau report`: the result document and the report's folder.
pub struct ReportJob {
    /// The result.
    pub result: ResultFile,
    /// The report's folder.
    pub out: PathBuf,
    /// Overwrite an existing report.
    pub force: bool,
}

impl ReportJob {
    /// Reads the result file the flags name.
    pub fn new(a: &ReportArgs) -> anyhow::Result<ReportJob> {
        let text = std::fs::read_to_string(&a.result)
            .with_context(|| format!("cannot read {}", a.result.display()))?;
        let result = ResultFile::from_json_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "{}:{}: not a calibration result: {e}",
                a.result.display(),
                e.line()
            )
        })?;
        Ok(ReportJob {
            result,
            out: a.out.clone(),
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
    /// Overwrite an existing demo.
    pub force: bool,
    /// No progress bar.
    pub quiet: bool,
    /// Summary as text or JSON.
    pub format: Format,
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
            force: a.force,
            quiet: a.quiet,
            format: a.format,
        }
    }
}
