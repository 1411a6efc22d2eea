//! Flags become values once: the machine, the error model, the identification options, the
//! measurements and the settings each command runs with, read and checked here. The commands
//! take these values and see no flag.

use crate::flags::{
    AngleArg, CalibrateArgs, DemoArgs, ReportArgs, SimulateArgs, SummaryFormat, ValidateArgs,
};
use anyhow::Context;
use std::path::{Path, PathBuf};
use tau_error::{
    ErrorModel, ErrorModelKind, IdentifyOptions, Measurement, Noise, PoseSpec, ResultFile,
    SolverKind, default_error_model, read_bounds, read_measurements, read_poses,
};
use tau_kin::AngleReading;
use tau_kin::Machine;

/// Reads a geometry file (either format) or the built-in 6-link nominal geometry. `--angles`
/// is refused unless the geometry is a thesis geometry, the only one it applies to.
pub fn machine(path: Option<&Path>, angles: Option<AngleArg>) -> anyhow::Result<Machine> {
    let reading: AngleReading = angles.unwrap_or(AngleArg::Radians).into();
    let machine = match path {
        None => Machine::links_nominal(),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            Machine::from_json_str(&text, reading)
                .with_context(|| format!("{}: unusable geometry", p.display()))?
        }
    };
    if angles.is_some() && !matches!(machine, Machine::Thesis(_)) {
        let what = path_or(path, "the built-in nominal geometry");
        anyhow::bail!("--angles applies to a thesis geometry only; {what} is a 6-link geometry");
    }
    Ok(machine)
}

/// The error model `kind`, or the machine's default, on `machine`.
pub fn error_model(kind: Option<ErrorModelKind>, machine: &Machine) -> anyhow::Result<ErrorModel> {
    let kind = kind.unwrap_or_else(|| default_error_model(machine));
    Ok(ErrorModel::new(kind, machine)?)
}

/// Reads a measurement file that must have at least one row.
pub fn measurements(path: &Path) -> anyhow::Result<Vec<Measurement>> {
    let ms = read_measurements(path)?;
    if ms.is_empty() {
        anyhow::bail!("{}: 0 data rows, at least 1 needed", path.display());
    }
    Ok(ms)
}

/// Reads a poses file that must have at least one row.
pub fn poses(path: &Path) -> anyhow::Result<Vec<PoseSpec>> {
    let poses = read_poses(path)?;
    if poses.is_empty() {
        anyhow::bail!("{}: 0 data rows, at least 1 needed", path.display());
    }
    Ok(poses)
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
    /// The poses to measure.
    pub poses: Vec<PoseSpec>,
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
        let poses = poses(&a.poses)?;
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
    pub format: SummaryFormat,
    /// No progress spinner.
    pub quiet: bool,
}

impl CalibrateJob {
    /// Reads the nominal machine, the bounds and the measurements the flags name.
    pub fn new(a: &CalibrateArgs) -> anyhow::Result<CalibrateJob> {
        check_calibrate_flags(a)?;
        let nominal = machine(a.geometry.as_deref(), a.angles)?;
        let model = error_model(a.error_model, &nominal)?;
        let options = identify_options(a, &model)?;
        let measurements = measurements(&a.measurements)?;
        let validation = match &a.validation {
            Some(p) => Some(self::measurements(p)?),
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

/// Default of `--seed`.
const DEFAULT_SEED: u64 = 0;
/// Default of `--bound-half-width-mm`.
const DEFAULT_BOUND_HALF_WIDTH_MM: f64 = 20.0;

/// Refuses the flags of `tau calibrate` that would have no effect: a seed or bounds for `lm`
/// with one run (unbounded, from nominal, no random start), encoder noise without tracker
/// noise (the weighting is set by `--tracker-sigma-um`).
fn check_calibrate_flags(a: &CalibrateArgs) -> anyhow::Result<()> {
    if a.solver == SolverKind::Lm && a.restarts <= 1 {
        let unused = [
            (a.seed.is_some(), "--seed"),
            (a.bounds.is_some(), "--bounds"),
            (a.bound_half_width_mm.is_some(), "--bound-half-width-mm"),
        ];
        if let Some((_, flag)) = unused.iter().find(|(given, _)| *given) {
            anyhow::bail!(
                "{flag} has no effect with --solver lm and one run: lm runs unbounded from \
                 nominal; use --solver complex or hybrid, or --restarts N (N > 1) for lm runs \
                 from seeded starts inside the bounds"
            );
        }
    }
    if a.encoder_sigma_um.is_some() && a.tracker_sigma_um.is_none() {
        anyhow::bail!(
            "--encoder-sigma-um needs --tracker-sigma-um: the noise weighting is switched on by \
             the tracker noise (give --tracker-sigma-um 0 for encoder noise alone)"
        );
    }
    Ok(())
}

/// The options of an identification from the flags (reads the bounds file).
fn identify_options(a: &CalibrateArgs, model: &ErrorModel) -> anyhow::Result<IdentifyOptions> {
    let mut opts = IdentifyOptions {
        residual: a.residual,
        solver: a.solver,
        restarts: a.restarts,
        seed: a.seed.unwrap_or(DEFAULT_SEED),
        bound_half_width: bound_half_width_mm(a) * 1e-3,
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

fn bound_half_width_mm(a: &CalibrateArgs) -> f64 {
    a.bound_half_width_mm.unwrap_or(DEFAULT_BOUND_HALF_WIDTH_MM)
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
        ("seed".into(), a.seed.unwrap_or(DEFAULT_SEED).to_string()),
        (
            "bounds".into(),
            path_or(
                a.bounds.as_deref(),
                &format!("nominal +- {} mm", bound_half_width_mm(a)),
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
    pub format: SummaryFormat,
    /// The figures' file, or standard output.
    pub output: Option<PathBuf>,
}

impl ValidateJob {
    /// Reads the machine and the measurements the flags name.
    pub fn new(a: &ValidateArgs) -> anyhow::Result<ValidateJob> {
        let machine = machine(a.geometry.as_deref(), a.angles)?;
        let measurements = measurements(&a.measurements)?;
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
            force: a.force,
            quiet: a.quiet,
            format: a.format,
        }
    }
}
