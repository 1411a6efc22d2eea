//! `tau.Machine`: a geometry of either format (from a file, a dict, or built in) and its
//! kinematics on numpy arrays. IK and FK work on the tool point, as `tau ik` and `tau fk` do.

use crate::arrays::{array3, configs, points};
use crate::errors::input;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use tau_data::{input_name, read_input_text};
use tau_kin::{AngleReading, Config, KinError, Machine, Vec3};
use tau_plan::{GeometryFile, parse_geometry};

/// Where a machine came from: how a result's inputs name it, and its file for the checksum.
#[derive(Clone, Debug)]
pub enum Origin {
    /// A geometry file.
    File(PathBuf),
    /// Built in, or made from a dict: the label.
    Label(String),
}

/// A Gantry-Tau geometry (the thesis's 3-DOF model or the 6-link model) and its kinematics.
#[pyclass(name = "Machine", module = "tau", frozen)]
#[derive(Clone, Debug)]
pub struct PyMachine {
    /// The geometry and the covariance a calibrated geometry carries.
    pub file: GeometryFile,
    /// Where it came from.
    pub origin: Origin,
}

/// The angle reading of a thesis geometry by its name.
fn angles(name: Option<&str>) -> PyResult<AngleReading> {
    match name.unwrap_or("radians") {
        "radians" => Ok(AngleReading::Radians),
        "thesis-degrees" => Ok(AngleReading::ThesisDegrees),
        other => Err(input(format!(
            "unknown angle reading {other:?}; expected radians or thesis-degrees"
        ))),
    }
}

impl PyMachine {
    /// The kinematic model.
    pub fn machine(&self) -> &Machine {
        &self.file.machine
    }

    /// A machine without a covariance, labelled.
    pub fn made(machine: Machine, label: &str) -> PyMachine {
        PyMachine {
            file: GeometryFile {
                machine,
                covariance: None,
            },
            origin: Origin::Label(label.to_string()),
        }
    }

    /// The machine of a `Machine`, a path or a dict; `None`: the built-in nominal 6-link.
    pub fn from_any(source: Option<&Bound<'_, PyAny>>) -> PyResult<PyMachine> {
        match source {
            None => Ok(PyMachine::made(
                Machine::links_nominal(),
                "built-in nominal 6-link geometry",
            )),
            Some(s) => match s.cast::<PyMachine>() {
                Ok(m) => Ok(m.get().clone()),
                Err(_) => PyMachine::load(s, None),
            },
        }
    }
}

#[pymethods]
impl PyMachine {
    /// The built-in nominal 6-link machine.
    #[staticmethod]
    fn nominal() -> PyMachine {
        PyMachine::made(Machine::links_nominal(), "built-in nominal 6-link geometry")
    }

    /// The thesis machine (the appendix `setup`), read with `angles`.
    #[staticmethod]
    #[pyo3(signature = (angles = None))]
    fn thesis(angles: Option<&str>) -> PyResult<PyMachine> {
        Ok(PyMachine::made(
            Machine::thesis(self::angles(angles)?),
            "built-in thesis geometry",
        ))
    }

    /// A geometry file (either format, with or without a covariance) or a dict of one;
    /// `angles` reads a thesis geometry (radians or thesis-degrees).
    #[staticmethod]
    #[pyo3(signature = (source, angles = None))]
    fn load(source: &Bound<'_, PyAny>, angles: Option<&str>) -> PyResult<PyMachine> {
        let reading = self::angles(angles)?;
        let (text, name, origin) = if source.is_instance_of::<PyDict>() {
            let py = source.py();
            let text: String = py
                .import("json")?
                .call_method1("dumps", (source,))?
                .extract()?;
            let label = "geometry dict".to_string();
            (text, label.clone(), Origin::Label(label))
        } else {
            let path: PathBuf = source.extract().map_err(|_| {
                input("a geometry is a path (str or os.PathLike), a dict or a tau.Machine")
            })?;
            let text = read_input_text(&path).map_err(input)?;
            (text, input_name(&path), Origin::File(path))
        };
        let file = parse_geometry(&text, reading)
            .map_err(|e| input(format!("{name}: unusable geometry: {e}")))?;
        if angles.is_some() && !matches!(file.machine, Machine::Thesis(_)) {
            return Err(input(format!(
                "angles applies to a thesis geometry only; {name} is a 6-link geometry"
            )));
        }
        Ok(PyMachine { file, origin })
    }

    /// The model family: `thesis` or `links`.
    #[getter]
    fn family(&self) -> &'static str {
        self.machine().family().as_str()
    }

    /// Whether the geometry carries the covariance of a calibration.
    #[getter]
    fn has_covariance(&self) -> bool {
        self.file.covariance.is_some()
    }

    /// The geometry in its file format (with the covariance, if it carries one).
    fn to_json(&self) -> String {
        tau_plan::geometry_json(self.machine(), self.file.covariance.as_ref())
    }

    /// The geometry file as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::arrays::from_json(py, &self.to_json())
    }

    /// Inverse kinematics of the tool point: `tcp` `(n, 3)` (or `(3,)`) metres, `config`
    /// `(3,)` or `(n, 3)` bits (default 1,1,1). Returns the encoder readings `(n, 3)`, metres
    /// (NaN where there is none) and the status of each row (`"ok"` or why not).
    #[pyo3(signature = (tcp, config = None))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        tcp: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        config: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
        let points = points(&tcp, "tcp", &["x", "y", "z"])?;
        let configs = configs(config, points.len())?;
        let machine = self.machine();
        let solved: Vec<Result<Vec3, KinError>> = py.detach(|| {
            points
                .iter()
                .zip(&configs)
                .map(|(t, &c)| machine.ik_tool_joints(t, c).map(|j| j.readings))
                .collect()
        });
        answer(py, &solved)
    }

    /// Forward kinematics of the tool point: encoder `readings` `(n, 3)` (or `(3,)`) metres,
    /// `config` as for `ik`, `near` a guess of the tool point `(3,)` or `(n, 3)` (default the
    /// model's start, the same for every row). Returns the tool point `(n, 3)`, metres (NaN
    /// where there is none) and the status of each row.
    #[pyo3(signature = (readings, config = None, near = None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        readings: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        config: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
        near: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
        let qs = points(&readings, "readings", &["q1", "q2", "q3"])?;
        let n = qs.len();
        let configs: Vec<Config> = configs(config, n)?;
        let machine = self.machine();
        let guesses: Vec<Vec3> = match near {
            None => vec![machine.default_tool_guess(); n],
            Some(a) => {
                let g = points(&a, "near", &["x", "y", "z"])?;
                match g.len() {
                    1 => vec![g[0]; n],
                    m if m == n => g,
                    m => {
                        return Err(input(format!(
                            "near: {m} rows for {n} readings; give one guess (3,) or one per \
                             row (n, 3)"
                        )));
                    }
                }
            }
        };
        let solved: Vec<Result<Vec3, KinError>> = py.detach(|| {
            qs.iter()
                .zip(&configs)
                .zip(&guesses)
                .map(|((q, &c), guess)| {
                    // Readings are what encoders show; the kinematics take true positions.
                    let positions = machine.positions_from_readings(q);
                    machine.check_range(&positions, &positions)?;
                    machine.fk_tool_pose(&positions, c, guess).map(|p| p.tcp)
                })
                .collect()
        });
        answer(py, &solved)
    }

    fn __repr__(&self) -> String {
        let from = match &self.origin {
            Origin::File(p) => input_name(p),
            Origin::Label(l) => l.clone(),
        };
        format!("tau.Machine({}, {from})", self.family())
    }
}

/// The values `(n, 3)` (NaN rows where unsolved) and the status array of solved rows.
fn answer<'py>(
    py: Python<'py>,
    solved: &[Result<Vec3, KinError>],
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
    let values: Vec<[f64; 3]> = solved
        .iter()
        .map(|r| match r {
            Ok(v) => [v[0], v[1], v[2]],
            Err(_) => [f64::NAN; 3],
        })
        .collect();
    // One "ok" object shared by every solved row: a status array costs a reference each.
    let ok = PyString::intern(py, "ok").into_any().unbind();
    let status: Vec<Py<PyAny>> = solved
        .iter()
        .map(|r| match r {
            Ok(_) => Ok(ok.clone_ref(py)),
            Err(e) => Ok(PyString::new(py, &e.to_string()).into_any().unbind()),
        })
        .collect::<PyResult<_>>()?;
    let status = PyArray1::from_vec(py, status).into_any();
    Ok((array3(py, &values), status))
}
