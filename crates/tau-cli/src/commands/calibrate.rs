//! `tau calibrate`.

use crate::flags::SummaryFormat;
use crate::output::report::write_report;
use crate::output::summary::summary_text;
use crate::output::{emit, outlier_warnings, pipeline_failure, spinner};
use crate::values::CalibrateJob;
use std::process::ExitCode;
use tau_error::{ResultFile, calibrate, write_atomic};

/// `tau calibrate`.
pub fn run(job: CalibrateJob) -> anyhow::Result<ExitCode> {
    let bar = spinner(job.quiet, &format!("calibrating {}", job.model.name()));
    let run = calibrate(
        job.model,
        &job.measurements,
        job.validation.as_deref(),
        &job.options,
    );
    bar.finish_and_clear();
    let run = run.map_err(pipeline_failure)?;
    for flag in &run.out_of_range {
        eprintln!("warning: {}", flag.message);
    }
    if let Some((_, after)) = &run.validation {
        eprint!("{}", outlier_warnings(after));
    }
    let result = ResultFile::from_run(&run, job.inputs);
    let json = result.to_json_string()? + "\n";
    if let Some(p) = &job.output {
        write_atomic(p, json.as_bytes())?;
    }
    if let Some(p) = &job.output_geometry {
        write_atomic(p, run.geometry_json().as_bytes())?;
    }
    if let (Some(p), Some(frame)) = (&job.output_frame, &run.frame) {
        write_atomic(p, frame.to_json_string().as_bytes())?;
    }
    if let Some(dir) = &job.report {
        let path = write_report(dir, &result, job.force)?;
        eprintln!("report: {}", path.display());
    }
    match job.format {
        SummaryFormat::Json => emit(None, &json)?,
        SummaryFormat::Text => emit(None, &summary_text(&run))?,
    }
    Ok(ExitCode::SUCCESS)
}
