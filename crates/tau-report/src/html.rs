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

/// `svg` with an accessible name: `role="img"`, `aria-label` and a `<title>` first inside,
/// each added where the drawing has none.
pub fn accessible(svg: &str, label: &str) -> String {
    let Some(start) = svg.find("<svg") else {
        return svg.to_string();
    };
    let Some(end) = svg[start..].find('>').map(|k| start + k) else {
        return svg.to_string();
    };
    let open = &svg[start..end];
    let mut tag = open.trim_end_matches('/').to_string();
    if !tag.contains(" role=") {
        tag += " role=\"img\"";
    }
    if !tag.contains(" aria-label=") {
        let _ = write!(tag, " aria-label=\"{}\"", escape(label));
    }
    let rest = &svg[end + 1..];
    let title = if rest.trim_start().starts_with("<title>") {
        String::new()
    } else {
        format!("\n<title>{}</title>", escape(label))
    };
    format!("{}{tag}>{title}{rest}", &svg[..start])
}

/// Draws every figure of the report, each with its accessible name (`accessible`).
pub fn figures(data: &ReportData) -> Result<Vec<Figure>, ReportError> {
    Ok(drawn(data)?
        .into_iter()
        .map(|f| Figure {
            svg: accessible(&f.svg, f.heading),
            ..f
        })
        .collect())
}

fn drawn(data: &ReportData) -> Result<Vec<Figure>, ReportError> {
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
                "residual (µm)",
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

/// Escapes text for HTML and shows its `code spans` (the libraries' messages quote parameter
/// names and flags between backticks) as code; a backtick without its pair stays as written.
pub fn escape_with_code(s: &str) -> String {
    let parts: Vec<&str> = s.split('`').collect();
    let mut out = String::with_capacity(s.len() + 16);
    for (i, part) in parts.iter().enumerate() {
        let paired = i % 2 == 1 && i + 1 < parts.len();
        let unpaired = i % 2 == 1 && !paired;
        if paired {
            out.push_str("<code>");
            out.push_str(&escape(part));
            out.push_str("</code>");
        } else {
            if unpaired {
                out.push('`');
            }
            out.push_str(&escape(part));
        }
    }
    out
}

fn key_values(out: &mut String, rows: &[(String, String)]) {
    out.push_str("<table class=\"kv\">\n");
    for (k, v) in rows {
        let _ = writeln!(
            out,
            "<tr><th>{}</th><td>{}</td></tr>",
            escape(k),
            escape_with_code(v)
        );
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
.badge.pass { background: #2e7d32; } .badge.attention { background: #9a5b00; } .badge.fail { background: #c62828; }
.reason { color: #333; }
.trust { margin: 0.5em 0; }
.fitness { font-size: 1.6em; font-weight: 700; line-height: 1.3; margin: 0.3em 0 0.2em; }
.fitness.meets { color: #1b5e20; } .fitness.does-not-meet { color: #b71c1c; } .fitness.cannot-tell { color: #8f5200; }
.headline { font-size: 1.1em; font-weight: 600; margin: 0.2em 0; }
.detail { margin: 0.2em 0 0.6em; color: #333; }
.deploy, .meta { margin: 0.4em 0; } .meta { font-size: 0.85em; color: #555; }
figcaption { font-size: 0.85em; color: #555; margin: 0.2em 0; }
@media (max-width: 900px) { .scroll > figure > svg { max-width: none; } }
.verdict { font-size: 1.05em; line-height: 1.4; margin: 0.5em 0 0.7em; }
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
        Some(v) if v.is_finite() => crate::policy::um(v),
        _ => "-".to_string(),
    }
}

/// The first screen: is it good enough (against the tolerance), can I trust it (the badge),
/// the figures, what to deploy, where the page comes from, and the validation plot.
fn first_screen(out: &mut String, data: &ReportData, figures: &[Figure]) {
    let a = &data.accuracy;
    out.push_str("<section class=\"first\" id=\"summary\">\n<div>\n");
    if let Some(f) = &data.fitness {
        let _ = writeln!(
            out,
            "<p class=\"fitness {c}\" id=\"fitness\">{}</p>\n<p class=\"headline\" id=\"headline\">{}</p>\n<p class=\"detail\" id=\"fitness-detail\">{}</p>",
            escape(&f.answer),
            escape(&f.figures),
            escape(&f.detail),
            c = escape(&f.class),
        );
    }
    if let Some(v) = &data.verdict {
        let _ = writeln!(
            out,
            "<p class=\"trust\">Can I trust it: <span class=\"badge {b}\" id=\"badge\">{B}</span> \
<span class=\"reason\" id=\"reason\">{}</span></p>\n<p class=\"verdict\" id=\"verdict\">{}</p>",
            escape(&v.reason),
            escape(&v.sentence),
            b = escape(&v.badge),
            B = escape(&v.badge.to_uppercase()),
        );
    }
    let _ = writeln!(
        out,
        "<table class=\"figures\" id=\"figures\">\n<tr><th class=\"name\">TCP error on {} validation poses</th><th>RMS (µm)</th><th>max (µm)</th></tr>\n\
<tr><td class=\"name\">nominal geometry (before)</td><td>{}</td><td>{}</td></tr>",
        a.poses,
        opt_um(a.before_rms_um),
        opt_um(a.before_max_um),
    );
    match a.without_outliers {
        Some((rms, max, n)) => {
            let _ = writeln!(
                out,
                "<tr class=\"calibrated\"><td class=\"name\">calibrated, {n} gross shot(s) left out</td><td>{}</td><td>{}</td></tr>\n\
<tr><td class=\"name\">calibrated, every pose</td><td>{}</td><td>{}</td></tr>",
                opt_um(Some(rms)),
                opt_um(Some(max)),
                opt_um(a.after_rms_um),
                opt_um(a.after_max_um)
            );
        }
        None => {
            let _ = writeln!(
                out,
                "<tr class=\"calibrated\"><td class=\"name\">calibrated (after)</td><td>{}</td><td>{}</td></tr>",
                opt_um(a.after_rms_um),
                opt_um(a.after_max_um)
            );
        }
    }
    let _ = writeln!(
        out,
        "<tr><td class=\"name\">predicted (estimate and noise in quadrature)</td><td>{}</td><td></td></tr>\n\
<tr><td class=\"name\">measurement noise floor{}</td><td>{}</td><td></td></tr>\n</table>",
        opt_um(a.predicted_rms_um),
        if a.noise_source.is_empty() {
            String::new()
        } else {
            format!(" ({})", escape(&a.noise_source))
        },
        opt_um(a.noise_floor_um)
    );
    if data.deploy.is_empty() {
        out.push_str(
            "<p class=\"deploy\" id=\"deploy\">To deploy: no calibrated geometry was written \
with this result; write it with <code>--output-geometry FILE</code> (the input of <code>tau \
compensate --geometry</code>).</p>\n",
        );
    } else {
        out.push_str("<p class=\"deploy\" id=\"deploy\">To deploy: ");
        let items: Vec<String> = data
            .deploy
            .iter()
            .map(|(f, what)| format!("<code>{}</code> ({})", escape(f), escape(what)))
            .collect();
        out.push_str(&items.join(", "));
        if !data.made_by.is_empty() {
            let _ = write!(out, "; made by <code>{}</code>", escape(&data.made_by));
        }
        out.push_str(".</p>\n");
    }
    if !data.metadata.is_empty() {
        let items: Vec<String> = data
            .metadata
            .iter()
            .map(|(k, v)| format!("{}: {}", escape(k), escape(v)))
            .collect();
        let _ = writeln!(
            out,
            "<p class=\"meta\" id=\"metadata\">{}</p>",
            items.join(" · ")
        );
    }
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
        let _ = writeln!(
            out,
            "<div class=\"scroll\"><figure id=\"validation\">\n{}\n<figcaption>{}</figcaption>\n</figure></div>",
            f.svg,
            escape(caption(f.stem))
        );
    }
    out.push_str("</div>\n</section>\n");
}

/// The caption under a figure.
fn caption(stem: &str) -> &'static str {
    match stem {
        "validation" => {
            "The TCP error of each validation pose with the nominal and the calibrated geometry (log axis), with the predicted RMS and the noise floor."
        }
        "workspace" => {
            "The predicted TCP error of the calibrated machine on three heights, in the machine frame, with the calibration (circles) and validation (crosses) poses of each height band."
        }
        "residuals" => {
            "The identification's residual of each calibration measurement before and after."
        }
        "validation-histogram" => {
            "How the validation errors spread, with the nominal and the calibrated geometry."
        }
        "correlation" => {
            "Correlation of the estimated parameters: dark cells are pairs the measurements cannot tell apart well."
        }
        "singular-values" => {
            "Singular values of the column-scaled identification Jacobian; their spread is the condition number."
        }
        "convergence" => "The solver's objective at each evaluation.",
        _ => "",
    }
}

fn figure(out: &mut String, figures: &[Figure], stem: &str) {
    if let Some(f) = figures.iter().find(|f| f.stem == stem) {
        let _ = write!(
            out,
            "<h3>{}</h3>\n<div class=\"scroll\"><figure id=\"{}\">\n{}\n<figcaption>{}</figcaption>\n</figure></div>\n",
            escape(f.heading),
            f.stem,
            f.svg,
            escape(caption(f.stem))
        );
    }
}

fn outlier_table(out: &mut String, rows: &[crate::OutlierRow], what: &str) {
    out.push_str("<div class=\"scroll\"><table class=\"outliers\">\n<tr><th class=\"name\">pose</th><th>error (µm)</th><th class=\"name\">test</th><th class=\"name\">what was done</th></tr>\n");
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
        "<table class=\"trust\">\n<tr><th class=\"name\">validation RMS</th><th>µm</th></tr>\n",
    );
    for (label, v) in [
        (
            "measured (calibrated geometry, gross shots left out)",
            a.without_outliers.map(|w| w.0).or(a.after_rms_um),
        ),
        ("predicted: the two below in quadrature", a.predicted_rms_um),
        ("  the estimate's uncertainty", a.predicted_estimation_um),
        ("  the measurement noise", a.noise_floor_um),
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
            "<p>{} validation pose(s) flagged as gross errors by validate's test; left out of the verdict's figures (the figures with them are beside).</p>",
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
<th>estimate</th><th>change (µm or µrad)</th><th>std (µm or µrad)</th></tr>\n",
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
    #[test]
    fn code_spans_become_code_and_a_lone_backtick_stays() {
        assert_eq!(
            escape_with_code("`frame.z` is poorly determined: <1e-3 & `--prior`"),
            "<code>frame.z</code> is poorly determined: &lt;1e-3 &amp; <code>--prior</code>"
        );
        assert_eq!(escape_with_code("a ` b"), "a ` b");
        assert_eq!(escape_with_code("`a` b `c"), "<code>a</code> b `c");
        assert_eq!(escape_with_code("no code"), "no code");
        assert_eq!(escape_with_code("`<x>`"), "<code>&lt;x&gt;</code>");
    }

    use super::*;

    /// WCAG 2 contrast ratio of two `#rrggbb` / `#rgb` colours.
    fn contrast(a: &str, b: &str) -> f64 {
        let lum = |h: &str| {
            let h = h.trim_start_matches('#');
            let h: String = if h.len() == 3 {
                h.chars().flat_map(|c| [c, c]).collect()
            } else {
                h.to_string()
            };
            let c: Vec<f64> = (0..3)
                .map(|i| u8::from_str_radix(&h[2 * i..2 * i + 2], 16).unwrap() as f64 / 255.0)
                .map(|x| {
                    if x <= 0.04045 {
                        x / 12.92
                    } else {
                        ((x + 0.055) / 1.055).powf(2.4)
                    }
                })
                .collect();
            0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
        };
        let (x, y) = (lum(a), lum(b));
        (x.max(y) + 0.05) / (x.min(y) + 0.05)
    }

    /// Every text colour of the page on white and on the table headers' grey, and white
    /// text on every badge, at least 4.5:1 (WCAG AA); the ratio itself checked on black and
    /// white (21:1) and on the mid grey #777 (4.48:1, just below).
    #[test]
    fn every_colour_of_the_page_has_contrast_4_5() {
        assert!((contrast("#000", "#fff") - 21.0).abs() < 1e-9);
        assert!((contrast("#777777", "#ffffff") - 4.48).abs() < 0.01);
        let mut checked = 0;
        for rule in STYLE.split('}') {
            for decl in rule.split([';', '{']) {
                let decl = decl.trim();
                let Some((prop, value)) = decl.split_once(':') else {
                    continue;
                };
                let value = value.trim();
                if !value.starts_with('#') {
                    continue;
                }
                match prop.trim() {
                    "color" => {
                        for bg in ["#ffffff", "#f3f3f3", "#eef5fb"] {
                            assert!(contrast(value, bg) >= 4.5, "{rule}: {value} on {bg}");
                        }
                        checked += 1;
                    }
                    "background" if rule.contains(".badge") => {
                        assert!(
                            contrast(value, "#ffffff") >= 4.5,
                            "{rule}: white on {value}"
                        );
                        checked += 1;
                    }
                    _ => {}
                }
            }
        }
        assert!(checked >= 8, "{checked}");
        for text in ["#1b7837", "#666666"] {
            assert!(contrast(text, "#ffffff") >= 4.5, "{text}");
        }
    }

    #[test]
    fn every_figure_has_an_accessible_name() {
        let f = figures(&data()).unwrap();
        assert_eq!(f.len(), FIGURE_STEMS.len());
        for fig in &f {
            let open = &fig.svg[..fig.svg.find('>').unwrap()];
            assert!(
                open.contains("role=\"img\"") && open.contains("aria-label=\""),
                "{}",
                fig.stem
            );
            assert!(
                fig.svg[open.len()..]
                    .trim_start_matches('>')
                    .trim_start()
                    .starts_with("<title>"),
                "{}",
                fig.stem
            );
        }
        // Added once, not twice, to a drawing that has them.
        let again = accessible(&f[0].svg, "x");
        assert_eq!(
            again.matches("<title>").count(),
            f[0].svg.matches("<title>").count()
        );
    }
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
        // Nothing to deploy: the page says how to write it.
        assert!(html.contains("no calibrated geometry was written"));
        let mut d = data();
        d.deploy = vec![("g.json".into(), "the calibrated geometry".into())];
        d.made_by = "tau calibrate --measurements m.csv --output-geometry g.json".into();
        let html = page(&d, &figs);
        assert!(html.contains(
            "To deploy: <code>g.json</code> (the calibrated geometry); made by <code>tau \
             calibrate --measurements m.csv --output-geometry g.json</code>."
        ));
    }
}
