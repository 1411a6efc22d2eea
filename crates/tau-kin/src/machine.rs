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

/// The model family of a [`Machine`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Family {
    /// The thesis's 3-DOF model.
    Thesis,
    /// The 6-link model.
    Links,
}

impl Family {
    /// The family's name in messages: `thesis` or `links`.
    pub fn as_str(self) -> &'static str {
        match self {
            Family::Thesis => "thesis",
            Family::Links => "links",
        }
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
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| KinError::InvalidGeometry {
                field: "(file)".to_string(),
                reason: e.to_string(),
            })?;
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

    /// Inverse kinematics with the encoder readings and the platform orientation.
    pub fn ik_joints(&self, t: &Vec3, config: Config) -> Result<MachineJoints, KinError> {
        match self {
            Machine::Thesis(m) => m.ik(t, config).map(|q| MachineJoints {
                q,
                readings: q,
                rotation: None,
            }),
            Machine::Links(m) => m.ik(t, config).map(|(q, pose)| MachineJoints {
                q,
                readings: m.geometry().encoder_readings(&q),
                rotation: Some(pose.rotation_vector()),
            }),
        }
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
