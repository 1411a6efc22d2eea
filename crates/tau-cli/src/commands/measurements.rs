//! `tau measurements merge`.

use crate::output::emit;
use crate::values::MergeJob;
use std::process::ExitCode;
use tau_error::{merge as join, write_measurements};

/// `tau measurements merge`: the measurements of a session, joined by id, written whole or not
/// at all.
pub fn merge(job: &MergeJob) -> anyhow::Result<ExitCode> {
    let (tracker, encoders) = &job.names;
    let ms = join(&job.tracker, &job.encoders, tracker, encoders)?;
    emit(job.output.as_deref(), &write_measurements(&ms))?;
    if job.output.is_some() {
        eprintln!(
            "{} measurements: {tracker} joined with {encoders} by id",
            ms.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}
