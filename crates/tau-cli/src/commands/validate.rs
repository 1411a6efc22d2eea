//! `tau validate`.

use crate::flags::SummaryFormat;
use crate::output::{by_fault, emit, outlier_warnings, validate_failure};
use crate::values::ValidateJob;
use serde::Serialize;
use std::process::ExitCode;
use tau_data::{Measurement, readings_out_of_range};
use tau_error::{FrameFit, fit_frame};
use tau_pipeline::fault::{frame_fault, predict_fault};
use tau_plan::ValidationPrediction;
use tau_plan::validate;
use tau_plan::{Placement, predict_calibrated_validation_in};

/// The predicted validation RMS of the job's geometry on `measurements` (machine frame) from
/// its covariance, if it has one.
fn prediction(
    job: &ValidateJob,
    measurements: &[Measurement],
    placement: Placement,
) -> anyhow::Result<Option<ValidationPrediction>> {
    let Some(cov) = &job.covariance else {
        return Ok(None);
    };
    let p = predict_calibrated_validation_in(
        &job.machine,
        cov,
        measurements,
        job.noise.as_ref(),
        placement,
    )
    .map_err(|e| {
        let fault = predict_fault(&e);
        let named = matches!(e, tau_plan::PredictError::Covariance(_));
        let e = by_fault(fault, e);
        if named {
            e.context(format!("{}: unusable covariance", job.geometry))
        } else {
            e
        }
    })?;
    Ok(Some(p))
}

fn um(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.3}"))
        .unwrap_or_else(|| "- (noise not known: give --tracker-sigma-um)".to_string())
}

/// What the JSON adds after the report's fields: the prediction's fields, the registration.
#[derive(Serialize)]
struct Extra<'a> {
    #[serde(flatten)]
    prediction: Option<&'a ValidationPrediction>,
    #[serde(skip_serializing_if = "Option::is_none")]
    registration: Option<&'a FrameFit>,
    /// The tracker frame the reference nests gave, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    reference_points: Option<&'a tau_data::NestFrame>,
}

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
    if let Some(n) = &job.nests {
        for w in n.warnings() {
            eprintln!("warning: {w}");
        }
    }
    for flag in readings_out_of_range(&job.machine, &job.measurements) {
        eprintln!("warning: {}", flag.message);
    }
    let fit = if job.register {
        Some(fit_frame(&job.machine, &job.measurements).map_err(|e| by_fault(frame_fault(&e), e))?)
    } else {
        None
    };
    let mapped = fit
        .as_ref()
        .map(|f| f.frame.frame().map_measurements(&job.measurements));
    let measurements = mapped.as_deref().unwrap_or(&job.measurements);
    let v = validate(&job.machine, measurements).map_err(validate_failure)?;
    let placement = match &fit {
        Some(f) => Placement::Registered {
            tracker: f.frame.frame().translation,
        },
        None => job.placement,
    };
    let predicted = prediction(job, measurements, placement)?;
    let text = match job.format {
        SummaryFormat::Json => v.to_json_string_with(Some(&Extra {
            prediction: predicted.as_ref(),
            registration: fit.as_ref(),
            reference_points: job.nests.as_ref(),
        }))?,
        SummaryFormat::Text => {
            let mut s = registration_text(fit.as_ref());
            if let Some(n) = &job.nests {
                s += &format!("tracker frame {}\n", n.describe());
            }
            s += &format!(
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
