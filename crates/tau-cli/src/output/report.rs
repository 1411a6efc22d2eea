//! A calibration result drawn as an HTML page with SVG plots (`tau report`, `--report DIR`,
//! `tau demo`): the result document's numbers, its verdict and advice ([`tau_report::policy`])
//! as tau-report's data, and the files; and the page comparing two results
//! (`tau report --compare`).

use anyhow::Context;
use std::path::{Path, PathBuf};
use tau_data::{WriteOptions, write_atomic_with};
use tau_pipeline::ResultFile;
use tau_report::policy::{
    self, Evidence, IdentificationOutlier, fixed_in_plain_words, identification_outliers,
};
use tau_report::{
    AccuracyFigures, AdviceRow, ChangeRow, CompareData, CrossRow, FIGURE_STEMS, FitnessData,
    FixedRow, FrameRow, MapData, OutlierRow, ParameterRow, ReportData, VerdictData, compare_page,
    figures,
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

/// The date today (UTC) as `YYYY-MM-DD`; `SOURCE_DATE_EPOCH` (seconds) stands for now when
/// set, as reproducible builds do.
pub fn today_utc() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|v| v.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as i64)
        });
    let [y, m, d] = civil_from_days(secs.div_euclid(86_400));
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian date of a day count from 1970-01-01 (H. Hinnant's
/// `civil_from_days`).
fn civil_from_days(z: i64) -> [i64; 3] {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    [yoe + era * 400 + i64::from(m <= 2), m, d]
}

/// A noise model in words, micrometres.
fn noise_words(n: &tau_error::Noise) -> String {
    let tracker = match n.tracker {
        tau_error::TrackerNoise::Isotropic { sigma } => {
            format!("tracker {} µm per axis", policy::um(sigma * 1e6))
        }
        tau_error::TrackerNoise::Distance { a, b, .. } => format!(
            "tracker {} µm + {} µm/m per axis",
            policy::um(a * 1e6),
            policy::um(b * 1e6)
        ),
        _ => "tracker noise of another form".to_string(),
    };
    format!(
        "{tracker}, encoders {} µm",
        policy::um(n.encoder.sigma * 1e6)
    )
}

/// The report's data from a result file, the identification outliers its document lists
/// and the tolerance given to the report (else the result's, else the default).
pub fn report_data(
    r: &ResultFile,
    outliers: Vec<IdentificationOutlier>,
    tolerance_um: Option<f64>,
) -> ReportData {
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
                "{} -> {}",
                policy::length(c.rms_before * 1e6),
                policy::length(c.rms_after * 1e6)
            ),
        ),
        (
            "residual max before -> after".to_string(),
            format!(
                "{} -> {}",
                policy::length(c.max_before * 1e6),
                policy::length(c.max_after * 1e6)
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
    if let Some(p) = c.prior_description("µ") {
        summary.push(("prior".to_string(), p));
    }
    if let Some(f) = &r.frame {
        summary.push(("measurement frame".to_string(), f.describe()));
    }
    for w in &c.warnings {
        summary.push(("warning".to_string(), w.clone()));
    }
    let evidence = Evidence::from_result(r, outliers.clone(), tolerance_um.or(r.tolerance_um));
    let verdict = policy::verdict(&evidence);
    let fit = policy::fitness(&evidence);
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
        noise_source: evidence.noise_source.clone(),
    };
    let mut metadata = vec![
        ("report drawn".to_string(), today_utc()),
        ("tau".to_string(), r.tau_version.clone()),
    ];
    if let Some(name) = acc
        .and_then(|a| a.calibrated_geometry.get("name"))
        .and_then(|v| v.as_str())
        .filter(|n| !n.is_empty())
    {
        metadata.push(("machine".to_string(), name.to_string()));
    }
    if r.reference_points.is_some() {
        metadata.push((
            "tracker frame".to_string(),
            "from reference nests".to_string(),
        ));
    } else if r.frame.is_some() {
        metadata.push((
            "tracker frame".to_string(),
            "estimated with the geometry".to_string(),
        ));
    }
    if let Some(n) = acc.and_then(|a| a.noise.as_ref()) {
        metadata.push((
            "noise".to_string(),
            format!("{} ({})", noise_words(n), evidence.noise_source),
        ));
    }
    // The map is in the machine frame; the measured TCPs are in the tracker's when a frame
    // was estimated: mapped by it (machine = R tracker + t).
    let frame = r.frame.as_ref().map(|f| f.frame());
    let to_machine = |p: &[f64; 3]| match &frame {
        Some(f) => {
            let m = f.to_machine(&tau_kin::Vec3::new(p[0], p[1], p[2]));
            [m.x, m.y, m.z]
        }
        None => *p,
    };
    let workspace = acc.and_then(|a| {
        a.workspace.as_ref().map(|m| MapData {
            x_m: m.x_m.clone(),
            y_m: m.y_m.clone(),
            z_m: m.z_m.clone(),
            std_um: m.std_um.clone(),
            calibration_m: a.calibration_tcp_m.iter().map(to_machine).collect(),
            validation_m: a
                .validation_measurements
                .iter()
                .map(|v| to_machine(&v.tcp_m))
                .collect(),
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
                        test: format!("above the threshold {} µm", policy::um(o.threshold_um)),
                        action: "left out of the verdict's figures".to_string(),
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
        fitness: Some(FitnessData {
            class: fit.fitness.as_str().to_string(),
            answer: fit.answer,
            headline: fit.headline,
            figures: fit.figures,
            detail: fit.detail,
        }),
        deploy: r.deployable.clone(),
        made_by: r.inputs_value("command"),
        metadata,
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
/// identification outliers it may list; `tolerance_um` the report's tolerance (else the
/// result's, else the default). Returns the page's path.
pub fn write_report(
    dir: &Path,
    result: &ResultFile,
    document: &serde_json::Value,
    tolerance_um: Option<f64>,
    force: bool,
) -> anyhow::Result<PathBuf> {
    let page = dir.join(PAGE);
    prepare(dir, &report_files(dir), force)?;
    let data = report_data(result, document_outliers(document), tolerance_um);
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
                registered: x.registered,
                note: x.note.clone(),
            })
            .collect(),
        frame: c.frame.as_ref().map(|f| FrameRow {
            at_m: f.at_m,
            displacement_um: (f.displacement_um, f.displacement_std_um),
            angle_urad: (f.angle_urad, f.angle_std_urad),
        }),
        warnings: c.warnings.clone(),
        verdict: c.verdict.clone(),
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

#[cfg(test)]
mod tests {
    use super::civil_from_days;

    /// Dates known apart from the algorithm: the epoch, a leap day, the last day of a
    /// century that is not a leap year and of one that is, and a day before the epoch.
    #[test]
    fn days_count_to_the_calendar() {
        assert_eq!(civil_from_days(0), [1970, 1, 1]);
        // 2024-02-29: 54 years of 365 days plus 13 leap days, plus 31 + 28 days.
        assert_eq!(civil_from_days(54 * 365 + 13 + 31 + 28), [2024, 2, 29]);
        // 2000 is a leap year: 2000-12-31 is day 11322; 2100-03-01 follows 2100-02-28.
        assert_eq!(civil_from_days(11_322), [2000, 12, 31]);
        let feb28 = civil_from_days(47_540);
        assert_eq!(feb28, [2100, 2, 28]);
        assert_eq!(civil_from_days(47_541), [2100, 3, 1]);
        assert_eq!(civil_from_days(-1), [1969, 12, 31]);
        // The tests' report date, 1798156800 s.
        assert_eq!(civil_from_days(1_798_156_800 / 86_400), [2026, 12, 25]);
    }
}
