//! Exit codes: 1 where the job could not be done although the input was usable, 2 for
//! unusable input or flags; and which library errors are which.

use tau_data::PoseRows;
use tau_error::{IdentifyError, SimulateError};
use tau_kin::KinError;
use tau_pipeline::PipelineError;
use tau_pipeline::fault::{Fault, identify_fault, kin_fault, validate_fault};
use tau_plan::ValidateError;

/// The job could not be done although the input was usable (exit code 1).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct JobFailed(pub String);

/// Exit code of an error: 1 where the job could not be done, 2 for unusable input or flags.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    for cause in e.chain() {
        if cause.downcast_ref::<JobFailed>().is_some() {
            return 1;
        }
        if let Some(k) = cause.downcast_ref::<KinError>() {
            return if kin_error_is_input(k) { 2 } else { 1 };
        }
    }
    2
}

/// Whether a kinematic error says the input was unusable (rather than the job impossible).
pub fn kin_error_is_input(e: &KinError) -> bool {
    kin_fault(e) == Fault::Input
}

/// A simulation's error: an unreachable pose (or one outside a track range) is a failed job,
/// named by its file and line in `poses`; the rest unusable input.
pub fn simulate_failure(e: SimulateError, poses: &PoseRows) -> anyhow::Error {
    match e {
        SimulateError::Unreachable { index, .. } => {
            anyhow::Error::new(JobFailed(format!("{}: {e}", poses.origin(index - 1))))
        }
        other => anyhow::Error::new(other),
    }
}

/// A library error as the CLI's, by its [`Fault`]: unusable input as itself (exit 2), a
/// failed job as [`JobFailed`] with its message (exit 1).
pub fn by_fault<E>(fault: Fault, e: E) -> anyhow::Error
where
    E: std::error::Error + Send + Sync + 'static,
{
    match fault {
        Fault::Input => anyhow::Error::new(e),
        Fault::Job => anyhow::Error::new(JobFailed(e.to_string())),
    }
}

fn identify_failure(e: IdentifyError) -> anyhow::Error {
    by_fault(identify_fault(&e), e)
}

/// A validation's error: no measurements is unusable input, the rest a failed job.
pub fn validate_failure(e: ValidateError) -> anyhow::Error {
    by_fault(validate_fault(&e), e)
}

/// A calibration run's error, by stage: identification (too few or no measurements, a bad
/// option or parameter vector: unusable input; the rest a failed job), validation as
/// [`validate_failure`], a calibrated geometry the model rejects by its cause.
pub fn pipeline_failure(e: PipelineError) -> anyhow::Error {
    match e {
        PipelineError::Identify(e) => identify_failure(e),
        PipelineError::Validate(e) => validate_failure(e),
        PipelineError::Calibrated(e) => anyhow::Error::new(e),
        other => anyhow::Error::new(other),
    }
}
