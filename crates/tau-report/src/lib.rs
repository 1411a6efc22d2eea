#![doc = include_str!("../README.md")]

mod compare;
mod html;
mod maps;
mod plots;
pub mod policy;

pub use compare::{
    ChangeRow, CompareData, CrossRow, FrameRow, PLOT_ROWS, compare_page, significance_plot,
};
pub use html::{FIGURE_STEMS, Figure, figures, page};

use serde::{Deserialize, Serialize};

/// Everything a calibration report shows.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ReportData {
    /// Title of the page.
    pub title: String,
    /// The error model's name.
    pub error_model: String,
    /// The parameters: name, nominal, estimate, standard deviation (metres or radians).
    pub parameters: Vec<ParameterRow>,
    /// Parameters fixed at nominal, with the reason.
    pub fixed: Vec<FixedRow>,
    /// Names of the estimated parameters, in the order of `correlation`.
    pub correlation_names: Vec<String>,
    /// Correlation matrix of the estimates, row-major, `n x n`.
    pub correlation: Vec<f64>,
    /// Singular values of the scaled identification Jacobian, largest first.
    pub singular_values: Vec<f64>,
    /// Condition number of the scaled identification Jacobian.
    pub condition_number: f64,
    /// Per-pose residual norms before calibration, micrometres.
    pub residuals_before_um: Vec<f64>,
    /// Per-pose residual norms after calibration, micrometres.
    pub residuals_after_um: Vec<f64>,
    /// Validation TCP errors per pose with the nominal geometry, micrometres.
    pub validation_before_um: Vec<f64>,
    /// Validation TCP errors per pose with the calibrated geometry, micrometres.
    pub validation_after_um: Vec<f64>,
    /// Solver convergence: objective value per evaluation.
    pub trace: Vec<f64>,
    /// Summary lines: label and value, shown at the top.
    pub summary: Vec<(String, String)>,
    /// The inputs that repeat the run: label and value (files, seed, options, version).
    pub inputs: Vec<(String, String)>,
    /// The verdict and its badge; `None` draws no first screen verdict.
    #[serde(default)]
    pub verdict: Option<VerdictData>,
    /// The accuracy figures of the first screen.
    #[serde(default)]
    pub accuracy: AccuracyFigures,
    /// The predicted TCP error over the workspace, with the poses.
    #[serde(default)]
    pub workspace: Option<MapData>,
    /// Validation poses flagged as gross errors.
    #[serde(default)]
    pub validation_outliers: Vec<OutlierRow>,
    /// Outliers of the identification (when the result lists them).
    #[serde(default)]
    pub identification_outliers: Vec<OutlierRow>,
    /// What to do next.
    #[serde(default)]
    pub advice: Vec<AdviceRow>,
    /// What could not be computed, and why.
    #[serde(default)]
    pub notes: Vec<String>,
    /// Is it good enough: the verdict against the tolerance.
    #[serde(default)]
    pub fitness: Option<FitnessData>,
    /// The files to deploy: name and what it is.
    #[serde(default)]
    pub deploy: Vec<(String, String)>,
    /// The command that made them.
    #[serde(default)]
    pub made_by: String,
    /// Where the page comes from: label and value (date, tau version, machine, tracker,
    /// noise).
    #[serde(default)]
    pub metadata: Vec<(String, String)>,
}

/// The verdict against the user's tolerance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FitnessData {
    /// `meets`, `does-not-meet` or `cannot-tell`.
    pub class: String,
    /// The answer in a few words.
    pub answer: String,
    /// The answer in one line, with its figures.
    pub headline: String,
    /// Its figures alone, shown under the answer.
    pub figures: String,
    /// The figures behind it.
    pub detail: String,
}

/// The verdict of the first screen.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct VerdictData {
    /// `pass`, `attention` or `fail`.
    pub badge: String,
    /// Why this badge.
    pub reason: String,
    /// The rule behind the badges.
    pub rule: String,
    /// The verdict in one sentence.
    pub sentence: String,
}

/// The validated and predicted TCP accuracy, micrometres.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AccuracyFigures {
    /// Validation poses (0: none).
    pub poses: usize,
    /// RMS with the nominal geometry.
    pub before_rms_um: Option<f64>,
    /// Max with the nominal geometry.
    pub before_max_um: Option<f64>,
    /// RMS with the calibrated geometry.
    pub after_rms_um: Option<f64>,
    /// Max with the calibrated geometry.
    pub after_max_um: Option<f64>,
    /// RMS and max with the calibrated geometry without the gross shots, and their count.
    pub without_outliers: Option<(f64, f64, usize)>,
    /// The predicted validation RMS.
    pub predicted_rms_um: Option<f64>,
    /// Its estimation part.
    pub predicted_estimation_um: Option<f64>,
    /// The noise floor (the noise part).
    pub noise_floor_um: Option<f64>,
    /// Where the noise floor comes from.
    pub noise_source: String,
}

/// The workspace map: predicted TCP error on slices, and the poses measured.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapData {
    /// Columns' x, metres.
    pub x_m: Vec<f64>,
    /// Rows' y, metres.
    pub y_m: Vec<f64>,
    /// Slices' z, metres.
    pub z_m: Vec<f64>,
    /// `std_um[slice][row][column]`, micrometres; `None` where not reached.
    pub std_um: Vec<Vec<Vec<Option<f64>>>>,
    /// Calibration TCPs, metres.
    pub calibration_m: Vec<[f64; 3]>,
    /// Validation TCPs, metres.
    pub validation_m: Vec<[f64; 3]>,
}

/// An outlier in the trust section.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OutlierRow {
    /// The pose (file, line, id).
    pub pose: String,
    /// Its error or residual, micrometres.
    pub error_um: Option<f64>,
    /// The threshold or test value.
    pub test: String,
    /// What was done with it.
    pub action: String,
}

/// One item of advice.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AdviceRow {
    /// The rule's id.
    pub rule: String,
    /// What to do.
    pub text: String,
}

/// One estimated parameter.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ParameterRow {
    /// Systematic name, e.g. `link4.length`.
    pub name: String,
    /// Nominal value (metres or radians).
    pub nominal: f64,
    /// Estimate (metres or radians).
    pub estimate: f64,
    /// Standard deviation of the estimate (metres or radians).
    pub std: f64,
}

/// One parameter fixed at nominal.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FixedRow {
    /// Systematic name.
    pub name: String,
    /// Why it was fixed.
    pub reason: String,
}

/// Why a report could not be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The plotting backend failed.
    #[error("plot `{plot}`: {message}")]
    Plot {
        /// Which plot.
        plot: String,
        /// The backend's message.
        message: String,
    },
}
