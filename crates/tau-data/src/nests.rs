//! Reference points (nests): points of the machine's bed and frame whose machine coordinates
//! are known, shot by the tracker at the start of a session, and the tracker frame they give.
//!
//! - A **reference points** file has header `id,x,y,z`: each nest's position in the machine
//!   frame, in the file's unit.
//! - A **reference shots** file has the same header: the tracker's shot of each nest (usually
//!   the average of static shots) in this session's tracker frame, in the file's unit.
//!
//! # The frame from the nests
//!
//! The shots `p_i` and the known points `m_i` of the ids in both files are registered in
//! closed form ([`register`], unit weights): `m = R p + t`. With isotropic shot noise of
//! `sigma` per axis (the known points taken as exact), the linearised covariance of the six
//! parameters `(x, y, z, rx, ry, rz)` of [`Frame::corrected`] at the fitted rotation is
//!
//! ```text
//! C = sigma^2 (sum_i J_i^T J_i)^-1,   J_i = d(R p_i + t)/d(x, y, z, rx, ry, rz)   (3 x 6)
//! ```
//!
//! (the Gauss-Newton covariance of the least-squares fit; a rotation keeps isotropic noise
//! isotropic, so the noise of `R p_i` is `sigma^2 I` whatever the tracker's heading).
//!
//! # Gross nests
//!
//! With at least 4 pairs, each nest is predicted by the frame fitted to the others (leave one
//! out): `d_i = |F_-i(p_i) - m_i|`. The nest of the largest `d_i` is gross when `d_i` exceeds
//! [`GROSS_SIGMAS`] `sigma` (a 3-D distance against the per-axis sigma: pure noise gives
//! `d_i` about `sqrt(3 (1 + h_i)) sigma`, 2 to 3 sigma, with `h_i` the nest's leverage); it is
//! left out and the test repeated on the rest while at least 4 remain.

use crate::frame::{Frame, FrameError, FrameFile, register};
use crate::measurement::vec3;
use crate::table::{Column, DataError, Table, input_name, read_input};
use crate::units::LengthUnit;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;
use tau_kin::Vec3;

/// The columns of a reference points file and of a reference shots file.
pub const REFERENCE_COLUMNS: [Column; 4] = [
    Column::required("id"),
    Column::required("x"),
    Column::required("y"),
    Column::required("z"),
];

/// The noise of a reference shot when none is given, micrometres per axis: a single shot's
/// (averaged static shots are better, and may be given).
pub const DEFAULT_NEST_SIGMA_UM: f64 = 10.0;

/// A nest is gross when its leave-one-out distance exceeds this many per-axis sigmas.
pub const GROSS_SIGMAS: f64 = 6.0;

/// One row of a reference points or reference shots file: an id and a position, metres.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferencePoint {
    /// The nest's id.
    pub id: String,
    /// Its position, metres.
    pub point: Vec3,
    /// The line it was read from.
    pub line: u64,
}

/// Parses a reference points or shots file's bytes written in `unit` (`file` names it in
/// messages): an empty or repeated id is an error naming the line.
pub fn parse_reference_points_in(
    file: &str,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<Vec<ReferencePoint>, DataError> {
    let t = Table::parse(file, bytes, &REFERENCE_COLUMNS)?;
    let mut seen: HashMap<String, u64> = HashMap::new();
    let mut out = Vec::with_capacity(t.rows().len());
    for row in t.rows() {
        let id = t.text(row, "id").unwrap_or("").trim().to_string();
        if id.is_empty() {
            return Err(t.invalid(row, "id", "is empty: every nest needs an id"));
        }
        if let Some(first) = seen.get(&id) {
            return Err(t.invalid(row, "id", &format!("is repeated (first on line {first})")));
        }
        seen.insert(id.clone(), row.line());
        out.push(ReferencePoint {
            id,
            point: vec3(&t, row, ["x", "y", "z"], unit)?,
            line: row.line(),
        });
    }
    Ok(out)
}

/// Reads a reference points or shots file written in `unit` (`-`: standard input).
pub fn read_reference_points_in(
    path: &Path,
    unit: LengthUnit,
) -> Result<Vec<ReferencePoint>, DataError> {
    let bytes = read_input(path)?;
    parse_reference_points_in(&input_name(path), &bytes, unit)
}

/// A nest of the registration and its distance after the fit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NestResidual {
    /// The nest's id.
    pub id: String,
    /// Used: `|F(p) - m|` of the final frame; left out: the leave-one-out distance that
    /// named it gross. Micrometres.
    pub distance_um: f64,
}

/// The tracker frame given by the reference nests (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NestFrame {
    /// The frame (machine = R tracker + t) with the covariance of its six parameters.
    pub frame: FrameFile,
    /// The shots' noise the covariance and the gross test used, micrometres per axis.
    pub sigma_um: f64,
    /// The nests the frame was fitted to, with their distances after the fit.
    pub used: Vec<NestResidual>,
    /// The nests left out as gross, with their leave-one-out distances.
    #[serde(default)]
    pub left_out: Vec<NestResidual>,
    /// Ids of the reference points that were not shot.
    #[serde(default)]
    pub not_shot: Vec<String>,
    /// Ids of shots that are not reference points.
    #[serde(default)]
    pub unknown_shots: Vec<String>,
}

impl NestFrame {
    /// The frame.
    pub fn frame(&self) -> Frame {
        self.frame.frame()
    }

    /// The warnings a user should see: gross nests left out, ids in one file only.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        for n in &self.left_out {
            w.push(format!(
                "reference nest {} left out: the frame of the other nests puts its shot {:.1} um \
                 from its reference point (more than {GROSS_SIGMAS} x {} um)",
                n.id, n.distance_um, self.sigma_um
            ));
        }
        if !self.not_shot.is_empty() {
            w.push(format!(
                "reference points never shot: {}",
                self.not_shot.join(", ")
            ));
        }
        if !self.unknown_shots.is_empty() {
            w.push(format!(
                "reference shots of ids that are not reference points (ignored): {}",
                self.unknown_shots.join(", ")
            ));
        }
        w
    }

    /// One line for a summary.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "from {} reference nests ({}): {}",
            self.used.len(),
            self.used
                .iter()
                .map(|n| format!("{} {:.1} um", n.id, n.distance_um))
                .collect::<Vec<_>>()
                .join(", "),
            self.frame.describe()
        );
        if let Some(std) = self.frame.std {
            s += &format!(
                "; std t ({:.1}, {:.1}, {:.1}) um, angles ({:.2}, {:.2}, {:.2}) urad",
                std[0] * 1e6,
                std[1] * 1e6,
                std[2] * 1e6,
                std[3] * 1e6,
                std[4] * 1e6,
                std[5] * 1e6
            );
        }
        if !self.left_out.is_empty() {
            s += &format!(
                "; left out: {}",
                self.left_out
                    .iter()
                    .map(|n| n.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        s
    }
}

/// `sigma^2 (sum J_i^T J_i)^-1` of the frame `f` at the shots `shots` (see the module docs).
fn covariance(f: &Frame, shots: &[Vec3], sigma: f64) -> Option<[[f64; 6]; 6]> {
    let c = [
        f.translation.x,
        f.translation.y,
        f.translation.z,
        0.0,
        0.0,
        0.0,
    ];
    let mut n = nalgebra::Matrix6::<f64>::zeros();
    for p in shots {
        let j = f.corrected_jacobian(&c, p);
        n += j.transpose() * j;
    }
    let inv = n.try_inverse()?;
    Some(std::array::from_fn(|a| {
        std::array::from_fn(|b| sigma * sigma * inv[(a, b)])
    }))
}

fn fit(pairs: &[(String, Vec3, Vec3)]) -> Result<Frame, FrameError> {
    let shots: Vec<Vec3> = pairs.iter().map(|p| p.1).collect();
    let known: Vec<Vec3> = pairs.iter().map(|p| p.2).collect();
    register(&shots, &known, &[])
}

/// The tracker frame of the nests `points` (machine frame) shot as `shots` (tracker frame)
/// with noise `sigma_m` per axis (see the module docs): ids matched, at least 3 pairs not on
/// one line, gross nests left out.
pub fn register_nests(
    points: &[ReferencePoint],
    shots: &[ReferencePoint],
    sigma_m: f64,
) -> Result<NestFrame, FrameError> {
    let known: HashMap<&str, &ReferencePoint> = points.iter().map(|p| (p.id.as_str(), p)).collect();
    let shot_ids: HashMap<&str, ()> = shots.iter().map(|s| (s.id.as_str(), ())).collect();
    let mut pairs: Vec<(String, Vec3, Vec3)> = Vec::new();
    let mut unknown_shots = Vec::new();
    for s in shots {
        match known.get(s.id.as_str()) {
            Some(k) => pairs.push((s.id.clone(), s.point, k.point)),
            None => unknown_shots.push(s.id.clone()),
        }
    }
    let not_shot: Vec<String> = points
        .iter()
        .filter(|p| !shot_ids.contains_key(p.id.as_str()))
        .map(|p| p.id.clone())
        .collect();
    if pairs.len() < 3 {
        return Err(FrameError::Degenerate {
            reason: format!(
                "{} reference nest(s) shot and known ({}); at least 3 not on one line are needed",
                pairs.len(),
                pairs
                    .iter()
                    .map(|p| p.0.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    }
    let mut left_out = Vec::new();
    while pairs.len() >= 4 {
        let mut worst: Option<(usize, f64)> = None;
        for i in 0..pairs.len() {
            let mut rest = pairs.clone();
            let (_, p, m) = rest.remove(i);
            let Ok(f) = fit(&rest) else { continue };
            let d = (f.to_machine(&p) - m).norm();
            if worst.is_none_or(|(_, w)| d > w) {
                worst = Some((i, d));
            }
        }
        match worst {
            Some((i, d)) if d > GROSS_SIGMAS * sigma_m => {
                let (id, _, _) = pairs.remove(i);
                left_out.push(NestResidual {
                    id,
                    distance_um: d * 1e6,
                });
            }
            _ => break,
        }
    }
    let frame = fit(&pairs)?;
    let shots_used: Vec<Vec3> = pairs.iter().map(|p| p.1).collect();
    let used = pairs
        .iter()
        .map(|(id, p, m)| NestResidual {
            id: id.clone(),
            distance_um: (frame.to_machine(p) - m).norm() * 1e6,
        })
        .collect();
    Ok(NestFrame {
        frame: FrameFile::new(&frame, covariance(&frame, &shots_used, sigma_m)),
        sigma_um: sigma_m * 1e6,
        used,
        left_out,
        not_shot,
        unknown_shots,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_random::Stream;

    fn nests() -> Vec<Vec3> {
        vec![
            Vec3::new(0.4, -0.9, 0.0),
            Vec3::new(2.4, -0.9, 0.0),
            Vec3::new(2.4, 0.8, 0.0),
            Vec3::new(0.4, 0.8, 0.0),
            Vec3::new(1.4, -0.9, 0.9),
            Vec3::new(1.4, 0.8, 1.6),
        ]
    }

    fn rows(points: &[Vec3]) -> Vec<ReferencePoint> {
        points
            .iter()
            .enumerate()
            .map(|(i, p)| ReferencePoint {
                id: format!("N{}", i + 1),
                point: *p,
                line: i as u64 + 2,
            })
            .collect()
    }

    fn normal(u: &mut Stream) -> f64 {
        let a = 1.0 - u.uniform();
        let b = u.uniform();
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }

    /// Over many noisy sessions the frame's errors have the covariance the formula states:
    /// the mean of `e^T C^-1 e` is 6 (chi-square on 6 degrees of freedom).
    #[test]
    fn the_covariance_matches_the_scatter_of_the_frame() {
        let truth = Frame::from_rpy(0.03, -0.02, -1.05, Vec3::new(7.0, -3.0, 0.4));
        let sigma = 2e-6;
        let mut u = Stream::chacha8(4);
        let known = rows(&nests());
        let mut sum = 0.0;
        let runs = 400;
        for _ in 0..runs {
            let shots: Vec<ReferencePoint> = known
                .iter()
                .map(|k| ReferencePoint {
                    point: truth.to_tracker(&k.point)
                        + Vec3::new(normal(&mut u), normal(&mut u), normal(&mut u)) * sigma,
                    ..k.clone()
                })
                .collect();
            let f = register_nests(&known, &shots, sigma).unwrap();
            assert!(f.left_out.is_empty());
            let est = f.frame();
            let c = nalgebra::Matrix6::from_fn(|a, b| f.frame.covariance.unwrap()[a][b]);
            // The truth in the parameters of `corrected` at the estimate's rotation.
            let d = truth.rotation * est.rotation.transpose();
            let rpy = Frame {
                rotation: d,
                translation: Vec3::zeros(),
            }
            .rpy();
            let e = nalgebra::Vector6::new(
                est.translation.x - truth.translation.x,
                est.translation.y - truth.translation.y,
                est.translation.z - truth.translation.z,
                -rpy[0],
                -rpy[1],
                -rpy[2],
            );
            sum += e.dot(&(c.try_inverse().unwrap() * e));
        }
        let mean = sum / runs as f64;
        // Mean of chi-square(6) over 400 runs: 6 +- 3 sqrt(12 / 400) = 6 +- 0.52.
        assert!((mean - 6.0).abs() < 0.6, "{mean}");
    }

    #[test]
    fn a_gross_nest_is_left_out_and_ids_in_one_file_named() {
        let truth = Frame::from_rpy(0.0, 0.01, 2.0, Vec3::new(-5.0, 4.0, 1.0));
        let known = rows(&nests());
        let mut shots: Vec<ReferencePoint> = known
            .iter()
            .map(|k| ReferencePoint {
                point: truth.to_tracker(&k.point),
                ..k.clone()
            })
            .collect();
        shots[2].point.x += 0.2e-3;
        shots.remove(5);
        shots.push(ReferencePoint {
            id: "X9".into(),
            point: Vec3::zeros(),
            line: 9,
        });
        let f = register_nests(&known, &shots, 2e-6).unwrap();
        assert_eq!(f.left_out.len(), 1);
        assert_eq!(f.left_out[0].id, "N3");
        assert!(f.left_out[0].distance_um > 150.0, "{:?}", f.left_out);
        assert_eq!(f.used.len(), 4);
        assert_eq!(f.not_shot, ["N6"]);
        assert_eq!(f.unknown_shots, ["X9"]);
        assert!((f.frame().translation - truth.translation).norm() < 1e-9);
        let w = f.warnings().join("\n");
        assert!(
            w.contains("nest N3 left out") && w.contains("N6") && w.contains("X9"),
            "{w}"
        );
    }

    #[test]
    fn too_few_or_collinear_nests_are_refused() {
        let known = rows(&nests());
        let e = register_nests(&known, &known[..2], 2e-6)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("2 reference nest(s)") && e.contains("N1, N2"),
            "{e}"
        );
        let line = rows(&[Vec3::zeros(), Vec3::x(), Vec3::x() * 2.0]);
        let e = register_nests(&line, &line, 2e-6).unwrap_err().to_string();
        assert!(e.contains("on one line"), "{e}");
    }

    #[test]
    fn reference_files_are_read_in_their_unit_and_bad_rows_named() {
        let text = b"id,x,y,z\nN1,400,-900,0\nN2,2400,-900,0\n";
        let r = parse_reference_points_in("r.csv", text, LengthUnit::Millimetre).unwrap();
        assert_eq!(r[1].id, "N2");
        assert!((r[1].point - Vec3::new(2.4, -0.9, 0.0)).norm() < 1e-15);
        assert_eq!(r[1].line, 3);
        let bad = [
            (
                &b"id,x,y,z\nN1,1,2,3\nN1,1,2,4\n"[..],
                "r.csv:3: column `id`: \"N1\" is repeated",
            ),
            (
                &b"id,x,y,z\nN1,1,2,abc\n"[..],
                "r.csv:2: column `z`: \"abc\" is not a number",
            ),
            (
                &b"id,x,y,z\n,1,2,3\n"[..],
                "r.csv:2: column `id`: \"\" is empty",
            ),
            (&b"id,x,y\nN1,1,2\n"[..], "r.csv:1"),
        ];
        for (text, want) in bad {
            let e = parse_reference_points_in("r.csv", text, LengthUnit::Metre)
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(want), "{e}");
        }
    }
}
