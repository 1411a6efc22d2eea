//! Geometry files with the covariance of a calibration: the geometry as tau-kin reads and
//! writes it (either format), plus an optional top-level field `covariance`
//! ([`ParameterCovariance`]) that `tau calibrate --output-geometry` writes. The kinematics
//! ignore it; `tau validate` predicts the TCP error from it. A file without it reads exactly
//! as tau-kin reads it.

use crate::covariance::{CovarianceError, ParameterCovariance};
use serde_json::Value;
use std::borrow::Cow;
use tau_kin::{AngleReading, KinError, Machine};

/// The field that carries the covariance.
pub const COVARIANCE_FIELD: &str = "covariance";

/// Why a geometry file cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryFileError {
    /// The geometry itself (tau-kin's error, naming the field).
    #[error(transparent)]
    Geometry(#[from] KinError),
    /// The covariance field.
    #[error(transparent)]
    Covariance(#[from] CovarianceError),
}

/// A geometry and, if the file has one, the covariance of the calibration that made it.
#[derive(Clone, Debug)]
pub struct GeometryFile {
    /// The machine.
    pub machine: Machine,
    /// The covariance of the estimated parameters, if the file carries one.
    pub covariance: Option<ParameterCovariance>,
}

/// The geometry's text without its covariance field, and that field's value if present. A
/// file that is not JSON, or has no such field, is returned as it is (tau-kin names its
/// errors).
fn split(text: &str) -> (Cow<'_, str>, Option<Value>) {
    let Ok(Value::Object(mut map)) = serde_json::from_str::<Value>(text) else {
        return (Cow::Borrowed(text), None);
    };
    let Some(cov) = map.remove(COVARIANCE_FIELD) else {
        return (Cow::Borrowed(text), None);
    };
    // The workspace's serde_json reads numbers exactly (`float_roundtrip`) and writes the
    // shortest text that reads back to the same f64, so the geometry's numbers do not change.
    let rest = serde_json::to_string_pretty(&Value::Object(map)).unwrap_or_default();
    (Cow::Owned(rest), Some(cov))
}

/// The geometry's text without the covariance field, for readers of the geometry alone.
pub fn geometry_text(text: &str) -> Cow<'_, str> {
    split(text).0
}

/// Parses a geometry file (see the module docs): the machine as [`Machine::from_json_str`]
/// reads it (with `angles` for a thesis geometry), and the checked covariance if present.
pub fn parse_geometry(text: &str, angles: AngleReading) -> Result<GeometryFile, GeometryFileError> {
    // Before the split, which reads the text as a map and would keep the last of a key.
    tau_kin::json_keys::unique_keys(text).map_err(KinError::from)?;
    let (rest, cov) = split(text);
    let machine = Machine::from_json_str(&rest, angles)?;
    let covariance = match cov {
        None => None,
        Some(v) => {
            let mut c: ParameterCovariance =
                serde_json::from_value(v).map_err(|e| CovarianceError {
                    field: COVARIANCE_FIELD.to_string(),
                    reason: format!("is not a parameter covariance: {e}"),
                })?;
            c.check(COVARIANCE_FIELD)?;
            if c.error_model.family() != machine.family() {
                return Err(CovarianceError {
                    field: format!("{COVARIANCE_FIELD}.error_model"),
                    reason: format!(
                        "`{}` needs the {} kinematics, but the geometry is a {} geometry",
                        c.error_model,
                        c.error_model.family(),
                        machine.family()
                    ),
                }
                .into());
            }
            // A file written before a parameter was renamed reads under the current names
            // (checked again: an old name and its new one must not both be there).
            if c.rename_old_parameters(&machine) {
                c.check(COVARIANCE_FIELD)?;
            }
            Some(c)
        }
    };
    Ok(GeometryFile {
        machine,
        covariance,
    })
}

/// The geometry file of `machine` with `covariance` (if given) as its last field: the
/// geometry's own text ([`Machine::to_json_string`]) unchanged before it.
pub fn geometry_json(machine: &Machine, covariance: Option<&ParameterCovariance>) -> String {
    let text = machine.to_json_string();
    let Some(c) = covariance else {
        return text;
    };
    let body = text.trim_end();
    let Some(head) = body.strip_suffix('}') else {
        return text;
    };
    let cov = serde_json::to_string_pretty(c)
        .unwrap_or_default()
        .replace('\n', "\n  ");
    format!(
        "{},\n  \"{COVARIANCE_FIELD}\": {cov}\n}}\n",
        head.trim_end()
    )
}
