//! `tau validate`.

use crate::flags::SummaryFormat;
use crate::output::{emit, validate_failure};
use crate::values::ValidateJob;
use std::process::ExitCode;
use tau_error::validate;

/// `tau validate`.
pub fn run(job: &ValidateJob) -> anyhow::Result<ExitCode> {
    let v = validate(&job.machine, &job.measurements).map_err(validate_failure)?;
    let text = match job.format {
        SummaryFormat::Json => serde_json::to_string_pretty(&v)? + "\n",
        SummaryFormat::Text => format!(
            "{} poses: rms_um {:.3}, max_um {:.3}, mean_um {:.3}\nper axis rms_um x {:.3} y {:.3} z {:.3}; max_um x {:.3} y {:.3} z {:.3}\n",
            v.poses,
            v.rms_um,
            v.max_um,
            v.mean_um,
            v.per_axis_rms_um[0],
            v.per_axis_rms_um[1],
            v.per_axis_rms_um[2],
            v.per_axis_max_um[0],
            v.per_axis_max_um[1],
            v.per_axis_max_um[2]
        ),
    };
    emit(job.output.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}
