//! `tau measurements merge`.

use crate::output::emit;
use crate::values::MergeJob;
use std::process::ExitCode;
use tau_data::{SessionFile, input_name, merge_files, write_measurements};

/// `tau measurements merge`: the measurements of a session, joined by id, written whole or not
/// at all.
pub fn merge(job: &MergeJob) -> anyhow::Result<ExitCode> {
    let tracker = SessionFile {
        path: &job.tracker.0,
        declared: job.tracker.1,
    };
    let encoders = SessionFile {
        path: &job.encoders.0,
        declared: job.encoders.1,
    };
    let ms = merge_files(&job.machine, tracker, encoders)?;
    emit(job.output.as_deref(), &write_measurements(&ms))?;
    if job.output.is_some() {
        eprintln!(
            "{} measurements: {} joined with {} by id",
            ms.len(),
            input_name(&job.tracker.0),
            input_name(&job.encoders.0)
        );
    }
    Ok(ExitCode::SUCCESS)
}
