//! The result document of a calibration run: what `tau calibrate --output` and `tau demo`
//! write and `tau report` reads.

use crate::accuracy::Accuracy;
use crate::run::CalibrationRun;
use serde::{Deserialize, Serialize};
use tau_data::FrameFile;
use tau_data::NestFrame;
use tau_data::RangeFlag;
use tau_error::Calibration;
use tau_kin::AngleReading;
use tau_plan::ValidationReport;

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
    /// The tracker frame given by reference nests (`--reference-points`), with its
    /// covariance, the nests used and left out; the calibration then ran in the machine frame
    /// on the shots mapped by it. Left out when no nests were given (and in files written
    /// before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_points: Option<NestFrame>,
    /// What a report needs beyond the identification: noise floor, predicted accuracy over
    /// the validation set and the workspace, the poses, the calibrated geometry and the
    /// validation measurements ([`crate::accuracy()`]);
    /// absent in files written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<Accuracy>,
    /// The file (a name beside this document) that holds the per-pose residuals and TCPs
    /// when there are more than [`INLINE_POSES`] calibration measurements; `residuals_before`,
    /// `residuals_after` and the accuracy's `calibration_tcp_m` are then empty here
    /// ([`ResultFile::split_per_pose`]). Left out when they are inline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residuals_file: Option<String>,
    /// The tolerance the run was given (`--tolerance-um`), micrometres RMS of the validated
    /// TCP error; left out when none was (the report then uses its default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance_um: Option<f64>,
    /// The files the run wrote that go to the machine: file name and what it is (the
    /// calibrated geometry, a compensation table); left out when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub deployable: Vec<(String, String)>,
}

/// Calibration measurements up to which a result document holds the per-pose residuals
/// itself; above, they go to a CSV file beside it, so that the document stays a few hundred
/// kilobytes at 100,000 poses (it would be 30 MB).
pub const INLINE_POSES: usize = 10_000;

/// The header of the per-pose CSV file ([`ResultFile::split_per_pose`]): the measurement's
/// number (1-based, file order), the measured TCP in metres (empty where the result has no
/// accuracy section), and the residual's three components before and after calibration, in
/// metres (of cart position for joint residuals, of TCP position for Cartesian ones).
pub const PER_POSE_HEADER: &str = "measurement,tcp_x_m,tcp_y_m,tcp_z_m,before_1_m,before_2_m,\
                                   before_3_m,after_1_m,after_2_m,after_3_m";

/// The per-pose file that goes with a result document at `path`: `r.json` ->
/// `r.residuals.csv`, in the same folder.
pub fn per_pose_path(path: &std::path::Path) -> std::path::PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "result".to_string());
    path.with_file_name(format!("{stem}.residuals.csv"))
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
            reference_points: None,
            accuracy: None,
            residuals_file: None,
            tolerance_um: None,
            deployable: Vec::new(),
        }
    }

    /// Above [`INLINE_POSES`] measurements: the per-pose residuals and TCPs moved out of the
    /// document into the CSV text returned (see [`PER_POSE_HEADER`]), the document naming
    /// `file` as where they are. `None`, and the document unchanged, at or below it.
    pub fn split_per_pose(&mut self, file: &str) -> Option<String> {
        let c = &mut self.calibration;
        let n = c.residuals_after.len();
        if n <= INLINE_POSES {
            return None;
        }
        let tcp = self
            .accuracy
            .as_mut()
            .map(|a| std::mem::take(&mut a.calibration_tcp_m))
            .unwrap_or_default();
        let mut text = String::with_capacity(n * 200);
        text += PER_POSE_HEADER
            .split_whitespace()
            .collect::<String>()
            .as_str();
        text.push('\n');
        let before = std::mem::take(&mut c.residuals_before);
        let after = std::mem::take(&mut c.residuals_after);
        for i in 0..n {
            let t = tcp.get(i).map_or_else(
                || ",,".to_string(),
                |p| format!("{:?},{:?},{:?}", p[0], p[1], p[2]),
            );
            let b = before.get(i).copied().unwrap_or([f64::NAN; 3]);
            let a = after[i];
            text += &format!(
                "{},{t},{:?},{:?},{:?},{:?},{:?},{:?}\n",
                i + 1,
                b[0],
                b[1],
                b[2],
                a[0],
                a[1],
                a[2]
            );
        }
        self.residuals_file = Some(file.to_string());
        Some(text)
    }

    /// The per-pose residuals and TCPs read back from the CSV `text` of
    /// [`ResultFile::split_per_pose`] (named `file` in messages); an error names the line and
    /// the field.
    pub fn join_per_pose(&mut self, text: &str, file: &str) -> Result<(), String> {
        let mut lines = text.lines();
        let header = lines.next().unwrap_or_default();
        let expected: String = PER_POSE_HEADER.split_whitespace().collect();
        if header.trim() != expected {
            return Err(format!("{file}:1: expected the header {expected}"));
        }
        let (mut tcp, mut before, mut after) = (Vec::new(), Vec::new(), Vec::new());
        for (k, line) in lines.enumerate() {
            let at = k + 2;
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != 10 {
                return Err(format!(
                    "{file}:{at}: expected 10 fields, found {}",
                    fields.len()
                ));
            }
            let names: Vec<&str> = expected.split(',').collect();
            let value = |j: usize| -> Result<f64, String> {
                fields[j].trim().parse::<f64>().map_err(|_| {
                    format!("{file}:{at}: {}: not a number: {:?}", names[j], fields[j])
                })
            };
            if fields[0].trim() != (k + 1).to_string() {
                return Err(format!(
                    "{file}:{at}: measurement: expected {}, found {:?}",
                    k + 1,
                    fields[0]
                ));
            }
            if !fields[1].is_empty() {
                tcp.push([value(1)?, value(2)?, value(3)?]);
            }
            before.push([value(4)?, value(5)?, value(6)?]);
            after.push([value(7)?, value(8)?, value(9)?]);
        }
        let c = &mut self.calibration;
        if after.len() != c.measurements {
            return Err(format!(
                "{file}: {} poses, but the result has {} measurements",
                after.len(),
                c.measurements
            ));
        }
        c.residuals_before = before;
        c.residuals_after = after;
        if let Some(a) = self.accuracy.as_mut() {
            a.calibration_tcp_m = tcp;
        }
        Ok(())
    }

    /// The same document with the tracker frame of the reference nests it was calibrated in.
    pub fn with_reference_points(mut self, nests: Option<NestFrame>) -> ResultFile {
        self.reference_points = nests;
        self
    }

    /// The same document with the tolerance given (micrometres RMS) and the deployable files.
    pub fn with_deployment(
        mut self,
        tolerance_um: Option<f64>,
        deployable: Vec<(String, String)>,
    ) -> ResultFile {
        self.tolerance_um = tolerance_um;
        self.deployable = deployable;
        self
    }

    /// The same document with its accuracy section ([`crate::accuracy()`]).
    pub fn with_accuracy(mut self, accuracy: Accuracy) -> ResultFile {
        self.accuracy = Some(accuracy);
        self
    }

    /// The document as pretty-printed JSON (no final newline).
    pub fn to_json_string(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }

    /// Parses a document written by [`ResultFile::to_json_string`]. A document written
    /// before a parameter was renamed reads under the current names
    /// ([`tau_error::renamed`], for the links of its calibrated geometry, or of the
    /// nominal machine when it carries none).
    pub fn from_json_str(text: &str) -> Result<ResultFile, serde_json::Error> {
        let mut result: ResultFile = serde_json::from_str(text)?;
        let machine = result
            .accuracy
            .as_ref()
            .filter(|a| !a.calibrated_geometry.is_null())
            .and_then(|a| {
                tau_plan::parse_geometry(&a.calibrated_geometry.to_string(), AngleReading::Radians)
                    .ok()
            })
            .map(|g| g.machine);
        result.calibration.rename_old_parameters(machine.as_ref());
        Ok(result)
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
