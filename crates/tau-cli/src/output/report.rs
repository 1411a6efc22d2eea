//! A calibration result drawn as an HTML page with SVG plots (`tau report`, `--report DIR`,
//! `tau demo`): the result document's numbers as tau-report's data, and the files.

use anyhow::Context;
use std::path::{Path, PathBuf};
use tau_error::{ResultFile, write_atomic};
use tau_report::{FixedRow, ParameterRow, ReportData, html};

fn norms_um(v: &[[f64; 3]], scale: f64) -> Vec<f64> {
    v.iter()
        .map(|e| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() * scale)
        .collect()
}

/// The report's data from a result file.
pub fn report_data(r: &ResultFile) -> ReportData {
    let c = &r.calibration;
    let free: Vec<usize> = (0..c.parameters.len())
        .filter(|&i| !c.parameters[i].fixed)
        .collect();
    let n = free.len();
    let mut correlation = vec![f64::NAN; n * n];
    for (a, &i) in free.iter().enumerate() {
        for (b, &j) in free.iter().enumerate() {
            if let Some(v) = c
                .correlation
                .get(i)
                .and_then(|row| row.get(j))
                .copied()
                .flatten()
            {
                correlation[a * n + b] = v;
            }
        }
    }
    let mut summary = vec![
        (
            "error model".to_string(),
            format!("{:?}", c.error_model).to_lowercase(),
        ),
        ("measurements".to_string(), c.measurements.to_string()),
        (
            "identifiable parameters".to_string(),
            format!("{} of {}", c.rank, c.parameters.len()),
        ),
        (
            "residual RMS before -> after".to_string(),
            format!(
                "{:.3} um -> {:.3} um",
                c.rms_before * 1e6,
                c.rms_after * 1e6
            ),
        ),
        (
            "residual max before -> after".to_string(),
            format!(
                "{:.3} um -> {:.3} um",
                c.max_before * 1e6,
                c.max_after * 1e6
            ),
        ),
        (
            "condition number".to_string(),
            format!("{:.3e}", c.condition_number),
        ),
        (
            "solver".to_string(),
            format!(
                "{} ({} evaluations, {} runs, stop: {:?})",
                c.solver, c.stats.evaluations, c.stats.runs, c.stats.stop
            ),
        ),
    ];
    if let (Some(b), Some(a)) = (&r.validation_before, &r.validation_after) {
        summary.push((
            "validation TCP error RMS nominal -> calibrated".to_string(),
            format!(
                "{:.3} um -> {:.3} um ({} poses)",
                b.rms_um, a.rms_um, a.poses
            ),
        ));
        summary.push((
            "validation TCP error max nominal -> calibrated".to_string(),
            format!("{:.3} um -> {:.3} um", b.max_um, a.max_um),
        ));
    }
    for w in &c.warnings {
        summary.push(("warning".to_string(), w.clone()));
    }
    ReportData {
        title: format!("Calibration report: {}", r.inputs_value("error model")),
        error_model: r.inputs_value("error model"),
        parameters: free
            .iter()
            .map(|&i| {
                let p = &c.parameters[i];
                ParameterRow {
                    name: p.name.clone(),
                    nominal: p.nominal,
                    estimate: p.estimate,
                    std: p.std.unwrap_or(f64::NAN),
                }
            })
            .collect(),
        fixed: c
            .fixed
            .iter()
            .map(|f| FixedRow {
                name: f.name.clone(),
                reason: f.reason.clone(),
            })
            .collect(),
        correlation_names: free.iter().map(|&i| c.parameters[i].name.clone()).collect(),
        correlation,
        singular_values: c.singular_values.clone(),
        condition_number: c.condition_number,
        residuals_before_um: norms_um(&c.residuals_before, 1e6),
        residuals_after_um: norms_um(&c.residuals_after, 1e6),
        validation_before_um: r
            .validation_before
            .as_ref()
            .map(|v| norms_um(&v.per_pose_um, 1.0))
            .unwrap_or_default(),
        validation_after_um: r
            .validation_after
            .as_ref()
            .map(|v| norms_um(&v.per_pose_um, 1.0))
            .unwrap_or_default(),
        trace: c.stats.trace.clone(),
        summary,
        inputs: r.inputs.clone(),
    }
}

/// The report's page in its folder.
const PAGE: &str = "report.html";

/// Every file [`write_report`] writes into `dir`: the page and one SVG per figure.
pub fn report_files(dir: &Path) -> Vec<PathBuf> {
    std::iter::once(dir.join(PAGE))
        .chain(
            html::FIGURE_STEMS
                .iter()
                .map(|stem| dir.join(format!("{stem}.svg"))),
        )
        .collect()
}

/// Writes `report.html` and one SVG per figure into `dir` (created if missing); refuses to
/// overwrite an existing report unless `force`. Returns the page's path.
pub fn write_report(dir: &Path, result: &ResultFile, force: bool) -> anyhow::Result<PathBuf> {
    let page = dir.join(PAGE);
    if page.exists() && !force {
        anyhow::bail!("{} exists; add --force to overwrite it", page.display());
    }
    if !dir.exists() {
        std::fs::create_dir(dir)
            .with_context(|| format!("cannot create folder {}", dir.display()))?;
    }
    let data = report_data(result);
    let figures = html::figures(&data)?;
    for f in &figures {
        write_atomic(&dir.join(format!("{}.svg", f.stem)), f.svg.as_bytes())?;
    }
    write_atomic(&page, html::page(&data, &figures).as_bytes())?;
    Ok(page)
}
