//! The thesis's calibration problem: its paths (Eq. 5.1-5.5), its fitness (appendix
//! `fitness_function`) as a [`tau_opt::Objective`] and as a [`tau_opt::LeastSquares`] problem,
//! and the settings of its Simulations 1-9 (Tables 6.1-6.3).
//!
//! ## The fitness
//! With `z_ij` the "measured" cart position of actuator j at pose i (IK with the nominal
//! lengths `[L1, L2_1, L3_1] = [1.25, 1.09, 1.25]` m) and `zhat_ij(x)` the IK with trial
//! lengths `x`, both in configuration `1,1,1` and the same
//! [`AngleReading`](tau_kin::AngleReading):
//!
//! ```text
//! E_j(x) = sqrt( (1/n) sum_i (z_ij - zhat_ij(x))^2 )     per actuator j = 1..3, metres
//! f(x)   = E_1 + E_2 + E_3                                 ("Final RMSE" of Tables 6.1-6.3)
//! ```
//!
//! The appendix maximises `fitness = -sum(E)` (MATLAB `mean` of a matrix is per column;
//! docs/thesis-findings.md, item 6); [`ThesisFitness`] minimises `f = -fitness`. Eq. 6.1 of
//! the text differs from the code; the printed tables follow the code.
//!
//! ## The sentinel
//! The appendix replaces every non-real `q` by `9e9`, both in the "measured" `z` (computed once
//! with the nominal lengths) and in `zhat`. [`Sentinel::Thesis9e9`] reproduces that: an arm
//! that cannot reach gives `9e9` for its actuator, a platform angle that is not real (the arc
//! cosine of a value outside [-1, 1]) gives `9e9` for all three actuators (the rotation matrix
//! is then complex and every pin with it), and an imaginary `LauxXZ` is replaced by its real
//! part 0 as `betafunction` does. Where both `z` and `zhat` are `9e9` the difference is 0 and
//! the cell silently drops out of the fitness (the circle's 4th point for arm 2,
//! docs/thesis-findings.md, item 8); where only one is, the error is about `9e9`.
//! [`Sentinel::Exclude`] is the honest form: a pose the nominal machine cannot reach is
//! excluded from the measured set up front (and reported by [`ThesisFitness::excluded`]).
//! The sentinel then only ever stands in `zhat`, against a real measured value, where it is
//! a plain penalty (about `9e9 / sqrt(n)` per unreachable cell) that keeps the direct search
//! away from trial lengths that cannot reach the path; it can no longer hide a cell.
//! The least-squares form ([`ThesisLeastSquares`]) instead reports such trial lengths as
//! infeasible.
//!
//! ## Speed
//! The per-pose quantities that do not depend on the lengths (pin offsets, squared y distances,
//! `Z - Db.z`) are computed once; an evaluation does, per pose, 2 square roots and a division
//! for the platform angle and one square root per arm, plus 3 square roots for the `E_j`. The
//! IK is tau-kin's own ([`tau_kin::thesis::PoseBlock`] for [`ThesisFitness::rmse`],
//! [`tau_kin::thesis::ModelTerms::pose_q`] pose by pose), so `zhat` equals
//! [`ThesisModel::ik`](tau_kin::ThesisModel::ik) bit for bit (tested).
//!
//! ## Files
//! The calibration paths and the path tables (`paths`, from tau-kin's
//! [`ThesisPath`](tau_kin::thesis::ThesisPath)), Simulations 1-9 (`simulations`), the fitness
//! (`fitness`) and its least-squares form (`least_squares`). The printed path tables are in
//! tau-kin ([`tau_kin::thesis::PRINTED_LINE_ENC`] and the others), whose tests use them too.

mod fitness;
mod least_squares;
mod paths;
mod simulations;

pub use fitness::{ExcludedPose, Sentinel, ThesisError, ThesisFitness};
pub use least_squares::ThesisLeastSquares;
pub use paths::{PathKind, Pose, circle_table, line_table};
pub use simulations::{NOMINAL_LENGTHS, Printed, SIMULATIONS, Simulation};
