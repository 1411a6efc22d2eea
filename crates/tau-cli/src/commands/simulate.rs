//! `tau simulate`.

use crate::output::{emit, simulate_failure};
use crate::values::SimulateJob;
use std::process::ExitCode;
use tau_data::write_measurements;
use tau_error::simulate;

/// `tau simulate`.
pub fn run(job: &SimulateJob) -> anyhow::Result<ExitCode> {
    let mut ms = simulate(&job.truth, &job.poses.poses, &job.noise, job.seed)
        .map_err(|e| simulate_failure(e, &job.poses))?;
    if let Some(f) = &job.tracker_frame {
        // The file gives machine <- tracker; the tracker sees R^T (machine - t).
        ms = f.inverse().map_measurements(&ms);
    }
    emit(job.output.as_deref(), &write_measurements(&ms))?;
    if job.output.is_some() {
        eprintln!(
            "{} measurements of {} ({}, encoder sigma {} um, seed {})",
            ms.len(),
            job.truth_label,
            job.tracker,
            job.encoder_sigma_um,
            job.seed
        );
    }
    Ok(ExitCode::SUCCESS)
}
