//! `tau validate`.

use crate::flags::SummaryFormat;
use crate::output::{emit, outlier_warnings, validate_failure};
use crate::values::ValidateJob;
use std::process::ExitCode;
use tau_error::{readings_out_of_range, validate};

/// `tau validate`.
pub fn run(job: &ValidateJob) -> anyhow::Result<ExitCode> {
    for flag in readings_out_of_range(&job.machine, &job.measurements) {
        eprintln!("warning: {}", flag.message);
    }
    let v = validate(&job.machine, &job.measurements).map_err(validate_failure)?;
    let text = match job.format {
        SummaryFormat::Json => v.to_json_string()?,
        SummaryFormat::Text => {
            let mut s = format!(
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
            );
            if let Some(w) = &v.without_outliers {
                let which: Vec<String> = v
                    .outliers
                    .iter()
                    .map(|o| o.measurement.to_string())
                    .collect();
                s += &format!(
                    "without the {} outlier(s) (measurement {}): {} poses: rms_um {:.3}, max_um {:.3}, mean_um {:.3}\n",
                    v.outliers.len(),
                    which.join(", "),
                    w.poses,
                    w.rms_um,
                    w.max_um,
                    w.mean_um
                );
            }
            s
        }
    };
    eprint!("{}", outlier_warnings(&v));
    emit(job.output.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}
