//! Assembly of the self-contained HTML page: tables, and the figures as inline SVG.

use crate::{ReportData, ReportError, plots};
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
pub const FIGURE_STEMS: [&str; 5] = [
    "correlation",
    "singular-values",
    "residuals",
    "validation-histogram",
    "convergence",
];

/// Draws every figure of the report.
pub fn figures(data: &ReportData) -> Result<Vec<Figure>, ReportError> {
    Ok(vec![
        Figure {
            stem: FIGURE_STEMS[0],
            heading: "Correlation matrix",
            svg: plots::heatmap(&data.correlation_names, &data.correlation)?,
        },
        Figure {
            stem: FIGURE_STEMS[1],
            heading: "Singular values of the identification Jacobian",
            svg: plots::singular_values(&data.singular_values, data.condition_number)?,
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

/// The whole page, with the figures inline.
pub fn page(data: &ReportData, figures: &[Figure]) -> String {
    let mut out = String::new();
    let title = escape(&data.title);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n\
<style>\nbody {{ font-family: sans-serif; max-width: 960px; margin: 2em auto; color: #222; }}\n\
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; }}\n\
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }}\n\
th {{ background: #f3f3f3; }} td.name, th.name {{ text-align: left; }}\n\
table.kv th {{ text-align: left; }} table.kv td {{ text-align: left; }}\n\
figure {{ margin: 1em 0; }} svg {{ max-width: 100%; height: auto; }}\n</style>\n</head>\n<body>\n\
<h1>{title}</h1>\n"
    );
    out.push_str("<h2>Summary</h2>\n");
    key_values(&mut out, &data.summary);

    let _ = writeln!(
        out,
        "<h2>Parameters ({})</h2>\n<p>Lengths and coordinates in metres, angles in radians; change \
and standard deviation in micrometres (microradians for angles).</p>",
        escape(&data.error_model)
    );
    out.push_str(
        "<table class=\"parameters\">\n<tr><th class=\"name\">parameter</th><th>nominal</th>\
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
    out.push_str("</table>\n");
    out.push_str("<h2>Fixed parameters</h2>\n");
    if data.fixed.is_empty() {
        out.push_str("<p>None: every parameter of the error model was identified.</p>\n");
    } else {
        let _ = writeln!(
            out,
            "<p>{} parameters cannot be told apart from the data and stay at nominal.</p>",
            data.fixed.len()
        );
        out.push_str(
            "<table class=\"fixed\">\n<tr><th class=\"name\">parameter</th><th class=\"name\">reason</th></tr>\n",
        );
        for f in &data.fixed {
            let _ = writeln!(
                out,
                "<tr><td class=\"name\">{}</td><td class=\"name\">{}</td></tr>",
                escape(&f.name),
                escape(&f.reason)
            );
        }
        out.push_str("</table>\n");
    }
    for fig in figures {
        let _ = write!(
            out,
            "<h2>{}</h2>\n<figure id=\"{}\">\n{}\n</figure>\n",
            escape(fig.heading),
            fig.stem,
            fig.svg
        );
    }
    out.push_str("<h2>Inputs</h2>\n<p>Everything needed to repeat this run.</p>\n");
    key_values(&mut out, &data.inputs);
    out.push_str("</body>\n</html>\n");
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
        assert_eq!(html.matches("<svg").count(), 5);
        for id in [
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
