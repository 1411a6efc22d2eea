//! A calibration assessed for the person who measured the machine: the accuracy section of
//! a result file ([`accuracy`](mod@accuracy)), the facts drawn from a result
//! ([`evidence`]), the verdict and its badge ([`verdict`](mod@verdict)), the advice
//! ([`advice`]) and the comparison of two calibrations ([`compare`](mod@compare)).

pub mod accuracy;
pub mod advice;
pub mod compare;
pub mod evidence;
pub mod verdict;

pub use accuracy::{
    Accuracy, NoiseSource, StoredMeasurement, WorkspaceMap, accuracy, map_region, workspace_map,
};
pub use advice::{Advice, advise, poses_to_add, thin_regions};
pub use compare::{Comparison, CrossValidation, ParameterChange, compare};
pub use evidence::{
    Evidence, FlaggedPose, IdentificationOutlier, ThinRegion, fixed_in_plain_words,
    identification_outliers,
};
pub use verdict::{Badge, Verdict, verdict};
