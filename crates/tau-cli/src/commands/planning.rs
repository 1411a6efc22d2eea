//! `tau path`, `tau plan`, `tau observability`.

use crate::flags::{ObservabilityArgs, PathArgs, PathKind, PlanArgs, SummaryFormat};
use crate::output::{JobFailed, by_fault, emit, spinner};
use crate::values;
use anyhow::Context;
use std::process::ExitCode;
use tau_data::write_poses;
use tau_error::ErrorModel;
use tau_error::workspace;
use tau_error::{PathError, Region};
use tau_kin::{AngleReading, Machine, ThesisModel, Vec3};
use tau_pipeline::fault::{path_fault, plan_fault};
use tau_plan as plan;
use tau_plan::{Observability, PlanError};

fn plan_failure(e: PlanError) -> anyhow::Error {
    by_fault(plan_fault(&e), e)
}

fn path_failure(e: PathError) -> anyhow::Error {
    by_fault(path_fault(&e), e)
}

/// Refuses a region whose corners can only be millimetres (exit 2, `--min` / `--max`).
fn plausible_region(kin: &Machine, region: &Region) -> anyhow::Result<()> {
    for (flag, corner) in [
        ("--min", region.at([0.0; 3])),
        ("--max", region.at([1.0; 3])),
    ] {
        kin.check_plausible_tcp(&corner).context(flag)?;
    }
    Ok(())
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// `tau path`.
pub fn path_cmd(a: &PathArgs) -> anyhow::Result<ExitCode> {
    if a.config.is_some() {
        match &a.kind {
            PathKind::ThesisLine { .. } => anyhow::bail!(
                "--config has no effect on thesis-line: the thesis's rule picks each point's \
                 configuration"
            ),
            PathKind::ThesisCircle => anyhow::bail!(
                "--config has no effect on thesis-circle: its points are in configuration \
                 1,1,1 as the thesis prints them"
            ),
            _ => {}
        }
    }
    let config = a.config.unwrap_or_default();
    let poses = match &a.kind {
        PathKind::Line { from, to, count } => workspace::line(v3(*from), v3(*to), *count, config),
        PathKind::Circle {
            center,
            radius,
            normal,
            count,
        } => workspace::circle(v3(*center), *radius, v3(*normal), *count, config),
        PathKind::Grid { min, max, counts } => {
            let region = Region::new(*min, *max).map_err(path_failure)?;
            workspace::grid(&region, *counts, config)
        }
        PathKind::Random {
            min,
            max,
            count,
            seed,
            max_condition,
            geometry,
        } => {
            let kin = values::machine(geometry.as_deref(), None)?;
            let region = Region::new(*min, *max).map_err(path_failure)?;
            plausible_region(&kin, &region)?;
            workspace::random(&kin, &region, *count, config, *max_condition, *seed)
        }
        PathKind::ThesisLine { count, angles } => {
            let reading: AngleReading = (*angles).into();
            workspace::thesis_line(&ThesisModel::thesis(reading), *count)
        }
        PathKind::ThesisCircle => Ok(workspace::thesis_circle()),
    }
    .map_err(path_failure)?;
    emit(a.output.as_deref(), &write_poses(&poses))?;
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

/// `tau plan --target-um`: poses chosen one by one until the predicted TCP error over the
/// workspace grid is at most the target.
fn plan_target(
    a: &PlanArgs,
    model: &ErrorModel,
    region: &Region,
    target_um: f64,
) -> anyhow::Result<ExitCode> {
    let tracker_um = a.tracker_sigma_um.unwrap_or(plan::DEFAULT_TRACKER_SIGMA_UM);
    let encoder_um = a.encoder_sigma_um.unwrap_or(plan::DEFAULT_ENCODER_SIGMA_UM);
    let noise = values::noise_from_um(tracker_um, encoder_um, 0.0);
    let bar = spinner(a.quiet, "planning poses to the target");
    let planned = plan::plan_region_to_target(
        model,
        region,
        a.candidates,
        a.config.unwrap_or_default(),
        a.max_condition,
        a.seed,
        a.residual,
        &noise,
        target_um,
    );
    bar.finish_and_clear();
    let p = planned.map_err(plan_failure)?;
    emit(a.output.as_deref(), &write_poses(&p.pose_specs()))?;
    eprint!(
        "{} of {} candidates chosen: predicted TCP error RMS over the workspace grid ({} \
         poses) {:.3} um <= target {} um (estimation part; tracker {tracker_um} um, encoder \
         {encoder_um} um; all candidates: {:.3} um)\n{}",
        p.poses.len(),
        a.candidates,
        p.grid_poses,
        p.predicted_rms_um,
        target_um,
        p.all_candidates_rms_um,
        observability_text(&p.observability, false)
    );
    Ok(ExitCode::SUCCESS)
}

/// `tau plan`.
pub fn plan_cmd(a: &PlanArgs) -> anyhow::Result<ExitCode> {
    let kin = values::machine(a.geometry.as_deref(), None)?;
    let model = values::error_model(a.error_model, &kin)?;
    let region = Region::new(a.min, a.max).map_err(path_failure)?;
    plausible_region(&kin, &region)?;
    if let Some(target_um) = a.target_um {
        return plan_target(a, &model, &region, target_um);
    }
    let bar = spinner(a.quiet, "planning poses");
    let selection = plan::plan(
        &model,
        &region,
        a.candidates,
        a.count,
        a.config.unwrap_or_default(),
        a.max_condition,
        a.seed,
        a.residual,
    );
    bar.finish_and_clear();
    let selection = selection.map_err(plan_failure)?;
    emit(a.output.as_deref(), &write_poses(&selection.pose_specs()))?;
    eprint!(
        "{} of {} candidates chosen ({} exchanges)\n{}",
        selection.poses.len(),
        a.candidates,
        selection.exchanges,
        observability_text(&selection.observability, false)
    );
    Ok(ExitCode::SUCCESS)
}

/// `tau observability`.
pub fn observability_cmd(a: &ObservabilityArgs) -> anyhow::Result<ExitCode> {
    let kin = values::machine(a.geometry.as_deref(), None)?;
    let model = values::error_model(a.error_model, &kin)?;
    let rows = values::poses(&a.poses, &kin, &values::declared(a.units))?;
    let o = plan::observability(&model, &rows.poses, a.residual).map_err(|e| match e {
        PlanError::Path(PathError::Pose { index, .. }) => {
            anyhow::Error::new(JobFailed(format!("{}: {e}", rows.origin(index - 1))))
        }
        other => plan_failure(other),
    })?;
    let text = match a.format {
        SummaryFormat::Json => serde_json::to_string_pretty(&o)? + "\n",
        SummaryFormat::Text => observability_text(&o, true),
    };
    emit(None, &text)?;
    Ok(ExitCode::SUCCESS)
}
