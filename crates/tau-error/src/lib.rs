#![doc = include_str!("../README.md")]

mod frame_fit;
mod identify;
mod model;
mod perturb;
mod rank;
pub mod sensitivity;
mod simulate;
pub mod workspace;

pub use frame_fit::{FrameFit, fit_frame};
pub use identify::minimum::needed as measurements_needed;
pub use identify::robust::ln_gamma;
pub use identify::stats::singular_values;
pub use identify::{
    Calibration, FixedParameter, GrossMeasurement, IdentifyError, IdentifyOptions, NoiseEstimate,
    NoiseSource, OutlierAction, ParameterEstimate, PriorClass, PriorKind, PriorScale, SolverKind,
    SolverStats, identify, weights,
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
