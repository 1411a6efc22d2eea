//! The page comparing two calibrations of one machine: the parameters' changes with their
//! significance, and each calibration's accuracy on the other's validation set.

use crate::html::{STYLE, escape};
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// One parameter both calibrations estimate (values in metres or radians).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChangeRow {
    /// Name.
    pub name: String,
    /// Unit: `m` or `rad`.
    pub unit: String,
    /// First calibration's estimate.
    pub a: f64,
    /// Second calibration's estimate.
    pub b: f64,
    /// `b - a`.
    pub change: f64,
    /// Combined standard deviation.
    pub std: f64,
    /// `|change| / std`.
    pub significance: f64,
}

/// One calibrated machine on the other's validation set.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CrossRow {
    /// `a on b's validation set`.
    pub label: String,
    /// RMS, max (micrometres) and poses, if computed.
    pub figures: Option<(f64, f64, usize)>,
    /// The set's own calibration's RMS on it, micrometres.
    pub own_rms_um: Option<f64>,
    /// RMS, max (micrometres) and poses with a frame fitted to the set.
    #[serde(default)]
    pub registered: Option<(f64, f64, usize)>,
    /// Why there are no figures.
    pub note: Option<String>,
}

/// The two tracker frames compared as a rigid motion.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameRow {
    /// Where the displacement is taken, metres.
    pub at_m: [f64; 3],
    /// Displacement there and its std, micrometres.
    pub displacement_um: (f64, Option<f64>),
    /// Angle and its std, microradians.
    pub angle_urad: (f64, Option<f64>),
}

/// Everything the comparison page shows.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CompareData {
    /// Title.
    pub title: String,
    /// The two files, as named.
    pub names: [String; 2],
    /// Their error models.
    pub error_models: [String; 2],
    /// The threshold of significance, standard deviations.
    pub sigmas: f64,
    /// The parameters both estimate.
    pub rows: Vec<ChangeRow>,
    /// The significant ones, most significant first.
    pub significant: Vec<String>,
    /// Parameters only one estimates: name and which.
    pub estimated_in_one: Vec<(String, String)>,
    /// The cross-validations.
    pub cross: Vec<CrossRow>,
    /// The frames compared, when both runs estimated one.
    #[serde(default)]
    pub frame: Option<FrameRow>,
    /// Warnings (different models, different fixed parameters).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The comparison in one line.
    #[serde(default)]
    pub verdict: String,
}

/// A bar per parameter: its significance `|change| / std` (log axis), the threshold as a
/// line; at most [`PLOT_ROWS`] rows, the most significant first.
pub fn significance_plot(d: &CompareData) -> String {
    let rows: Vec<&ChangeRow> = d.rows.iter().take(PLOT_ROWS).collect();
    let n = rows.len().max(1);
    let (left, right, top, row_h) = (190.0, 30.0, 40.0, 16.0);
    let w = 720.0;
    let h = top + row_h * n as f64 + 40.0;
    let label = format!(
        "Significance of each parameter change (|change| / std), {} standard deviations marked",
        d.sigmas
    );
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w:.0} {h:.0}\" width=\"{w:.0}\" height=\"{h:.0}\" \
font-family=\"sans-serif\" font-size=\"12\" role=\"img\" aria-label=\"{}\">\n<title>{}</title>\n\
<rect width=\"{w:.0}\" height=\"{h:.0}\" fill=\"white\"/>\n\
<text x=\"{left}\" y=\"18\" font-weight=\"bold\">|change| / std (log scale)</text>\n",
        escape(&label),
        escape(&label)
    );
    let hi = rows
        .iter()
        .map(|r| r.significance)
        .filter(|v| v.is_finite())
        .fold(d.sigmas * 3.0, f64::max);
    let lo = 0.01f64;
    let px = |v: f64| {
        let v = v.clamp(lo, hi);
        left + (w - left - right) * (v / lo).log10() / (hi / lo).log10()
    };
    for (i, r) in rows.iter().enumerate() {
        let y = top + row_h * i as f64;
        let sig = r.significance > d.sigmas;
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text><rect class=\"bar\" x=\"{left}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{}\"/>",
            left - 6.0,
            y + row_h - 4.0,
            escape(&r.name),
            y + 2.0,
            (px(r.significance) - left).max(0.5),
            row_h - 4.0,
            if sig { "#b2182b" } else { "#2166ac" }
        );
    }
    let x3 = px(d.sigmas);
    let _ = writeln!(
        out,
        "<line x1=\"{x3:.1}\" x2=\"{x3:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"#333\" stroke-dasharray=\"5 3\"/>\
<text x=\"{x3:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{} std</text>",
        top - 4.0,
        top + row_h * n as f64,
        top + row_h * n as f64 + 16.0,
        d.sigmas
    );
    out.push_str("</svg>");
    out
}

/// Rows the significance plot shows at most.
pub const PLOT_ROWS: usize = 40;

/// The comparison page.
pub fn compare_page(d: &CompareData) -> String {
    let mut out = String::new();
    let title = escape(&d.title);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{title}</title>\n\
<style>\n{STYLE}tr.significant td {{ font-weight: 700; background: #fdecea; }}\n</style>\n</head>\n<body>\n<main>\n<h1>{title}</h1>\n"
    );
    let (a, b) = (escape(&d.names[0]), escape(&d.names[1]));
    let _ = writeln!(
        out,
        "<p class=\"verdict\" id=\"verdict\">{} and {} ({} and {}): {}</p>",
        a,
        b,
        escape(&d.error_models[0]),
        escape(&d.error_models[1]),
        escape(&d.verdict)
    );
    for w in &d.warnings {
        let _ = writeln!(out, "<p class=\"warning\">Warning: {}.</p>", escape(w));
    }
    out.push_str("<h2 id=\"cross\">Accuracy on each other's validation set</h2>\n<p>Each calibrated machine on the other's validation shots: with its own tracker frame (right for one tracker set-up), and with a frame fitted to the shots (six parameters taken from them: right when the tracker moved).</p>\n<div class=\"scroll\"><table class=\"cross\">\n<tr><th class=\"name\">calibration on set</th><th>RMS, own frame (µm)</th><th>max, own frame (µm)</th><th>RMS, frame fitted (µm)</th><th>poses</th><th>set's own calibration RMS (µm)</th></tr>\n");
    let v = |x: Option<f64>| x.map_or("-".to_string(), crate::policy::um);
    for c in &d.cross {
        let own = v(c.own_rms_um);
        let reg = v(c.registered.map(|r| r.0));
        match (c.figures, &c.note) {
            (Some((rms, max, n)), _) => {
                let _ = writeln!(
                    out,
                    "<tr><td class=\"name\">{}</td><td>{}</td><td>{}</td><td>{reg}</td><td>{n}</td><td>{own}</td></tr>",
                    escape(&c.label),
                    v(Some(rms)),
                    v(Some(max))
                );
            }
            (None, note) => {
                let _ = writeln!(
                    out,
                    "<tr><td class=\"name\">{}</td><td colspan=\"2\" class=\"name\">not computed: {}</td><td>{reg}</td><td></td><td>{own}</td></tr>",
                    escape(&c.label),
                    escape(note.as_deref().unwrap_or("unknown"))
                );
            }
        }
    }
    out.push_str("</table></div>\n");
    if let Some(f) = &d.frame {
        let std = |s: Option<f64>| s.map_or("-".to_string(), crate::policy::um);
        let _ = writeln!(
            out,
            "<h2 id=\"frames\">The tracker frames</h2>\n<p>The two runs' tracker frames compared as a rigid motion (the machine frame of {a} to that of {b} for one tracker point): its angle, and the displacement it makes at the middle of the workspace (x {:.3}, y {:.3}, z {:.3} m).</p>\n\
<table class=\"frames\" id=\"frame-change\">\n<tr><th class=\"name\">difference</th><th>value</th><th>std</th><th>significance (std)</th></tr>\n\
<tr><td class=\"name\">displacement (µm)</td><td>{}</td><td>{}</td><td>{}</td></tr>\n\
<tr><td class=\"name\">angle (µrad)</td><td>{}</td><td>{}</td><td>{}</td></tr>\n</table>",
            f.at_m[0],
            f.at_m[1],
            f.at_m[2],
            crate::policy::um(f.displacement_um.0),
            std(f.displacement_um.1),
            f.displacement_um
                .1
                .filter(|s| *s > 0.0)
                .map_or("-".to_string(), |s| format!(
                    "{:.1}",
                    f.displacement_um.0 / s
                )),
            crate::policy::um(f.angle_urad.0),
            std(f.angle_urad.1),
            f.angle_urad
                .1
                .filter(|s| *s > 0.0)
                .map_or("-".to_string(), |s| format!("{:.1}", f.angle_urad.0 / s)),
        );
    }
    let _ = writeln!(
        out,
        "<h2 id=\"changes\">Parameter changes</h2>\n<p>change = {b} - {a}; std = sqrt(std_a^2 + std_b^2); \
significance = |change| / std. Rows above {} standard deviations are marked and come first. \
The tracker frame's parameters (corrections of each run's own starting registration) are compared as frames above, not here.</p>",
        d.sigmas
    );
    let _ = writeln!(
        out,
        "<div class=\"scroll\"><figure id=\"significance\">\n{}\n<figcaption>The significance of each change, most significant first; the dashed line is {} standard deviations.</figcaption>\n</figure></div>",
        significance_plot(d),
        d.sigmas
    );
    out.push_str("<div class=\"scroll\"><table class=\"changes\">\n<tr><th class=\"name\">parameter</th><th class=\"name\">unit of a, b</th><th>a</th><th>b</th><th>change (µm or µrad)</th><th>std (µm or µrad)</th><th>significance (std)</th></tr>\n");
    for r in &d.rows {
        let sig = r.significance > d.sigmas;
        let _ = writeln!(
            out,
            "<tr{}><td class=\"name\">{}</td><td class=\"name\">{}</td><td>{:.6}</td><td>{:.6}</td><td>{:.1}</td><td>{:.1}</td><td>{:.1}</td></tr>",
            if sig { " class=\"significant\"" } else { "" },
            escape(&r.name),
            escape(&r.unit),
            r.a,
            r.b,
            r.change * 1e6,
            r.std * 1e6,
            r.significance
        );
    }
    out.push_str("</table></div>\n");
    if !d.estimated_in_one.is_empty() {
        out.push_str("<h3>Estimated in one calibration only</h3>\n<ul>\n");
        for (name, which) in &d.estimated_in_one {
            let _ = writeln!(out, "<li>{} (only {})</li>", escape(name), escape(which));
        }
        out.push_str("</ul>\n");
    }
    out.push_str("</main>\n</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_rows_are_marked_and_named() {
        let d = CompareData {
            title: "Comparison".into(),
            names: ["a.json".into(), "b.json".into()],
            error_models: ["full".into(), "full".into()],
            sigmas: 3.0,
            rows: vec![
                ChangeRow {
                    name: "link1.length".into(),
                    unit: "m".into(),
                    a: 1.25,
                    b: 1.251,
                    change: 1e-3,
                    std: 1e-4,
                    significance: 10.0,
                },
                ChangeRow {
                    name: "link2.length".into(),
                    unit: "m".into(),
                    a: 1.09,
                    b: 1.0901,
                    change: 1e-4,
                    std: 1e-4,
                    significance: 1.0,
                },
            ],
            significant: vec!["link1.length".into()],
            estimated_in_one: vec![],
            cross: vec![CrossRow {
                label: "a on b".into(),
                figures: None,
                own_rms_um: Some(20.0),
                registered: None,
                note: Some("b.json carries no validation measurements".into()),
            }],
            verdict: "1 of 2 parameters changed by more than 3 standard deviations: link1.length."
                .into(),
            ..CompareData::default()
        };
        let html = compare_page(&d);
        assert_eq!(html.matches("class=\"significant\"").count(), 1);
        assert!(html.contains("1 of 2 parameters changed by more than 3 standard deviations"));
        assert!(
            html.contains("<td class=\"name\">m</td><td>1.250000</td><td>1.251000</td><td>1000.0</td><td>100.0</td><td>10.0</td>"),
            "{html}"
        );
        assert!(html.contains("not computed: b.json carries no validation measurements"));
        // The plot: one bar per row, the significant one in the marked colour, and named.
        let svg = significance_plot(&d);
        assert_eq!(svg.matches("class=\"bar\"").count(), 2);
        assert_eq!(svg.matches("#b2182b").count(), 1);
        assert!(svg.contains("<title>") && svg.contains("aria-label"));
    }
}
