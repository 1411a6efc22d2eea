//! `tau validate`.

use crate::flags::SummaryFormat;
use crate::output::JobFailed;
use crate::output::{emit, validate_failure};
use crate::values::ValidateJob;
use std::process::ExitCode;
use tau_error::{FrameError, FrameFit, fit_frame, validate};

/// The registered frame, for the text summary: translation, angles, their standard
/// deviations and the degrees of freedom used.
fn registration_text(fit: Option<&FrameFit>) -> String {
    let Some(fit) = fit else {
        return String::new();
    };
    let f = &fit.frame;
    let t = f.translation_m;
    let rpy = f.frame().rpy().map(f64::to_degrees);
    let mut s = format!(
        "registered frame (machine = R tracker + t): t = ({:.6}, {:.6}, {:.6}) m, roll {:.6} \
         pitch {:.6} yaw {:.6} deg\n",
        t[0], t[1], t[2], rpy[0], rpy[1], rpy[2]
    );
    if let Some(sd) = f.std {
        s += &format!(
            "std x {:.3} y {:.3} z {:.3} um, rx {:.3} ry {:.3} rz {:.3} urad\n",
            sd[0] * 1e6,
            sd[1] * 1e6,
            sd[2] * 1e6,
            sd[3] * 1e6,
            sd[4] * 1e6,
            sd[5] * 1e6
        );
    }
    s += &format!(
        "the frame used {} of the {} degrees of freedom: rms_dof_um {:.3} (sqrt(3 sum |e|^2 / (3M - 6)))\n",
        fit.dof_used,
        fit.dof_used + fit.dof_left,
        fit.rms_dof_um
    );
    s
}

/// `tau validate`.
pub fn run(job: &ValidateJob) -> anyhow::Result<ExitCode> {
    let (fit, v) = if job.register {
        let fit = fit_frame(&job.machine, &job.measurements).map_err(|e| match e {
            FrameError::Measurement { .. } => anyhow::Error::new(JobFailed(e.to_string())),
            other => anyhow::Error::new(other),
        })?;
        let mapped = fit.frame.frame().map_measurements(&job.measurements);
        (
            Some(fit),
            validate(&job.machine, &mapped).map_err(validate_failure)?,
        )
    } else {
        (
            None,
            validate(&job.machine, &job.measurements).map_err(validate_failure)?,
        )
    };
    let text = match job.format {
        SummaryFormat::Json => match &fit {
            Some(fit) => {
                let mut value = serde_json::to_value(&v)?;
                value["registration"] = serde_json::to_value(fit)?;
                serde_json::to_string_pretty(&value)? + "\n"
            }
            None => serde_json::to_string_pretty(&v)? + "\n",
        },
        SummaryFormat::Text => {
            registration_text(fit.as_ref())
                + &format!(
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
                )
        }
    };
    emit(job.output.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}
