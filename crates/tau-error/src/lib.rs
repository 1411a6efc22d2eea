#![doc = include_str!("../README.md")]

mod covariance;
mod frame_fit;
mod geometry_file;
mod identify;
mod model;
mod perturb;
mod rank;
pub mod sensitivity;
mod simulate;
pub mod workspace;

pub use covariance::{CovarianceBlock, CovarianceError, ParameterCovariance, machine_parameters};
pub use frame_fit::{FrameFit, fit_frame};
pub use geometry_file::{
    COVARIANCE_FIELD, GeometryFile, GeometryFileError, geometry_json, geometry_text, parse_geometry,
};
pub use identify::minimum::needed as measurements_needed;
pub use identify::stats::singular_values;
pub use identify::{
    Calibration, FixedParameter, GrossMeasurement, IdentifyError, IdentifyOptions, NoiseEstimate,
    NoiseSource, OutlierAction, ParameterEstimate, SolverKind, SolverStats, identify, weights,
};
pub use model::{
    ErrorModel, ErrorModelKind, FRAME_PARAM_NAMES, ModelError, ResidualKind, current_name, renamed,
    residual,
};
pub use perturb::{Perturbation, perturbed_machine};
pub use simulate::{
    EncoderNoise, Noise, SimulateError, TRACKER_MPE_FORM, TrackerMpe, TrackerNoise, simulate,
};
pub use workspace::{DEFAULT_MAX_CONDITION, PathError, Region};
