//! The machine's kinematics of its tool point: `tau ik` and `tau fk` work on the tool point
//! where the 6-link geometry has a `tool` offset ([`LinkModel::ik_tool`]), on the TCP (the
//! reflector's centre, what calibration works on) otherwise and for the thesis model.

use crate::links::LinkModel;
use crate::{Config, KinError, Machine, MachineJoints, MachinePose, Vec3};

impl Machine {
    /// The tool offset of a 6-link geometry (platform coordinates, metres), if it has one.
    pub fn tool_offset(&self) -> Option<Vec3> {
        self.as_links().and_then(|m| m.geometry().tool)
    }

    /// The forward-kinematics guess of the tool point when the caller has none, metres: the
    /// model's start ([`Machine::default_fk_start`]) moved by the tool offset.
    pub fn default_tool_guess(&self) -> Vec3 {
        self.default_fk_start() + self.tool_offset().unwrap_or_else(Vec3::zeros)
    }

    /// [`Machine::ik_joints`] of the tool point `tool` (metres): the readings that put the
    /// geometry's tool point there; the TCP itself where there is no tool offset.
    pub fn ik_tool_joints(&self, tool: &Vec3, config: Config) -> Result<MachineJoints, KinError> {
        match (self, self.tool_offset()) {
            (Machine::Links(m), Some(_)) => {
                let (q, pose) = m.ik_tool(tool, config)?;
                m.check_range(&q, tool)?;
                Ok(MachineJoints {
                    q,
                    readings: m.geometry().encoder_readings(&q),
                    rotation: Some(pose.rotation_vector()),
                })
            }
            _ => self.ik_joints(tool, config),
        }
    }

    /// [`Machine::fk_pose`] with the tool point in place of the TCP (`near` a guess of the tool
    /// point); the TCP itself where there is no tool offset.
    pub fn fk_tool_pose(
        &self,
        q: &Vec3,
        config: Config,
        near: &Vec3,
    ) -> Result<MachinePose, KinError> {
        match (self, self.tool_offset()) {
            (Machine::Links(m), Some(offset)) => {
                let pose = m.fk(q, config, Some(&(near - offset)))?;
                Ok(tool_pose(m, &pose))
            }
            _ => self.fk_pose(q, config, near),
        }
    }

    /// [`Machine::fk_all`] with the tool point in place of the TCP, each with its distance
    /// from `near` (a guess of the tool point), nearest first.
    pub fn fk_all_tool(
        &self,
        q: &Vec3,
        config: Config,
        near: &Vec3,
    ) -> Result<Vec<(MachinePose, f64)>, KinError> {
        match (self, self.tool_offset()) {
            (Machine::Links(m), Some(offset)) => {
                let mut all: Vec<(MachinePose, f64)> = m
                    .fk_all(q, config, Some(&(near - offset)))?
                    .into_iter()
                    .map(|(pose, _)| {
                        let p = tool_pose(m, &pose);
                        let d = (p.tcp - near).norm();
                        (p, d)
                    })
                    .collect();
                all.sort_by(|a, b| a.1.total_cmp(&b.1));
                Ok(all)
            }
            _ => self.fk_all(q, config, near),
        }
    }
}

fn tool_pose(m: &LinkModel, pose: &crate::links::Pose) -> MachinePose {
    MachinePose {
        tcp: m.tool_point(pose),
        rotation: Some(pose.rotation_vector()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::links::LinkGeometry;
    use crate::{AngleReading, ThesisGeometry};

    #[test]
    fn the_tool_is_read_written_and_refused_where_it_cannot_be() {
        let mut g = LinkGeometry::nominal();
        g.tool = Some(Vec3::new(0.0125, -1.0 / 3.0, -0.2));
        let text = g.to_json_string();
        assert!(
            text.contains("\n  \"tool\": [0.0125, -0.3333333333333333, -0.2],\n"),
            "{text}"
        );
        let m = Machine::from_json_str(&text, AngleReading::Radians).unwrap();
        assert_eq!(m.tool_offset(), g.tool);
        assert_eq!(LinkGeometry::nominal().tool, None);
        // A calibrated geometry (new parameters) keeps the tool: it is no parameter.
        let moved: Vec<f64> = g.params().iter().map(|p| p + 1e-4).collect();
        assert_eq!(g.with_params(&moved).unwrap().tool, g.tool);
        assert!(!LinkGeometry::nominal().to_json_string().contains("tool"));
        let bad = text.replace("[0.0125, -0.3333333333333333, -0.2]", "[0.1, 0.2]");
        let e = LinkGeometry::from_json_str(&bad).unwrap_err().to_string();
        assert_eq!(e, "geometry field `tool`: expected 3 numbers, got 2", "{e}");
        // The thesis model has no platform orientation to carry a tool: `tool` is refused.
        let thesis =
            crate::thesis::THESIS_GEOMETRY_JSON.replacen('{', "{\"tool\": [0, 0, 0.1],", 1);
        let e = ThesisGeometry::from_json_str(&thesis).unwrap_err();
        assert!(
            matches!(e, KinError::InvalidGeometry { ref field, .. } if field == "tool"),
            "{e}"
        );
    }

    #[test]
    fn the_machine_s_tool_point_round_trips_and_is_the_tcp_without_a_tool() {
        let mut g = LinkGeometry::nominal();
        g.links[1].platform.x += 0.002;
        g.links[4].base.y -= 0.0015;
        g.tool = Some(Vec3::new(0.05, 0.0, -0.2));
        let m = Machine::Links(LinkModel::new(g).unwrap());
        let tool = Vec3::new(1.3, 0.1, 1.0);
        let j = m.ik_tool_joints(&tool, Config::default()).unwrap();
        let near = tool + Vec3::new(0.01, -0.01, 0.01);
        let p = m.fk_tool_pose(&j.q, Config::default(), &near).unwrap();
        assert!((p.tcp - tool).norm() < 1e-12, "{}", p.tcp - tool);
        let all = m.fk_all_tool(&j.q, Config::default(), &near).unwrap();
        assert!((all[0].0.tcp - tool).norm() < 1e-12);
        assert!((all[0].1 - (tool - near).norm()).abs() < 1e-12);
        // The TCP is 0.2 m above the tool point, 5 cm behind: the readings differ from the
        // TCP's own IK at the tool point.
        let at_tcp = m.ik_joints(&tool, Config::default()).unwrap();
        assert!((at_tcp.readings - j.readings).norm() > 0.01);
        let plain = Machine::links_nominal();
        assert_eq!(
            plain.ik_tool_joints(&tool, Config::default()).unwrap(),
            plain.ik_joints(&tool, Config::default()).unwrap()
        );
    }
}
