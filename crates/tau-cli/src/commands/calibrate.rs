//! `tau calibrate`.

use crate::flags::SummaryFormat;
use crate::output::report::write_report;
use crate::output::summary::summary_text;
use crate::output::{emit, outlier_warnings, pipeline_failure, spinner};
use crate::values::CalibrateJob;
use std::process::ExitCode;
use tau_data::write_atomic;
use tau_pipeline::accuracy;
use tau_pipeline::{ResultFile, calibrate, per_pose_path};

/// `tau calibrate`.
pub fn run(job: CalibrateJob) -> anyhow::Result<ExitCode> {
    if let Some(n) = &job.nests {
        for w in n.warnings() {
            eprintln!("warning: {w}");
        }
    }
    let bar = spinner(
        job.quiet,
        &format!("calibrating {}", job.model.model().name()),
    );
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
    let accuracy = accuracy(
        &run,
        &job.measurements,
        job.validation.as_deref(),
        job.options.noise.as_ref(),
    );
    // What goes to the machine: the calibrated geometry (the input of `tau compensate`).
    let shown = |p: &std::path::Path| p.display().to_string();
    let mut deployable = Vec::new();
    if let Some(p) = &job.output_geometry {
        deployable.push((
            shown(p),
            "the calibrated geometry, for tau compensate --geometry".to_string(),
        ));
    }
    let result = ResultFile::from_run(&run, job.inputs)
        .with_accuracy(accuracy)
        .with_reference_points(job.nests.clone())
        .with_deployment(job.tolerance_um, deployable);
    let json = result.to_json_string()? + "\n";
    if let Some(p) = &job.output {
        // Past INLINE_POSES poses the per-pose residuals go to a CSV file beside it.
        let mut document = result.clone();
        let per_pose = per_pose_path(p);
        let name = per_pose
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        match document.split_per_pose(&name) {
            Some(csv) => {
                write_atomic(&per_pose, csv.as_bytes())?;
                let text = document.to_json_string()? + "\n";
                if let Err(e) = write_atomic(p, text.as_bytes()) {
                    // No half-written output: the CSV goes with the document or not at all.
                    let _ = std::fs::remove_file(&per_pose);
                    return Err(e.into());
                }
            }
            None => write_atomic(p, json.as_bytes())?,
        }
    }
    if let Some(p) = &job.output_geometry {
        write_atomic(p, run.geometry_json().as_bytes())?;
    }
    // The frame written is the estimated one, or the nests' (the run then has none).
    let frame = run.frame.as_ref().or(job.nests.as_ref().map(|n| &n.frame));
    if let (Some(p), Some(frame)) = (&job.output_frame, frame) {
        write_atomic(p, frame.to_json_string().as_bytes())?;
    }
    if let Some(dir) = &job.report {
        let path = write_report(
            dir,
            &result,
            &serde_json::to_value(&result)?,
            None,
            job.force,
        )?;
        eprintln!("report: {}", path.display());
    }
    match job.format {
        SummaryFormat::Json => emit(None, &json)?,
        SummaryFormat::Text => {
            let mut text = summary_text(&run);
            if let Some(n) = &job.nests {
                text += &format!(
                    "tracker frame {}; calibrated in the machine frame the nests define\n",
                    n.describe()
                );
            }
            emit(None, &text)?
        }
    }
    Ok(ExitCode::SUCCESS)
}
