//! A calibration result drawn as an HTML page with SVG plots (`tau report`, `--report DIR`,
//! `tau demo`): the result document's numbers, its verdict and advice ([`tau_report::policy`])
//! as tau-report's data, and the files; and the page comparing two results
//! (`tau report --compare`).

use anyhow::Context;
use std::path::{Path, PathBuf};
use tau_data::{WriteOptions, write_atomic_with};
use tau_pipeline::NoiseSource;
use tau_pipeline::ResultFile;
use tau_report::policy::{
    self, Evidence, IdentificationOutlier, fixed_in_plain_words, identification_outliers,
};
use tau_report::{
    AccuracyFigures, AdviceRow, ChangeRow, CompareData, CrossRow, FIGURE_STEMS, FixedRow, MapData,
    OutlierRow, ParameterRow, ReportData, VerdictData, compare_page, figures,
};

fn norms_um(v: &[[f64; 3]], scale: f64) -> Vec<f64> {
    v.iter()
        .map(|e| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() * scale)
        .collect()
}

/// The identification outliers of a result document (its `outliers` list, when the
/// identification wrote one).
pub fn document_outliers(document: &serde_json::Value) -> Vec<IdentificationOutlier> {
    identification_outliers(document)
}

/// The report's data from a result file and the identification outliers its document lists.
pub fn report_data(r: &ResultFile, outliers: Vec<IdentificationOutlier>) -> ReportData {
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
            c.error_model.as_str().to_string(),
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
    if let Some(f) = &r.frame {
        summary.push(("measurement frame".to_string(), f.describe()));
    }
    for w in &c.warnings {
        summary.push(("warning".to_string(), w.clone()));
    }
    let evidence = Evidence::from_result(r, outliers.clone());
    let verdict = policy::verdict(&evidence);
    let advice = policy::advise(&evidence);
    let acc = r.accuracy.as_ref();
    let prediction = acc.and_then(|a| a.predicted_validation.as_ref());
    let after = r.validation_after.as_ref();
    let accuracy = AccuracyFigures {
        poses: evidence.validation_poses,
        before_rms_um: evidence.before_rms_um,
        before_max_um: evidence.before_max_um,
        after_rms_um: evidence.after_rms_um,
        after_max_um: evidence.after_max_um,
        without_outliers: after.and_then(|v| {
            v.without_outliers
                .as_ref()
                .map(|w| (w.rms_um, w.max_um, v.outliers.len()))
        }),
        predicted_rms_um: evidence.predicted_rms_um,
        predicted_estimation_um: prediction.map(|p| p.predicted_estimation_rms_um),
        noise_floor_um: evidence.noise_floor_um,
        noise_source: match acc.map(|a| a.noise_source) {
            Some(NoiseSource::Given) => "from the given noise".to_string(),
            Some(NoiseSource::Residuals) => "estimated from the residuals".to_string(),
            None => String::new(),
        },
    };
    let workspace = acc.and_then(|a| {
        a.workspace.as_ref().map(|m| MapData {
            x_m: m.x_m.clone(),
            y_m: m.y_m.clone(),
            z_m: m.z_m.clone(),
            std_um: m.std_um.clone(),
            calibration_m: a.calibration_tcp_m.clone(),
            validation_m: a.validation_measurements.iter().map(|v| v.tcp_m).collect(),
        })
    });
    let mut notes: Vec<String> = acc.map(|a| a.notes.clone()).unwrap_or_default();
    if acc.is_none() {
        notes.push(
            "this result file has no accuracy section (written by an older tau): no prediction, \
             no noise floor, no workspace map"
                .to_string(),
        );
    }
    ReportData {
        title: format!("Calibration report: {}", c.error_model.as_str()),
        error_model: c.error_model.as_str().to_string(),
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
                reason: fixed_in_plain_words(&f.reason),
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
        validation_after_um: after
            .map(|v| norms_um(&v.per_pose_um, 1.0))
            .unwrap_or_default(),
        trace: c.stats.trace.clone(),
        summary,
        inputs: r.inputs.clone(),
        verdict: Some(VerdictData {
            badge: verdict.badge.as_str().to_string(),
            reason: verdict.reason,
            rule: verdict.rule,
            sentence: verdict.sentence,
        }),
        accuracy,
        workspace,
        validation_outliers: after
            .map(|v| {
                v.outliers
                    .iter()
                    .map(|o| OutlierRow {
                        pose: o.label.clone(),
                        error_um: Some(o.error_um),
                        test: format!("above the threshold {:.1} um", o.threshold_um),
                        action: "kept in the headline figures; shown without beside".to_string(),
                    })
                    .collect()
            })
            .unwrap_or_default(),
        identification_outliers: outliers
            .iter()
            .map(|o| OutlierRow {
                pose: o.id.clone(),
                error_um: o.residual_um,
                test: o
                    .test
                    .map_or(String::new(), |t| format!("test value {t:.2}")),
                action: o.action.clone(),
            })
            .collect(),
        advice: advice
            .into_iter()
            .map(|a| AdviceRow {
                rule: a.rule,
                text: a.text,
            })
            .collect(),
        notes,
    }
}

/// The report's page in its folder.
const PAGE: &str = "report.html";
/// The comparison's page in its folder.
const COMPARE_PAGE: &str = "compare.html";

/// Every file [`write_report`] writes into `dir`: the page and one SVG per figure.
pub fn report_files(dir: &Path) -> Vec<PathBuf> {
    std::iter::once(dir.join(PAGE))
        .chain(
            FIGURE_STEMS
                .iter()
                .map(|stem| dir.join(format!("{stem}.svg"))),
        )
        .collect()
}

/// The files of `files` that exist (as anything: a file, a folder, a link, even a dangling one).
pub fn existing(files: &[PathBuf]) -> Vec<PathBuf> {
    files
        .iter()
        .filter(|f| std::fs::symlink_metadata(f).is_ok())
        .cloned()
        .collect()
}

/// At most this many files are named in a message; the rest are counted.
const LISTED: usize = 8;

/// `files` for a message: `a, b, c`, the first [`LISTED`] and a count of the rest.
pub fn list_files(files: &[PathBuf]) -> String {
    let mut s = files
        .iter()
        .take(LISTED)
        .map(|f| f.display().to_string())
        .collect::<Vec<_>>()
        .join(", ");
    if files.len() > LISTED {
        s += &format!(" and {} more", files.len() - LISTED);
    }
    s
}

/// Every file [`write_compare`] writes into `dir`.
pub fn compare_files(dir: &Path) -> Vec<PathBuf> {
    vec![dir.join(COMPARE_PAGE)]
}

/// Refuses, unless `force`, to replace any of `files` (every file the folder's writer writes,
/// not only its page); creates `dir` if missing.
fn prepare(dir: &Path, files: &[PathBuf], force: bool) -> anyhow::Result<()> {
    if !force {
        let taken = existing(files);
        if !taken.is_empty() {
            anyhow::bail!(
                "{} holds files this would replace: {}; nothing was written, add --force to \
                 replace them",
                dir.display(),
                list_files(&taken)
            );
        }
    }
    if !dir.exists() {
        std::fs::create_dir(dir)
            .with_context(|| format!("cannot create folder {}", dir.display()))?;
    }
    Ok(())
}

/// Writes `report.html` and one SVG per figure into `dir` (created if missing); refuses to
/// overwrite an existing report unless `force`. `document` is the result as JSON, for the
/// identification outliers it may list. Returns the page's path.
pub fn write_report(
    dir: &Path,
    result: &ResultFile,
    document: &serde_json::Value,
    force: bool,
) -> anyhow::Result<PathBuf> {
    let page = dir.join(PAGE);
    prepare(dir, &report_files(dir), force)?;
    let data = report_data(result, document_outliers(document));
    let figures = figures(&data)?;
    let options = WriteOptions {
        replace_read_only: force,
    };
    for f in &figures {
        let svg = dir.join(format!("{}.svg", f.stem));
        write_atomic_with(&svg, f.svg.as_bytes(), &options)?;
    }
    write_atomic_with(
        &page,
        tau_report::page(&data, &figures).as_bytes(),
        &options,
    )?;
    Ok(page)
}

/// The comparison page's data of `a` and `b`, named `names`.
pub fn compare_data(a: &ResultFile, b: &ResultFile, names: [&str; 2]) -> CompareData {
    let c = policy::compare(a, b, names);
    CompareData {
        title: format!("Two calibrations compared: {} and {}", names[0], names[1]),
        names: [names[0].to_string(), names[1].to_string()],
        error_models: c.error_models.clone(),
        sigmas: policy::SIGNIFICANT_SIGMAS,
        rows: c
            .parameters
            .iter()
            .map(|p| ChangeRow {
                name: p.name.clone(),
                unit: p.unit.clone(),
                a: p.a,
                b: p.b,
                change: p.change,
                std: p.std,
                significance: p.significance,
            })
            .collect(),
        significant: c.significant.clone(),
        estimated_in_one: c.estimated_in_one.clone(),
        cross: c
            .cross
            .iter()
            .map(|x| CrossRow {
                label: x.label.clone(),
                figures: x.figures,
                own_rms_um: x.own_rms_um,
                note: x.note.clone(),
            })
            .collect(),
    }
}

/// Writes `compare.html` into `dir` (created if missing); refuses to overwrite it unless
/// `force`. Returns the page's path and the names of the significant changes.
pub fn write_compare(
    dir: &Path,
    a: &ResultFile,
    b: &ResultFile,
    names: [&str; 2],
    force: bool,
) -> anyhow::Result<(PathBuf, Vec<String>)> {
    let page = dir.join(COMPARE_PAGE);
    prepare(dir, &compare_files(dir), force)?;
    let data = compare_data(a, b, names);
    let options = WriteOptions {
        replace_read_only: force,
    };
    write_atomic_with(&page, compare_page(&data).as_bytes(), &options)?;
    Ok((page, data.significant))
}
