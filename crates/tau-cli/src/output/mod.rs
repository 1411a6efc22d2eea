//! What the commands share to print and write: standard output or a file, number formatting,
//! progress, exit codes, and the calibration's summary and report.

mod exit;
pub mod report;
pub mod summary;

pub use exit::{
    JobFailed, by_fault, exit_code, kin_error_is_input, pipeline_failure, simulate_failure,
    validate_failure,
};

use anyhow::Context;
use std::io::Write;
use std::path::{Path, PathBuf};
use tau_data::write_atomic;
use tau_plan::ValidationReport;

/// The files `tau demo` writes into its folder, besides its report in `report/`.
const DEMO_FILES: &[&str] = &[
    "true-geometry.json",
    "poses.csv",
    "tracker-frame-true.json",
    "tracker-export.csv",
    "controller-log.csv",
    "measurements.csv",
    "validation-tracker-export.csv",
    "validation-controller-log.csv",
    "validation.csv",
    "frame-link6.json",
    "result-link6.json",
    "calibrated-link6.json",
    "frame-full.json",
    "result-full.json",
    "calibrated-full.json",
    "sample.nc",
    "sample-compensated.nc",
    "table-full.csv",
];

/// The folder of `tau demo`'s report in its folder `dir`.
pub fn demo_report_dir(dir: &Path) -> PathBuf {
    dir.join("report")
}

/// Every file `tau demo --out dir` writes: its own and its report's.
pub fn demo_files(dir: &Path) -> Vec<PathBuf> {
    DEMO_FILES
        .iter()
        .map(|name| dir.join(name))
        .chain(report::report_files(&demo_report_dir(dir)))
        .collect()
}

/// A number with enough digits to round-trip (Rust's shortest exact representation).
pub fn num(v: f64) -> String {
    format!("{v}")
}

/// Writes `text` to the file named by `--output`, or to standard output.
pub fn emit(output: Option<&Path>, text: &str) -> anyhow::Result<()> {
    match output {
        Some(p) => Ok(write_atomic(p, text.as_bytes())?),
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())
                .and_then(|_| out.flush())
                .context("cannot write to standard output")
        }
    }
}

/// A spinner on stderr for work that may take over a second; hidden when stderr is not a
/// terminal or with `--quiet`. Finish it with `finish_and_clear`.
pub fn spinner(quiet: bool, message: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message(message.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

/// The warnings of a validation's outliers, one line each, for stderr.
pub fn outlier_warnings(v: &ValidationReport) -> String {
    let mut s = String::new();
    for o in &v.outliers {
        s += &format!(
            "warning: {}: error {:.1} um is implausible for the noise (threshold {:.1} um); \
             kept in the figures of all poses, left out of the figures without outliers\n",
            o.label, o.error_um, o.threshold_um
        );
    }
    s
}
