//! The calibration pipeline as one library call, and what it needs around it.
//!
//! - [`calibrate`] ([`run`](mod@run)): measurements in; identification, the calibrated
//!   machine and, given a separate set, validation of nominal and calibrated machines out;
//! - [`ResultFile`] ([`result`]): the run as a JSON document (the calibration, the inputs
//!   that repeat it, the validations);
//! - [`read_bounds`] ([`bounds`]): a bounds file for the bounded solvers;
//! - [`default_error_model`]: the error model a machine is calibrated with unless told;
//! - [`perturbed_machine`] ([`perturb`]): seeded perturbed 6-link machines for simulation;
//! - [`CalibrateSettings`] ([`settings`]): a calibration's settings as a user states them,
//!   turned into the error model, the frame, the options and the result's inputs.

pub mod bounds;
pub mod perturb;
pub mod result;
pub mod run;
pub mod settings;

pub use bounds::{BoundsError, read_bounds};
pub use perturb::{Perturbation, perturbed_machine};
pub use result::{INLINE_POSES, PER_POSE_HEADER, ResultFile, per_pose_path};
pub use run::{CalibrationRun, PipelineError, calibrate, calibrate_in, start_frame};
pub use settings::{CalibrateSettings, FrameMode, SettingsError, Source, Sources};

use crate::model::ErrorModelKind;
use tau_kin::Machine;

/// The error model a machine is calibrated with unless told otherwise: `thesis3` for the
/// thesis model (its only one), `link6` (the six link lengths) for the 6-link model.
pub fn default_error_model(machine: &Machine) -> ErrorModelKind {
    match machine {
        Machine::Thesis(_) => ErrorModelKind::Thesis3,
        Machine::Links(_) => ErrorModelKind::Link6,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ErrorModel;
    use tau_kin::AngleReading;

    #[test]
    fn the_default_error_model_fits_the_machine() {
        for machine in [
            Machine::thesis(AngleReading::Radians),
            Machine::links_nominal(),
        ] {
            let kind = default_error_model(&machine);
            assert_eq!(kind.family(), machine.family());
            assert!(ErrorModel::new(kind, &machine).is_ok());
        }
        assert_eq!(
            default_error_model(&Machine::links_nominal()),
            ErrorModelKind::Link6
        );
    }
}
