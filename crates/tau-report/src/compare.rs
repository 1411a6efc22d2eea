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
    /// Why there are no figures.
    pub note: Option<String>,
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
}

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
        "<p class=\"verdict\" id=\"verdict\">{}</p>",
        if d.significant.is_empty() {
            format!(
                "No parameter changed by more than {} standard deviations between {a} ({}) and {b} ({}).",
                d.sigmas,
                escape(&d.error_models[0]),
                escape(&d.error_models[1])
            )
        } else {
            format!(
                "{} of {} parameters changed by more than {} standard deviations between {a} and {b}: {}.",
                d.significant.len(),
                d.rows.len(),
                d.sigmas,
                escape(&d.significant.join(", "))
            )
        }
    );
    out.push_str("<h2 id=\"cross\">Accuracy on each other's validation set</h2>\n<table class=\"cross\">\n<tr><th class=\"name\">calibration on set</th><th>RMS (um)</th><th>max (um)</th><th>poses</th><th>set's own calibration RMS (um)</th></tr>\n");
    for c in &d.cross {
        let own = c.own_rms_um.map_or("-".to_string(), |v| format!("{v:.1}"));
        match (c.figures, &c.note) {
            (Some((rms, max, n)), _) => {
                let _ = writeln!(
                    out,
                    "<tr><td class=\"name\">{}</td><td>{rms:.1}</td><td>{max:.1}</td><td>{n}</td><td>{own}</td></tr>",
                    escape(&c.label)
                );
            }
            (None, note) => {
                let _ = writeln!(
                    out,
                    "<tr><td class=\"name\">{}</td><td colspan=\"3\" class=\"name\">not computed: {}</td><td>{own}</td></tr>",
                    escape(&c.label),
                    escape(note.as_deref().unwrap_or("unknown"))
                );
            }
        }
    }
    out.push_str("</table>\n");
    let _ = writeln!(
        out,
        "<h2 id=\"changes\">Parameter changes</h2>\n<p>change = {b} - {a}; std = sqrt(std_a^2 + std_b^2); \
significance = |change| / std. Rows above {} standard deviations are marked. Micrometres (microradians for angles).</p>",
        d.sigmas
    );
    out.push_str("<div class=\"scroll\"><table class=\"changes\">\n<tr><th class=\"name\">parameter</th><th>a</th><th>b</th><th>change (um)</th><th>std (um)</th><th>significance (sigma)</th></tr>\n");
    for r in &d.rows {
        let sig = r.significance > d.sigmas;
        let _ = writeln!(
            out,
            "<tr{}><td class=\"name\">{}</td><td>{:.6}</td><td>{:.6}</td><td>{:.1}</td><td>{:.1}</td><td>{:.1}</td></tr>",
            if sig { " class=\"significant\"" } else { "" },
            escape(&r.name),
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
                note: Some("b.json carries no validation measurements".into()),
            }],
        };
        let html = compare_page(&d);
        assert_eq!(html.matches("class=\"significant\"").count(), 1);
        assert!(html.contains("1 of 2 parameters changed by more than 3 standard deviations"));
        assert!(
            html.contains("<td>1000.0</td><td>100.0</td><td>10.0</td>"),
            "{html}"
        );
        assert!(html.contains("not computed: b.json carries no validation measurements"));
    }
}
