//! The true accuracy of a calibrated geometry, and a nominal controller on the true machine.
//!
//! **True error of a platform point** (metres in, micrometres out). On `N` seeded cart
//! readings the true machine reaches (TCP positions uniform in a box, kept as in
//! [`session::reachable_poses`](super::session::reachable_poses)):
//!
//! ```text
//! reading   = q_true + offset_true                          (exact, no noise)
//! true      = point of FK_true(reading - offset_true)        (true machine, its own offset p)
//! predicted = point of FK_cal(reading - offset_cal)          (calibrated machine, its own p)
//! e_i       = predicted_i - true_i,   rms = sqrt(mean |e_i|^2),   max = max |e_i|
//! ```
//!
//! in the machine frame with no fit. With a [`FrameCheck`] (the calibration's estimated
//! tracker frame and the true one) the prediction is carried through the tracker, as a
//! calibration in the tracker's frame predicts the shots: `predicted -> T_true(T_est^-1(.))`.
//! The fitted figures are those after the best rigid motion `T` of the predictions onto the
//! true points, `e_i = T(predicted_i) - true_i` ([`fit_rigid`], Horn's quaternion method):
//! the part of the error no placement of the machine explains.
//!
//! **Compensation check** ([`executed_tool_point`]): a controller with the nominal
//! kinematics drives its encoders to `IK_nominal(C) + offset_nominal` for a command `C` of
//! its tool point; the true carts are those readings minus the true offsets, and the tool
//! lands at the point of `FK_true` with the true tool offset.
//!
//! All kinematics are this module's own ([`kinematics`](super::kinematics)); the FK of each
//! machine starts from the true pose, so both solve for the assembly the truth is in.

use super::V3;
use super::frame::{Frame, fit_rigid};
use super::geometry::Machine;
use super::kinematics::{Bits, Pose, fk, fk_readings, ik};
use super::session::{DEFAULT_BOX, reachable_poses};

/// Which point of the platform is evaluated; each machine uses its own offset for it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PlatformPoint {
    /// The TCP (offset zero).
    Tcp,
    /// The geometry's `tool`.
    Tool,
    /// The reflector of this name.
    Target(String),
}

impl PlatformPoint {
    /// Its offset in `m`'s platform frame, metres.
    pub fn offset(&self, m: &Machine) -> Result<V3, String> {
        match self {
            PlatformPoint::Tcp => Ok(V3::zeros()),
            PlatformPoint::Tool => m.tool.ok_or_else(|| "the geometry has no tool".to_string()),
            PlatformPoint::Target(name) => m
                .target(name)
                .ok_or_else(|| format!("the geometry has no target {name}")),
        }
    }
}

/// The estimated and the true tracker frame (`machine = R tracker + t`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameCheck {
    /// The frame the calibration estimated.
    pub estimated: Frame,
    /// The true frame.
    pub truth: Frame,
}

/// Where and how many readings are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccuracyOptions {
    /// Number of readings.
    pub count: usize,
    /// Seed of the positions.
    pub seed: u64,
    /// Box of TCP positions, metres.
    pub region: ([f64; 3], [f64; 3]),
    /// Configuration.
    pub bits: Bits,
    /// Largest condition number of the true `dq/dt`.
    pub max_condition: f64,
}

impl Default for AccuracyOptions {
    fn default() -> AccuracyOptions {
        AccuracyOptions {
            count: 200,
            seed: 1000,
            region: DEFAULT_BOX,
            bits: [1, 1, 1],
            max_condition: 50.0,
        }
    }
}

/// True errors of a platform point, micrometres.
#[derive(Clone, Debug, PartialEq)]
pub struct Accuracy {
    /// Number of readings evaluated.
    pub points: usize,
    /// RMS of `|predicted - true|`, no fit.
    pub rms_um: f64,
    /// Largest `|predicted - true|`, no fit.
    pub max_um: f64,
    /// RMS after the best rigid fit of the predictions onto the true points.
    pub fitted_rms_um: f64,
    /// Largest after that fit.
    pub fitted_max_um: f64,
    /// The fit (predicted to true).
    pub fit: Frame,
    /// Per reading, `predicted - true` (no fit).
    pub errors_um: Vec<V3>,
}

fn rms_max(errors: impl Iterator<Item = V3>) -> (f64, f64) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for e in errors {
        sum += e.norm_squared();
        max = max.max(e.norm());
        n += 1;
    }
    ((sum / n as f64).sqrt(), max)
}

/// `count` exact encoder readings of poses the true machine reaches (see [`AccuracyOptions`]),
/// with the true poses.
pub fn reachable_readings(
    truth: &Machine,
    opts: &AccuracyOptions,
) -> Result<Vec<([f64; 3], Pose)>, String> {
    let (poses, _) = reachable_poses(
        truth,
        opts.region,
        opts.bits,
        opts.max_condition,
        opts.count,
        opts.seed,
    )?;
    Ok(poses
        .into_iter()
        .map(|s| (truth.readings(s.q), s.pose))
        .collect())
}

/// The true error of `point` of the calibrated machine against the true machine (see the
/// module documentation).
pub fn true_accuracy(
    calibrated: &Machine,
    truth: &Machine,
    point: &PlatformPoint,
    frames: Option<&FrameCheck>,
    opts: &AccuracyOptions,
) -> Result<Accuracy, String> {
    let p_true = point.offset(truth)?;
    let p_cal = point.offset(calibrated)?;
    let through = frames.map(|f| f.truth.after(&f.estimated.inverse()));
    let mut truths = Vec::with_capacity(opts.count);
    let mut predicted = Vec::with_capacity(opts.count);
    for (readings, pose) in reachable_readings(truth, opts)? {
        let t = fk_readings(truth, readings, opts.bits, &pose)?;
        let c = fk_readings(calibrated, readings, opts.bits, &pose)
            .map_err(|e| format!("calibrated machine: {e}"))?;
        truths.push(t.point(&p_true));
        let x = c.point(&p_cal);
        predicted.push(through.map_or(x, |f| f.to_machine(&x)));
    }
    let fit = fit_rigid(&predicted, &truths);
    let errors_um: Vec<V3> = predicted
        .iter()
        .zip(&truths)
        .map(|(p, t)| (p - t) * 1e6)
        .collect();
    let (rms_um, max_um) = rms_max(errors_um.iter().copied());
    let (fitted_rms_um, fitted_max_um) = rms_max(
        predicted
            .iter()
            .zip(&truths)
            .map(|(p, t)| (fit.to_machine(p) - t) * 1e6),
    );
    Ok(Accuracy {
        points: truths.len(),
        rms_um,
        max_um,
        fitted_rms_um,
        fitted_max_um,
        fit,
        errors_um,
    })
}

/// [`true_accuracy`] of a calibrated geometry document (tau's 6-link JSON, read by
/// [`Machine::from_json`]).
pub fn true_accuracy_of_json(
    calibrated_json: &str,
    truth: &Machine,
    point: &PlatformPoint,
    frames: Option<&FrameCheck>,
    opts: &AccuracyOptions,
) -> Result<Accuracy, String> {
    let calibrated = Machine::from_json(calibrated_json)?;
    true_accuracy(&calibrated, truth, point, frames, opts)
}

/// Where the true machine puts its tool when a controller with the `nominal` kinematics is
/// commanded to put the tool at `command` (machine frame, metres) in configuration `bits`.
/// Without a `tool` a machine's tool point is its TCP.
pub fn executed_tool_point(
    nominal: &Machine,
    truth: &Machine,
    command: &V3,
    bits: Bits,
) -> Result<V3, String> {
    let tool_nominal = nominal.tool.unwrap_or_else(V3::zeros);
    let tool_true = truth.tool.unwrap_or_else(V3::zeros);
    let planned = ik(nominal, command, &tool_nominal, bits)?;
    let readings = nominal.readings(planned.q);
    let pose = fk(truth, truth.carts(readings), bits, &planned.pose)?;
    Ok(pose.point(&tool_true))
}

#[cfg(test)]
mod tests {
    use super::super::kinematics::rotation_from_vector;
    use super::super::session::{Perturbation, SessionOptions, perturbed_machine};
    use super::*;

    fn small() -> AccuracyOptions {
        AccuracyOptions {
            count: 60,
            ..AccuracyOptions::default()
        }
    }

    fn truth() -> Machine {
        perturbed_machine(
            &SessionOptions::default().nominal,
            &Perturbation::default(),
            4,
        )
    }

    /// A machine moved as a whole by the rigid motion `f` (the platform frame unchanged).
    fn moved(m: &Machine, f: &Frame) -> Machine {
        let mut out = m.clone();
        for t in &mut out.tracks {
            t.origin = f.to_machine(&t.origin);
            t.direction = f.rotation * t.direction;
        }
        for l in &mut out.links {
            l.base = f.rotation * l.base;
        }
        out
    }

    #[test]
    fn the_truth_has_no_error_and_the_nominal_has_millimetres() {
        let truth = truth();
        let json = truth.to_json("truth");
        for point in [
            PlatformPoint::Tcp,
            PlatformPoint::Tool,
            PlatformPoint::Target("R2".into()),
        ] {
            let a = true_accuracy_of_json(&json, &truth, &point, None, &small()).unwrap();
            assert_eq!(a.points, 60);
            assert!(a.max_um < 1e-4 && a.fitted_max_um < 1e-4, "{a:?}");
        }
        let nominal = SessionOptions::default().nominal;
        let a = true_accuracy(&nominal, &truth, &PlatformPoint::Tool, None, &small()).unwrap();
        eprintln!(
            "nominal vs truth, tool: rms {:.0} um, max {:.0} um; fitted rms {:.0} um",
            a.rms_um, a.max_um, a.fitted_rms_um
        );
        assert!(a.rms_um > 300.0 && a.max_um < 20_000.0, "{a:?}");
        assert!(a.fitted_rms_um < a.rms_um);
        let rms = (a.errors_um.iter().map(|e| e.norm_squared()).sum::<f64>() / 60.0).sqrt();
        assert!((rms - a.rms_um).abs() < 1e-9 * rms);
        assert!(
            true_accuracy(
                &nominal,
                &truth,
                &PlatformPoint::Target("R9".into()),
                None,
                &small()
            )
            .unwrap_err()
            .contains("R9")
        );
    }

    /// A calibration that places the whole machine 2 mm and 1 mrad off is wrong in the machine
    /// frame and right after a fit; with the tracker frame it would have estimated (the
    /// placement error moved into the frame), it is right as the tracker sees it.
    #[test]
    fn placement_errors_are_taken_up_by_the_fit_and_by_the_frame() {
        let truth = truth();
        let shift = Frame {
            rotation: rotation_from_vector(&V3::new(1e-3, -0.5e-3, 0.8e-3)),
            translation: V3::new(2e-3, -1e-3, 0.5e-3),
        };
        let placed = moved(&truth, &shift);
        let point = PlatformPoint::Target("R1".into());
        let a = true_accuracy(&placed, &truth, &point, None, &small()).unwrap();
        assert!(a.rms_um > 1000.0, "{a:?}");
        assert!(a.fitted_max_um < 1e-3, "{a:?}");
        assert!(
            (a.fit.after(&shift).rotation - crate::reference::M3::identity())
                .abs()
                .max()
                < 1e-9
        );

        let true_frame = Frame {
            rotation: rotation_from_vector(&V3::new(0.01, 0.02, 2.0)),
            translation: V3::new(-25.0, 12.0, 1.5),
        };
        // Shots y in the tracker frame: truth = T_true(y), placed = shift(truth) = shift T_true(y).
        let frames = FrameCheck {
            estimated: shift.after(&true_frame),
            truth: true_frame,
        };
        let b = true_accuracy(&placed, &truth, &point, Some(&frames), &small()).unwrap();
        assert!(b.max_um < 1e-3, "{b:?}");
        let wrong = FrameCheck {
            estimated: true_frame,
            truth: true_frame,
        };
        let c = true_accuracy(&placed, &truth, &point, Some(&wrong), &small()).unwrap();
        assert!((c.rms_um - a.rms_um).abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn a_nominal_controller_on_the_true_machine() {
        let nominal = SessionOptions::default().nominal;
        let c = V3::new(1.35, 0.12, 1.0);
        let exact = executed_tool_point(&nominal, &nominal, &c, [1, 1, 1]).unwrap();
        assert!((exact - c).norm() < 1e-12);

        let truth = truth();
        let off = executed_tool_point(&nominal, &truth, &c, [1, 1, 1]).unwrap();
        assert!((off - c).norm() > 1e-4);
        // Compensation by fixed-point iteration on the command: the executed point converges
        // to the wanted one, so the map is smooth and close to the identity.
        let mut command = c;
        for _ in 0..8 {
            let got = executed_tool_point(&nominal, &truth, &command, [1, 1, 1]).unwrap();
            command += c - got;
        }
        let got = executed_tool_point(&nominal, &truth, &command, [1, 1, 1]).unwrap();
        assert!((got - c).norm() < 1e-9, "{:e}", (got - c).norm());

        // Encoder offsets: a truth that differs only by them moves the carts by minus them.
        let mut shifted = nominal.clone();
        shifted.tracks[0].encoder_offset = 1e-3;
        let got = executed_tool_point(&nominal, &shifted, &c, [1, 1, 1]).unwrap();
        let readings = nominal.readings(
            ik(&nominal, &c, &nominal.tool.unwrap(), [1, 1, 1])
                .unwrap()
                .q,
        );
        let q = shifted.carts(readings);
        let want = fk(&nominal, q, [1, 1, 1], &Pose::at(c)).unwrap();
        assert!((got - want.point(&nominal.tool.unwrap())).norm() < 1e-12);
    }
}
