//! `tau.calibrate` and its result: the settings of `tau calibrate` as keyword arguments,
//! turned into the library's values by [`CalibrateSettings`] (the CLI's one conversion), run by
//! [`tau_pipeline::calibrate`], recorded by [`ResultFile`] as `tau calibrate --output` writes it.

use crate::arrays::from_json;
use crate::errors::{Job, input, raise};
use crate::machine::{Origin, PyMachine};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;
use tau_error::{OutlierAction, PriorKind, ResidualKind, SolverKind, TrackerMpe};
use tau_pipeline::fault::{self, Fault};
use tau_pipeline::{
    CalibrateSettings, CalibrationRun, FrameMode, FramedModel, ResultFile, Source, Sources,
    accuracy, calibrate,
};

/// A calibration: the run and its result document.
#[pyclass(name = "Calibration", module = "tau", frozen)]
pub struct PyCalibration {
    run: CalibrationRun,
    result: ResultFile,
}

fn parsed<T: std::str::FromStr>(name: Option<&str>) -> PyResult<Option<T>>
where
    T::Err: std::fmt::Display,
{
    name.map(|s| s.parse::<T>().map_err(input)).transpose()
}

/// How a result's inputs name a source given as a path or as an array.
fn source(s: &Bound<'_, PyAny>) -> Option<PathBuf> {
    s.extract::<PathBuf>().ok()
}

/// A file, or an array by its label.
fn file_or_array(p: &Option<PathBuf>) -> Source<'_> {
    match p {
        Some(p) => Source::File(p.as_path()),
        None => Source::Memory("numpy array"),
    }
}

/// `tau.calibrate`: see the stub for the arguments.
#[pyfunction(name = "calibrate")]
#[pyo3(signature = (
    measurements, *, geometry = None, validation = None, units = "m", error_model = None,
    frame = None, solver = "lm", residual = "joint", restarts = 1, seed = None, bounds = None,
    bound_half_width_mm = None, tracker_sigma_um = None, tracker_mpe = None,
    encoder_sigma_um = None, outliers = None, prior = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate_py(
    py: Python<'_>,
    measurements: &Bound<'_, PyAny>,
    geometry: Option<&Bound<'_, PyAny>>,
    validation: Option<&Bound<'_, PyAny>>,
    units: &str,
    error_model: Option<&str>,
    frame: Option<&str>,
    solver: &str,
    residual: &str,
    restarts: usize,
    seed: Option<u64>,
    bounds: Option<PathBuf>,
    bound_half_width_mm: Option<f64>,
    tracker_sigma_um: Option<f64>,
    tracker_mpe: Option<&str>,
    encoder_sigma_um: Option<f64>,
    outliers: Option<&str>,
    prior: Option<&str>,
) -> PyResult<PyCalibration> {
    for (name, v) in [
        ("bound_half_width_mm", bound_half_width_mm),
        ("tracker_sigma_um", tracker_sigma_um),
        ("encoder_sigma_um", encoder_sigma_um),
    ] {
        match v {
            Some(v) if !v.is_finite() => {
                return Err(input(format!("{name}: {v} is not a finite number")));
            }
            Some(v) if v < 0.0 || (name == "bound_half_width_mm" && v == 0.0) => {
                return Err(input(format!("{name}: {v} is not positive")));
            }
            _ => {}
        }
    }
    let settings = CalibrateSettings {
        error_model: parsed(error_model)?,
        frame: parsed::<FrameMode>(frame)?,
        output_frame: false,
        solver: solver.parse::<SolverKind>().map_err(input)?,
        residual: residual.parse::<ResidualKind>().map_err(input)?,
        restarts,
        seed,
        bounds,
        bound_half_width_mm,
        tracker_sigma_um,
        tracker_mpe: parsed::<TrackerMpe>(tracker_mpe)?,
        encoder_sigma_um,
        outliers: parsed::<OutlierAction>(outliers)?,
        prior: parsed::<PriorKind>(prior)?,
    };
    settings.check().map_err(input)?;
    let nominal = PyMachine::from_any(geometry)?;
    let model = settings.error_model(nominal.machine()).map_err(input)?;
    let frame = settings.frame_mode(&model).map_err(input)?;
    let kin = model.nominal_kinematics();
    let ms = crate::arrays::measurements(measurements, kin, units, "measurements")?;
    let vs = match validation {
        Some(v) => Some(crate::arrays::measurements(v, kin, units, "validation")?),
        None => None,
    };
    let m_path = source(measurements);
    let v_path = validation.and_then(source);
    let name = m_path
        .as_deref()
        .map(tau_data::input_name)
        .unwrap_or_else(|| "measurements".to_string());
    let framed = FramedModel::new(model, frame, &ms).map_err(|e| {
        raise(
            fault::frame_fault(&e),
            Job::Calibration,
            format!("{name}: {e}"),
        )
    })?;
    let options = settings.identify_options(framed.model()).map_err(input)?;
    let geometry_source = match (&nominal.origin, geometry) {
        (_, None) => None,
        (Origin::File(p), Some(_)) => Some(Source::File(p.as_path())),
        (Origin::Label(l), Some(_)) => Some(Source::Memory(l.as_str())),
    };
    let sources = Sources {
        measurements: file_or_array(&m_path),
        geometry: geometry_source,
        validation: validation.map(|_| file_or_array(&v_path)),
    };
    let inputs = settings.inputs(&sources, framed.model(), frame);
    let (run, result) = py
        .detach(|| {
            let run = calibrate(framed, &ms, vs.as_deref(), &options)?;
            let acc = accuracy(&run, &ms, vs.as_deref(), options.noise.as_ref());
            let result = ResultFile::from_run(&run, inputs).with_accuracy(acc);
            Ok::<_, tau_pipeline::PipelineError>((run, result))
        })
        .map_err(|e| raise(fault::pipeline_fault(&e), Job::Calibration, e.to_string()))?;
    Ok(PyCalibration { run, result })
}

/// An option's values as a float array, NaN where there is none.
fn nan(v: impl IntoIterator<Item = Option<f64>>) -> Vec<f64> {
    v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect()
}

#[pymethods]
impl PyCalibration {
    /// The parameters' names, in model order.
    #[getter]
    fn names(&self) -> Vec<String> {
        let c = &self.run.calibration;
        c.parameters.iter().map(|p| p.name.clone()).collect()
    }

    /// The estimated parameters (metres, radians), in model order.
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.run.calibration.estimate()).into_pyarray(py)
    }

    /// The nominal parameters, in model order.
    #[getter]
    fn nominal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let c = &self.run.calibration;
        let v: Vec<f64> = c.parameters.iter().map(|p| p.nominal).collect();
        Array1::from(v).into_pyarray(py)
    }

    /// The standard deviations, NaN for the fixed parameters.
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(nan(self.run.calibration.std())).into_pyarray(py)
    }

    /// The correlation matrix, NaN in the rows and columns of the fixed parameters.
    #[getter]
    fn correlation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = &self.run.calibration.correlation;
        let n = c.len();
        let flat = nan(c.iter().flatten().copied());
        let a = Array2::from_shape_vec((n, n), flat).map_err(input)?;
        Ok(a.into_pyarray(py))
    }

    /// The parameters held at nominal: (name, reason).
    #[getter]
    fn fixed(&self) -> Vec<(String, String)> {
        let c = &self.run.calibration;
        c.fixed
            .iter()
            .map(|f| (f.name.clone(), f.reason.clone()))
            .collect()
    }

    /// The number of identifiable parameters.
    #[getter]
    fn rank(&self) -> usize {
        self.run.calibration.rank
    }

    /// The solver's statistics (evaluations, iterations, stop reason, runs, ...).
    #[getter]
    fn solver<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.run.calibration.stats).map_err(input)?;
        from_json(py, &text)
    }

    /// The RMS residual at nominal and at the estimate, metres.
    #[getter]
    fn rms(&self) -> (f64, f64) {
        let c = &self.run.calibration;
        (c.rms_before, c.rms_after)
    }

    /// The validation of the nominal and the calibrated machine (dicts), if a validation set
    /// was given.
    #[getter]
    fn validation<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>> {
        match &self.run.validation {
            None => Ok(None),
            Some((before, after)) => {
                // As the result document holds them.
                let b = serde_json::to_string(before).map_err(input)?;
                let a = serde_json::to_string(after).map_err(input)?;
                Ok(Some((from_json(py, &b)?, from_json(py, &a)?)))
            }
        }
    }

    /// The warnings of the identification.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.run.calibration.warnings.clone()
    }

    /// The calibrated machine (with the covariance of its estimated parameters).
    #[getter]
    fn calibrated(&self) -> PyResult<PyMachine> {
        let text = self.run.geometry_json();
        let file = tau_plan::parse_geometry(&text, tau_kin::AngleReading::Radians)
            .map_err(|e| raise(Fault::Input, Job::Calibration, e.to_string()))?;
        Ok(PyMachine {
            file,
            origin: Origin::Label("calibrated geometry".to_string()),
        })
    }

    /// The result document, byte for byte what `tau calibrate --output` writes.
    fn to_json(&self) -> PyResult<String> {
        Ok(self.result.to_json_string().map_err(input)? + "\n")
    }

    /// The result document as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.to_json()?)
    }

    /// The calibrated geometry's file, as `tau calibrate --output-geometry` writes it.
    fn geometry_json(&self) -> String {
        self.run.geometry_json()
    }

    /// The estimated frame's file, as `tau calibrate --output-frame` writes it: the identity
    /// with its test where `--frame auto` held it there; `None` with `--frame machine`.
    fn frame_json(&self) -> Option<String> {
        self.run.frame.as_ref().map(|f| f.to_json_string())
    }

    fn __repr__(&self) -> String {
        let c = &self.run.calibration;
        format!(
            "tau.Calibration({}, rank {}, rms {:.3} -> {:.3} um)",
            c.error_model.as_str(),
            c.rank,
            c.rms_before * 1e6,
            c.rms_after * 1e6
        )
    }
}
