#![doc = include_str!("../README.md")]

mod accuracy;
mod bounds;
mod compensate;
pub mod fault;
mod frame;
mod result;
mod run;
mod settings;

pub use accuracy::{
    Accuracy, MAP_COLUMNS, NoiseSource, StoredMeasurement, WorkspaceMap, accuracy, map_region,
    workspace_map,
};
pub use bounds::{BoundsError, read_bounds};
pub use compensate::{
    CompensateError, ErrorFigures, Given, MachineMap, Verification, default_nominal,
    default_table_box, target_config,
};
pub use frame::{FrameMode, FramedModel};
pub use result::{INLINE_POSES, PER_POSE_HEADER, ResultFile, per_pose_path};
pub use run::{CalibrationRun, PipelineError, calibrate};
pub use settings::{
    CalibrateSettings, DEFAULT_BOUND_HALF_WIDTH_MM, DEFAULT_SEED, SettingsError, Source, Sources,
    checksums,
};

use tau_error::ErrorModelKind;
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
    use tau_error::ErrorModel;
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
