//! The human summary of a calibration run, as `tau calibrate` and `tau demo` print it.

use tau_pipeline::CalibrationRun;

/// Gross measurements listed one per line; the rest are counted (all are in the result file).
const LISTED_OUTLIERS: usize = 20;

/// The share of measurements failing the outlier test above which the summary says that the
/// error model, not the shots, is the likely cause.
const MODEL_ERROR_SHARE: f64 = 0.01;

/// The human summary of a calibration.
pub fn summary_text(run: &CalibrationRun) -> String {
    let c = &run.calibration;
    let mut s = String::new();
    s += &format!(
        "error model {} ({} parameters, {} identifiable), solver {}, {} residuals, {} measurements\n",
        run.model.name(),
        run.model.len(),
        c.rank,
        c.solver,
        c.residual.as_str(),
        c.measurements
    );
    s += &format!(
        "residual RMS {:.3} um -> {:.3} um (max {:.3} um -> {:.3} um)\n",
        c.rms_before * 1e6,
        c.rms_after * 1e6,
        c.max_before * 1e6,
        c.max_after * 1e6
    );
    s += &format!("condition number {:.3e}\n", c.condition_number);
    if let Some(n) = &c.noise_estimate {
        let source = match n.source {
            tau_error::NoiseSource::Given => "given",
            tau_error::NoiseSource::Estimated => "estimated",
        };
        let encoder = if n.source == tau_error::NoiseSource::Estimated && !n.encoder_estimated {
            " (not estimable: held at 0.1 x the tracker's)"
        } else {
            ""
        };
        s += &format!(
            "noise ({source}): tracker {:.3} um, encoder {:.3} um{encoder}\n",
            n.tracker_sigma_um, n.encoder_sigma_um
        );
    }
    if let Some(p) = c.prior_description("u") {
        s += &format!("prior {p}\n");
    }
    if !c.outliers.is_empty() {
        s += &format!(
            "{} gross measurements ({}); residual RMS with them in the fit {:.3} um\n",
            c.outliers.len(),
            c.outliers[0].action,
            c.rms_with_outliers.unwrap_or(f64::NAN) * 1e6
        );
        for o in c.outliers.iter().take(LISTED_OUTLIERS) {
            s += &format!(
                "  measurement {}{}: residual {:.1} um, test value {:.1} (p = {:.1e})\n",
                o.measurement,
                o.id.as_deref()
                    .map(|i| format!(" (id {i})"))
                    .unwrap_or_default(),
                o.residual_um,
                o.test,
                o.p_value
            );
        }
        if c.outliers.len() > LISTED_OUTLIERS {
            s += &format!(
                "  ... and {} more (the result file lists every one under `outliers`)\n",
                c.outliers.len() - LISTED_OUTLIERS
            );
        }
        // Gross shots are a few; a large share failing is the error model not explaining
        // the data (a residual of the geometry it does not have), not bad shots.
        if c.outliers.len() as f64 > MODEL_ERROR_SHARE * c.measurements as f64 {
            s += &format!(
                "  {:.1} % of the measurements fail the test: more than bad shots would; the \
                 error model may not explain the data (try a fuller one, e.g. `full`)\n",
                100.0 * c.outliers.len() as f64 / c.measurements as f64
            );
        }
    }
    // Changes and standard deviations in micrometres (microradians for angles).
    let scale = 1e6;
    s += "parameter                    nominal        estimate      change_um     std_um\n";
    for p in c.parameters.iter().filter(|p| !p.fixed) {
        s += &format!(
            "{:<24} {:>14.9} {:>14.9} {:>12.3} {:>10}\n",
            p.name,
            p.nominal,
            p.estimate,
            (p.estimate - p.nominal) * scale,
            p.std
                .map(|v| format!("{:.3}", v * scale))
                .unwrap_or_else(|| "-".into())
        );
    }
    if !c.fixed.is_empty() {
        s += &format!(
            "{} parameters fixed at nominal (not identifiable from these measurements)\n",
            c.fixed.len()
        );
    }
    if let Some(f) = &run.frame {
        s += &format!("measurement frame: {}\n", f.describe());
    }
    if let Some((before, after)) = &run.validation {
        s += &format!(
            "validation on {} poses: TCP error RMS {:.3} um -> {:.3} um, max {:.3} um -> {:.3} um\n",
            after.poses, before.rms_um, after.rms_um, before.max_um, after.max_um
        );
    }
    for w in &c.warnings {
        s += &format!("warning: {w}\n");
    }
    s
}
