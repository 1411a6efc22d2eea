//! Whose fault a failure is: unusable input (the CLI's exit code 2) or a job that could not
//! be done although the input was usable (exit code 1). One classification of every library
//! error, for the CLI's exit codes and the Python package's exception classes.

use crate::compensate::CompensateError;
use crate::run::PipelineError;
use tau_compensate::{ProgramError, TableError};
use tau_data::FrameError;
use tau_error::SimulateError;
use tau_error::{IdentifyError, PathError};
use tau_kin::KinError;
use tau_plan::PlanError;
use tau_plan::PredictError;
use tau_plan::ValidateError;

/// The kind of a failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// The input or the settings are unusable (exit code 2).
    Input,
    /// The job could not be done although the input was usable (exit code 1).
    Job,
}

impl Fault {
    /// The CLI's exit code of the failure: 2 for input, 1 for a job.
    pub fn exit_code(self) -> u8 {
        match self {
            Fault::Input => 2,
            Fault::Job => 1,
        }
    }
}

/// A kinematic error: an unusable geometry, configuration, number or unit is input; a pose
/// out of reach, out of range or without a solution is a failed job.
pub fn kin_fault(e: &KinError) -> Fault {
    match e {
        KinError::InvalidGeometry { .. }
        | KinError::InvalidConfig { .. }
        | KinError::NotFinite { .. }
        | KinError::Implausible { .. } => Fault::Input,
        _ => Fault::Job,
    }
}

/// An identification's error: too few or no measurements, a bad option or parameter vector
/// are input; the rest a failed job.
pub fn identify_fault(e: &IdentifyError) -> Fault {
    match e {
        IdentifyError::TooFewMeasurements { .. }
        | IdentifyError::NoMeasurements
        | IdentifyError::InvalidOption { .. }
        | IdentifyError::Model { .. } => Fault::Input,
        _ => Fault::Job,
    }
}

/// A validation's error: no measurements is input, the rest a failed job.
pub fn validate_fault(e: &ValidateError) -> Fault {
    match e {
        ValidateError::NoMeasurements => Fault::Input,
        _ => Fault::Job,
    }
}

/// A calibration run's error by its stage ([`identify_fault`], [`validate_fault`]); a
/// calibrated geometry the model rejects is input (the model's own error).
pub fn pipeline_fault(e: &PipelineError) -> Fault {
    match e {
        PipelineError::Identify(e) => identify_fault(e),
        PipelineError::Validate(e) => validate_fault(e),
        PipelineError::Calibrated(_) => Fault::Input,
    }
}

/// A simulation's error: an unreachable pose (or one outside a track range) is a failed job;
/// the rest input.
pub fn simulate_fault(e: &SimulateError) -> Fault {
    match e {
        SimulateError::Unreachable { .. } => Fault::Job,
        _ => Fault::Input,
    }
}

/// A path's error: too few valid poses or a pose without a solution are failed jobs; the
/// rest (region, counts, arguments) input.
pub fn path_fault(e: &PathError) -> Fault {
    match e {
        PathError::TooFewValid { .. } | PathError::Pose { .. } => Fault::Job,
        _ => Fault::Input,
    }
}

/// A planning error: a path's as [`path_fault`]; no valid grid point or an unreachable target
/// are failed jobs; the rest (counts, configurations) input.
pub fn plan_fault(e: &PlanError) -> Fault {
    match e {
        PlanError::Path(p) => path_fault(p),
        PlanError::NoValidGridPoint { .. } | PlanError::TargetUnreachable { .. } => Fault::Job,
        _ => Fault::Input,
    }
}

/// A prediction's error: a covariance or error model that does not fit the machine is
/// input; no poses, or a pose without a TCP sensitivity, a failed job.
pub fn predict_fault(e: &PredictError) -> Fault {
    match e {
        PredictError::Covariance(_) | PredictError::Model(_) => Fault::Input,
        _ => Fault::Job,
    }
}

/// A frame error: a measurement without a forward kinematics solution for the registration
/// is a failed job; a frame file that cannot be used, or too few measurements, is input.
pub fn frame_fault(e: &FrameError) -> Fault {
    match e {
        FrameError::Measurement { .. } => Fault::Job,
        _ => Fault::Input,
    }
}

/// A program's rewrite (tau-compensate): a target the calibrated machine cannot reach (or
/// only with a cart outside its track's range) and a command that is no finite number are
/// failed jobs; a line or field that cannot be read, a refused code, options that do not go
/// together, an output that is the input and a file that cannot be read or written are input.
pub fn compensate_fault(e: &ProgramError) -> Fault {
    match e {
        ProgramError::Unreachable { .. } | ProgramError::NotFinite { .. } => Fault::Job,
        _ => Fault::Input,
    }
}

/// A volumetric table's error (tau-compensate): a node or probe the calibrated machine cannot
/// reach, a command that is no finite number and a bound no grid within the node limit meets
/// are failed jobs; a box, spacing or bound that cannot be used, a table file that cannot be
/// read and an output that cannot be written are input.
pub fn table_fault(e: &TableError) -> Fault {
    match e {
        TableError::Unreachable { .. }
        | TableError::NotFinite { .. }
        | TableError::BoundNotMet { .. } => Fault::Job,
        _ => Fault::Input,
    }
}

/// A map from targets to commands that cannot be made: the geometries do not go together,
/// always input.
pub fn map_fault(e: &CompensateError) -> Fault {
    match e {
        CompensateError::Family { .. }
        | CompensateError::TruthFamily { .. }
        | CompensateError::Nominal(_) => Fault::Input,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tau_kin::Point;

    #[test]
    fn an_unreachable_pose_is_a_job_and_a_bad_geometry_input() {
        let unreachable = KinError::Unreachable {
            arm: 1,
            tcp: Point([9.0, 0.0, 0.0]),
            needed_m: 3.0,
            length_m: 1.0,
        };
        assert_eq!(kin_fault(&unreachable), Fault::Job);
        let bad = KinError::InvalidGeometry {
            field: "L1".into(),
            reason: "is negative".into(),
        };
        assert_eq!(kin_fault(&bad).exit_code(), 2);
        assert_eq!(validate_fault(&ValidateError::NoMeasurements), Fault::Input);
        assert_eq!(identify_fault(&IdentifyError::NoMeasurements), Fault::Input);
    }

    #[test]
    fn a_covariance_that_does_not_fit_is_input_and_no_poses_a_job() {
        let bad = PredictError::Covariance(tau_plan::CovarianceError {
            field: "covariance.matrix".into(),
            reason: "is not symmetric".into(),
        });
        assert_eq!(predict_fault(&bad), Fault::Input);
        assert_eq!(predict_fault(&PredictError::NoPoses), Fault::Job);
    }

    #[test]
    fn an_unreachable_target_is_a_job_and_a_refused_line_input() {
        let unreachable = ProgramError::Unreachable {
            name: "p.nc".into(),
            line: 3,
            text: "G1 X9000".into(),
            target: [9.0, 0.0, 1.0],
            reason: "out of reach".into(),
        };
        assert_eq!(compensate_fault(&unreachable), Fault::Job);
        let refused = ProgramError::Record {
            name: "p.csv".into(),
            line: 1,
            message: "no column `z`".into(),
        };
        assert_eq!(compensate_fault(&refused).exit_code(), 2);
        let node = TableError::Unreachable {
            point: [9.0, 0.0, 1.0],
            reason: "out of reach".into(),
        };
        assert_eq!(table_fault(&node), Fault::Job);
        assert_eq!(
            table_fault(&TableError::Invalid("box".into())),
            Fault::Input
        );
    }
}
