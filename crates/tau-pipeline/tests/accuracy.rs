//! Test support: the true TCP error of a calibrated machine against the machine it models, on a noise-free
//! workspace grid: what a calibration is for, measurable only in simulation.
//!
//! For each grid pose `t` (configuration `c`) the true machine's cart positions
//! `q = IK_true(t, c)` give its encoder readings `r = q + e_true`; the calibrated machine
//! turns the same readings into a TCP, `FK_cal(r - e_cal)`, and the error is
//!
//! ```text
//! e(t) = FK_cal(r - e_cal) - t                                   3-D, micrometres
//! rms_um = sqrt( sum_t |e(t)|^2 / N )
//! ```
//!
//! that is [`validate`] of the calibrated machine on noise-free measurements of the true one
//! ([`simulate`] with [`Noise::none`]).

use tau_data::PoseSpec;
use tau_error::workspace::random;
use tau_error::{Noise, PathError, Region, SimulateError, simulate};
use tau_kin::{Config, Machine};
use tau_plan::{ValidateError, ValidationReport, validate};

/// Grid poses whose kinematic condition number exceeds this are not used (the demo's
/// limit on measured poses).
pub const GRID_MAX_CONDITION: f64 = 50.0;

/// Why a true TCP error cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AccuracyError {
    /// The grid cannot be drawn.
    #[error("workspace grid: {0}")]
    Grid(#[from] PathError),
    /// The true machine cannot reach a grid pose.
    #[error("true machine: {0}")]
    Truth(#[from] SimulateError),
    /// The calibrated machine has no TCP for a grid pose.
    #[error("calibrated machine: {0}")]
    Calibrated(#[from] ValidateError),
}

/// `n` seeded random poses of `machine` in `region` (configuration 1,1,1, condition number at
/// most [`GRID_MAX_CONDITION`]): the workspace grid of [`true_tcp_error`].
pub fn random_workspace_poses(
    machine: &Machine,
    region: &Region,
    n: usize,
    seed: u64,
) -> Result<Vec<PoseSpec>, AccuracyError> {
    Ok(random(
        machine,
        region,
        n,
        Config::THESIS_DEFAULT,
        GRID_MAX_CONDITION,
        seed,
    )?)
}

/// The TCP error of `calibrated` against `truth` on the noise-free `grid` (see the module
/// docs), micrometres.
pub fn true_tcp_error(
    calibrated: &Machine,
    truth: &Machine,
    grid: &[PoseSpec],
) -> Result<ValidationReport, AccuracyError> {
    let exact = simulate(truth, grid, &Noise::none(), 0)?;
    Ok(validate(calibrated, &exact)?)
}

mod tests {
    use super::*;
    use tau_error::{Perturbation, perturbed_machine};
    use tau_kin::links::LinkModel;

    /// The machine against itself has no error (to the IK/FK round trip); the nominal against a machine whose only
    /// error is one encoder offset of 0.3 mm is off by exactly the cart's TCP motion of 0.3 mm:
    /// at the platform a cart shift moves the TCP by `dt/dq` times it (finite difference of
    /// the true machine's FK).
    #[test]
    fn an_encoder_offset_error_shows_as_its_tcp_motion() {
        let truth = Machine::links_nominal();
        let grid = random_workspace_poses(&truth, &Region::links_default(), 50, 3).unwrap();
        // IK then FK of the same machine: zero to the solvers' precision.
        assert!(true_tcp_error(&truth, &truth, &grid).unwrap().rms_um < 1e-6);
        let mut g = perturbed_machine(0, &Perturbation::default());
        g.tracks[0].encoder_offset += 3e-4;
        let shifted = Machine::Links(LinkModel::new(g).unwrap());
        let report = true_tcp_error(&truth, &shifted, &grid).unwrap();
        for (p, e) in grid.iter().zip(&report.per_pose_um) {
            let q = shifted.ik(&p.tcp, p.config).unwrap();
            // The nominal reads the readings q + e + 0.3 mm with offset e: carts at q + 0.3 mm.
            let mut q1 = q;
            q1[0] += 3e-4;
            let t = truth.fk(&q1, p.config, &p.tcp).unwrap();
            for a in 0..3 {
                assert!(((t - p.tcp)[a] * 1e6 - e[a]).abs() < 1e-6, "{e:?}");
            }
        }
        assert!(report.rms_um > 100.0, "{}", report.rms_um);
    }
}
