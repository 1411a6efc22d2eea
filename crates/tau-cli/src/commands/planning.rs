//! `tau path`, `tau plan`, `tau observability`.

use crate::flags::SummaryFormat;
use crate::output::{JobFailed, by_fault, emit, spinner};
use crate::values::{ObservabilityJob, PathJob, PathSpec, PlanJob};
use std::process::ExitCode;
use tau_data::write_poses;
use tau_error::PathError;
use tau_error::workspace;
use tau_pipeline::fault::{path_fault, plan_fault};
use tau_plan as plan;
use tau_plan::{Observability, PlanError};

fn plan_failure(e: PlanError) -> anyhow::Error {
    by_fault(plan_fault(&e), e)
}

fn path_failure(e: PathError) -> anyhow::Error {
    by_fault(path_fault(&e), e)
}

/// `tau path`.
pub fn path_cmd(job: &PathJob) -> anyhow::Result<ExitCode> {
    let poses = match &job.path {
        PathSpec::Line {
            from,
            to,
            count,
            config,
        } => workspace::line(*from, *to, *count, *config),
        PathSpec::Circle {
            center,
            radius,
            normal,
            count,
            config,
        } => workspace::circle(*center, *radius, *normal, *count, *config),
        PathSpec::Grid {
            region,
            counts,
            config,
        } => workspace::grid(region, *counts, *config),
        PathSpec::Random {
            machine,
            region,
            count,
            config,
            max_condition,
            seed,
        } => workspace::random(machine, region, *count, *config, *max_condition, *seed),
        PathSpec::ThesisLine { model, count } => workspace::thesis_line(model, *count),
        PathSpec::ThesisCircle => Ok(workspace::thesis_circle()),
    }
    .map_err(path_failure)?;
    emit(job.output.as_deref(), &write_poses(&poses))?;
    Ok(ExitCode::SUCCESS)
}

fn observability_text(o: &Observability, list_fixed: bool) -> String {
    let sv: Vec<String> = o
        .singular_values
        .iter()
        .map(|v| format!("{v:.4e}"))
        .collect();
    let mut s = format!(
        "error model {}: {} poses, {} identifiable parameters, {} fixed\n\
         O1 {:.6e} m  O2 {:.6e}  O3 {:.6e} m  O4 {:.6e} m  condition number {:.4e}\n\
         singular values (m): {}\n",
        o.error_model,
        o.poses,
        o.rank,
        o.fixed.len(),
        o.o1,
        o.o2,
        o.o3,
        o.o4,
        o.condition_number,
        sv.join(" ")
    );
    if list_fixed {
        for f in &o.fixed {
            s += &format!("fixed {}: {}\n", f.name, f.reason);
        }
    }
    s
}

/// `tau plan`: poses chosen by D-optimality, to a count or, with `--target-um`, one by one
/// until the predicted TCP error over the workspace grid is at most the target.
pub fn plan_cmd(job: &PlanJob) -> anyhow::Result<ExitCode> {
    if let Some(t) = &job.target {
        let bar = spinner(job.quiet, "planning poses to the target");
        let planned = plan::plan_region_to_target(
            &job.model,
            &job.region,
            job.candidates,
            job.config,
            job.max_condition,
            job.seed,
            job.residual,
            &t.noise,
            t.target_um,
        );
        bar.finish_and_clear();
        let p = planned.map_err(plan_failure)?;
        emit(job.output.as_deref(), &write_poses(&p.pose_specs()))?;
        eprint!(
            "{} of {} candidates chosen: predicted TCP error RMS over the workspace grid ({} \
             poses) {:.3} um <= target {} um (estimation part; tracker {} um, encoder {} um; \
             all candidates: {:.3} um)\n{}",
            p.poses.len(),
            job.candidates,
            p.grid_poses,
            p.predicted_rms_um,
            t.target_um,
            t.tracker_sigma_um,
            t.encoder_sigma_um,
            p.all_candidates_rms_um,
            observability_text(&p.observability, false)
        );
        return Ok(ExitCode::SUCCESS);
    }
    let bar = spinner(job.quiet, "planning poses");
    let selection = plan::plan(
        &job.model,
        &job.region,
        job.candidates,
        job.count,
        job.config,
        job.max_condition,
        job.seed,
        job.residual,
    );
    bar.finish_and_clear();
    let selection = selection.map_err(plan_failure)?;
    emit(job.output.as_deref(), &write_poses(&selection.pose_specs()))?;
    eprint!(
        "{} of {} candidates chosen ({} exchanges)\n{}",
        selection.poses.len(),
        job.candidates,
        selection.exchanges,
        observability_text(&selection.observability, false)
    );
    Ok(ExitCode::SUCCESS)
}

/// `tau observability`.
pub fn observability_cmd(job: &ObservabilityJob) -> anyhow::Result<ExitCode> {
    let rows = &job.poses;
    let o = plan::observability(&job.model, &rows.poses, job.residual).map_err(|e| match e {
        PlanError::Path(PathError::Pose { index, .. }) => {
            anyhow::Error::new(JobFailed(format!("{}: {e}", rows.origin(index - 1))))
        }
        other => plan_failure(other),
    })?;
    let text = match job.format {
        SummaryFormat::Json => serde_json::to_string_pretty(&o)? + "\n",
        SummaryFormat::Text => observability_text(&o, true),
    };
    emit(None, &text)?;
    Ok(ExitCode::SUCCESS)
}
