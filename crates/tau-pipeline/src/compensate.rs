//! A calibration put on the machine: the map from a program's target to what a controller
//! that keeps its nominal kinematics must be given, so that the real machine, as calibrated,
//! puts its tool point on the target; and the check of that map against a known true machine.
//!
//! A controller with nominal kinematics, commanded to put its tool point at `c`, drives its
//! encoders to `r = IK_nominal(c) + offset_nominal` (encoder readings). The real machine puts
//! its tool point at `t` when its encoders read `r = IK_calibrated(t) + offset_calibrated`. So
//! the command for target `t` is (metres, the machine frame, each machine's own tool point)
//!
//! ```text
//! r(t) = IK_calibrated(t) + offset_calibrated        (MachineMap::carts: cart targets)
//! c(t) = FK_nominal(r(t) - offset_nominal)           (MachineMap::command)
//! ```
//!
//! in the configuration the target names, the forward kinematics started at `t` (the command
//! lies within millimetres of the target). The targets a rewrite hands over come from
//! `tau-compensate`, which knows nothing of the machine.

use tau_compensate::{Output, Target};
use tau_kin::links::{LinkGeometry, LinkModel};
use tau_kin::{Config, Family, KinError, Machine, Vec3};

/// Why a map from targets to commands cannot be made (always unusable input).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CompensateError {
    /// The nominal geometry is of another family than the calibrated one.
    #[error(
        "the nominal geometry is a {nominal} geometry, but the calibrated one is a {calibrated} geometry: the controller's kinematics must be of the calibrated machine's family"
    )]
    Family {
        /// The calibrated geometry's family.
        calibrated: Family,
        /// The nominal geometry's family.
        nominal: Family,
    },
    /// The true machine of a verification is of another family than the nominal one.
    #[error(
        "the true geometry is a {truth} geometry, but the nominal one is a {nominal} geometry: a verification executes the controller's commands on a machine of its family"
    )]
    TruthFamily {
        /// The true geometry's family.
        truth: Family,
        /// The nominal geometry's family.
        nominal: Family,
    },
    /// The built-in nominal geometry cannot carry the calibrated geometry's tool.
    #[error("the built-in nominal geometry with the calibrated geometry's tool: {0}")]
    Nominal(KinError),
}

/// The calibrated machine (what the machine does) and the nominal one (what its controller
/// computes with): the map from a target of the tool point to the controller's command.
#[derive(Clone, Debug)]
pub struct MachineMap {
    calibrated: Machine,
    nominal: Machine,
}

impl MachineMap {
    /// The map of a calibrated machine on a controller with the `nominal` kinematics, of one
    /// family.
    pub fn new(calibrated: Machine, nominal: Machine) -> Result<MachineMap, CompensateError> {
        if calibrated.family() != nominal.family() {
            return Err(CompensateError::Family {
                calibrated: calibrated.family(),
                nominal: nominal.family(),
            });
        }
        Ok(MachineMap {
            calibrated,
            nominal,
        })
    }

    /// The calibrated machine.
    pub fn calibrated(&self) -> &Machine {
        &self.calibrated
    }

    /// The controller's nominal machine.
    pub fn nominal(&self) -> &Machine {
        &self.nominal
    }

    /// The encoder readings (metres) that put the calibrated machine's tool point at `target`
    /// in `config`: `IK_calibrated(target) + offset_calibrated`. `OutOfRange` where a cart
    /// would leave its track's range, `Unreachable` (and the other kinematic errors) where the
    /// calibrated machine cannot reach the target.
    pub fn carts(&self, target: &Vec3, config: Config) -> Result<Vec3, KinError> {
        Ok(self.calibrated.ik_tool_joints(target, config)?.readings)
    }

    /// The command (metres) the nominal controller is to be given for `target`:
    /// `FK_nominal(carts(target) - offset_nominal)` at the nominal's tool point, the solution
    /// of `config` nearest the target; `OutOfRange` also where the controller's own track
    /// ranges (its soft limits) would refuse the carts.
    pub fn command(&self, target: &Vec3, config: Config) -> Result<Vec3, KinError> {
        let readings = self.carts(target, config)?;
        let q = self.nominal.positions_from_readings(&readings);
        self.nominal.check_range(&q, target)?;
        Ok(self.nominal.fk_tool_pose(&q, config, target)?.tcp)
    }
}

impl MachineMap {
    /// What the controller is given for a program's target (tau-compensate's map): the
    /// command ([`MachineMap::command`]) or, for [`Output::Carts`], the encoder readings
    /// ([`MachineMap::carts`]), in the configuration of [`target_config`]; the reason as text
    /// where there is none.
    pub fn given(&self, target: &Target, output: Output) -> Result<Given, String> {
        let config = target_config(target)?;
        let t = Vec3::from(target.position);
        match output {
            Output::Carts => self.carts(&t, config).map(Given::Readings),
            Output::Position => self.command(&t, config).map(Given::Position),
        }
        .map_err(|e| e.to_string())
    }

    /// The command at a table's node `p` (metres) in the default configuration, as
    /// tau-compensate's tables take it.
    pub fn node_command(&self, p: [f64; 3]) -> Result<[f64; 3], String> {
        self.command(&Vec3::from(p), Config::default())
            .map(|c| [c[0], c[1], c[2]])
            .map_err(|e| e.to_string())
    }
}

/// The configuration of a program's target: a CSV row's `c1, c2, c3`, else the default
/// 1,1,1 (G-code and CSV programs without the columns).
pub fn target_config(target: &Target) -> Result<Config, String> {
    match target.config {
        Some(bits) => Config::new(bits).map_err(|e| e.to_string()),
        None => Ok(Config::default()),
    }
}

impl Given {
    /// The numbers the program gets, metres.
    pub fn values(&self) -> [f64; 3] {
        let (Given::Position(v) | Given::Readings(v)) = self;
        [v[0], v[1], v[2]]
    }
}

/// The controller's geometry when none is named: the built-in nominal geometry of the
/// calibrated machine's family, with the calibrated geometry's tool offset (the tool the
/// calibration was made for, which the controller is set up with).
pub fn default_nominal(calibrated: &Machine) -> Result<Machine, CompensateError> {
    match calibrated {
        Machine::Thesis(m) => Ok(Machine::thesis(m.angles())),
        Machine::Links(_) => {
            let mut g = LinkGeometry::nominal();
            g.tool = calibrated.tool_offset();
            Ok(Machine::Links(
                LinkModel::new(g).map_err(CompensateError::Nominal)?,
            ))
        }
    }
}

/// The box a volumetric table covers when none is given, metres: the planning box of the
/// 6-link machine ([`tau_error::Region::links_default`], TCP positions) moved by the tool
/// offset, so that it holds the tool point's positions at those TCPs with the platform level.
/// `None` for the thesis model, which has no default box of the tool point.
pub fn default_table_box(machine: &Machine) -> Option<([f64; 3], [f64; 3])> {
    if !matches!(machine, Machine::Links(_)) {
        return None;
    }
    let region = tau_error::Region::links_default();
    let tool = machine.tool_offset().unwrap_or_else(Vec3::zeros);
    let shift = |p: [f64; 3]| [p[0] + tool[0], p[1] + tool[1], p[2] + tool[2]];
    Some((shift(region.min), shift(region.max)))
}

/// What the controller is given for a target: a command of its tool point (through its
/// nominal kinematics) or the encoder readings themselves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Given {
    /// A position of the tool point, metres.
    Position(Vec3),
    /// Encoder readings `q1, q2, q3`, metres.
    Readings(Vec3),
}

/// The RMS and largest of a set of error lengths, micrometres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorFigures {
    /// Points counted.
    pub points: usize,
    /// RMS of the error's length, micrometres.
    pub rms_um: f64,
    /// Largest error, micrometres.
    pub max_um: f64,
}

/// The tool-point error of a known true machine at a program's targets, before compensation
/// (the targets given to the nominal controller as they are) and after (the compensated
/// commands or cart targets): for a study, where the truth is known.
#[derive(Clone, Debug)]
pub struct Verification {
    truth: Machine,
    nominal: Machine,
    before: Sums,
    after: Sums,
    failed: usize,
}

#[derive(Clone, Copy, Debug, Default)]
struct Sums {
    points: usize,
    sum2: f64,
    max2: f64,
}

impl Sums {
    fn add(&mut self, e: &Vec3) {
        let e2 = e.norm_squared();
        self.points += 1;
        self.sum2 += e2;
        self.max2 = self.max2.max(e2);
    }

    fn figures(&self) -> ErrorFigures {
        if self.points == 0 {
            return ErrorFigures::default();
        }
        ErrorFigures {
            points: self.points,
            rms_um: (self.sum2 / self.points as f64).sqrt() * 1e6,
            max_um: self.max2.sqrt() * 1e6,
        }
    }
}

impl Verification {
    /// A check of commands against the true machine `truth`, on a controller with the
    /// `nominal` kinematics.
    pub fn new(truth: Machine, nominal: Machine) -> Result<Verification, CompensateError> {
        if truth.family() != nominal.family() {
            return Err(CompensateError::TruthFamily {
                truth: truth.family(),
                nominal: nominal.family(),
            });
        }
        Ok(Verification {
            truth,
            nominal,
            before: Sums::default(),
            after: Sums::default(),
            failed: 0,
        })
    }

    /// Where the true machine puts its tool point when the controller is given `given` in
    /// `config` (`near`, a guess of the point): the readings `IK_nominal(c) + offset_nominal`
    /// of a command `c`, or the readings given, less the true offsets, through `FK_true`.
    pub fn executed(&self, given: Given, config: Config, near: &Vec3) -> Result<Vec3, KinError> {
        let readings = match given {
            Given::Position(c) => self.nominal.ik_tool_joints(&c, config)?.readings,
            Given::Readings(r) => r,
        };
        let q = self.truth.positions_from_readings(&readings);
        self.truth.check_range(&q, &q)?;
        Ok(self.truth.fk_tool_pose(&q, config, near)?.tcp)
    }

    /// Counts one target: its true error given as it is (`before`) and given `after`. A target
    /// the true machine cannot execute either way is counted in [`Verification::failed`]
    /// and left out of both figures.
    pub fn add(&mut self, target: &Vec3, config: Config, after: Given) {
        let before = self.executed(Given::Position(*target), config, target);
        let after = self.executed(after, config, target);
        match (before, after) {
            (Ok(b), Ok(a)) => {
                self.before.add(&(b - target));
                self.after.add(&(a - target));
            }
            _ => self.failed += 1,
        }
    }

    /// The true tool-point error at the targets given as they are, micrometres.
    pub fn before(&self) -> ErrorFigures {
        self.before.figures()
    }

    /// The true tool-point error at the targets given compensated, micrometres.
    pub fn after(&self) -> ErrorFigures {
        self.after.figures()
    }

    /// Targets the true machine could not execute (before or after), left out of the figures.
    pub fn failed(&self) -> usize {
        self.failed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tau_kin::AngleReading;

    fn perturbed() -> Machine {
        let mut g = LinkGeometry::nominal();
        g.links[0].length += 1.5e-3;
        g.links[2].platform.x -= 0.8e-3;
        g.links[4].base.z += 0.6e-3;
        g.tracks[1].encoder_offset = 0.4e-3;
        g.tool = Some(Vec3::new(0.0, 0.0, -0.15));
        Machine::Links(LinkModel::new(g).unwrap())
    }

    #[test]
    fn the_nominal_controller_given_the_command_puts_the_calibrated_tool_on_the_target() {
        let calibrated = perturbed();
        let nominal = default_nominal(&calibrated).unwrap();
        assert_eq!(nominal.tool_offset(), calibrated.tool_offset());
        let map = MachineMap::new(calibrated.clone(), nominal.clone()).unwrap();
        // The calibrated machine as the truth: the command executes exactly on it.
        let mut check = Verification::new(calibrated, nominal).unwrap();
        for t in [
            Vec3::new(1.3, 0.1, 0.9),
            Vec3::new(1.6, 0.3, 1.1),
            Vec3::new(1.0, -0.05, 0.8),
        ] {
            let c = map.command(&t, Config::default()).unwrap();
            assert!((c - t).norm() > 1e-4, "a millimetre-sized correction");
            assert!((c - t).norm() < 1e-2);
            check.add(&t, Config::default(), Given::Position(c));
            let r = map.carts(&t, Config::default()).unwrap();
            let got = check
                .executed(Given::Readings(r), Config::default(), &t)
                .unwrap();
            assert!((got - t).norm() < 1e-10, "{}", got - t);
        }
        assert_eq!(check.after().points, 3);
        assert!(check.after().max_um < 1e-4, "{:?}", check.after());
        assert!(check.before().rms_um > 100.0, "{:?}", check.before());
        assert_eq!(check.failed(), 0);
    }

    #[test]
    fn the_nominal_maps_onto_itself_and_families_must_agree() {
        let m = Machine::links_nominal();
        let map = MachineMap::new(m.clone(), m.clone()).unwrap();
        let t = Vec3::new(1.4, 0.15, 1.15);
        assert!((map.command(&t, Config::default()).unwrap() - t).norm() < 1e-12);
        let e = MachineMap::new(m, Machine::thesis(AngleReading::Radians)).unwrap_err();
        assert!(e.to_string().contains("thesis"), "{e}");
        let far = Vec3::new(1.4, 0.15, 9.0);
        assert!(matches!(
            map.command(&far, Config::default()),
            Err(KinError::Unreachable { .. })
        ));
        let (min, max) = default_table_box(&perturbed()).unwrap();
        let want = ([0.9, -0.1, 0.75], [1.9, 0.4, 1.25]);
        for a in 0..3 {
            assert!((min[a] - want.0[a]).abs() < 1e-15 && (max[a] - want.1[a]).abs() < 1e-15);
        }
        assert!(default_table_box(&Machine::thesis(AngleReading::Radians)).is_none());
    }
}
