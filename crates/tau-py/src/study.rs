//! `tau.simulate`, `tau.validate`, `tau.plan`, `tau.observability` and the measurement files:
//! each a call of the library function the CLI's command calls, on numpy arrays or files.

use crate::arrays::{self, from_json, measurement_array, pose_array};
use crate::errors::{Job, input, raise};
use crate::machine::PyMachine;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use tau_data::{read_frame, write_measurements};
use tau_error::{ErrorModel, ErrorModelKind, Noise, Region, ResidualKind, fit_frame, simulate};
use tau_kin::Machine;
use tau_pipeline::{default_error_model, fault};
use tau_plan::{self as plan, Placement, predict_calibrated_validation_in, validate};

fn error_model(name: Option<&str>, machine: &Machine) -> PyResult<ErrorModel> {
    let kind = match name {
        Some(s) => s.parse::<ErrorModelKind>().map_err(input)?,
        None => default_error_model(machine),
    };
    ErrorModel::new(kind, machine).map_err(input)
}

fn non_negative(name: &str, v: f64) -> PyResult<f64> {
    if !v.is_finite() || v < 0.0 {
        return Err(input(format!(
            "{name}: {v} is not a finite number of zero or more"
        )));
    }
    Ok(v)
}

/// `tau.simulate`: measurements of `poses` by the machine `truth` with seeded noise.
#[pyfunction(name = "simulate")]
#[pyo3(signature = (
    poses, *, truth = None, units = "m", tracker_sigma_um = 10.0, encoder_sigma_um = 1.0,
    encoder_resolution_um = 0.0, seed = 1, tracker_frame = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_py<'py>(
    py: Python<'py>,
    poses: &Bound<'py, PyAny>,
    truth: Option<&Bound<'py, PyAny>>,
    units: &str,
    tracker_sigma_um: f64,
    encoder_sigma_um: f64,
    encoder_resolution_um: f64,
    seed: u64,
    tracker_frame: Option<PathBuf>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let truth = PyMachine::from_any(truth)?;
    let machine = truth.machine();
    let (specs, rows) = arrays::poses(poses, machine, units)?;
    let noise = Noise::from_um(
        non_negative("tracker_sigma_um", tracker_sigma_um)?,
        non_negative("encoder_sigma_um", encoder_sigma_um)?,
        non_negative("encoder_resolution_um", encoder_resolution_um)?,
    );
    let frame = match &tracker_frame {
        Some(p) => Some(read_frame(p).map_err(input)?.frame()),
        None => None,
    };
    let ms = py
        .detach(|| simulate(machine, &specs, &noise, seed))
        .map_err(|e| {
            let message = match (&e, &rows) {
                (tau_error::SimulateError::Unreachable { index, .. }, Some(r)) => {
                    format!("{}: {e}", r.origin(index - 1))
                }
                _ => e.to_string(),
            };
            raise(fault::simulate_fault(&e), Job::Reach, message)
        })?;
    // The file gives machine <- tracker; the tracker sees R^T (machine - t).
    let ms = match frame {
        Some(f) => f.inverse().map_measurements(&ms),
        None => ms,
    };
    Ok(measurement_array(py, &ms))
}

/// `tau.validate`: the TCP errors of `machine` on `measurements`, as `tau validate --format
/// json` reports them, with the predicted RMS beside the measured one when the geometry
/// carries the covariance of its calibration.
#[pyfunction(name = "validate")]
#[pyo3(signature = (
    machine, measurements, *, units = "m", frame = None, register = false,
    tracker_sigma_um = None, encoder_sigma_um = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn validate_py<'py>(
    py: Python<'py>,
    machine: &Bound<'py, PyAny>,
    measurements: &Bound<'py, PyAny>,
    units: &str,
    frame: Option<PathBuf>,
    register: bool,
    tracker_sigma_um: Option<f64>,
    encoder_sigma_um: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    if register && frame.is_some() {
        return Err(input(
            "frame and register cannot be used together: a frame file gives the frame, \
             register fits it",
        ));
    }
    if encoder_sigma_um.is_some() && tracker_sigma_um.is_none() {
        return Err(input(
            "encoder_sigma_um needs tracker_sigma_um: the validation shots' noise is given by \
             both (give tracker_sigma_um=0 for encoder noise alone)",
        ));
    }
    let m = PyMachine::from_any(Some(machine))?;
    let kin = m.machine();
    let covariance = m.file.covariance.as_ref();
    if covariance.is_none() && tracker_sigma_um.is_some() {
        return Err(input(
            "tracker_sigma_um sets the noise of the predicted validation RMS, but the geometry \
             carries no covariance to predict from (a geometry written by tau calibrate \
             --output-geometry does)",
        ));
    }
    let noise = match tracker_sigma_um {
        Some(t) => Some(Noise::from_um(
            non_negative("tracker_sigma_um", t)?,
            non_negative("encoder_sigma_um", encoder_sigma_um.unwrap_or(0.0))?,
            0.0,
        )),
        None => None,
    };
    let mut ms = arrays::measurements(measurements, kin, units, "measurements")?;
    // The shots' frame, for the prediction: the tracker stood at its origin.
    let mut placement = Placement::Machine;
    if let Some(p) = &frame {
        let f = read_frame(p).map_err(input)?.frame();
        ms = f.map_measurements(&ms);
        placement = Placement::Frame {
            tracker: f.translation,
        };
    }
    let fit = if register {
        let fit = fit_frame(kin, &ms)
            .map_err(|e| raise(fault::frame_fault(&e), Job::Calibration, e.to_string()))?;
        ms = fit.frame.frame().map_measurements(&ms);
        placement = Placement::Registered {
            tracker: fit.frame.frame().translation,
        };
        Some(fit)
    } else {
        None
    };
    let report = py
        .detach(|| validate(kin, &ms))
        .map_err(|e| raise(fault::validate_fault(&e), Job::Calibration, e.to_string()))?;
    let prediction = match covariance {
        Some(cov) => Some(
            py.detach(|| {
                predict_calibrated_validation_in(kin, cov, &ms, noise.as_ref(), placement)
            })
            .map_err(|e| raise(fault::predict_fault(&e), Job::Calibration, e.to_string()))?,
        ),
        None => None,
    };
    let text = report.to_json_string().map_err(input)?;
    let out = from_json(py, &text)?;
    if let Some(p) = prediction {
        let text = serde_json::to_string(&p).map_err(input)?;
        out.cast::<PyDict>()?
            .update(from_json(py, &text)?.cast::<PyDict>()?.as_mapping())?;
    }
    if let Some(fit) = fit {
        let text = serde_json::to_string(&fit).map_err(input)?;
        out.cast::<PyDict>()?
            .set_item("registration", from_json(py, &text)?)?;
    }
    Ok(out)
}

fn region(kin: &Machine, min: [f64; 3], max: [f64; 3]) -> PyResult<Region> {
    let region = Region::new(min, max)
        .map_err(|e| raise(fault::path_fault(&e), Job::Planning, e.to_string()))?;
    // A corner that can only be millimetres is refused, as `tau plan` refuses it.
    for (name, corner) in [("min", region.at([0.0; 3])), ("max", region.at([1.0; 3]))] {
        kin.check_plausible_tcp(&corner)
            .map_err(|e| input(format!("{name}: {e}")))?;
    }
    Ok(region)
}

/// `tau.plan`: `count` poses chosen from `candidates` random valid poses in the box for the
/// observability of the error model's parameters (D-optimal, greedy plus exchange); with
/// `target_um`, as `tau plan --target-um`: poses chosen one by one until the predicted RMS
/// TCP error over the workspace grid is at most the target, for an identification with the
/// noise `tracker_sigma_um`, `encoder_sigma_um` (defaults 10 and 1 um).
#[pyfunction(name = "plan")]
#[pyo3(signature = (
    machine = None, *, error_model = None, candidates = 400, count = None, seed = 1,
    min = [0.9, -0.1, 0.9], max = [1.9, 0.4, 1.4], config = [1, 1, 1], max_condition = 100.0,
    residual = "joint", target_um = None, tracker_sigma_um = None, encoder_sigma_um = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn plan_py<'py>(
    py: Python<'py>,
    machine: Option<&Bound<'py, PyAny>>,
    error_model: Option<&str>,
    candidates: usize,
    count: Option<usize>,
    seed: u64,
    min: [f64; 3],
    max: [f64; 3],
    config: [u8; 3],
    max_condition: f64,
    residual: &str,
    target_um: Option<f64>,
    tracker_sigma_um: Option<f64>,
    encoder_sigma_um: Option<f64>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
    if target_um.is_some() && count.is_some() {
        return Err(input(
            "count and target_um cannot be used together: the target decides the count",
        ));
    }
    if target_um.is_none()
        && let Some(name) = [
            (tracker_sigma_um.is_some(), "tracker_sigma_um"),
            (encoder_sigma_um.is_some(), "encoder_sigma_um"),
        ]
        .iter()
        .find_map(|(given, name)| given.then_some(*name))
    {
        return Err(input(format!(
            "{name} is the noise of a plan to a target: it needs target_um"
        )));
    }
    let m = PyMachine::from_any(machine)?;
    let kin = m.machine();
    let model = self::error_model(error_model, kin)?;
    let residual: ResidualKind = residual.parse().map_err(input)?;
    let config = tau_kin::Config::new(config).map_err(input)?;
    if !(max_condition.is_finite() && max_condition > 0.0) {
        return Err(input(format!(
            "max_condition: {max_condition} is not positive"
        )));
    }
    let region = region(kin, min, max)?;
    let planning =
        |e: tau_plan::PlanError| raise(fault::plan_fault(&e), Job::Planning, e.to_string());
    if let Some(target_um) = target_um {
        let noise = Noise::from_um(
            non_negative(
                "tracker_sigma_um",
                tracker_sigma_um.unwrap_or(plan::DEFAULT_TRACKER_SIGMA_UM),
            )?,
            non_negative(
                "encoder_sigma_um",
                encoder_sigma_um.unwrap_or(plan::DEFAULT_ENCODER_SIGMA_UM),
            )?,
            0.0,
        );
        let planned = py
            .detach(|| {
                plan::plan_region_to_target(
                    &model,
                    &region,
                    candidates,
                    config,
                    max_condition,
                    seed,
                    residual,
                    &noise,
                    target_um,
                )
            })
            .map_err(planning)?;
        let text = serde_json::to_string(&planned).map_err(input)?;
        return Ok((pose_array(py, &planned.pose_specs()), from_json(py, &text)?));
    }
    let selection = py
        .detach(|| {
            plan::plan(
                &model,
                &region,
                candidates,
                count.unwrap_or(40),
                config,
                max_condition,
                seed,
                residual,
            )
        })
        .map_err(planning)?;
    let text = serde_json::to_string(&selection).map_err(input)?;
    Ok((
        pose_array(py, &selection.pose_specs()),
        from_json(py, &text)?,
    ))
}

/// `tau.observability`: the observability indices of the error model's parameters over
/// `poses`, as `tau observability --format json` reports them.
#[pyfunction(name = "observability")]
#[pyo3(signature = (poses, *, machine = None, error_model = None, residual = "joint", units = "m"))]
pub fn observability_py<'py>(
    py: Python<'py>,
    poses: &Bound<'py, PyAny>,
    machine: Option<&Bound<'py, PyAny>>,
    error_model: Option<&str>,
    residual: &str,
    units: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let m = PyMachine::from_any(machine)?;
    let kin = m.machine();
    let model = self::error_model(error_model, kin)?;
    let residual: ResidualKind = residual.parse().map_err(input)?;
    let (specs, rows) = arrays::poses(poses, kin, units)?;
    let o = py
        .detach(|| plan::observability(&model, &specs, residual))
        .map_err(|e| {
            let message = match (&e, &rows) {
                (tau_plan::PlanError::Path(tau_error::PathError::Pose { index, .. }), Some(r)) => {
                    format!("{}: {e}", r.origin(index - 1))
                }
                _ => e.to_string(),
            };
            raise(fault::plan_fault(&e), Job::Planning, message)
        })?;
    let text = serde_json::to_string(&o).map_err(input)?;
    from_json(py, &text)
}

/// `tau.read_measurements`: a measurements file as an `(n, 9)` array (metres).
#[pyfunction(name = "read_measurements")]
#[pyo3(signature = (path, *, units = "m", machine = None))]
pub fn read_measurements_py<'py>(
    py: Python<'py>,
    path: PathBuf,
    units: &str,
    machine: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = PyMachine::from_any(machine)?;
    let path = path.into_pyobject(py)?;
    let ms = arrays::measurements(path.as_any(), m.machine(), units, "measurements")?;
    Ok(measurement_array(py, &ms))
}

/// `tau.write_measurements`: an `(n, 9)` array as the CSV text `tau simulate` writes.
#[pyfunction(name = "write_measurements")]
pub fn write_measurements_py(measurements: &Bound<'_, PyAny>) -> PyResult<String> {
    if measurements.extract::<PathBuf>().is_ok() {
        return Err(input(
            "write_measurements takes an (n, 9) array, not a path",
        ));
    }
    let nominal = Machine::links_nominal();
    let ms = arrays::measurements(measurements, &nominal, "m", "measurements")?;
    Ok(write_measurements(&ms))
}

/// `tau.write_poses`: an `(n, 3)` or `(n, 6)` array as the CSV text `tau plan` writes.
#[pyfunction(name = "write_poses")]
pub fn write_poses_py(poses: &Bound<'_, PyAny>) -> PyResult<String> {
    if poses.extract::<PathBuf>().is_ok() {
        return Err(input(
            "write_poses takes an (n, 3) or (n, 6) array, not a path",
        ));
    }
    let nominal = Machine::links_nominal();
    let (specs, _) = arrays::poses(poses, &nominal, "m")?;
    Ok(tau_data::write_poses(&specs))
}
