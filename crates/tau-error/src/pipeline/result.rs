//! The result document of a calibration run: what `tau calibrate --output` and `tau demo`
//! write and `tau report` reads.

use super::run::CalibrationRun;
use crate::frame::FrameFile;
use crate::identify::Calibration;
use crate::screen::RangeFlag;
use crate::validate::ValidationReport;
use serde::{Deserialize, Serialize};

/// A calibration, the inputs that repeat its run and (optionally) its validation on a
/// separate set. Nothing in it depends on time or thread count.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ResultFile {
    /// The tau version that wrote it.
    pub tau_version: String,
    /// The calibration.
    #[serde(flatten)]
    pub calibration: Calibration,
    /// The inputs that repeat the run: label and value.
    pub inputs: Vec<(String, String)>,
    /// Validation with the nominal geometry, if a validation set was given.
    pub validation_before: Option<ValidationReport>,
    /// Validation with the calibrated geometry, if a validation set was given.
    pub validation_after: Option<ValidationReport>,
    /// Calibration measurements outside the nominal track ranges; left out when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub measurements_out_of_range: Vec<RangeFlag>,
    /// The estimated measurement frame (tracker to machine) with the covariance of its six
    /// parameters, when it was estimated; its parameters also appear as `frame.*` parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<FrameFile>,
}

impl ResultFile {
    /// The result document of a run, with the inputs that repeat it.
    pub fn from_run(run: &CalibrationRun, inputs: Vec<(String, String)>) -> ResultFile {
        ResultFile {
            // Every tau crate carries the workspace's version.
            tau_version: env!("CARGO_PKG_VERSION").to_string(),
            calibration: run.calibration.clone(),
            inputs,
            validation_before: run.validation.as_ref().map(|v| v.0.clone()),
            validation_after: run.validation.as_ref().map(|v| v.1.clone()),
            measurements_out_of_range: run.out_of_range.clone(),
            frame: run.frame.clone(),
        }
    }

    /// The document as pretty-printed JSON (no final newline).
    pub fn to_json_string(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }

    /// Parses a document written by [`ResultFile::to_json_string`].
    pub fn from_json_str(text: &str) -> Result<ResultFile, serde_json::Error> {
        serde_json::from_str(text)
    }

    /// The value of an input by label, or empty.
    pub fn inputs_value(&self, label: &str) -> String {
        self.inputs
            .iter()
            .find(|(k, _)| k == label)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    }
}
