//! The ASCII point export of metrology software (Spatial Analyzer's "Export ASCII" and the
//! like), read as it is written.
//!
//! ```text
//! // SA Version: 2023.1
//! // Frame: A::World
//! // Units: Millimeters
//! CAL::Session1::P001  1400.012  200.004  1099.987  0.012  10:00:01  first shot
//! CAL::Session1::P002, 1500.503, -99.996, 1200.011, 0.015
//! ```
//!
//! - No header: every line that is not blank and not a comment (`//` or `#`) is a point:
//!   its name, then `x y z`, separated by spaces, tabs or commas (a line with a comma is split
//!   at commas, else at blanks, and a name may then hold spaces: the name is everything before
//!   the first three numbers in a row).
//! - The name is `Collection::Group::Target`; the point's id is its last part (the target).
//! - The comment lines may name the version, the frame and the units (`Units: mm`,
//!   `Units: Millimeters`; see [`crate::Dialect`] for the unit words).
//! - After `x y z`, a number is the point's uncertainty (one standard deviation, in the file's
//!   unit); further fields (time stamp, comment) are passed over. Uncertainties become weights
//!   ([`uncertainty_weights`]).
//!
//! A file is taken for this form ([`looks_like_point_list`]) when its first line that is not
//! blank or a comment is a point line: a name and three numbers, which no CSV header is.

use crate::dialect::{Comment, FileUnit, comment_unit, comment_value, strip_comments};
use crate::table::DataError;

/// One line of a point export, numbers as written (the file's unit).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PointLine {
    /// The full name, `Collection::Group::Target`.
    pub name: String,
    /// The id: the name's last `::` part.
    pub id: String,
    /// `x y z` as written.
    pub xyz: [f64; 3],
    /// The uncertainty as written, if given.
    pub sigma: Option<f64>,
    /// Fields after `x y z` (and the uncertainty) that are passed over.
    pub extra: usize,
    /// The line.
    pub line: u64,
}

/// A point export: its points, the unit it states, and what its comments say.
#[derive(Clone, Debug)]
pub(crate) struct PointExport {
    pub points: Vec<PointLine>,
    pub unit: Option<FileUnit>,
    pub version: Option<String>,
    pub frame: Option<String>,
}

fn number(s: &str) -> Option<f64> {
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The fields of a point line: split at commas where it has one, else at blanks.
fn fields(line: &str) -> Vec<&str> {
    if line.contains(',') {
        line.split(',').map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    }
}

/// Where the first three numbers in a row start, after at least one field of name.
fn numbers_at(f: &[&str]) -> Option<usize> {
    (1..f.len().saturating_sub(2)).find(|&k| f[k..k + 3].iter().all(|s| number(s).is_some()))
}

/// Whether `bytes` read as a point export: its first line that is not blank or a comment is
/// a name and three numbers.
pub fn looks_like_point_list(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    let first = text
        .lines()
        .map(|l| l.trim_start_matches('\u{feff}').trim())
        .find(|l| !l.is_empty() && crate::dialect::comment_text(l).is_none());
    first.is_some_and(|l| numbers_at(&fields(l)).is_some())
}

/// Parses a point export's bytes (`file` names it in messages).
pub(crate) fn parse_point_export(file: &str, bytes: &[u8]) -> Result<PointExport, DataError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let (bytes, comments) = strip_comments(bytes);
    let text = std::str::from_utf8(&bytes).map_err(|e| DataError::Io {
        file: file.to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
    })?;
    let mut points = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k as u64 + 1;
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        let f = fields(l);
        let field_error = |column: &str, value: &str, reason: &str| DataError::Field {
            file: file.to_string(),
            line,
            column: column.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        };
        let Some(at) = numbers_at(&f) else {
            // Name where the first number should be: say which of x, y, z is not a number.
            let at = if l.contains(',') { 1 } else { f.len().min(1) };
            for (c, column) in ["x", "y", "z"].iter().enumerate() {
                match f.get(at + c) {
                    None => {
                        return Err(DataError::Line {
                            file: file.to_string(),
                            line,
                            message: format!(
                                "{} fields, but a point line is `Name x y z [uncertainty] [...]`",
                                f.len()
                            ),
                        });
                    }
                    Some(v) if number(v).is_none() => {
                        return Err(field_error(column, v, "is not a finite number"));
                    }
                    Some(_) => {}
                }
            }
            return Err(DataError::Line {
                file: file.to_string(),
                line,
                message: "is not a point line `Name x y z [uncertainty] [...]`".to_string(),
            });
        };
        let name = if l.contains(',') {
            if at != 1 {
                return Err(field_error("x", f[1], "is not a finite number"));
            }
            f[0].to_string()
        } else {
            f[..at].join(" ")
        };
        let id = name.rsplit("::").next().unwrap_or("").trim().to_string();
        if id.is_empty() {
            return Err(field_error(
                "name",
                &name,
                "has no point id: its last `::` part is empty",
            ));
        }
        let xyz = [0, 1, 2].map(|c| number(f[at + c]).unwrap_or(f64::NAN));
        let rest = &f[at + 3..];
        let sigma = match rest.first().map(|s| (s, number(s))) {
            Some((_, Some(s))) if s >= 0.0 => Some(s),
            Some((s, Some(_))) => {
                return Err(field_error(
                    "uncertainty",
                    s,
                    "is negative: an uncertainty is a standard deviation",
                ));
            }
            _ => None,
        };
        let extra = rest.len() - usize::from(sigma.is_some());
        points.push(PointLine {
            name,
            id,
            xyz,
            sigma,
            extra,
            line,
        });
    }
    let said = |key: &str| -> Option<String> {
        comments
            .iter()
            .find_map(|c: &Comment| comment_value(c, key))
            .map(str::to_string)
    };
    Ok(PointExport {
        unit: comment_unit(file, &comments)?,
        version: said("version").or_else(|| {
            comments
                .iter()
                .find(|c| c.text.to_ascii_lowercase().contains("version"))
                .map(|c| c.text.clone())
        }),
        frame: said("frame").or_else(|| said("coordinate")),
        points,
    })
}

/// The weights of points of uncertainties `sigma` (one per point, all given): `w_i =
/// (1 / s_i^2) / mean_j(1 / s_j^2)`, the inverse variances scaled to a mean of 1, so that a
/// point of the harmonic-mean variance weighs 1 and the weights sum to the count, as unit
/// weights do (the `weight` column multiplies a pose's squared residuals). Equal uncertainties
/// give weights of exactly 1: the file calibrates as one without them. `None` where every
/// uncertainty is 0 (not computed by the software); the index of a zero among positive ones
/// otherwise.
pub fn uncertainty_weights(sigma: &[f64]) -> Result<Option<Vec<f64>>, usize> {
    if sigma.iter().all(|&s| s == 0.0) {
        return Ok(None);
    }
    if let Some(i) = sigma.iter().position(|&s| s <= 0.0) {
        return Err(i);
    }
    if sigma.iter().all(|&s| s == sigma[0]) {
        return Ok(Some(vec![1.0; sigma.len()]));
    }
    let inv: Vec<f64> = sigma.iter().map(|s| 1.0 / (s * s)).collect();
    let mean = inv.iter().sum::<f64>() / inv.len() as f64;
    Ok(Some(inv.iter().map(|v| v / mean).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::LengthUnit;

    const EXPORT: &str = "// SA Version: 2023.1\r\n\
                          // Frame: A::World\n\
                          // Units: Millimeters\n\
                          \n\
                          CAL::Session 1::P001  1400.012  200.004  1099.987  0.012  10:00:01  first\n\
                          CAL::S::P002, 1500.5, -99.996, 1200.011, 0.015\n\
                          P003\t1.5e3\t0\t-1\n";

    #[test]
    fn points_names_units_and_uncertainties_are_read() {
        assert!(looks_like_point_list(EXPORT.as_bytes()));
        let e = parse_point_export("T.txt", EXPORT.as_bytes()).unwrap();
        assert_eq!(e.unit.as_ref().unwrap().unit, LengthUnit::Millimetre);
        assert_eq!(e.frame.as_deref(), Some("A::World"));
        assert_eq!(e.version.as_deref(), Some("2023.1"));
        let ids: Vec<&str> = e.points.iter().map(|p| p.id.as_str()).collect();
        assert_eq!(ids, ["P001", "P002", "P003"]);
        assert_eq!(e.points[0].name, "CAL::Session 1::P001");
        assert_eq!(e.points[0].xyz, [1400.012, 200.004, 1099.987]);
        assert_eq!(e.points[0].sigma, Some(0.012));
        assert_eq!(e.points[0].extra, 2);
        assert_eq!(e.points[1].xyz, [1500.5, -99.996, 1200.011]);
        assert_eq!((e.points[1].sigma, e.points[1].extra), (Some(0.015), 0));
        assert_eq!(
            (e.points[2].xyz, e.points[2].sigma),
            ([1500.0, 0.0, -1.0], None)
        );
        let lines: Vec<u64> = e.points.iter().map(|p| p.line).collect();
        assert_eq!(lines, [5, 6, 7]);
    }

    #[test]
    fn a_csv_header_is_no_point_list() {
        for text in ["id,x,y,z\nP1,1,2,3\n", "// c\nPoint Name\tX\tY\tZ\n", ""] {
            assert!(!looks_like_point_list(text.as_bytes()), "{text:?}");
        }
        assert!(looks_like_point_list(b"# units: m\n\nP1 1 2 3\n"));
    }

    #[test]
    fn bad_lines_name_line_field_and_value() {
        let cases = [
            (
                "P1 1 2 3\nP2 1 two 3\n",
                "T.txt:2: column `y`: \"two\" is not a finite number",
            ),
            (
                "P1 1 2 3\nP2 1 2\n",
                "T.txt:2: 3 fields, but a point line is `Name x y z [uncertainty] [...]`",
            ),
            (
                "A::B:: 1 2 3\n",
                "T.txt:1: column `name`: \"A::B::\" has no point id: its last `::` part is empty",
            ),
            (
                "P1 1 2 3 -0.1\n",
                "T.txt:1: column `uncertainty`: \"-0.1\" is negative: an uncertainty is a standard deviation",
            ),
            (
                "P1,1,2,3\nP 2,x,2,3,4\n",
                "T.txt:2: column `x`: \"x\" is not a finite number",
            ),
            (
                "// units: ft\nP1 1 2 3\n",
                "T.txt:1: `// units: ft`: unit of length \"ft\" is not one tau reads (m or mm); export the file in millimetres or metres",
            ),
        ];
        for (text, msg) in cases {
            let e = parse_point_export("T.txt", text.as_bytes()).unwrap_err();
            assert_eq!(e.to_string(), msg, "{text:?}");
        }
    }

    #[test]
    fn weights_are_inverse_variances_of_mean_one() {
        // By hand: sigma 1 and 2 give inverse variances 1 and 1/4, mean 5/8: weights 8/5, 2/5.
        let w = uncertainty_weights(&[1.0, 2.0]).unwrap().unwrap();
        assert_eq!(w, [1.6, 0.4]);
        assert_eq!(uncertainty_weights(&[0.3; 4]).unwrap().unwrap(), [1.0; 4]);
        assert_eq!(uncertainty_weights(&[0.0, 0.0]).unwrap(), None);
        assert_eq!(uncertainty_weights(&[0.1, 0.0, 0.2]).unwrap_err(), 1);
        // The weights sum to the count and their ratios are the variance ratios.
        let s = [0.01, 0.012, 0.02, 0.05, 0.011];
        let w = uncertainty_weights(&s).unwrap().unwrap();
        assert!((w.iter().sum::<f64>() - 5.0).abs() < 1e-12);
        for i in 0..5 {
            let r = w[i] / w[0];
            assert!((r - (s[0] / s[i]).powi(2)).abs() < 1e-12, "{i}");
        }
    }
}
