//! The measurement frame: the rigid transform from a laser tracker's frame to the machine's,
//! its closed-form registration, and its file (`frame.json`).
//!
//! # Convention
//!
//! ```text
//! p_machine = R p_tracker + t          metres; R a rotation (R^T R = I, det R = +1)
//! p_tracker = R^T (p_machine - t)
//! ```
//!
//! # Registration (Kabsch / Umeyama without scale)
//!
//! Given tracker points `p_i`, machine points `m_i` and weights `w_i > 0`, the `(R, t)` that
//! minimises `sum_i w_i |R p_i + t - m_i|^2` is, with the weighted centroids `p_c`, `m_c` and
//! `H = sum_i w_i (p_i - p_c)(m_i - m_c)^T = U S V^T` (SVD),
//!
//! ```text
//! R = V diag(1, 1, d) U^T,   d = sign det(V U^T)   (d = -1 would be a reflection)
//! t = m_c - R p_c
//! ```
//!
//! (Umeyama 1991, "Least-squares estimation of transformation parameters between two point
//! patterns", eq. 39-42 with the scale fixed at 1.) Fewer than 3 points, or points on one line
//! (the second singular value of `H` at most `1e-12` times the first), leave the rotation about
//! that line undetermined: an error.
//!
//! # Small corrections
//!
//! The identification moves a frame by six parameters `(x, y, z, rx, ry, rz)` (metres,
//! radians) around a start rotation `R0`:
//!
//! ```text
//! R = Rz(rz) Ry(ry) Rx(rx) R0,   t = (x, y, z)
//! ```
//!
//! so the angles are rotations about the machine's axes, small whatever the tracker's heading,
//! and the parameterisation has no gimbal lock near the estimate. A frame file's covariance is
//! of these six parameters at the file's own rotation (`R0` = the file's `rotation`).

use crate::measurement::Measurement;
use crate::table::input_name;
use nalgebra::{Matrix3, Rotation3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tau_kin::{KinError, Machine};
use tau_kin::{Mat3, Vec3};

/// Largest `|R^T R - I|` (largest entry) a frame file's rotation may have.
pub const ORTHONORMAL_TOL: f64 = 1e-9;

/// Why a frame cannot be read or registered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FrameError {
    /// The file cannot be read or is not JSON.
    #[error("{file}: {reason}")]
    File {
        /// The file.
        file: String,
        /// Why.
        reason: String,
    },
    /// A field of a frame file is missing or unusable.
    #[error("{file}: field `{field}`: {reason}")]
    Field {
        /// The file.
        file: String,
        /// The field, a JSON path (`rotation[1][2]`, 0-based).
        field: String,
        /// What is wrong, with the value.
        reason: String,
    },
    /// The machine has no forward kinematics solution for a measurement's readings.
    #[error("{label}: no forward kinematics solution for the registration: {source}")]
    Measurement {
        /// The measurement (`measurement 3 (id P7)`).
        label: String,
        /// Why.
        source: KinError,
    },
    /// The points do not determine a rigid transform.
    #[error("cannot register the tracker frame onto the machine's: {reason}")]
    Degenerate {
        /// Why.
        reason: String,
    },
}

/// A rigid transform from a tracker's frame to the machine's: `machine = R tracker + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The rotation `R`.
    pub rotation: Mat3,
    /// The translation `t`, metres.
    pub translation: Vec3,
}

impl Default for Frame {
    fn default() -> Self {
        Frame::identity()
    }
}

/// `Rx(a)`, `Ry(a)`, `Rz(a)` and their derivatives with respect to `a`.
fn axis_rotation(axis: usize, a: f64) -> (Mat3, Mat3) {
    let (s, c) = a.sin_cos();
    match axis {
        0 => (
            Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            Matrix3::new(0.0, 0.0, 0.0, 0.0, -s, -c, 0.0, c, -s),
        ),
        1 => (
            Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            Matrix3::new(-s, 0.0, c, 0.0, 0.0, 0.0, -c, 0.0, -s),
        ),
        _ => (
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            Matrix3::new(-s, -c, 0.0, c, -s, 0.0, 0.0, 0.0, 0.0),
        ),
    }
}

impl Frame {
    /// The identity: tracker and machine frames coincide.
    pub fn identity() -> Frame {
        Frame {
            rotation: Mat3::identity(),
            translation: Vec3::zeros(),
        }
    }

    /// The frame `R = Rz(yaw) Ry(pitch) Rx(roll)`, `t = translation` (radians, metres).
    pub fn from_rpy(roll: f64, pitch: f64, yaw: f64, translation: Vec3) -> Frame {
        Frame {
            rotation: Rotation3::from_euler_angles(roll, pitch, yaw).into_inner(),
            translation,
        }
    }

    /// The tracker point `p` in the machine frame: `R p + t`.
    pub fn to_machine(&self, p: &Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }

    /// The machine point `p` in the tracker frame: `R^T (p - t)`.
    pub fn to_tracker(&self, p: &Vec3) -> Vec3 {
        self.rotation.transpose() * (p - self.translation)
    }

    /// The inverse transform (machine to tracker).
    pub fn inverse(&self) -> Frame {
        let rt = self.rotation.transpose();
        Frame {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// `self` after `inner`: the transform `p -> self(inner(p))`.
    pub fn compose(&self, inner: &Frame) -> Frame {
        Frame {
            rotation: self.rotation * inner.rotation,
            translation: self.rotation * inner.translation + self.translation,
        }
    }

    /// Roll, pitch and yaw of `R = Rz(yaw) Ry(pitch) Rx(roll)`, radians.
    pub fn rpy(&self) -> [f64; 3] {
        let (r, p, y) = Rotation3::from_matrix_unchecked(self.rotation).euler_angles();
        [r, p, y]
    }

    /// The frame moved by the small corrections `c = (x, y, z, rx, ry, rz)` (see the module
    /// docs): `R = Rz(rz) Ry(ry) Rx(rx) R0` with `R0` this frame's rotation, `t = (x, y, z)`.
    pub fn corrected(&self, c: &[f64; 6]) -> Frame {
        let (rx, _) = axis_rotation(0, c[3]);
        let (ry, _) = axis_rotation(1, c[4]);
        let (rz, _) = axis_rotation(2, c[5]);
        Frame {
            rotation: rz * ry * rx * self.rotation,
            translation: Vec3::new(c[0], c[1], c[2]),
        }
    }

    /// `d(R p + t)/d(x, y, z, rx, ry, rz)` of [`Frame::corrected`] at corrections `c`, for the
    /// tracker point `p` (3 x 6: metres per metre, metres per radian).
    pub fn corrected_jacobian(&self, c: &[f64; 6], p: &Vec3) -> nalgebra::Matrix3x6<f64> {
        let (rx, drx) = axis_rotation(0, c[3]);
        let (ry, dry) = axis_rotation(1, c[4]);
        let (rz, drz) = axis_rotation(2, c[5]);
        let a = self.rotation * p;
        let mut j = nalgebra::Matrix3x6::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&Mat3::identity());
        j.set_column(3, &(rz * ry * drx * a));
        j.set_column(4, &(rz * dry * rx * a));
        j.set_column(5, &(drz * ry * rx * a));
        j
    }
}

/// The rigid transform that maps `tracker` points onto `machine` points in the weighted
/// least-squares sense (see the module docs). `weights` empty means all 1.
pub fn register(tracker: &[Vec3], machine: &[Vec3], weights: &[f64]) -> Result<Frame, FrameError> {
    let degenerate = |reason: String| FrameError::Degenerate { reason };
    if tracker.len() != machine.len() || (!weights.is_empty() && weights.len() != tracker.len()) {
        return Err(degenerate(format!(
            "{} tracker points, {} machine points and {} weights do not match",
            tracker.len(),
            machine.len(),
            weights.len()
        )));
    }
    if tracker.len() < 3 {
        return Err(degenerate(format!(
            "{} points; at least 3 not on one line are needed",
            tracker.len()
        )));
    }
    let w = |i: usize| if weights.is_empty() { 1.0 } else { weights[i] };
    let wsum: f64 = (0..tracker.len()).map(w).sum();
    if !(wsum.is_finite() && wsum > 0.0) {
        return Err(degenerate(format!(
            "the weights sum to {wsum}, not a positive number"
        )));
    }
    let pc = (0..tracker.len()).map(|i| tracker[i] * w(i)).sum::<Vec3>() / wsum;
    let mc = (0..machine.len()).map(|i| machine[i] * w(i)).sum::<Vec3>() / wsum;
    let mut h = Mat3::zeros();
    for i in 0..tracker.len() {
        h += w(i) * (tracker[i] - pc) * (machine[i] - mc).transpose();
    }
    if !h.iter().all(|v| v.is_finite()) {
        return Err(degenerate("a point is not finite".to_string()));
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return Err(degenerate(
            "the SVD of the cross-covariance failed".to_string(),
        ));
    };
    let mut s: Vec<f64> = svd.singular_values.iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    if s[0] <= 0.0 || s[1] <= 1e-12 * s[0] {
        return Err(degenerate(format!(
            "the {} points lie on one line (singular values {:.3e}, {:.3e}, {:.3e} m^2)",
            tracker.len(),
            s[0],
            s[1],
            s[2]
        )));
    }
    let v = vt.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let rotation = v * Mat3::from_diagonal(&Vec3::new(1.0, 1.0, d)) * u.transpose();
    Ok(Frame {
        rotation,
        translation: mc - rotation * pc,
    })
}

/// The contents of a frame file (see `docs/formats.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameFile {
    /// Always `machine = rotation * tracker + translation_m`.
    #[serde(default)]
    pub convention: String,
    /// The rotation `R`, rows.
    pub rotation: [[f64; 3]; 3],
    /// The translation `t`, metres.
    pub translation_m: [f64; 3],
    /// Roll, pitch and yaw of `R = Rz(yaw) Ry(pitch) Rx(roll)`, degrees; informational (not read
    /// back: the rotation is).
    #[serde(default)]
    pub rpy_deg: Option<[f64; 3]>,
    /// Covariance of `(x, y, z, rx, ry, rz)` (m, rad; see [`Frame::corrected`] at `rotation`),
    /// if known.
    #[serde(default)]
    pub covariance: Option<[[f64; 6]; 6]>,
    /// Standard deviations of `(x, y, z, rx, ry, rz)` (m, rad), the covariance's diagonal's
    /// square roots; informational.
    #[serde(default)]
    pub std: Option<[f64; 6]>,
    /// The test of the estimated frame against the identity that decided whether it was held
    /// there (`--frame auto`, [`IdentityTest`]); informational (not read back), left out when
    /// no test was made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identity_test: Option<IdentityTest>,
}

/// The test of an estimated measurement frame against the identity (`--frame auto`).
///
/// With `d` the free frame parameters' distance from the identity frame (in the parameters of
/// [`Frame::corrected`]) and `C` their covariance, the Wald statistic is `W = d^T C^-1 d` on
/// `k` degrees of freedom (`k` the free frame parameters). In the linearised model, fixing
/// the frame at the identity leaves a bias whose squared size in the calibration's whitened
/// residuals is the non-centrality `lambda` of `W`, while estimating it adds `k` (the variance
/// of `k` more parameters); `W - k` estimates `lambda` without bias, so the identity predicts
/// better when `W < 2 k` (Mallows' Cp, and Akaike's criterion for nested Gaussian models). The
/// frame is then held at the identity: the calibration is the one of `--frame machine`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdentityTest {
    /// `W = d^T C^-1 d`.
    pub statistic: f64,
    /// `k`, the free frame parameters.
    pub degrees_of_freedom: usize,
    /// `2 k`: the frame is held at the identity when `W` is below it.
    pub threshold: f64,
    /// Whether the frame was held at the identity.
    pub held: bool,
}

impl IdentityTest {
    /// The test of the frame parameters `d` (distance from the identity) with covariance `c`;
    /// `None` when `c` is not positive definite (the frame is then estimated).
    pub fn new(d: &[f64], c: &nalgebra::DMatrix<f64>) -> Option<IdentityTest> {
        let k = d.len();
        if k == 0 || c.shape() != (k, k) {
            return None;
        }
        let chol = c.clone().cholesky()?;
        let d = nalgebra::DVector::from_column_slice(d);
        let statistic = d.dot(&chol.solve(&d));
        let threshold = 2.0 * k as f64;
        statistic.is_finite().then_some(IdentityTest {
            statistic,
            degrees_of_freedom: k,
            threshold,
            held: statistic < threshold,
        })
    }

    /// One line for a summary.
    pub fn describe(&self) -> String {
        if self.held {
            format!(
                "the estimated frame is within noise of the identity (Wald {:.2} on {} degrees of \
                 freedom, below {:.0}): held at the identity, as --frame machine",
                self.statistic, self.degrees_of_freedom, self.threshold
            )
        } else {
            format!(
                "the estimated frame differs from the identity (Wald {:.3e} on {} degrees of \
                 freedom, at least {:.0}): estimated",
                self.statistic, self.degrees_of_freedom, self.threshold
            )
        }
    }
}

/// The text of [`FrameFile::convention`].
pub const FRAME_CONVENTION: &str = "machine = rotation * tracker + translation_m";

impl FrameFile {
    /// The file of `frame` with the covariance `cov` of its six corrections, if known.
    pub fn new(frame: &Frame, cov: Option<[[f64; 6]; 6]>) -> FrameFile {
        let r = frame.rotation;
        FrameFile {
            convention: FRAME_CONVENTION.to_string(),
            rotation: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
            translation_m: [
                frame.translation.x,
                frame.translation.y,
                frame.translation.z,
            ],
            rpy_deg: Some(frame.rpy().map(f64::to_degrees)),
            covariance: cov,
            std: cov.map(|c| std::array::from_fn(|i| c[i][i].max(0.0).sqrt())),
            identity_test: None,
        }
    }

    /// One line for a summary: the translation, the angles and, when known, the test
    /// against the identity.
    pub fn describe(&self) -> String {
        let t = self.translation_m;
        let rpy = self.frame().rpy().map(f64::to_degrees);
        let mut s = format!(
            "machine = R tracker + t: t = ({:.6}, {:.6}, {:.6}) m, roll {:.6} pitch {:.6} yaw \
             {:.6} deg",
            t[0], t[1], t[2], rpy[0], rpy[1], rpy[2]
        );
        if let Some(test) = &self.identity_test {
            s += "; ";
            s += &test.describe();
        }
        s
    }

    /// The frame.
    pub fn frame(&self) -> Frame {
        Frame {
            rotation: Mat3::from_fn(|i, j| self.rotation[i][j]),
            translation: Vec3::from(self.translation_m),
        }
    }

    /// Pretty-printed JSON with a final newline.
    pub fn to_json_string(&self) -> String {
        // Plain numbers and arrays: serialisation cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }

    /// Parses and checks a frame file's text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<FrameFile, FrameError> {
        let field = |field: String, reason: String| FrameError::Field {
            file: file.to_string(),
            field,
            reason,
        };
        tau_kin::json_keys::unique_keys(text).map_err(|e| FrameError::File {
            file: format!("{file}:{}", e.line),
            reason: format!("`{}` is given twice; a key is given once", e.path),
        })?;
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| FrameError::File {
                file: format!("{file}:{}", e.line()),
                reason: format!("not JSON: {e}"),
            })?;
        let Some(obj) = value.as_object() else {
            return Err(FrameError::File {
                file: file.to_string(),
                reason: "a frame file is a JSON object with `rotation` and `translation_m`"
                    .to_string(),
            });
        };
        const KNOWN: [&str; 7] = [
            "convention",
            "rotation",
            "translation_m",
            "rpy_deg",
            "covariance",
            "std",
            "identity_test",
        ];
        if let Some(k) = obj.keys().find(|k| !KNOWN.contains(&k.as_str())) {
            return Err(field(
                k.clone(),
                format!("unknown field; expected {}", KNOWN.join(", ")),
            ));
        }
        let numbers =
            |name: &str, v: &serde_json::Value, n: usize| -> Result<Vec<f64>, FrameError> {
                let Some(a) = v.as_array() else {
                    return Err(field(
                        name.to_string(),
                        format!("must be an array of {n} numbers, got {v}"),
                    ));
                };
                if a.len() != n {
                    return Err(field(
                        name.to_string(),
                        format!("must have {n} numbers, got {}", a.len()),
                    ));
                }
                a.iter()
                    .enumerate()
                    .map(|(i, x)| match x.as_f64() {
                        Some(f) if f.is_finite() => Ok(f),
                        _ => Err(field(
                            format!("{name}[{i}]"),
                            format!("must be a finite number, got {x}"),
                        )),
                    })
                    .collect()
            };
        let matrix = |name: &str, n: usize| -> Result<Option<Vec<Vec<f64>>>, FrameError> {
            let Some(v) = obj.get(name) else {
                return Ok(None);
            };
            if v.is_null() {
                return Ok(None);
            }
            let Some(rows) = v.as_array() else {
                return Err(field(
                    name.to_string(),
                    format!("must be {n} rows of {n} numbers, got {v}"),
                ));
            };
            if rows.len() != n {
                return Err(field(
                    name.to_string(),
                    format!("must have {n} rows, got {}", rows.len()),
                ));
            }
            rows.iter()
                .enumerate()
                .map(|(i, r)| numbers(&format!("{name}[{i}]"), r, n))
                .collect::<Result<Vec<_>, _>>()
                .map(Some)
        };
        let Some(rot) = matrix("rotation", 3)? else {
            return Err(field("rotation".to_string(), "is missing".to_string()));
        };
        let Some(t) = obj.get("translation_m") else {
            return Err(field("translation_m".to_string(), "is missing".to_string()));
        };
        let t = numbers("translation_m", t, 3)?;
        let r = Mat3::from_fn(|i, j| rot[i][j]);
        let off = (r.transpose() * r - Mat3::identity()).amax();
        if off > ORTHONORMAL_TOL {
            return Err(field(
                "rotation".to_string(),
                format!(
                    "is not orthonormal: largest entry of R^T R - I is {off:.3e} (at most \
                     {ORTHONORMAL_TOL:e})"
                ),
            ));
        }
        let det = r.determinant();
        if det < 0.0 {
            return Err(field(
                "rotation".to_string(),
                format!("is a reflection (determinant {det:.6}), not a rotation"),
            ));
        }
        let cov = matrix("covariance", 6)?;
        if let Some(c) = &cov {
            for i in 0..6 {
                if c[i][i] < 0.0 {
                    return Err(field(
                        format!("covariance[{i}][{i}]"),
                        format!("is a variance and must not be negative, got {}", c[i][i]),
                    ));
                }
            }
        }
        if let Some(v) = obj.get("rpy_deg").filter(|v| !v.is_null()) {
            numbers("rpy_deg", v, 3)?;
        }
        if let Some(v) = obj.get("std").filter(|v| !v.is_null()) {
            numbers("std", v, 6)?;
        }
        if let Some(v) = obj.get("convention")
            && v.as_str() != Some(FRAME_CONVENTION)
        {
            return Err(field(
                "convention".to_string(),
                format!("must be {FRAME_CONVENTION:?}, got {v}"),
            ));
        }
        Ok(FrameFile {
            convention: FRAME_CONVENTION.to_string(),
            rotation: std::array::from_fn(|i| std::array::from_fn(|j| rot[i][j])),
            translation_m: [t[0], t[1], t[2]],
            rpy_deg: None,
            covariance: cov.map(|c| std::array::from_fn(|i| std::array::from_fn(|j| c[i][j]))),
            std: None,
            identity_test: None,
        })
    }
}

/// Reads and checks a frame file (see [`FrameFile::parse`]); `-` reads standard input.
pub fn read_frame(path: &Path) -> Result<FrameFile, FrameError> {
    let file = input_name(path);
    let text = crate::table::read_input_text(path).map_err(|e| FrameError::File {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    FrameFile::parse(&file, &text)
}

impl Frame {
    /// The measurements with their TCPs mapped from the tracker frame into the machine frame.
    pub fn map_measurements(&self, ms: &[Measurement]) -> Vec<Measurement> {
        ms.iter()
            .map(|m| Measurement {
                tcp: self.to_machine(&m.tcp),
                ..m.clone()
            })
            .collect()
    }
}

/// The TCP of each measurement's encoder readings under `kin`: the forward kinematics of
/// `readings - offset` in the measurement's configuration, the solution nearest `near[i]` (or
/// the machine's default start, [`Machine::default_fk_start`], without `near`).
pub fn machine_points(
    kin: &Machine,
    ms: &[Measurement],
    near: Option<&[Vec3]>,
) -> Result<Vec<Vec3>, FrameError> {
    let start = kin.default_fk_start();
    ms.par_iter()
        .enumerate()
        .map(|(i, m)| {
            let q = kin.positions_from_readings(&m.q);
            let guess = near.map_or(start, |n| n[i]);
            kin.fk(&q, m.config, &guess)
                .map_err(|source| FrameError::Measurement {
                    label: m.label(i),
                    source,
                })
        })
        .collect()
}

/// The start frame of a calibration: the registration of the measured TCPs (tracker frame)
/// onto the forward kinematics of their encoder readings under `kin` (the nominal machine),
/// weighted by the measurements' weights. The forward kinematics starts at the machine's
/// default start, then once more at the registered TCPs, so that each pose gets the
/// solution of its configuration nearest where it was measured.
pub fn register_measurements(kin: &Machine, ms: &[Measurement]) -> Result<Frame, FrameError> {
    let tracker: Vec<Vec3> = ms.iter().map(|m| m.tcp).collect();
    let weights: Vec<f64> = ms.iter().map(|m| m.weight).collect();
    let first = register(&tracker, &machine_points(kin, ms, None)?, &weights)?;
    let near: Vec<Vec3> = tracker.iter().map(|p| first.to_machine(p)).collect();
    register(&tracker, &machine_points(kin, ms, Some(&near))?, &weights)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_random::Stream;

    #[test]
    fn identity_test_is_the_wald_statistic_against_twice_its_degrees_of_freedom() {
        // Closed forms: diagonal C, W = sum d_i^2 / c_ii; C = [[2, 1], [1, 2]],
        // C^-1 = [[2, -1], [-1, 2]] / 3, so d = (1, 1) gives W = 2 / 3.
        let diag = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 4.0]));
        let t = IdentityTest::new(&[1.0, 2.0], &diag).unwrap();
        assert!((t.statistic - 2.0).abs() < 1e-12, "{t:?}");
        assert_eq!((t.degrees_of_freedom, t.threshold, t.held), (2, 4.0, true));
        let t = IdentityTest::new(&[2.0, 0.0], &diag).unwrap();
        assert_eq!((t.statistic, t.held), (4.0, false), "held only below 2k");
        let c = nalgebra::DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        let t = IdentityTest::new(&[1.0, 1.0], &c).unwrap();
        assert!((t.statistic - 2.0 / 3.0).abs() < 1e-12, "{t:?}");
        // Not positive definite, no parameters, wrong shape: no test.
        let singular = nalgebra::DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        assert!(IdentityTest::new(&[1.0, 1.0], &singular).is_none());
        assert!(IdentityTest::new(&[], &nalgebra::DMatrix::zeros(0, 0)).is_none());
        assert!(IdentityTest::new(&[1.0], &diag).is_none());
    }

    fn random_frame(u: &mut Stream) -> Frame {
        let tau = std::f64::consts::TAU;
        Frame::from_rpy(
            u.uniform_in(-3.1, 3.1),
            u.uniform_in(-1.5, 1.5),
            u.uniform_in(0.0, tau),
            Vec3::new(
                u.uniform_in(-20.0, 20.0),
                u.uniform_in(-20.0, 20.0),
                u.uniform_in(-20.0, 20.0),
            ),
        )
    }

    fn points(u: &mut Stream, n: usize) -> Vec<Vec3> {
        (0..n)
            .map(|_| {
                Vec3::new(
                    u.uniform_in(-1.0, 1.0),
                    u.uniform_in(-1.0, 1.0),
                    u.uniform_in(-1.0, 1.0),
                )
            })
            .collect()
    }

    #[test]
    fn registration_recovers_random_rigid_transforms_in_any_point_order() {
        let mut u = Stream::chacha8(1);
        for case in 0..200 {
            let f = random_frame(&mut u);
            let tracker = points(&mut u, 3 + case % 20);
            let machine: Vec<Vec3> = tracker.iter().map(|p| f.to_machine(p)).collect();
            let g = register(&tracker, &machine, &[]).unwrap();
            assert!((g.rotation - f.rotation).amax() < 1e-10, "case {case}");
            assert!((g.translation - f.translation).amax() < 1e-9, "case {case}");
            assert!((g.rotation.determinant() - 1.0).abs() < 1e-12);
            // Reversed order, same answer.
            let (mut t2, mut m2) = (tracker.clone(), machine.clone());
            t2.reverse();
            m2.reverse();
            let h = register(&t2, &m2, &[]).unwrap();
            assert!((h.rotation - g.rotation).amax() < 1e-12);
        }
    }

    #[test]
    fn with_noise_the_registration_is_the_least_squares_minimum() {
        let mut u = Stream::chacha8(2);
        let f = random_frame(&mut u);
        let tracker = points(&mut u, 30);
        let machine: Vec<Vec3> = tracker
            .iter()
            .map(|p| {
                f.to_machine(p)
                    + Vec3::new(
                        u.uniform_in(-1e-3, 1e-3),
                        u.uniform_in(-1e-3, 1e-3),
                        u.uniform_in(-1e-3, 1e-3),
                    )
            })
            .collect();
        let g = register(&tracker, &machine, &[]).unwrap();
        let cost = |h: &Frame| -> f64 {
            tracker
                .iter()
                .zip(&machine)
                .map(|(p, m)| (h.to_machine(p) - m).norm_squared())
                .sum()
        };
        let c0 = cost(&g);
        let t = g.translation;
        let c = [t.x, t.y, t.z, 0.0, 0.0, 0.0];
        for k in 0..6 {
            for s in [-1e-5, 1e-5] {
                let mut d = c;
                d[k] += s;
                assert!(cost(&g.corrected(&d)) > c0, "direction {k} step {s}");
            }
        }
    }

    #[test]
    fn degenerate_points_are_refused() {
        let line: Vec<Vec3> = (0..5)
            .map(|i| Vec3::new(i as f64, 2.0 * i as f64, 0.5))
            .collect();
        let e = register(&line, &line, &[]).unwrap_err().to_string();
        assert!(e.contains("on one line"), "{e}");
        let two = [Vec3::zeros(), Vec3::x()];
        assert!(
            register(&two, &two, &[])
                .unwrap_err()
                .to_string()
                .contains("2 points")
        );
    }

    #[test]
    fn inverse_and_compose_round_trip() {
        let mut u = Stream::chacha8(3);
        let (f, g) = (random_frame(&mut u), random_frame(&mut u));
        let p = Vec3::new(0.3, -1.2, 2.0);
        assert!((f.to_tracker(&f.to_machine(&p)) - p).amax() < 1e-12);
        assert!((f.inverse().to_machine(&p) - f.to_tracker(&p)).amax() < 1e-12);
        assert!((f.compose(&g).to_machine(&p) - f.to_machine(&g.to_machine(&p))).amax() < 1e-12);
        let [r, pi, y] = f.rpy();
        assert!((Frame::from_rpy(r, pi, y, f.translation).rotation - f.rotation).amax() < 1e-12);
    }

    #[test]
    fn frame_files_round_trip_and_bad_ones_name_the_field() {
        let f = Frame::from_rpy(0.01, -0.02, 1.7, Vec3::new(3.0, -2.0, 0.5));
        let text = FrameFile::new(&f, None).to_json_string();
        let back = FrameFile::parse("f.json", &text).unwrap().frame();
        assert_eq!(back, f);
        let bad = [
            (
                r#"{"translation_m":[0,0,0]}"#,
                "field `rotation`: is missing",
            ),
            (
                r#"{"rotation":[[1,0,0],[0,1,0]],"translation_m":[0,0,0]}"#,
                "field `rotation`: must have 3 rows",
            ),
            (
                r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"translation_m":[0,0]}"#,
                "field `translation_m`: must have 3 numbers",
            ),
            (
                r#"{"rotation":[[1,0,0],[0,1,0],[0,0,"x"]],"translation_m":[0,0,0]}"#,
                "field `rotation[2][2]`: must be a finite number",
            ),
            (
                r#"{"rotation":[[1,0,0],[0,1.1,0],[0,0,1]],"translation_m":[0,0,0]}"#,
                "field `rotation`: is not orthonormal",
            ),
            (
                r#"{"rotation":[[1,0,0],[0,1,0],[0,0,-1]],"translation_m":[0,0,0]}"#,
                "field `rotation`: is a reflection",
            ),
            (
                r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"translation_m":[0,0,0],"scale":1}"#,
                "field `scale`: unknown field",
            ),
        ];
        for (text, want) in bad {
            let e = FrameFile::parse("f.json", text).unwrap_err().to_string();
            assert!(e.starts_with("f.json: ") && e.contains(want), "{e}");
        }
    }
}
