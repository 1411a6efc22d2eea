//! A calibration assessed for the person who measured the machine (the report's policy): the
//! facts drawn from a result ([`Evidence`]), the verdict and its badge
//! ([`verdict()`]), the advice ([`advise`]) and the comparison of two calibrations
//! ([`compare()`]). The accuracy section they read is the result file's own
//! ([`tau_pipeline::accuracy`]).

mod advice;
mod compare;
mod evidence;
mod fitness;
mod stats;
mod verdict;

pub use advice::{Advice, advise, poses_to_add};
pub use compare::{
    Comparison, CrossValidation, FrameChange, ParameterChange, SIGNIFICANT_SIGMAS, compare,
    frame_change,
};
pub use evidence::{
    CleanFigures, Evidence, FlaggedPose, IdentificationOutlier, ThinRegion, fixed_in_plain_words,
    identification_outliers, thin_regions,
};
pub use fitness::{
    CONFIDENCE, DEFAULT_TOLERANCE_UM, Fitness, FitnessVerdict, RmsInterval, effective_dof, fitness,
    rms_interval,
};
pub use stats::{chi2_cdf, chi2_quantile};
pub use verdict::{Badge, Verdict, length, um, verdict};
