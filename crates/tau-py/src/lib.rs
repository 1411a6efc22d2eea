//! The Python package `tau`: the tau libraries (geometry, kinematics, simulation, planning,
//! calibration) on numpy arrays and files, for studies scripted in Python. It exposes the
//! library layer, not the CLI: each function calls the library function the CLI's command
//! calls, with the same settings, results and messages. Long work runs with the GIL released.

mod arrays;
mod calibrate;
mod errors;
mod machine;
mod study;

use pyo3::prelude::*;

/// The native module `tau._tau`; the package `tau` re-exports it.
#[pymodule]
fn _tau(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<machine::PyMachine>()?;
    m.add_class::<calibrate::PyCalibration>()?;
    m.add_function(wrap_pyfunction!(calibrate::calibrate_py, m)?)?;
    m.add_function(wrap_pyfunction!(study::simulate_py, m)?)?;
    m.add_function(wrap_pyfunction!(study::validate_py, m)?)?;
    m.add_function(wrap_pyfunction!(study::plan_py, m)?)?;
    m.add_function(wrap_pyfunction!(study::observability_py, m)?)?;
    m.add_function(wrap_pyfunction!(study::read_measurements_py, m)?)?;
    m.add_function(wrap_pyfunction!(study::write_measurements_py, m)?)?;
    m.add_function(wrap_pyfunction!(study::write_poses_py, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The error models' names from the library's one list, so the package cannot drift from it.
    let names = pyo3::types::PyTuple::new(m.py(), tau_error::ErrorModelKind::names())?;
    m.add("ERROR_MODELS", names)?;
    Ok(())
}
