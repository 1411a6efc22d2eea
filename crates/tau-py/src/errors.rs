//! The exception classes of `tau` and the one conversion of library errors into them: a
//! library error's [`Fault`] picks the class (input: exit code 2 in the CLI; a job that could
//! not be done: exit code 1), its message is the CLI's.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use tau_pipeline::fault::Fault;

create_exception!(
    tau,
    TauError,
    PyException,
    "Base class of every error tau raises; `exit_code` is the code the CLI exits with."
);
create_exception!(
    tau,
    InputError,
    TauError,
    "Unusable input or settings (the CLI's exit code 2): a malformed file, a NaN, a bad unit, \
     settings that cannot be used together."
);
create_exception!(
    tau,
    JobError,
    TauError,
    "The job could not be done although the input was usable (the CLI's exit code 1)."
);
create_exception!(
    tau,
    ReachError,
    JobError,
    "A pose the machine cannot reach, or readings outside a track's range (exit code 1)."
);
create_exception!(
    tau,
    CalibrationError,
    JobError,
    "An identification, validation or registration that could not be done (exit code 1)."
);
create_exception!(
    tau,
    PlanningError,
    JobError,
    "Poses that could not be planned (exit code 1)."
);

/// Which exit-1 class a failed job raises.
#[derive(Clone, Copy, Debug)]
pub enum Job {
    /// [`ReachError`].
    Reach,
    /// [`CalibrationError`].
    Calibration,
    /// [`PlanningError`].
    Planning,
}

/// The exception of a failure of `fault`, with `message`.
pub fn raise(fault: Fault, job: Job, message: impl Into<String>) -> PyErr {
    let message = message.into();
    match (fault, job) {
        (Fault::Input, _) => InputError::new_err(message),
        (Fault::Job, Job::Reach) => ReachError::new_err(message),
        (Fault::Job, Job::Calibration) => CalibrationError::new_err(message),
        (Fault::Job, Job::Planning) => PlanningError::new_err(message),
    }
}

/// An [`InputError`] with the error's message (errors that are always input: unreadable
/// files, bad settings, models that do not fit).
pub fn input(e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(e.to_string())
}

/// Adds the classes to the module, each with its `exit_code`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let classes = [
        ("TauError", py.get_type::<TauError>(), None),
        ("InputError", py.get_type::<InputError>(), Some(2)),
        ("JobError", py.get_type::<JobError>(), Some(1)),
        ("ReachError", py.get_type::<ReachError>(), Some(1)),
        (
            "CalibrationError",
            py.get_type::<CalibrationError>(),
            Some(1),
        ),
        ("PlanningError", py.get_type::<PlanningError>(), Some(1)),
    ];
    for (name, class, code) in classes {
        if let Some(code) = code {
            class.setattr("exit_code", code)?;
        }
        m.add(name, class)?;
    }
    Ok(())
}
