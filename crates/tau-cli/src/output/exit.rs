//! Exit codes: 1 where the job could not be done although the input was usable, 2 for
//! unusable input or flags; and which library errors are which.

use tau_data::PoseRows;
use tau_error::SimulateError;
use tau_kin::KinError;
use tau_pipeline::PipelineError;
use tau_pipeline::fault::{Fault, kin_fault, pipeline_fault, simulate_fault, validate_fault};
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

/// A simulation's error by its [`Fault`] ([`simulate_fault`]); a failed job names the pose
/// by its file and line in `poses`.
pub fn simulate_failure(e: SimulateError, poses: &PoseRows) -> anyhow::Error {
    match simulate_fault(&e) {
        Fault::Input => anyhow::Error::new(e),
        Fault::Job => {
            let message = match &e {
                SimulateError::Unreachable { index, .. } => {
                    format!("{}: {e}", poses.origin(index - 1))
                }
                _ => e.to_string(),
            };
            anyhow::Error::new(JobFailed(message))
        }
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

/// A validation's error by its [`Fault`] ([`validate_fault`]).
pub fn validate_failure(e: ValidateError) -> anyhow::Error {
    by_fault(validate_fault(&e), e)
}

/// A calibration run's error by its [`Fault`] ([`pipeline_fault`]: by stage).
pub fn pipeline_failure(e: PipelineError) -> anyhow::Error {
    by_fault(pipeline_fault(&e), e)
}
