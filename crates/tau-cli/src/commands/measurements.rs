//! `tau measurements merge`.

use crate::output::emit;
use crate::values::{MergeJob, print_notes};
use std::process::ExitCode;
use tau_data::{SessionFile, input_name, merge_files, write_measurements};

/// `tau measurements merge`: the measurements of a session, joined by id, written whole or not
/// at all.
pub fn merge(job: &MergeJob) -> anyhow::Result<ExitCode> {
    let tracker = SessionFile {
        path: &job.tracker.0,
        unit: job.tracker.1,
        dialect: &job.tracker_dialect,
    };
    let encoders = SessionFile {
        path: &job.encoders.0,
        unit: job.encoders.1,
        dialect: &job.encoder_dialect,
    };
    let merged = merge_files(&job.machine, tracker, encoders, &job.options)?;
    print_notes(&merged.notes);
    let ms = merged.measurements;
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
