//! One calibration run: identify the error model's parameters from measurements, build the
//! calibrated machine, and validate nominal and calibrated machines on a separate set.
//!
//! With a measurement frame in the model ([`crate::FramedModel`]) the measurements are in the tracker's frame; the validation set is taken
//! to be in the same tracker frame and is mapped into the machine frame with the estimated
//! frame before both machines are validated. The calibrated machine is in the machine frame.

use crate::frame::{FrameMode, FramedModel};
use tau_data::Measurement;
use tau_data::{Frame, FrameFile};
use tau_data::{RangeFlag, readings_out_of_range};
use tau_error::TrackerNoise;
use tau_error::{Calibration, IdentifyError, IdentifyOptions, identify};
use tau_error::{ErrorModel, ModelError};
use tau_kin::{Machine, Vec3};
use tau_opt::Bounds;
use tau_plan::ParameterCovariance;
use tau_plan::geometry_json;
use tau_plan::{ValidateError, ValidationReport, validate};

/// Why a calibration run failed: the stage and its own error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// The identification failed.
    #[error(transparent)]
    Identify(IdentifyError),
    /// The estimated parameters give no usable machine.
    #[error(transparent)]
    Calibrated(ModelError),
    /// A validation (of the nominal or of the calibrated machine) failed.
    #[error(transparent)]
    Validate(ValidateError),
}

/// A calibration and, when a validation set was given, its validation.
#[derive(Clone, Debug)]
pub struct CalibrationRun {
    /// The error model.
    pub model: ErrorModel,
    /// The identification's result.
    pub calibration: Calibration,
    /// The calibrated machine.
    pub calibrated: Machine,
    /// Validation of the nominal and of the calibrated machine, in that order.
    pub validation: Option<(ValidationReport, ValidationReport)>,
    /// The calibration measurements whose readings put a cart outside its track's range on
    /// the nominal machine ([`readings_out_of_range`]); they are used, and flagged.
    pub out_of_range: Vec<RangeFlag>,
    /// The estimated measurement frame with the covariance of its six parameters, when the
    /// model has one.
    pub frame: Option<FrameFile>,
}

impl CalibrationRun {
    /// The calibrated geometry's file: the geometry and the covariance of the estimated
    /// parameters, when the identification has one ([`tau_plan::geometry_json`]). The frame's
    /// parameters are left out (marginalised): they belong to the tracker set-up, not to the
    /// machine (the frame file carries them, `--output-frame`); a distance-dependent tracker
    /// noise is recorded with the tracker's position in the machine frame.
    pub fn geometry_json(&self) -> String {
        let frame: Vec<&String> = self
            .model
            .frame_indices()
            .map(|i| &self.model.param_names()[i])
            .collect();
        let mut covariance = ParameterCovariance::from_calibration(&self.calibration)
            .and_then(|c| c.marginal(|name| !frame.iter().any(|f| *f == name)));
        // A distance-dependent tracker noise stands where the tracker stood, in the machine
        // frame the geometry is in (the frame's translation for a tracker at its origin).
        let placed = self.model.frame(&self.calibration.estimate());
        if let Some(c) = covariance.as_mut()
            && let Some(n) = c.noise.as_mut()
            && let TrackerNoise::Distance { tracker, .. } = n.tracker
        {
            *n = n.with_tracker_at(&placed.to_machine(&Vec3::from(tracker)));
        }
        geometry_json(&self.calibrated, covariance.as_ref())
    }
}

/// The estimated frame of `calibration` and the covariance of its six parameters (from the
/// standard deviations and correlations; `None` when any is missing).
fn estimated_frame(model: &ErrorModel, calibration: &Calibration) -> Option<FrameFile> {
    let idx: Vec<usize> = model.frame_indices().collect();
    if idx.is_empty() {
        return None;
    }
    let x = calibration.estimate();
    let cov = calibration
        .covariance(&idx)
        .map(|c| std::array::from_fn(|a| std::array::from_fn(|b| c[(a, b)])));
    Some(FrameFile::new(&model.frame(&x), cov))
}

/// Identifies the framed model from `measurements` with `options` (over the framed model's
/// parameters), then, if `validation` is given, validates the model's nominal machine (in the
/// model's frame at nominal) and the calibrated one (in the estimated frame) on it.
/// Measurements outside the nominal track ranges are flagged
/// ([`CalibrationRun::out_of_range`]), not refused.
///
/// The frame follows the model's [`FrameMode`]: machine, none; estimate, estimated with the
/// geometry; auto, estimated and tested against the identity ([`tau_data::IdentityTest`]), and
/// where the data cannot tell it from the identity the calibration is repeated without it, as
/// with `--frame machine` (options and bounds the same, less the frame's), and the run's frame
/// is the identity, with the test.
pub fn calibrate(
    framed: FramedModel,
    measurements: &[Measurement],
    validation: Option<&[Measurement]>,
    options: &IdentifyOptions,
) -> Result<CalibrationRun, PipelineError> {
    let (model, mode) = framed.into_parts();
    // The nominal machine is validated in its own frame, the model's at nominal (the
    // closed-form registration of the calibration shots onto the nominal machine, or the
    // identity), and the calibrated one in the estimated frame: the "before" figure is then
    // the same for every error model of a session.
    let before = model.frame(model.nominal());
    let mut run = calibrate_validated_in(model, measurements, validation, options, &before)?;
    // Without a frame there is no test.
    let Some(test) = run.calibration.identity_test.clone() else {
        return Ok(run);
    };
    if mode != FrameMode::Auto {
        return Ok(run);
    }
    if !test.held {
        if let Some(f) = run.frame.as_mut() {
            f.identity_test = Some(test);
        }
        return Ok(run);
    }
    // The nominal is validated in the same registered frame as before (the session's
    // "before" figure does not depend on the decision).
    let before = run.model.frame(run.model.nominal());
    let options = without_frame_options(options, &run.model);
    let machine = run.model.without_frame();
    let mut held = calibrate_validated_in(machine, measurements, validation, &options, &before)?;
    let mut file = FrameFile::new(&Frame::identity(), None);
    file.identity_test = Some(test);
    held.frame = Some(file);
    Ok(held)
}

/// `options` for `model` without its frame: the bounds less the frame's parameters (the
/// last six, [`ErrorModel::with_frame`]).
fn without_frame_options(options: &IdentifyOptions, model: &ErrorModel) -> IdentifyOptions {
    let first = model.frame_indices().start;
    let mut out = options.clone();
    if let Some(b) = &options.bounds
        && let Ok(kept) = Bounds::new(b.lower()[..first].to_vec(), b.upper()[..first].to_vec())
    {
        out.bounds = Some(kept);
    }
    out
}

/// [`calibrate`] with the nominal validated in the frame `before`.
fn calibrate_validated_in(
    model: ErrorModel,
    measurements: &[Measurement],
    validation: Option<&[Measurement]>,
    options: &IdentifyOptions,
    before: &Frame,
) -> Result<CalibrationRun, PipelineError> {
    let out_of_range = readings_out_of_range(model.nominal_kinematics(), measurements);
    let calibration = identify(&model, measurements, options).map_err(PipelineError::Identify)?;
    let calibrated = calibration
        .kinematics(&model)
        .map_err(PipelineError::Calibrated)?;
    let after = model.frame(&calibration.estimate());
    let validation = match validation {
        None => None,
        Some(v) => Some((
            validate(model.nominal_kinematics(), &before.map_measurements(v))
                .map_err(PipelineError::Validate)?,
            validate(&calibrated, &after.map_measurements(v)).map_err(PipelineError::Validate)?,
        )),
    };
    let frame = estimated_frame(&model, &calibration);
    Ok(CalibrationRun {
        model,
        calibration,
        calibrated,
        validation,
        out_of_range,
        frame,
    })
}
