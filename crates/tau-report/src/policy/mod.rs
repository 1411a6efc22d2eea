//! A calibration assessed for the person who measured the machine (the report's policy): the
//! facts drawn from a result ([`evidence`]), the verdict and its badge
//! ([`verdict`](mod@verdict)), the advice ([`advice`]) and the comparison of two calibrations
//! ([`compare`](mod@compare)). The accuracy section they read is the result file's own
//! ([`tau_pipeline::accuracy`]).

pub mod advice;
pub mod compare;
pub mod evidence;
pub mod verdict;

pub use advice::{Advice, advise, poses_to_add};
pub use compare::{Comparison, CrossValidation, ParameterChange, compare};
pub use evidence::{
    Evidence, FlaggedPose, IdentificationOutlier, ThinRegion, fixed_in_plain_words,
    identification_outliers, thin_regions,
};
pub use verdict::{Badge, Verdict, verdict};
