//! `tau simulate`, `tau calibrate`, `tau validate`.

use crate::cli::{AngleArg, CalibrateArgs, Format, SimulateArgs, ValidateArgs};
use crate::output::{JobFailed, emit, spinner, write_atomic};
use crate::report;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::process::ExitCode;
use tau_error::{
    Calibration, Column, ErrorModel, ErrorModelKind, IdentifyError, IdentifyOptions, Measurement,
    Noise, SimulateError, Table, ValidateError, ValidationReport, identify, read_measurements,
    read_poses, simulate, validate, write_measurements,
};
use tau_kin::{AngleReading, Family, Machine};
use tau_opt::Bounds;

/// Reads a measurement file that must have at least one row.
pub fn read_nonempty_measurements(path: &Path) -> anyhow::Result<Vec<Measurement>> {
    let ms = read_measurements(path)?;
    if ms.is_empty() {
        anyhow::bail!("{}: 0 data rows, at least 1 needed", path.display());
    }
    Ok(ms)
}

/// Reads a geometry file (either format) or the built-in 6-link nominal geometry.
pub fn load_kinematics(path: Option<&Path>, angles: Option<AngleArg>) -> anyhow::Result<Machine> {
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

/// The noise of the flags, micrometres on the command line, metres inside.
pub fn noise_from_um(tracker_sigma_um: f64, encoder_sigma_um: f64, resolution_um: f64) -> Noise {
    let mut n = Noise::isotropic(tracker_sigma_um * 1e-6, encoder_sigma_um * 1e-6);
    n.encoder.resolution = resolution_um * 1e-6;
    n
}

fn simulate_failure(e: SimulateError) -> anyhow::Error {
    match e {
        SimulateError::Unreachable { .. } => anyhow::Error::new(JobFailed(e.to_string())),
        other => anyhow::Error::new(other),
    }
}

/// `tau simulate`.
pub fn simulate_cmd(a: &SimulateArgs) -> anyhow::Result<ExitCode> {
    let truth = load_kinematics(a.geometry.as_deref(), a.angles)?;
    let poses = read_poses(&a.poses)?;
    if poses.is_empty() {
        anyhow::bail!("{}: 0 data rows, at least 1 needed", a.poses.display());
    }
    let noise = noise_from_um(
        a.tracker_sigma_um,
        a.encoder_sigma_um,
        a.encoder_resolution_um,
    );
    let ms = simulate(&truth, &poses, &noise, a.seed).map_err(simulate_failure)?;
    emit(a.output.as_deref(), &write_measurements(&ms))?;
    if a.output.is_some() {
        eprintln!(
            "{} measurements of {} (tracker sigma {} um, encoder sigma {} um, seed {})",
            ms.len(),
            a.geometry
                .as_deref()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| "the built-in nominal geometry".into()),
            a.tracker_sigma_um,
            a.encoder_sigma_um,
            a.seed
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Reads a bounds file (header `name,lower,upper`) over the model's parameters; parameters it
/// does not name get nominal +- `half_width`.
pub fn read_bounds(path: &Path, model: &ErrorModel, half_width: f64) -> anyhow::Result<Bounds> {
    const COLUMNS: [Column; 3] = [
        Column::required("name"),
        Column::required("lower"),
        Column::required("upper"),
    ];
    let table = Table::read(path, &COLUMNS)?;
    table.require_rows(1, "a bounds file names at least one parameter")?;
    let mut lower: Vec<f64> = model.nominal().iter().map(|v| v - half_width).collect();
    let mut upper: Vec<f64> = model.nominal().iter().map(|v| v + half_width).collect();
    for row in table.rows() {
        let name = table.text(row, "name").unwrap_or("");
        let Some(i) = model.index_of(name) else {
            return Err(table
                .invalid(
                    row,
                    "name",
                    &format!("is not a parameter of error model `{}`", model.name()),
                )
                .into());
        };
        let lo = table.number(row, "lower", None)?;
        let hi = table.number(row, "upper", None)?;
        if lo >= hi {
            let reason = if lo > hi {
                format!("is above the upper bound {hi} (inverted bounds of `{name}`)")
            } else {
                format!("equals the upper bound (empty bounds of `{name}`)")
            };
            return Err(table.invalid(row, "lower", &reason).into());
        }
        let nominal = model.nominal()[i];
        if nominal < lo || nominal > hi {
            return Err(table
                .invalid(
                    row,
                    "lower",
                    &format!(
                        "and upper {hi} do not contain the nominal value {nominal} of `{name}`"
                    ),
                )
                .into());
        }
        lower[i] = lo;
        upper[i] = hi;
    }
    Ok(Bounds::new(lower, upper)?)
}

fn identify_failure(e: IdentifyError) -> anyhow::Error {
    match e {
        IdentifyError::TooFewMeasurements { .. }
        | IdentifyError::NoMeasurements
        | IdentifyError::InvalidOption { .. }
        | IdentifyError::Model { .. } => anyhow::Error::new(e),
        other => anyhow::Error::new(JobFailed(other.to_string())),
    }
}

fn validate_failure(e: ValidateError) -> anyhow::Error {
    match e {
        ValidateError::NoMeasurements => anyhow::Error::new(e),
        other => anyhow::Error::new(JobFailed(other.to_string())),
    }
}

/// What `tau calibrate --output` writes: the calibration, how it was run, and (optionally)
/// the validation on a separate set. Nothing in it depends on time or thread count.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ResultFile {
    /// The tau version that wrote it.
    pub tau_version: String,
    /// The calibration.
    #[serde(flatten)]
    pub calibration: Calibration,
    /// The inputs that repeat the run: label and value.
    pub inputs: Vec<(String, String)>,
    /// Validation with the nominal geometry, if a validation set was given.
    pub validation_before: Option<ValidationReport>,
    /// Validation with the calibrated geometry, if a validation set was given.
    pub validation_after: Option<ValidationReport>,
}

impl ResultFile {
    /// The result file of a run, with the inputs that repeat it.
    pub fn from_run(run: &Run, inputs: Vec<(String, String)>) -> ResultFile {
        ResultFile {
            tau_version: env!("CARGO_PKG_VERSION").to_string(),
            calibration: run.calibration.clone(),
            inputs,
            validation_before: run.validation.as_ref().map(|v| v.0.clone()),
            validation_after: run.validation.as_ref().map(|v| v.1.clone()),
        }
    }
}

/// The options of an identification from the flags.
pub fn identify_options(a: &CalibrateArgs, model: &ErrorModel) -> anyhow::Result<IdentifyOptions> {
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

/// Runs a calibration and, when asked, its validation: the pieces `calibrate` and `demo` share.
pub struct Run {
    /// The error model.
    pub model: ErrorModel,
    /// The result.
    pub calibration: Calibration,
    /// The calibrated machine.
    pub calibrated: Machine,
    /// Validation with nominal and with calibrated geometry.
    pub validation: Option<(ValidationReport, ValidationReport)>,
}

/// Identifies `kind` on `nominal` from `ms`, then validates on `validation` if given.
pub fn run_calibration(
    nominal: &Machine,
    kind: ErrorModelKind,
    ms: &[Measurement],
    validation: Option<&[Measurement]>,
    opts: &IdentifyOptions,
) -> anyhow::Result<Run> {
    let model = ErrorModel::new(kind, nominal)?;
    run_with_model(model, nominal, ms, validation, opts)
}

fn run_with_model(
    model: ErrorModel,
    nominal: &Machine,
    ms: &[Measurement],
    validation: Option<&[Measurement]>,
    opts: &IdentifyOptions,
) -> anyhow::Result<Run> {
    let calibration = identify(&model, ms, opts).map_err(identify_failure)?;
    let calibrated = calibration.kinematics(&model)?;
    let validation = match validation {
        None => None,
        Some(v) => Some((
            validate(nominal, v).map_err(validate_failure)?,
            validate(&calibrated, v).map_err(validate_failure)?,
        )),
    };
    Ok(Run {
        model,
        calibration,
        calibrated,
        validation,
    })
}

/// The human summary of a calibration.
pub fn summary_text(run: &Run) -> String {
    let c = &run.calibration;
    let mut s = String::new();
    s += &format!(
        "error model {} ({} parameters, {} identifiable), solver {}, {} residuals, {} measurements\n",
        run.model.name(),
        run.model.len(),
        c.rank,
        c.solver,
        c.residual.as_str(),
        c.measurements
    );
    s += &format!(
        "residual RMS {:.3} um -> {:.3} um (max {:.3} um -> {:.3} um)\n",
        c.rms_before * 1e6,
        c.rms_after * 1e6,
        c.max_before * 1e6,
        c.max_after * 1e6
    );
    s += &format!("condition number {:.3e}\n", c.condition_number);
    // Changes and standard deviations in micrometres (microradians for angles).
    let scale = 1e6;
    s += "parameter                    nominal        estimate      change_um     std_um\n";
    for p in c.parameters.iter().filter(|p| !p.fixed) {
        s += &format!(
            "{:<24} {:>14.9} {:>14.9} {:>12.3} {:>10}\n",
            p.name,
            p.nominal,
            p.estimate,
            (p.estimate - p.nominal) * scale,
            p.std
                .map(|v| format!("{:.3}", v * scale))
                .unwrap_or_else(|| "-".into())
        );
    }
    if !c.fixed.is_empty() {
        s += &format!(
            "{} parameters fixed at nominal (not identifiable from these measurements)\n",
            c.fixed.len()
        );
    }
    if let Some((before, after)) = &run.validation {
        s += &format!(
            "validation on {} poses: TCP error RMS {:.3} um -> {:.3} um, max {:.3} um -> {:.3} um\n",
            after.poses, before.rms_um, after.rms_um, before.max_um, after.max_um
        );
    }
    for w in &c.warnings {
        s += &format!("warning: {w}\n");
    }
    s
}

/// `tau calibrate`.
pub fn calibrate_cmd(a: &CalibrateArgs) -> anyhow::Result<ExitCode> {
    let nominal = load_kinematics(a.geometry.as_deref(), a.angles)?;
    let kind = match a.error_model {
        Some(k) => k,
        None if nominal.family() == Family::Thesis => ErrorModelKind::Thesis3,
        None => ErrorModelKind::Link6,
    };
    let model = ErrorModel::new(kind, &nominal)?;
    let opts = identify_options(a, &model)?;
    let ms = read_nonempty_measurements(&a.measurements)?;
    let validation = match &a.validation {
        Some(p) => Some(read_nonempty_measurements(p)?),
        None => None,
    };
    let bar = spinner(a.quiet, &format!("calibrating {}", model.name()));
    let run = run_with_model(model, &nominal, &ms, validation.as_deref(), &opts);
    bar.finish_and_clear();
    let run = run?;
    let result = ResultFile::from_run(&run, calibrate_inputs(a, &run));
    let json = serde_json::to_string_pretty(&result)? + "\n";
    if let Some(p) = &a.output {
        write_atomic(p, json.as_bytes())?;
    }
    if let Some(p) = &a.output_geometry {
        write_atomic(p, (run.calibrated.to_json_string() + "\n").as_bytes())?;
    }
    if let Some(dir) = &a.report {
        let path = report::write_report(dir, &result, a.force)?;
        eprintln!("report: {}", path.display());
    }
    match a.format {
        Format::Json => emit(None, &json)?,
        _ => emit(None, &summary_text(&run))?,
    }
    Ok(ExitCode::SUCCESS)
}

fn calibrate_inputs(a: &CalibrateArgs, run: &Run) -> Vec<(String, String)> {
    let path = |p: &Option<std::path::PathBuf>, default: &str| {
        p.as_deref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| default.to_string())
    };
    vec![
        ("command".into(), "tau calibrate".into()),
        ("measurements".into(), a.measurements.display().to_string()),
        (
            "geometry".into(),
            path(&a.geometry, "built-in nominal 6-link geometry"),
        ),
        ("validation".into(), path(&a.validation, "none")),
        ("error model".into(), run.model.name().to_string()),
        ("solver".into(), a.solver.to_string()),
        ("residual".into(), a.residual.as_str().to_string()),
        ("restarts".into(), a.restarts.to_string()),
        ("seed".into(), a.seed.to_string()),
        (
            "bounds".into(),
            path(
                &a.bounds,
                &format!("nominal +- {} mm", a.bound_half_width_mm),
            ),
        ),
        ("tau version".into(), env!("CARGO_PKG_VERSION").to_string()),
    ]
}

/// `tau validate`.
pub fn validate_cmd(a: &ValidateArgs) -> anyhow::Result<ExitCode> {
    let kin = load_kinematics(a.geometry.as_deref(), a.angles)?;
    let ms = read_nonempty_measurements(&a.measurements)?;
    let v = validate(&kin, &ms).map_err(validate_failure)?;
    let text = match a.format {
        Format::Json => serde_json::to_string_pretty(&v)? + "\n",
        _ => format!(
            "{} poses: rms_um {:.3}, max_um {:.3}, mean_um {:.3}\nper axis rms_um x {:.3} y {:.3} z {:.3}; max_um x {:.3} y {:.3} z {:.3}\n",
            v.poses,
            v.rms_um,
            v.max_um,
            v.mean_um,
            v.per_axis_rms_um[0],
            v.per_axis_rms_um[1],
            v.per_axis_rms_um[2],
            v.per_axis_max_um[0],
            v.per_axis_max_um[1],
            v.per_axis_max_um[2]
        ),
    };
    emit(a.output.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}
