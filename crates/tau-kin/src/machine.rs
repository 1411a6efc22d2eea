//! One machine of either model family: the thesis's 3-DOF model or the 6-link model, with the
//! encoder readings, the platform orientation and the Jacobians the calibration needs.
//!
//! The 6-link geometry carries one encoder offset per track: the encoder reads
//! `reading = q + encoder_offset` ([`LinkGeometry::encoder_readings`]), `q` the true cart
//! position, metres. The thesis model has none: its readings are the cart positions.

use crate::linalg::condition3;
use crate::links::{LinkGeometry, LinkModel};
use crate::{AngleReading, Config, KinError, Mat3, Point, ThesisGeometry, ThesisModel, Vec3};
use std::fmt;

/// How many machine sizes ([`Machine::size_m`]) from its centre a position may lie before it
/// is taken for a unit error ([`Machine::check_plausible_tcp`]).
pub const PLAUSIBLE_SIZES: f64 = 10.0;

/// The model family of a [`Machine`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Family {
    /// The thesis's 3-DOF model.
    Thesis,
    /// The 6-link model.
    Links,
}

impl Family {
    /// Both families, in the order they are offered.
    pub const ALL: [Family; 2] = [Family::Thesis, Family::Links];

    /// The family's name in messages and on the command line: `thesis` or `links`.
    pub fn as_str(self) -> &'static str {
        match self {
            Family::Thesis => "thesis",
            Family::Links => "links",
        }
    }
}

impl std::str::FromStr for Family {
    type Err = String;
    fn from_str(s: &str) -> Result<Family, String> {
        Family::ALL
            .into_iter()
            .find(|f| f.as_str() == s)
            .ok_or_else(|| format!("unknown model family {s:?}; expected thesis or links"))
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An inverse-kinematics solution as a controller sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MachineJoints {
    /// True cart positions, metres.
    pub q: Vec3,
    /// Encoder readings of `q`: `q + encoder_offset` (6-link), `q` (thesis), metres.
    pub readings: Vec3,
    /// Platform orientation as a rotation vector, radians (6-link model only).
    pub rotation: Option<Vec3>,
}

/// A forward-kinematics solution: the TCP and, where the model has one, the orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MachinePose {
    /// TCP position, metres.
    pub tcp: Vec3,
    /// Platform orientation as a rotation vector, radians (6-link model only).
    pub rotation: Option<Vec3>,
}

/// A kinematic model of the machine: the thesis model or the 6-link model.
// Both variants are large (the 6-link model holds its geometry and cluster model); a
// `Machine` is built once per parameter vector and never stored in bulk, so boxing would
// only add an indirection. Not `non_exhaustive`: callers match the two families exhaustively.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Machine {
    /// The thesis's 3-DOF model.
    Thesis(ThesisModel),
    /// The 6-link model.
    Links(LinkModel),
}

impl Machine {
    /// Parses a geometry file's text: the 6-link format when the top-level object has a
    /// `tracks` field, the thesis format otherwise (read with `angles`). Errors name the field.
    pub fn from_json_str(text: &str, angles: AngleReading) -> Result<Machine, KinError> {
        crate::json_keys::unique_keys(text)?;
        let value: serde_json::Value = match serde_json::from_str(text) {
            Ok(v) => v,
            // Not JSON: the reader of the format the text names gives the error, with the
            // field at the error's position (`links[2].length`), as it would for that format.
            Err(e) => {
                let err = if text.contains("\"tracks\"") {
                    LinkGeometry::from_json_str(text).err()
                } else {
                    ThesisGeometry::from_json_str(text).err()
                };
                return Err(err.unwrap_or_else(|| KinError::InvalidGeometry {
                    field: "(file)".to_string(),
                    reason: e.to_string(),
                }));
            }
        };
        if value.get("tracks").is_some() {
            Ok(Machine::Links(LinkModel::new(
                LinkGeometry::from_json_str(text)?,
            )?))
        } else {
            Ok(Machine::Thesis(ThesisModel::new(
                ThesisGeometry::from_json_str(text)?,
                angles,
            )?))
        }
    }

    /// The nominal 6-link machine ([`LinkGeometry::nominal`]).
    pub fn links_nominal() -> Machine {
        Machine::Links(LinkModel::nominal())
    }

    /// The thesis machine (the appendix `setup`) in the given angle reading.
    pub fn thesis(angles: AngleReading) -> Machine {
        Machine::Thesis(ThesisModel::thesis(angles))
    }

    /// The geometry in its file format (6-link or thesis), ending with a newline.
    pub fn to_json_string(&self) -> String {
        match self {
            Machine::Thesis(m) => {
                let mut s = m.geometry().to_json_string();
                if !s.ends_with('\n') {
                    s.push('\n');
                }
                s
            }
            Machine::Links(m) => m.geometry().to_json_string(),
        }
    }

    /// The model family.
    pub fn family(&self) -> Family {
        match self {
            Machine::Thesis(_) => Family::Thesis,
            Machine::Links(_) => Family::Links,
        }
    }

    /// Whether solutions carry the platform orientation (the 6-link model).
    pub fn has_orientation(&self) -> bool {
        matches!(self, Machine::Links(_))
    }

    /// The 6-link model, if this is one.
    pub fn as_links(&self) -> Option<&LinkModel> {
        match self {
            Machine::Links(m) => Some(m),
            Machine::Thesis(_) => None,
        }
    }

    /// The thesis model, if this is one.
    pub fn as_thesis(&self) -> Option<&ThesisModel> {
        match self {
            Machine::Thesis(m) => Some(m),
            Machine::Links(_) => None,
        }
    }

    /// The forward-kinematics start when the caller has no guess, metres: the middle of the
    /// model's workspace ([`ThesisModel::DEFAULT_FK_START`]; for the 6-link model the middle of
    /// the nominal workspace x 0.9..1.9, y -0.1..0.4, z 0.9..1.4).
    pub fn default_fk_start(&self) -> Vec3 {
        match self {
            Machine::Thesis(_) => Vec3::from(ThesisModel::DEFAULT_FK_START),
            Machine::Links(_) => Vec3::new(1.4, 0.15, 1.15),
        }
    }

    /// Inverse kinematics: the true cart positions `q` (metres) for TCP position `t`.
    pub fn ik(&self, t: &Vec3, config: Config) -> Result<Vec3, KinError> {
        match self {
            Machine::Thesis(m) => m.ik(t, config),
            Machine::Links(m) => Ok(m.ik(t, config)?.0),
        }
    }

    /// Inverse kinematics as a controller sees it: the encoder readings and the platform
    /// orientation, and `OutOfRange` when a cart position lies outside its track's range
    /// ([`Machine::check_range`]). [`Machine::ik`] is the mathematics alone, without ranges.
    pub fn ik_joints(&self, t: &Vec3, config: Config) -> Result<MachineJoints, KinError> {
        match self {
            Machine::Thesis(m) => m.ik(t, config).map(|q| MachineJoints {
                q,
                readings: q,
                rotation: None,
            }),
            Machine::Links(m) => {
                let (q, pose) = m.ik(t, config)?;
                m.check_range(&q, t)?;
                Ok(MachineJoints {
                    q,
                    readings: m.geometry().encoder_readings(&q),
                    rotation: Some(pose.rotation_vector()),
                })
            }
        }
    }

    /// The track ranges: `OutOfRange` when a true cart position `q` (metres) lies outside the
    /// range its track sets ([`LinkModel::check_range`], the one place the check is made),
    /// naming `at` (the TCP asked for, or the cart positions given). The thesis model and
    /// tracks without a `range` have no limit.
    pub fn check_range(&self, q: &Vec3, at: &Vec3) -> Result<(), KinError> {
        match self {
            Machine::Thesis(_) => Ok(()),
            Machine::Links(m) => m.check_range(q, at),
        }
    }

    /// The base joint of every link at cart position `q_a` of its arm, metres (the thesis
    /// model: the cart pins A, B, D, its tracks along x).
    fn base_points(&self, q: &Vec3) -> Vec<Vec3> {
        match self {
            Machine::Thesis(m) => {
                let g = m.geometry();
                [g.ab, g.bb, g.db]
                    .iter()
                    .enumerate()
                    .map(|(a, p)| Vec3::from(*p) + Vec3::new(q[a], 0.0, 0.0))
                    .collect()
            }
            Machine::Links(m) => m.base_joints(q).to_vec(),
        }
    }

    /// The points that span the machine, metres: the base joints at cart position 0 and, for
    /// tracks with a range, at both ends of it.
    fn span_points(&self) -> Vec<Vec3> {
        let mut points = self.base_points(&Vec3::zeros());
        if let Machine::Links(m) = self {
            for (a, tr) in m.geometry().tracks.iter().enumerate() {
                if let Some(ends) = tr.range {
                    for end in ends {
                        let mut q = Vec3::zeros();
                        q[a] = end;
                        for (j, p) in self.base_points(&q).into_iter().enumerate() {
                            if m.geometry().links[j].arm == a + 1 {
                                points.push(p);
                            }
                        }
                    }
                }
            }
        }
        points
    }

    /// The machine's size, metres: the largest distance between two of its span points (base
    /// joints at cart position 0 and at the ends of the track ranges) plus its longest link.
    /// About 2.7 m for the built-in geometries.
    pub fn size_m(&self) -> f64 {
        let points = self.span_points();
        let mut span: f64 = 0.0;
        for (i, a) in points.iter().enumerate() {
            for b in &points[i + 1..] {
                span = span.max((a - b).norm());
            }
        }
        let longest = match self {
            Machine::Thesis(m) => {
                let g = m.geometry();
                [g.l1, g.l2_1, g.l2_2, g.l3_1, g.l3_2, g.l3_3]
                    .into_iter()
                    .fold(0.0, f64::max)
            }
            Machine::Links(m) => m
                .geometry()
                .links
                .iter()
                .map(|l| l.length)
                .fold(0.0, f64::max),
        };
        span + longest
    }

    /// The machine's centre, metres: the mean of its span points (see [`Machine::size_m`]).
    pub fn centre(&self) -> Vec3 {
        let points = self.span_points();
        points.iter().sum::<Vec3>() / points.len() as f64
    }

    /// The plausibility rule of positions: a point farther than [`PLAUSIBLE_SIZES`] times the
    /// machine's size from its centre cannot be a position in metres (a TCP typed in
    /// millimetres lies about a thousand times too far).
    /// `as_mm` is the point the same input gives read as millimetres: whether it passes the
    /// rule decides whether a refusal suggests millimetres.
    fn plausible(
        &self,
        what: String,
        value: String,
        p: &Vec3,
        as_mm: &Vec3,
    ) -> Result<(), KinError> {
        let size_m = self.size_m();
        let centre = self.centre();
        let distance_m = (p - centre).norm();
        if distance_m.is_nan() || distance_m > PLAUSIBLE_SIZES * size_m {
            let millimetres = (as_mm - centre).norm() <= PLAUSIBLE_SIZES * size_m;
            return Err(KinError::Implausible {
                what,
                value,
                distance_m,
                size_m,
                factor: PLAUSIBLE_SIZES,
                millimetres,
            });
        }
        Ok(())
    }

    /// `Implausible` when TCP position `t` lies more than [`PLAUSIBLE_SIZES`] times the
    /// machine's size ([`Machine::size_m`]) from its centre ([`Machine::centre`]): a unit
    /// error (millimetres), not a pose out of reach.
    pub fn check_plausible_tcp(&self, t: &Vec3) -> Result<(), KinError> {
        self.plausible(
            "TCP position".to_string(),
            Point::from(t).to_string(),
            t,
            &(t / 1000.0),
        )
    }

    /// `Implausible` when the encoder reading of an arm puts its cart (the base joint of the
    /// arm's first link) more than [`PLAUSIBLE_SIZES`] times the machine's size from its
    /// centre (see [`Machine::check_plausible_tcp`]).
    pub fn check_plausible_readings(&self, readings: &Vec3) -> Result<(), KinError> {
        let q = self.positions_from_readings(readings);
        let points = self.base_points(&q);
        let as_mm = self.base_points(&self.positions_from_readings(&(readings / 1000.0)));
        for a in 0..3 {
            let first = match self {
                Machine::Thesis(_) => a,
                Machine::Links(m) => m.geometry().links_of_arm(a + 1)[0],
            };
            self.plausible(
                format!("encoder reading q{} =", a + 1),
                format!("{} m", readings[a]),
                &points[first],
                &as_mm[first],
            )?;
        }
        Ok(())
    }

    /// Forward kinematics: the TCP position at true cart positions `q`, the solution of
    /// `config` nearest `near` (metres).
    pub fn fk(&self, q: &Vec3, config: Config, near: &Vec3) -> Result<Vec3, KinError> {
        match self {
            Machine::Thesis(m) => m.fk(q, config, Some(near)),
            Machine::Links(m) => Ok(m.fk(q, config, Some(near))?.t),
        }
    }

    /// Forward kinematics with the platform orientation (see [`Machine::fk`]).
    pub fn fk_pose(&self, q: &Vec3, config: Config, near: &Vec3) -> Result<MachinePose, KinError> {
        match self {
            Machine::Thesis(m) => m.fk(q, config, Some(near)).map(|tcp| MachinePose {
                tcp,
                rotation: None,
            }),
            Machine::Links(m) => m.fk(q, config, Some(near)).map(|pose| MachinePose {
                tcp: pose.t,
                rotation: Some(pose.rotation_vector()),
            }),
        }
    }

    /// Every assembly mode of `config` found at true cart positions `q`, each with its
    /// distance from `near` (metres), nearest first ([`ThesisModel::fk_all`],
    /// [`LinkModel::fk_all`]). The thesis model never fails here: no solution is an empty list.
    pub fn fk_all(
        &self,
        q: &Vec3,
        config: Config,
        near: &Vec3,
    ) -> Result<Vec<(MachinePose, f64)>, KinError> {
        match self {
            Machine::Thesis(m) => Ok(m
                .fk_all(q, config, Some(near))
                .into_iter()
                .map(|s| {
                    let pose = MachinePose {
                        tcp: s.tcp,
                        rotation: None,
                    };
                    (pose, s.distance)
                })
                .collect()),
            Machine::Links(m) => Ok(m
                .fk_all(q, config, Some(near))?
                .into_iter()
                .map(|(pose, d)| {
                    let pose = MachinePose {
                        tcp: pose.t,
                        rotation: Some(pose.rotation_vector()),
                    };
                    (pose, d)
                })
                .collect()),
        }
    }

    /// Encoder readings of true cart positions: `q + encoder_offset` (6-link), `q` (thesis).
    pub fn encoder_readings(&self, q: &Vec3) -> Vec3 {
        match self {
            Machine::Thesis(_) => *q,
            Machine::Links(m) => m.geometry().encoder_readings(q),
        }
    }

    /// True cart positions of encoder readings: `reading - encoder_offset` (6-link),
    /// `reading` (thesis).
    pub fn positions_from_readings(&self, readings: &Vec3) -> Vec3 {
        match self {
            Machine::Thesis(_) => *readings,
            Machine::Links(m) => m.geometry().positions_from_readings(readings),
        }
    }

    /// The kinematic Jacobian `dq/dt` (m/m) at the IK solution of `t`, with that solution `q`.
    pub fn kinematic_jacobian(&self, t: &Vec3, config: Config) -> Result<(Vec3, Mat3), KinError> {
        match self {
            Machine::Thesis(m) => {
                let (q, jt, _) = m.ik_jacobians(t, config)?;
                Ok((q, jt))
            }
            Machine::Links(m) => {
                let (q, pose) = m.ik(t, config)?;
                Ok((q, m.kinematic_jacobian(&pose, &q)?))
            }
        }
    }

    /// The pose validity check of planning: the IK solution exists (6-link: inside the track
    /// ranges, [`LinkModel::check_pose`]) and the condition number of `dq/dt` does not exceed
    /// `max_condition` (`IllConditioned`). Returns the true cart positions.
    pub fn check_pose(
        &self,
        t: &Vec3,
        config: Config,
        max_condition: f64,
    ) -> Result<Vec3, KinError> {
        match self {
            Machine::Links(m) => Ok(m.check_pose(t, config, max_condition)?.0),
            Machine::Thesis(m) => {
                if max_condition.is_nan() {
                    return Err(KinError::NotFinite {
                        what: "condition limit",
                        value: max_condition,
                    });
                }
                let (q, jt, _) = m.ik_jacobians(t, config)?;
                let condition = condition3(&jt);
                if condition.is_nan() || condition > max_condition {
                    return Err(KinError::IllConditioned {
                        tcp: Point::from(t),
                        condition,
                        limit: max_condition,
                    });
                }
                Ok(q)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::links::LinkGeometry;

    fn ranged(range: [f64; 2]) -> Machine {
        let mut g = LinkGeometry::nominal();
        for t in g.tracks.iter_mut() {
            t.range = Some(range);
        }
        Machine::Links(LinkModel::new(g).unwrap())
    }

    #[test]
    fn size_is_the_largest_base_joint_distance_plus_the_longest_link() {
        // Nominal base joints at q = 0 (data/gantry-tau-links.json): the farthest pair is
        // (0, 0.025, 1.612) and (0, 0.19, 0.188): sqrt(0.165^2 + 1.424^2) = 1.433527 m; the
        // longest link is 1.25 m.
        let want = (0.165f64.powi(2) + 1.424f64.powi(2)).sqrt() + 1.25;
        let got = Machine::links_nominal().size_m();
        assert!((got - want).abs() < 1e-12, "{got} {want}");
        // The thesis pins: Bb (0, 0.125, 1.612) and Db (0, 0.125, 0.188): 1.424 m.
        let thesis = Machine::thesis(AngleReading::Radians);
        assert!((thesis.size_m() - (1.424 + 1.25)).abs() < 1e-12);
        // A range moves the track ends apart: 2 m of travel along x on top of the 1.424 m.
        let r = ranged([-0.5, 1.5]);
        assert!(r.size_m() > (2.0f64.powi(2) + 1.424f64.powi(2)).sqrt() + 1.25 - 1e-9);
    }

    #[test]
    fn millimetres_are_implausible_metres_are_not() {
        let m = Machine::links_nominal();
        assert!(m.check_plausible_tcp(&Vec3::new(1.4, 0.2, 1.1)).is_ok());
        // 26 m is within 10 sizes (26.7 m) of the centre; 1400, 200, 1100 is 1.8 km away.
        assert!(m.check_plausible_tcp(&Vec3::new(25.0, 0.0, 0.0)).is_ok());
        match m.check_plausible_tcp(&Vec3::new(1400.0, 200.0, 1100.0)) {
            Err(e @ KinError::Implausible { .. }) => {
                let s = e.to_string();
                assert!(
                    s.starts_with("TCP position (1400.000, 200.000, 1100.000) is 17"),
                    "{s}"
                );
                assert!(
                    s.ends_with("it looks like millimetres; tau reads metres"),
                    "{s}"
                );
            }
            other => panic!("{other:?}"),
        }
        assert!(
            m.check_plausible_readings(&Vec3::new(1.0, 1.2, 1.1))
                .is_ok()
        );
        let e = m
            .check_plausible_readings(&Vec3::new(1.0, 1200.0, 1.1))
            .unwrap_err();
        assert!(
            e.to_string().starts_with("encoder reading q2 = 1200 m is"),
            "{e}"
        );
    }

    #[test]
    fn ik_joints_refuse_a_cart_outside_its_range_and_ik_does_not() {
        // The case: range [-0.1, 1.5], TCP (0.2, 0.2, 1.1) needs q1 = -1.096.
        let m = ranged([-0.1, 1.5]);
        let t = Vec3::new(0.2, 0.2, 1.1);
        let q = m.ik(&t, Config::default()).unwrap();
        assert!((q[0] + 1.096).abs() < 1e-3, "{q}");
        match m.ik_joints(&t, Config::default()) {
            Err(KinError::OutOfRange {
                arm, q_m, min_m, ..
            }) => {
                assert_eq!(arm, 1);
                assert_eq!(q_m, q[0]);
                assert_eq!(min_m, -0.1);
            }
            other => panic!("{other:?}"),
        }
        assert!(
            m.ik_joints(&Vec3::new(1.4, 0.2, 1.1), Config::default())
                .is_ok()
        );
        assert!(
            m.check_range(&Vec3::new(-0.1, 1.5, 0.0), &Vec3::zeros())
                .is_ok()
        );
        assert!(
            m.check_range(&Vec3::new(0.0, 1.5001, 0.0), &Vec3::zeros())
                .is_err()
        );
    }
}
