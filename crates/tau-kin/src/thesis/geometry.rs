//! The thesis geometry (the appendix `setup`): its file format, validation and the auxiliary
//! triangle `L4`, `L5` of Eq. 3.21-3.22.

use crate::KinError;
use serde::{Deserialize, Serialize};

/// The thesis geometry compiled into the crate (`geometries/thesis.json`, the appendix `setup`).
pub const THESIS_GEOMETRY_JSON: &str = include_str!("../../geometries/thesis.json");

/// The parameters of the appendix `setup`, metres.
///
/// Carts move along x; a cart pin (`Ab`, `Bb`, `Db`) is given at cart position 0, so the pin of
/// cart i sits at `(q_i, b_y, b_z)`. Platform pins (`Ap`, `Bp`, `Dp`) are offsets from the TCP
/// at beta = 0. `L2_2`, `L3_2`, `L3_3` are carried but not used by the 3-DOF model
/// (docs/thesis-findings.md, item 12).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisGeometry {
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// Always `"m"`.
    #[serde(default = "metres")]
    pub units: String,
    /// Length of link 1 (arm 1).
    #[serde(rename = "L1")]
    pub l1: f64,
    /// Length of link 2 (arm 2, the link the model uses).
    #[serde(rename = "L2_1")]
    pub l2_1: f64,
    /// Length of link 3 (arm 2, unused by the 3-DOF model).
    #[serde(rename = "L2_2")]
    pub l2_2: f64,
    /// Length of link 4 (arm 3, the link the model uses).
    #[serde(rename = "L3_1")]
    pub l3_1: f64,
    /// Length of link 5 (arm 3, unused by the 3-DOF model).
    #[serde(rename = "L3_2")]
    pub l3_2: f64,
    /// Length of link 6 (arm 3, unused by the 3-DOF model).
    #[serde(rename = "L3_3")]
    pub l3_3: f64,
    /// Pin A on the cart of arm 1 (x is the cart offset, 0 in the thesis).
    #[serde(rename = "Ab")]
    pub ab: [f64; 3],
    /// Pin B on the cart of arm 2.
    #[serde(rename = "Bb")]
    pub bb: [f64; 3],
    /// Pin D on the cart of arm 3.
    #[serde(rename = "Db")]
    pub db: [f64; 3],
    /// Pin A on the platform, offset from the TCP.
    #[serde(rename = "Ap")]
    pub ap: [f64; 3],
    /// Pin B on the platform, offset from the TCP.
    #[serde(rename = "Bp")]
    pub bp: [f64; 3],
    /// Pin D on the platform, offset from the TCP.
    #[serde(rename = "Dp")]
    pub dp: [f64; 3],
    /// z of pin E on the platform (the second joint of the arm-3 triangle, Eq. 3.21).
    #[serde(rename = "Ep_z")]
    pub ep_z: f64,
}

fn metres() -> String {
    "m".to_string()
}

impl ThesisGeometry {
    /// The appendix `setup`.
    pub fn thesis() -> ThesisGeometry {
        // The compiled-in file is tested to parse; a failure here is a build defect.
        ThesisGeometry::from_json_str(THESIS_GEOMETRY_JSON)
            .expect("the compiled-in thesis geometry is valid")
    }

    /// Parses and validates a geometry file's text.
    pub fn from_json_str(text: &str) -> Result<ThesisGeometry, KinError> {
        crate::json_keys::unique_keys(text)?;
        let g: ThesisGeometry =
            serde_json::from_str(text).map_err(|e| KinError::InvalidGeometry {
                field: json_error_field(&e),
                reason: e.to_string(),
            })?;
        g.validate()?;
        Ok(g)
    }

    /// The geometry as pretty JSON, in the file format.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("a geometry always serialises")
    }

    /// The three lengths the model uses: `[L1, L2_1, L3_1]`.
    pub fn model_lengths(&self) -> [f64; 3] {
        [self.l1, self.l2_1, self.l3_1]
    }

    /// Checks units, finiteness, positive lengths and a real `L5`.
    pub fn validate(&self) -> Result<(), KinError> {
        if self.units != "m" {
            return Err(invalid(
                "units",
                format!("must be \"m\", found {:?}", self.units),
            ));
        }
        let lengths = [
            ("L1", self.l1),
            ("L2_1", self.l2_1),
            ("L2_2", self.l2_2),
            ("L3_1", self.l3_1),
            ("L3_2", self.l3_2),
            ("L3_3", self.l3_3),
        ];
        for (name, v) in lengths {
            if !(v > 0.0 && v <= crate::MAX_GEOMETRY_M) {
                return Err(invalid(
                    name,
                    format!(
                        "must be a positive length of at most {} m, found {}",
                        crate::MAX_GEOMETRY_M,
                        crate::error::shown(v)
                    ),
                ));
            }
        }
        let pins = [
            ("Ab", self.ab),
            ("Bb", self.bb),
            ("Db", self.db),
            ("Ap", self.ap),
            ("Bp", self.bp),
            ("Dp", self.dp),
        ];
        for (name, p) in pins {
            for (k, v) in p.iter().enumerate() {
                if v.is_nan() || v.abs() > crate::MAX_GEOMETRY_M {
                    return Err(invalid(
                        &format!("{name}[{k}]"),
                        format!(
                            "must be finite and within {} m, found {}",
                            crate::MAX_GEOMETRY_M,
                            crate::error::shown(*v)
                        ),
                    ));
                }
            }
        }
        if !self.ep_z.is_finite() {
            return Err(invalid("Ep_z", format!("is not finite: {}", self.ep_z)));
        }
        let (l4, l5sq) = aux_triangle(self.dp[2], self.ep_z);
        if l5sq.is_nan() || l5sq < 0.0 || !l4.is_finite() {
            return Err(invalid(
                "Ep_z",
                format!(
                    "with Dp.z = {} gives L5^2 = {l5sq:.6} < 0 (Eq. 3.22 has no real solution)",
                    self.dp[2]
                ),
            ));
        }
        Ok(())
    }
}

fn invalid(field: &str, reason: String) -> KinError {
    KinError::InvalidGeometry {
        field: field.to_string(),
        reason,
    }
}

/// The field named in a serde_json error message (`missing field `L1``), or `(file)`.
fn json_error_field(e: &serde_json::Error) -> String {
    let msg = e.to_string();
    for marker in ["missing field `", "unknown field `", "duplicate field `"] {
        if let Some(start) = msg.find(marker) {
            let rest = &msg[start + marker.len()..];
            if let Some(end) = rest.find('`') {
                return rest[..end].to_string();
            }
        }
    }
    "(file)".to_string()
}

/// `L4` and `L5^2` of Eq. 3.21-3.22. `cos 120° = -1/2` exactly, as MATLAB's `cosd(120)`.
pub(super) fn aux_triangle(dp_z: f64, ep_z: f64) -> (f64, f64) {
    let l4 = 0.5 * (dp_z * dp_z + ep_z * ep_z + dp_z * ep_z).sqrt();
    (l4, dp_z * dp_z - l4 * l4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_errors_name_the_field() {
        let bad = THESIS_GEOMETRY_JSON.replace("\"L2_1\": 1.09", "\"L2_1\": -1.09");
        let e = ThesisGeometry::from_json_str(&bad).unwrap_err();
        assert!(e.to_string().contains("L2_1"), "{e}");
        assert!(e.to_string().contains("-1.09"), "{e}");
        let unknown = THESIS_GEOMETRY_JSON.replace("\"L1\"", "\"L9\": 1, \"L1\"");
        let e = ThesisGeometry::from_json_str(&unknown).unwrap_err();
        assert!(
            matches!(e, KinError::InvalidGeometry { ref field, .. } if field == "L9"),
            "{e}"
        );
        let missing = THESIS_GEOMETRY_JSON.replace("\"Ep_z\": -0.065", "\"name2\": 0");
        let missing = missing.replace(",\n  \"name2\": 0", "");
        let e = ThesisGeometry::from_json_str(&missing).unwrap_err();
        assert!(e.to_string().contains("Ep_z"), "{e}");
    }

    #[test]
    fn geometry_round_trips_through_json() {
        let g = ThesisGeometry::thesis();
        assert_eq!(
            ThesisGeometry::from_json_str(&g.to_json_string()).unwrap(),
            g
        );
    }
}
