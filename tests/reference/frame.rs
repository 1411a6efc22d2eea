//! The tracker-to-machine frame, its JSON file, and the best rigid fit of two point sets.
//!
//! A frame maps tracker coordinates to machine coordinates, `machine = R tracker + t`
//! (docs/formats.md, "Frame"), metres. The file holds `rotation` (3 rows) and `translation_m`;
//! `rpy_deg` is written for reading (`R = Rz(yaw) Ry(pitch) Rx(roll)`), and every other key
//! (`covariance`, `std`, `identity_test`, ...) is ignored when read.
//!
//! The rigid fit is Horn's closed form with unit quaternions (B. K. P. Horn, "Closed-form
//! solution of absolute orientation using unit quaternions", J. Opt. Soc. Am. A 4 (1987)
//! 629-642): with centred points `a'_i`, `b'_i` and `S = sum a'_i b'_i^T`, the rotation that
//! minimises `sum |R a_i + t - b_i|^2` is the quaternion of the largest eigenvalue of Horn's
//! symmetric 4 x 4 matrix `N(S)`, and `t = mean(b) - R mean(a)`. It is not the SVD
//! (Kabsch/Umeyama) solution tau uses, so the two agree only if both are right.

use super::{M3, V3};
use nalgebra::{Matrix4, SymmetricEigen};
use serde_json::{Value, json};

/// A rigid transform `machine = rotation * tracker + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Proper rotation.
    pub rotation: M3,
    /// Translation, metres.
    pub translation: V3,
}

impl Frame {
    /// The identity: tracker and machine coordinates are the same.
    pub fn identity() -> Frame {
        Frame {
            rotation: M3::identity(),
            translation: V3::zeros(),
        }
    }

    /// Machine coordinates of a tracker point: `R p + t`.
    pub fn to_machine(&self, tracker: &V3) -> V3 {
        self.rotation * tracker + self.translation
    }

    /// Tracker coordinates of a machine point: `R^T (p - t)`.
    pub fn to_tracker(&self, machine: &V3) -> V3 {
        self.rotation.transpose() * (machine - self.translation)
    }

    /// The transform that maps machine to tracker coordinates.
    pub fn inverse(&self) -> Frame {
        let rt = self.rotation.transpose();
        Frame {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// `self` after `first`: `p -> self(first(p))`.
    pub fn after(&self, first: &Frame) -> Frame {
        Frame {
            rotation: self.rotation * first.rotation,
            translation: self.rotation * first.translation + self.translation,
        }
    }

    /// Roll, pitch, yaw in degrees of `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn rpy_deg(&self) -> [f64; 3] {
        let r = &self.rotation;
        let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
        let roll = r[(2, 1)].atan2(r[(2, 2)]);
        let yaw = r[(1, 0)].atan2(r[(0, 0)]);
        [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()]
    }

    /// The frame file (tau's format): `convention`, `rotation`, `translation_m`, `rpy_deg`.
    pub fn to_json(&self) -> String {
        let rows: Vec<Value> = (0..3)
            .map(|i| {
                json!([
                    self.rotation[(i, 0)],
                    self.rotation[(i, 1)],
                    self.rotation[(i, 2)]
                ])
            })
            .collect();
        let doc = json!({
            "convention": "machine = rotation * tracker + translation_m",
            "rotation": rows,
            "translation_m": [self.translation.x, self.translation.y, self.translation.z],
            "rpy_deg": self.rpy_deg(),
        });
        let mut s = serde_json::to_string_pretty(&doc).expect("frame serialises");
        s.push('\n');
        s
    }

    /// Reads a frame file: `rotation` (orthonormal to 1e-9, determinant +1) and
    /// `translation_m`; other keys are ignored.
    pub fn from_json(text: &str) -> Result<Frame, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
        let num = |x: &Value, path: String| {
            x.as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{path}: expected a finite number, got {x}"))
        };
        let rows = v
            .get("rotation")
            .and_then(Value::as_array)
            .filter(|r| r.len() == 3)
            .ok_or("rotation: expected 3 rows")?;
        let mut rotation = M3::zeros();
        for (i, row) in rows.iter().enumerate() {
            let row = row
                .as_array()
                .filter(|r| r.len() == 3)
                .ok_or_else(|| format!("rotation[{i}]: expected 3 numbers"))?;
            for (k, x) in row.iter().enumerate() {
                rotation[(i, k)] = num(x, format!("rotation[{i}][{k}]"))?;
            }
        }
        let t = v
            .get("translation_m")
            .and_then(Value::as_array)
            .filter(|t| t.len() == 3)
            .ok_or("translation_m: expected 3 numbers")?;
        let mut translation = V3::zeros();
        for k in 0..3 {
            translation[k] = num(&t[k], format!("translation_m[{k}]"))?;
        }
        let off = (rotation.transpose() * rotation - M3::identity())
            .abs()
            .max();
        if off > 1e-9 || rotation.determinant() <= 0.0 {
            return Err(format!(
                "rotation: not a proper rotation (|R^T R - I| = {off:e}, det {})",
                rotation.determinant()
            ));
        }
        Ok(Frame {
            rotation,
            translation,
        })
    }
}

/// The rotation of a unit quaternion `(w, x, y, z)`.
pub fn quaternion_rotation(q: [f64; 4]) -> M3 {
    let [w, x, y, z] = q;
    M3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// The rigid motion `T` that minimises `sum_i |T(from_i) - to_i|^2` (Horn's quaternion
/// method); at least three points not on one line. Panics on lists of different lengths.
pub fn fit_rigid(from: &[V3], to: &[V3]) -> Frame {
    assert_eq!(
        from.len(),
        to.len(),
        "fit_rigid: point lists differ in length"
    );
    assert!(!from.is_empty(), "fit_rigid: no points");
    let n = from.len() as f64;
    let ca = from.iter().sum::<V3>() / n;
    let cb = to.iter().sum::<V3>() / n;
    let mut s = M3::zeros();
    for (a, b) in from.iter().zip(to) {
        s += (a - ca) * (b - cb).transpose();
    }
    let (sxx, sxy, sxz) = (s[(0, 0)], s[(0, 1)], s[(0, 2)]);
    let (syx, syy, syz) = (s[(1, 0)], s[(1, 1)], s[(1, 2)]);
    let (szx, szy, szz) = (s[(2, 0)], s[(2, 1)], s[(2, 2)]);
    #[rustfmt::skip]
    let horn = Matrix4::new(
        sxx + syy + szz, syz - szy,        szx - sxz,        sxy - syx,
        syz - szy,       sxx - syy - szz,  sxy + syx,        szx + sxz,
        szx - sxz,       sxy + syx,        -sxx + syy - szz, syz + szy,
        sxy - syx,       szx + sxz,        syz + szy,        -sxx - syy + szz,
    );
    let eig = SymmetricEigen::new(horn);
    let k = eig.eigenvalues.imax();
    let v = eig.eigenvectors.column(k);
    let norm = v.norm();
    let rotation = quaternion_rotation([v[0] / norm, v[1] / norm, v[2] / norm, v[3] / norm]);
    Frame {
        rotation,
        translation: cb - rotation * ca,
    }
}

#[cfg(test)]
mod tests {
    use super::super::draw;
    use super::super::kinematics::rotation_from_vector;
    use super::*;

    #[test]
    fn horn_recovers_a_known_motion_and_is_a_least_squares_minimum() {
        let mut rng = draw::stream(11, 0);
        let rotation = rotation_from_vector(&V3::new(0.4, -1.1, 2.5));
        let frame = Frame {
            rotation,
            translation: V3::new(12.0, -3.0, 0.7),
        };
        let from: Vec<V3> = (0..20)
            .map(|_| V3::from_fn(|_, _| draw::symmetric(&mut rng, 2.0)))
            .collect();
        let exact: Vec<V3> = from.iter().map(|p| frame.to_machine(p)).collect();
        let fit = fit_rigid(&from, &exact);
        assert!((fit.rotation - rotation).abs().max() < 1e-13);
        assert!((fit.translation - frame.translation).abs().max() < 1e-12);

        // With noise: no small rigid motion of the fit lowers the sum of squares.
        let noisy: Vec<V3> = exact
            .iter()
            .map(|p| p + V3::from_fn(|_, _| 1e-3 * draw::normal(&mut rng)))
            .collect();
        let fit = fit_rigid(&from, &noisy);
        let cost = |f: &Frame| -> f64 {
            from.iter()
                .zip(&noisy)
                .map(|(a, b)| (f.to_machine(a) - b).norm_squared())
                .sum()
        };
        let best = cost(&fit);
        for k in 0..6 {
            for sign in [-1.0, 1.0] {
                let mut d = [0.0; 6];
                d[k] = sign * 1e-5;
                let moved = Frame {
                    rotation: rotation_from_vector(&V3::new(d[3], d[4], d[5])),
                    translation: V3::new(d[0], d[1], d[2]),
                }
                .after(&fit);
                assert!(cost(&moved) > best, "direction {k} {sign}");
            }
        }
    }

    #[test]
    fn frame_file_round_trip_and_rpy() {
        // Rz(90 deg): tracker x is machine y.
        let frame = Frame {
            rotation: M3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
            translation: V3::new(3.0, 0.2, -0.5),
        };
        assert_eq!(
            frame.to_machine(&V3::new(1.0, 0.0, 0.0)),
            V3::new(3.0, 1.2, -0.5)
        );
        let rpy = frame.rpy_deg();
        assert!(rpy[0].abs() < 1e-12 && rpy[1].abs() < 1e-12 && (rpy[2] - 90.0).abs() < 1e-12);
        let back = Frame::from_json(&frame.to_json()).unwrap();
        assert_eq!(back, frame);
        let p = V3::new(0.3, -2.0, 4.0);
        assert!((frame.to_tracker(&frame.to_machine(&p)) - p).norm() < 1e-15);
        assert!((frame.inverse().after(&frame).to_machine(&p) - p).norm() < 1e-15);
        let bad = frame.to_json().replace("-1.0", "-1.1");
        assert!(Frame::from_json(&bad).unwrap_err().contains("rotation"));
    }
}
