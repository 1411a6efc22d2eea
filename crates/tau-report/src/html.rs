//! Assembly of the self-contained HTML page: tables, and the figures as inline SVG.

use crate::{MapData, ReportData, ReportError, maps, plots};
use std::fmt::Write;

/// One figure of the report: a file stem (for the separate SVG file), a heading, the SVG.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// File stem, e.g. `convergence` (written as `convergence.svg`).
    pub stem: &'static str,
    /// Section heading.
    pub heading: &'static str,
    /// The SVG document.
    pub svg: String,
}

/// The file stems of the figures, in the order [`figures`] draws them.
pub const FIGURE_STEMS: [&str; 7] = [
    "validation",
    "workspace",
    "residuals",
    "validation-histogram",
    "correlation",
    "singular-values",
    "convergence",
];

/// Draws every figure of the report.
pub fn figures(data: &ReportData) -> Result<Vec<Figure>, ReportError> {
    let a = &data.accuracy;
    Ok(vec![
        Figure {
            stem: FIGURE_STEMS[0],
            heading: "Validation TCP error per pose",
            svg: maps::validation_plot(
                &data.validation_before_um,
                &data.validation_after_um,
                a.predicted_rms_um,
                a.noise_floor_um,
            ),
        },
        Figure {
            stem: FIGURE_STEMS[1],
            heading: "Predicted TCP error over the workspace",
            svg: maps::workspace_map(data.workspace.as_ref().unwrap_or(&MapData::default())),
        },
        Figure {
            stem: FIGURE_STEMS[2],
            heading: "Residuals per pose, before and after",
            svg: plots::before_after_bars(
                &data.residuals_before_um,
                &data.residuals_after_um,
                "Identification residual per pose",
                "residual (um)",
            )?,
        },
        Figure {
            stem: FIGURE_STEMS[3],
            heading: "Validation TCP errors, nominal and calibrated",
            svg: plots::histogram(
                &data.validation_before_um,
                &data.validation_after_um,
                "Validation TCP error",
            )?,
        },
        Figure {
            stem: FIGURE_STEMS[4],
            heading: "Correlation matrix",
            svg: plots::heatmap(&data.correlation_names, &data.correlation)?,
        },
        Figure {
            stem: FIGURE_STEMS[5],
            heading: "Singular values of the identification Jacobian",
            svg: plots::singular_values(&data.singular_values, data.condition_number)?,
        },
        Figure {
            stem: FIGURE_STEMS[6],
            heading: "Solver convergence",
            svg: plots::convergence(&data.trace, "Objective against evaluation")?,
        },
    ])
}

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

fn key_values(out: &mut String, rows: &[(String, String)]) {
    out.push_str("<table class=\"kv\">\n");
    for (k, v) in rows {
        let _ = writeln!(out, "<tr><th>{}</th><td>{}</td></tr>", escape(k), escape(v));
    }
    out.push_str("</table>\n");
}

/// The page's style: one column on a phone, the first screen in two columns from 900 px.
pub const STYLE: &str = "\
body { font-family: system-ui, -apple-system, 'Segoe UI', sans-serif; margin: 0; color: #222; background: #fafafa; }
main { max-width: 1360px; margin: 0 auto; padding: 8px 20px 40px; background: white; }
h1 { font-size: 1.25em; margin: 0.4em 0 0.3em; color: #444; font-weight: 600; }
h2 { font-size: 1.2em; margin: 1.6em 0 0.5em; border-bottom: 1px solid #ddd; padding-bottom: 0.2em; }
h3 { font-size: 1.05em; margin: 1.2em 0 0.4em; }
.first { display: grid; grid-template-columns: minmax(0, 1fr) minmax(0, 1.15fr); gap: 28px; align-items: start; }
@media (max-width: 900px) { .first { grid-template-columns: minmax(0, 1fr); gap: 8px; } main { padding: 6px 10px 30px; } }
.badge { display: inline-block; padding: 0.25em 0.8em; border-radius: 5px; font-weight: 700; color: white; letter-spacing: 0.05em; font-size: 1.05em; }
.badge.pass { background: #2e7d32; } .badge.attention { background: #b26a00; } .badge.fail { background: #c62828; }
.reason { margin: 0.4em 0; color: #333; }
.verdict { font-size: 1.3em; line-height: 1.4; margin: 0.5em 0 0.7em; }
.rule { font-size: 0.85em; color: #555; margin: 0.4em 0; }
table { border-collapse: collapse; margin: 0.4em 0 1em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f3f3f3; } td.name, th.name { text-align: left; }
table.kv th, table.kv td { text-align: left; }
table.figures td, table.figures th { font-size: 1.05em; padding: 0.3em 0.8em; }
tr.calibrated td { font-weight: 700; background: #eef5fb; }
.scroll { overflow-x: auto; max-width: 100%; }
figure { margin: 0.5em 0; } svg { max-width: 100%; height: auto; display: block; }
nav { font-size: 0.9em; margin: 0.6em 0; } nav a { margin-right: 1.2em; }
ol.advice li { margin: 0.4em 0; } code.rule { color: #555; font-size: 0.85em; }
details { margin-top: 2em; border-top: 1px solid #ddd; padding-top: 0.5em; }
summary { font-size: 1.2em; font-weight: 600; cursor: pointer; }
.note { color: #555; }
";

fn opt_um(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.1}"),
        _ => "-".to_string(),
    }
}

/// The first screen: badge, verdict, figures and the validation plot.
fn first_screen(out: &mut String, data: &ReportData, figures: &[Figure]) {
    let a = &data.accuracy;
    out.push_str("<section class=\"first\" id=\"summary\">\n<div>\n");
    if let Some(v) = &data.verdict {
        let _ = writeln!(
            out,
            "<p><span class=\"badge {b}\" id=\"badge\">{B}</span></p>\n<p class=\"reason\">{}</p>\n\
<p class=\"verdict\" id=\"verdict\">{}</p>",
            escape(&v.reason),
            escape(&v.sentence),
            b = escape(&v.badge),
            B = escape(&v.badge.to_uppercase()),
        );
    }
    let _ = writeln!(
        out,
        "<table class=\"figures\" id=\"figures\">\n<tr><th class=\"name\">TCP error on {} validation poses</th><th>RMS (um)</th><th>max (um)</th></tr>\n\
<tr><td class=\"name\">nominal geometry (before)</td><td>{}</td><td>{}</td></tr>\n\
<tr class=\"calibrated\"><td class=\"name\">calibrated (after)</td><td>{}</td><td>{}</td></tr>",
        a.poses,
        opt_um(a.before_rms_um),
        opt_um(a.before_max_um),
        opt_um(a.after_rms_um),
        opt_um(a.after_max_um)
    );
    if let Some((rms, max, n)) = a.without_outliers {
        let _ = writeln!(
            out,
            "<tr><td class=\"name\">calibrated, without {n} outlier(s)</td><td>{rms:.1}</td><td>{max:.1}</td></tr>"
        );
    }
    let _ = writeln!(
        out,
        "<tr><td class=\"name\">predicted (estimate + noise)</td><td>{}</td><td></td></tr>\n\
<tr><td class=\"name\">measurement noise floor{}</td><td>{}</td><td></td></tr>\n</table>",
        opt_um(a.predicted_rms_um),
        if a.noise_source.is_empty() {
            String::new()
        } else {
            format!(" ({})", escape(&a.noise_source))
        },
        opt_um(a.noise_floor_um)
    );
    if let Some(v) = &data.verdict {
        let _ = writeln!(
            out,
            "<p class=\"rule\">Badge rule: {}.</p>",
            escape(&v.rule)
        );
    }
    out.push_str(
        "<nav><a href=\"#workspace\">Workspace</a><a href=\"#trust\">Can I trust it</a>\
<a href=\"#next\">What next</a><a href=\"#appendix\">Appendix</a></nav>\n</div>\n<div>\n",
    );
    if let Some(f) = figures.iter().find(|f| f.stem == "validation") {
        let _ = writeln!(out, "<figure id=\"validation\">\n{}\n</figure>", f.svg);
    }
    out.push_str("</div>\n</section>\n");
}

fn figure(out: &mut String, figures: &[Figure], stem: &str) {
    if let Some(f) = figures.iter().find(|f| f.stem == stem) {
        let _ = write!(
            out,
            "<h3>{}</h3>\n<figure id=\"{}\">\n{}\n</figure>\n",
            escape(f.heading),
            f.stem,
            f.svg
        );
    }
}

fn outlier_table(out: &mut String, rows: &[crate::OutlierRow], what: &str) {
    out.push_str("<div class=\"scroll\"><table class=\"outliers\">\n<tr><th class=\"name\">pose</th><th>error (um)</th><th class=\"name\">test</th><th class=\"name\">what was done</th></tr>\n");
    for r in rows {
        let _ = writeln!(
            out,
            "<tr><td class=\"name\">{}</td><td>{}</td><td class=\"name\">{}</td><td class=\"name\">{}</td></tr>",
            escape(&r.pose),
            opt_um(r.error_um),
            escape(&r.test),
            escape(&r.action)
        );
    }
    let _ = writeln!(out, "</table></div><!-- {what} -->");
}

/// The whole page, with the figures inline: the first screen (verdict, badge, figures, the
/// validation plot), the workspace map, the trust section, the advice, and the appendix in a
/// collapsed `<details>`.
pub fn page(data: &ReportData, figures: &[Figure]) -> String {
    let mut out = String::new();
    let title = escape(&data.title);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{title}</title>\n\
<style>\n{STYLE}</style>\n</head>\n<body>\n<main>\n<h1>{title}</h1>\n"
    );
    first_screen(&mut out, data, figures);

    out.push_str("<h2 id=\"workspace\">Accuracy over the workspace</h2>\n");
    out.push_str(
        "<p>The predicted TCP error of the calibrated machine (from the covariance of the \
estimates; the measurement noise is not included) on three heights of the workspace. Where the \
poses were thin the error is larger.</p>\n",
    );
    if data.workspace.is_some() {
        if let Some(f) = figures.iter().find(|f| f.stem == "workspace") {
            let _ = writeln!(
                out,
                "<div class=\"scroll\"><figure id=\"workspace-map\">\n{}\n</figure></div>",
                f.svg
            );
        }
    } else {
        out.push_str("<p class=\"note\">No workspace map for this calibration.</p>\n");
    }

    let a = &data.accuracy;
    out.push_str("<h2 id=\"trust\">Can I trust it</h2>\n<h3>Measured against predicted</h3>\n");
    out.push_str(
        "<table class=\"trust\">\n<tr><th class=\"name\">validation RMS</th><th>um</th></tr>\n",
    );
    for (label, v) in [
        ("measured (calibrated geometry)", a.after_rms_um),
        ("predicted", a.predicted_rms_um),
        (
            "  of which the estimate's uncertainty",
            a.predicted_estimation_um,
        ),
        ("  of which the measurement noise", a.noise_floor_um),
    ] {
        let _ = writeln!(
            out,
            "<tr><td class=\"name\">{}</td><td>{}</td></tr>",
            escape(label),
            opt_um(v)
        );
    }
    out.push_str("</table>\n<h3>Outliers</h3>\n");
    if data.validation_outliers.is_empty() {
        out.push_str("<p>No validation pose is flagged as a gross error.</p>\n");
    } else {
        let _ = writeln!(
            out,
            "<p>{} validation pose(s) flagged as gross errors; they stay in the headline figures.</p>",
            data.validation_outliers.len()
        );
        outlier_table(&mut out, &data.validation_outliers, "validation");
    }
    if data.identification_outliers.is_empty() {
        out.push_str(
            "<p>The identification lists no outliers among the calibration measurements.</p>\n",
        );
    } else {
        let _ = writeln!(
            out,
            "<p>{} calibration measurement(s) flagged by the identification.</p>",
            data.identification_outliers.len()
        );
        outlier_table(&mut out, &data.identification_outliers, "identification");
    }
    figure(&mut out, figures, "residuals");
    figure(&mut out, figures, "validation-histogram");

    out.push_str("<h2 id=\"next\">What next</h2>\n");
    if data.advice.is_empty() {
        out.push_str("<p>Nothing: no advice rule fires for this calibration.</p>\n");
    } else {
        out.push_str("<ol class=\"advice\">\n");
        for item in &data.advice {
            let _ = writeln!(
                out,
                "<li>{} <code class=\"rule\">[{}]</code></li>",
                escape(&item.text),
                escape(&item.rule)
            );
        }
        out.push_str("</ol>\n");
    }
    for n in &data.notes {
        let _ = writeln!(out, "<p class=\"note\">Note: {}</p>", escape(n));
    }

    out.push_str("<details id=\"appendix\">\n<summary>Appendix: parameters, fixed parameters, correlation, singular values, solver, inputs</summary>\n");
    out.push_str("<h3>Summary of the identification</h3>\n");
    key_values(&mut out, &data.summary);
    let _ = writeln!(
        out,
        "<h3>Parameters ({})</h3>\n<p>Lengths and coordinates in metres, angles in radians; change \
and standard deviation in micrometres (microradians for angles).</p>",
        escape(&data.error_model)
    );
    out.push_str(
        "<div class=\"scroll\"><table class=\"parameters\">\n<tr><th class=\"name\">parameter</th><th>nominal</th>\
<th>estimate</th><th>change (um)</th><th>std (um)</th></tr>\n",
    );
    for p in &data.parameters {
        let _ = writeln!(
            out,
            "<tr><td class=\"name\">{}</td><td>{:.6}</td><td>{:.6}</td><td>{:.3}</td><td>{:.3}</td></tr>",
            escape(&p.name),
            p.nominal,
            p.estimate,
            (p.estimate - p.nominal) * 1e6,
            p.std * 1e6
        );
    }
    out.push_str("</table></div>\n<h3>Fixed parameters</h3>\n");
    if data.fixed.is_empty() {
        out.push_str("<p>None: every parameter of the error model was identified.</p>\n");
    } else {
        let _ = writeln!(
            out,
            "<p>{} parameters cannot be told apart from others with these measurements and stay \
at nominal (the full reasons are in the result file's <code>fixed</code> list).</p>",
            data.fixed.len()
        );
        out.push_str(
            "<div class=\"scroll\"><table class=\"fixed\">\n<tr><th class=\"name\">parameter</th><th class=\"name\">why it is fixed</th></tr>\n",
        );
        for f in &data.fixed {
            let _ = writeln!(
                out,
                "<tr><td class=\"name\">{}</td><td class=\"name\">{}</td></tr>",
                escape(&f.name),
                escape(&f.reason)
            );
        }
        out.push_str("</table></div>\n");
    }
    figure(&mut out, figures, "correlation");
    figure(&mut out, figures, "singular-values");
    figure(&mut out, figures, "convergence");
    out.push_str("<h3>Inputs</h3>\n<p>Everything needed to repeat this run, with the checksums of the files read.</p>\n<div class=\"scroll\">");
    key_values(&mut out, &data.inputs);
    out.push_str("</div>\n</details>\n</main>\n</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FixedRow, ParameterRow};

    fn data() -> ReportData {
        ReportData {
            title: "Calibration <link6>".into(),
            error_model: "link6".into(),
            parameters: vec![ParameterRow {
                name: "link1.length".into(),
                nominal: 1.25,
                estimate: 1.2512,
                std: 2e-6,
            }],
            fixed: vec![FixedRow {
                name: "track1.origin.x".into(),
                reason: "no effect".into(),
            }],
            correlation_names: vec!["link1.length".into()],
            correlation: vec![1.0],
            singular_values: vec![3.0, 0.1],
            condition_number: 30.0,
            residuals_before_um: vec![100.0, 200.0],
            residuals_after_um: vec![1.0, 2.0],
            validation_before_um: vec![150.0, 90.0],
            validation_after_um: vec![3.0, 4.0],
            trace: vec![1.0, 0.5, 0.1],
            summary: vec![("RMS after".into(), "3.2 um".into())],
            inputs: vec![("seed".into(), "7".into())],
            ..ReportData::default()
        }
    }

    #[test]
    fn page_holds_every_section_with_its_numbers() {
        let d = data();
        let figs = figures(&d).unwrap();
        let html = page(&d, &figs);
        assert!(html.contains("<title>Calibration &lt;link6&gt;</title>"));
        // change = (1.2512 - 1.25) m = 1200 um; std 2 um.
        assert!(html.contains("<td>1200.000</td><td>2.000</td>"), "{html}");
        assert!(html.contains("track1.origin.x"));
        assert_eq!(html.matches("<svg").count(), 6);
        for id in [
            "validation",
            "correlation",
            "singular-values",
            "residuals",
            "validation-histogram",
            "convergence",
        ] {
            assert!(html.contains(&format!("<figure id=\"{id}\">")), "{id}");
        }
        assert!(html.contains("<th>seed</th><td>7</td>"));
        // Self-contained: nothing is loaded from elsewhere.
        assert!(!html.contains("<script") && !html.contains("<link") && !html.contains(" src="));
    }
}
