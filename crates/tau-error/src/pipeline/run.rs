//! One calibration run: identify the error model's parameters from measurements, build the
//! calibrated machine, and validate nominal and calibrated machines on a separate set.

use crate::geometry_file::geometry_json;
use crate::identify::{Calibration, IdentifyError, IdentifyOptions, identify};
use crate::measurement::Measurement;
use crate::model::{ErrorModel, ModelError};
use crate::predict::ParameterCovariance;
use crate::screen::{RangeFlag, readings_out_of_range};
use crate::validate::{ValidateError, ValidationReport, validate};
use tau_kin::Machine;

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
}

impl CalibrationRun {
    /// The calibrated geometry's file: the geometry and the covariance of the estimated
    /// parameters, when the identification has one ([`crate::geometry_file`]).
    pub fn geometry_json(&self) -> String {
        let covariance = ParameterCovariance::from_calibration(&self.calibration);
        geometry_json(&self.calibrated, covariance.as_ref())
    }
}

/// Identifies `model` from `measurements` with `options`, then, if `validation` is given,
/// validates the model's nominal machine and the calibrated one on it. Measurements outside
/// the nominal track ranges are flagged ([`CalibrationRun::out_of_range`]), not refused.
pub fn calibrate(
    model: ErrorModel,
    measurements: &[Measurement],
    validation: Option<&[Measurement]>,
    options: &IdentifyOptions,
) -> Result<CalibrationRun, PipelineError> {
    let out_of_range = readings_out_of_range(model.nominal_kinematics(), measurements);
    let calibration = identify(&model, measurements, options).map_err(PipelineError::Identify)?;
    let calibrated = calibration
        .kinematics(&model)
        .map_err(PipelineError::Calibrated)?;
    let validation = match validation {
        None => None,
        Some(v) => Some((
            validate(model.nominal_kinematics(), v).map_err(PipelineError::Validate)?,
            validate(&calibrated, v).map_err(PipelineError::Validate)?,
        )),
    };
    Ok(CalibrationRun {
        model,
        calibration,
        calibrated,
        validation,
        out_of_range,
    })
}
