//! numpy arrays and files in, library values out: rows of three numbers, poses (`x, y, z[, c1,
//! c2, c3]`) and measurements (`x, y, z, q1, q2, q3, c1, c2, c3`), each checked finite with the
//! row and column named; and the measurements and poses back as arrays.

use crate::errors::input;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray2, PyArrayLikeDyn};
use pyo3::prelude::*;
use std::path::PathBuf;
use tau_data::{
    Declared, LengthUnit, Measurement, PoseRows, PoseSpec, check_measurement_units,
    check_pose_units, input_name, read_measurements_in, read_pose_rows_in,
};
use tau_kin::{Config, Machine, Vec3};

/// A 2-D array of `what` with one of the widths `widths` (a 1-D array of the first width is one
/// row), as rows; every value finite.
pub fn rows(
    array: &PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    what: &str,
    columns: &[&str],
    widths: &[usize],
) -> PyResult<Vec<Vec<f64>>> {
    let a = array.as_array();
    let shape = a.shape().to_vec();
    let (n, w) = match shape.as_slice() {
        [w] if *w == widths[0] => (1, *w),
        [n, w] if widths.contains(w) => (*n, *w),
        _ => {
            let want: Vec<String> = widths.iter().map(|w| format!("(n, {w})")).collect();
            return Err(input(format!(
                "{what}: an array of shape {} is needed, got shape {shape:?}",
                want.join(" or ")
            )));
        }
    };
    let flat: Vec<f64> = a.iter().copied().collect();
    let mut out = Vec::with_capacity(n);
    for r in 0..n {
        let row = flat[r * w..(r + 1) * w].to_vec();
        if let Some(c) = row.iter().position(|v| !v.is_finite()) {
            return Err(input(format!(
                "{what} row {r}, column {}: {} is not a finite number",
                columns[c], row[c]
            )));
        }
        out.push(row);
    }
    Ok(out)
}

/// Points of three finite numbers: an `(n, 3)` array or one `(3,)` point, without a copy per
/// row (the kinematics take thousands).
pub fn points(
    array: &PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    what: &str,
    columns: &[&str; 3],
) -> PyResult<Vec<Vec3>> {
    let a = array.as_array();
    let shape = a.shape().to_vec();
    if !matches!(shape.as_slice(), [3] | [_, 3]) {
        return Err(input(format!(
            "{what}: an array of shape (n, 3) is needed, got shape {shape:?}"
        )));
    }
    let flat: Vec<f64> = match a.as_slice() {
        Some(s) => s.to_vec(),
        None => a.iter().copied().collect(),
    };
    let mut out = Vec::with_capacity(flat.len() / 3);
    for (r, p) in flat.chunks_exact(3).enumerate() {
        if let Some(c) = p.iter().position(|v| !v.is_finite()) {
            return Err(input(format!(
                "{what} row {r}, column {}: {} is not a finite number",
                columns[c], p[c]
            )));
        }
        out.push(Vec3::new(p[0], p[1], p[2]));
    }
    Ok(out)
}

/// Configuration bits from three numbers of row `r` (each 0 or 1).
pub fn config(bits: &[f64], what: &str, r: usize) -> PyResult<Config> {
    let mut b = [0u8; 3];
    for k in 0..3 {
        if bits[k] != 0.0 && bits[k] != 1.0 {
            return Err(input(format!(
                "{what} row {r}, column c{}: {} is not a configuration bit (0 or 1)",
                k + 1,
                bits[k]
            )));
        }
        b[k] = bits[k] as u8;
    }
    Config::new(b).map_err(input)
}

/// The configurations of `n` rows: one `(3,)` for all, `(n, 3)` one each, or `None`: 1,1,1.
pub fn configs(
    array: Option<PyArrayLikeDyn<'_, f64, AllowTypeChange>>,
    n: usize,
) -> PyResult<Vec<Config>> {
    let Some(array) = array else {
        return Ok(vec![Config::default(); n]);
    };
    let rows = rows(&array, "config", &["c1", "c2", "c3"], &[3])?;
    let list: Vec<Config> = rows
        .iter()
        .enumerate()
        .map(|(r, b)| config(b, "config", r))
        .collect::<PyResult<_>>()?;
    match list.len() {
        1 => Ok(vec![list[0]; n]),
        m if m == n => Ok(list),
        m => Err(input(format!(
            "config: {m} rows for {n} poses; give one configuration (3,) or one per pose (n, 3)"
        ))),
    }
}

/// A vector of a row of three.
pub fn vec3(r: &[f64]) -> Vec3 {
    Vec3::new(r[0], r[1], r[2])
}

/// Rows of three as an `(n, 3)` array.
pub fn array3<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    Array2::from_shape_vec((rows.len(), 3), flat)
        .expect("n rows of 3")
        .into_pyarray(py)
}

/// The unit of a file, by its name (m, mm, um, in).
pub fn declared(units: &str) -> PyResult<Declared> {
    let unit: LengthUnit = units.parse().map_err(input)?;
    Ok(Declared::new(unit, "units"))
}

/// Poses given as a file (CSV `x,y,z[,c1,c2,c3]`, in `units`, checked for `machine`) or an
/// array `(n, 3)` or `(n, 6)` (metres, configuration bits in the last three columns).
pub fn poses(
    source: &Bound<'_, PyAny>,
    machine: &Machine,
    units: &str,
) -> PyResult<(Vec<PoseSpec>, Option<PoseRows>)> {
    if let Ok(path) = source.extract::<PathBuf>() {
        let declared = declared(units)?;
        let rows = read_pose_rows_in(&path, declared.unit).map_err(input)?;
        if rows.poses.is_empty() {
            return Err(input(format!(
                "{}: 0 data rows, at least 1 needed",
                input_name(&path)
            )));
        }
        check_pose_units(machine, &rows, &declared).map_err(input)?;
        return Ok((rows.poses.clone(), Some(rows)));
    }
    let array: PyArrayLikeDyn<'_, f64, AllowTypeChange> = source.extract()?;
    let columns = ["x", "y", "z", "c1", "c2", "c3"];
    let rows = rows(&array, "poses", &columns, &[3, 6])?;
    if rows.is_empty() {
        return Err(input("poses: 0 rows, at least 1 needed"));
    }
    let poses = rows
        .iter()
        .enumerate()
        .map(|(r, row)| {
            let config = if row.len() == 6 {
                config(&row[3..], "poses", r)?
            } else {
                Config::default()
            };
            Ok(PoseSpec::new(vec3(row), config))
        })
        .collect::<PyResult<_>>()?;
    Ok((poses, None))
}

/// The columns of a measurements array.
pub const MEASUREMENT_COLUMNS: [&str; 9] = ["x", "y", "z", "q1", "q2", "q3", "c1", "c2", "c3"];

/// Measurements given as a file (CSV as `tau calibrate` reads it, in `units`, checked for
/// `machine`) or an array `(n, 9)`: x, y, z, q1, q2, q3 (metres), c1, c2, c3.
pub fn measurements(
    source: &Bound<'_, PyAny>,
    machine: &Machine,
    units: &str,
    what: &str,
) -> PyResult<Vec<Measurement>> {
    if let Ok(path) = source.extract::<PathBuf>() {
        let declared = declared(units)?;
        let ms = read_measurements_in(&path, declared.unit).map_err(input)?;
        if ms.is_empty() {
            return Err(input(format!(
                "{}: 0 data rows, at least 1 needed",
                input_name(&path)
            )));
        }
        check_measurement_units(machine, &ms, &declared).map_err(input)?;
        return Ok(ms);
    }
    let array: PyArrayLikeDyn<'_, f64, AllowTypeChange> = source.extract()?;
    let rows = rows(&array, what, &MEASUREMENT_COLUMNS, &[9])?;
    if rows.is_empty() {
        return Err(input(format!("{what}: 0 rows, at least 1 needed")));
    }
    rows.iter()
        .enumerate()
        .map(|(r, row)| {
            let config = config(&row[6..], what, r)?;
            Ok(Measurement::new(vec3(row), vec3(&row[3..6]), config))
        })
        .collect()
}

/// Measurements as an `(n, 9)` array: x, y, z, q1, q2, q3, c1, c2, c3.
pub fn measurement_array<'py>(py: Python<'py>, ms: &[Measurement]) -> Bound<'py, PyArray2<f64>> {
    let mut flat = Vec::with_capacity(ms.len() * 9);
    for m in ms {
        flat.extend(m.tcp.iter());
        flat.extend(m.q.iter());
        flat.extend(m.config.bits().iter().map(|&b| f64::from(b)));
    }
    Array2::from_shape_vec((ms.len(), 9), flat)
        .expect("n rows of 9")
        .into_pyarray(py)
}

/// Poses as an `(n, 6)` array: x, y, z, c1, c2, c3.
pub fn pose_array<'py>(py: Python<'py>, poses: &[PoseSpec]) -> Bound<'py, PyArray2<f64>> {
    let mut flat = Vec::with_capacity(poses.len() * 6);
    for p in poses {
        flat.extend(p.tcp.iter());
        flat.extend(p.config.bits().iter().map(|&b| f64::from(b)));
    }
    Array2::from_shape_vec((poses.len(), 6), flat)
        .expect("n rows of 6")
        .into_pyarray(py)
}

/// A JSON text as Python objects (`json.loads`).
pub fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}
