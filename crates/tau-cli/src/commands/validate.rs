//! `tau validate`.

use crate::flags::SummaryFormat;
use crate::output::{JobFailed, emit, outlier_warnings, validate_failure};
use crate::values::ValidateJob;
use std::process::ExitCode;
use tau_error::{
    ErrorModel, ValidationPrediction, predict_validation, readings_out_of_range, validate,
};

/// The predicted validation RMS of the job's geometry from its covariance, if it has one.
fn prediction(job: &ValidateJob) -> anyhow::Result<Option<ValidationPrediction>> {
    let Some(cov) = &job.covariance else {
        return Ok(None);
    };
    let model = ErrorModel::new(cov.error_model, &job.machine)?;
    let x = model.nominal().to_vec();
    let block = cov.block(&model, &x)?;
    let p = predict_validation(&model, &x, &block, &job.measurements, job.noise.as_ref())
        .map_err(|e| JobFailed(e.to_string()))?;
    Ok(Some(p))
}

fn um(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.3}"))
        .unwrap_or_else(|| "- (noise not known: give --tracker-sigma-um)".to_string())
}

/// `tau validate`.
pub fn run(job: &ValidateJob) -> anyhow::Result<ExitCode> {
    for flag in readings_out_of_range(&job.machine, &job.measurements) {
        eprintln!("warning: {}", flag.message);
    }
    let v = validate(&job.machine, &job.measurements).map_err(validate_failure)?;
    let predicted = prediction(job)?;
    let text = match job.format {
        SummaryFormat::Json => v.to_json_string_with(predicted.as_ref())?,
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
            if let Some(p) = &predicted {
                s += &format!(
                    "predicted rms_um {} beside measured {:.3}: estimation part {:.3}, noise part {}\n",
                    um(p.predicted_rms_um),
                    v.rms_um,
                    p.predicted_estimation_rms_um,
                    um(p.predicted_noise_rms_um)
                );
                if !p.predicted_left_out.is_empty() {
                    s += &format!(
                        "not machine parameters, left out of the prediction: {}\n",
                        p.predicted_left_out.join(", ")
                    );
                }
            }
            s
        }
    };
    eprint!("{}", outlier_warnings(&v));
    emit(job.output.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}
