//! The damped Newton iteration shared by the 6-link IK and FK.

use super::NEWTON_TOL_M;
use crate::linalg::solve6;
use crate::{KinError, Point};
use nalgebra::{Matrix6, Vector6};

/// Iterations allowed; from the closed-form starts the iteration converges quadratically in
/// 2-5 steps, so running out means the start was in another basin or the pose is singular.
pub(super) const MAX_ITERATIONS: usize = 30;

/// Residuals at or below this are rounding noise (a few ulps of the ~2 m joint coordinates);
/// the iteration stops polishing there.
const POLISHED_M: f64 = 1e-14;

/// The largest step component allowed (metres or radians); a longer Newton step is scaled
/// down, because a step that long means the linearisation is far from valid.
const MAX_STEP: f64 = 0.25;

/// Condition numbers above this are treated as singular: the Newton step would be rounding
/// noise amplified beyond the 1e-12 m tolerance.
pub(super) const SINGULAR_CONDITION: f64 = 1e13;

/// Newton on six equations in six unknowns. `eval` gives the residuals and their Jacobian
/// with respect to the increment that `apply` adds to the state. Stops when the largest
/// residual is below [`POLISHED_M`], or below [`NEWTON_TOL_M`] and no longer falling.
pub(super) fn newton<S>(
    solver: &'static str,
    at: Point,
    state: &mut S,
    mut eval: impl FnMut(&S) -> Result<(Vector6<f64>, Matrix6<f64>), KinError>,
    mut apply: impl FnMut(&mut S, &Vector6<f64>),
) -> Result<usize, KinError> {
    let mut previous = f64::INFINITY;
    let mut rmax = f64::INFINITY;
    for it in 0..=MAX_ITERATIONS {
        let (r, j) = eval(state)?;
        rmax = r.amax();
        if !rmax.is_finite() {
            break;
        }
        if rmax <= POLISHED_M || (rmax <= NEWTON_TOL_M && rmax > 0.25 * previous) {
            return Ok(it);
        }
        if it == MAX_ITERATIONS {
            break;
        }
        previous = rmax;
        let mut step =
            solve6(&j, &(-r), SINGULAR_CONDITION).map_err(|condition| KinError::Singular {
                solver,
                at,
                condition,
            })?;
        let longest = step.amax();
        if longest > MAX_STEP {
            step *= MAX_STEP / longest;
        }
        apply(state, &step);
    }
    Err(KinError::NotConverged {
        solver,
        iterations: MAX_ITERATIONS,
        residual_m: rmax,
    })
}
