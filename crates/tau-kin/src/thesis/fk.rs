//! Forward kinematics of the thesis model: damped Newton and continuation on the IK, from one
//! guess or from a documented grid of starts.

use super::{ThesisModel, check_finite_point};
use crate::{Config, KinError, Point, Vec3};

/// One forward-kinematics solution with its distance from the starting guess.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkSolution {
    /// TCP position, metres.
    pub tcp: Vec3,
    /// Distance from the guess, metres.
    pub distance: f64,
}

/// The largest residual, metres, that forward kinematics accepts as converged.
pub const FK_TOLERANCE_M: f64 = 1e-12;
const FK_MAX_ITERATIONS: usize = 200;
/// The longest step damped Newton takes, metres: it keeps the iteration near the guess, where
/// several assembly modes lie close together (the thesis reading turns the platform by up to
/// 45 rad per metre of z).
const FK_MAX_STEP_M: f64 = 0.02;

impl ThesisModel {
    /// The default FK start: the middle of the thesis workspace (the line path of Eq. 5.1 runs
    /// x 0.84..2.1, y 0..0.54, z 0.865..1.45).
    pub const DEFAULT_FK_START: [f64; 3] = [1.4, 0.25, 1.1];

    /// Forward kinematics: the TCP position that gives cart positions `q` in `config`, reached
    /// from the guess `near` (default [`Self::DEFAULT_FK_START`]).
    ///
    /// A parallel machine has several assembly modes; the solution returned is one reached
    /// from the guess, two ways: damped Newton, and continuation (where the IK is defined at
    /// the guess, the cart positions move in steps from `IK(guess)` to `q` and the TCP is
    /// followed by Newton's method, each step accepted only if Newton contracts). Of the two,
    /// the one nearer the guess is returned. In the thesis reading, where several modes lie
    /// within centimetres of each other and Newton's basins are small, use [`Self::fk_all`].
    pub fn fk(&self, q: &Vec3, config: Config, near: Option<&Vec3>) -> Result<Vec3, KinError> {
        check_finite_point(q, "cart positions")?;
        let guess = near
            .copied()
            .unwrap_or_else(|| Vec3::from(Self::DEFAULT_FK_START));
        check_finite_point(&guess, "FK start")?;
        match self.solve_from(&guess, q, config) {
            (Ok(a), Some(b)) if (b - guess).norm() < (a - guess).norm() => Ok(b),
            (Ok(a), _) => Ok(a),
            (Err(_), Some(b)) => Ok(b),
            (Err(e), None) => Err(e),
        }
    }

    /// The solutions reached from `start` by damped Newton and by continuation.
    fn solve_from(
        &self,
        start: &Vec3,
        q: &Vec3,
        config: Config,
    ) -> (Result<Vec3, KinError>, Option<Vec3>) {
        let direct = self.newton(start, q, config, FK_MAX_ITERATIONS, true, FK_MAX_STEP_M);
        let followed = self
            .ik(start, config)
            .ok()
            .and_then(|q0| self.follow(start, &q0, q, config))
            .and_then(|t| {
                self.newton(&t, q, config, FK_MAX_ITERATIONS, true, FK_MAX_STEP_M)
                    .ok()
            });
        (direct, followed)
    }

    /// Follows the TCP from `t0` (where IK = `q0`) as the cart positions move to `q`.
    fn follow(&self, t0: &Vec3, q0: &Vec3, q: &Vec3, config: Config) -> Option<Vec3> {
        let (mut s, mut ds, mut t) = (0.0f64, 1.0f64, *t0);
        while s < 1.0 {
            let s_new = (s + ds).min(1.0);
            let target = q0 + (q - q0) * s_new;
            match self.newton(&t, &target, config, 8, false, f64::INFINITY) {
                Ok(t_new) => {
                    (s, t) = (s_new, t_new);
                    ds *= 2.0;
                }
                Err(_) => {
                    ds *= 0.5;
                    if ds < 1e-4 {
                        return None;
                    }
                }
            }
        }
        Some(t)
    }

    /// Newton's method on `IK(t) = q` from `t0`. With `damped`, steps are cut to
    /// `FK_MAX_STEP_M` and halved while the IK is undefined at the new point or the residual
    /// does not decrease, and the iteration
    /// goes on to the limit of double precision; without it, every step must be a full step
    /// that at least halves the one before (the iteration contracts) and the residual must
    /// fall below 1e-10 m within `max_iterations`.
    fn newton(
        &self,
        t0: &Vec3,
        q: &Vec3,
        config: Config,
        max_iterations: usize,
        damped: bool,
        max_step: f64,
    ) -> Result<Vec3, KinError> {
        let mut t = *t0;
        let (qt, mut jac, _) = self.ik_jacobians(&t, config)?;
        let mut r = qt - q;
        let mut iterations = 0;
        let mut last_step = f64::INFINITY;
        let not_converged = |iterations, residual_m| KinError::NotConverged {
            solver: "forward kinematics",
            iterations,
            residual_m,
        };
        while iterations < max_iterations && r.amax() > 0.0 {
            if !damped && r.amax() <= 1e-10 {
                return Ok(t);
            }
            iterations += 1;
            let singular = |condition| KinError::Singular {
                solver: "forward kinematics",
                at: Point::from(&t),
                condition,
            };
            let sv = jac.singular_values();
            let (smax, smin) = (sv.max(), sv.min());
            if smin.is_nan() || smin <= 1e-12 * smax {
                return Err(singular(smax / smin));
            }
            let step = jac.lu().solve(&r).ok_or_else(|| singular(f64::INFINITY))?;
            if !damped {
                let size = step.norm();
                if size > 0.5 * last_step {
                    return Err(not_converged(iterations, r.amax()));
                }
                last_step = size;
                t -= step;
                let (qc, jc, _) = self.ik_jacobians(&t, config)?;
                (jac, r) = (jc, qc - q);
                continue;
            }
            let mut lambda = (max_step / step.norm()).min(1.0);
            let mut accepted = false;
            while lambda > 1e-8 {
                let cand = t - step * lambda;
                if let Ok((qc, jc, _)) = self.ik_jacobians(&cand, config) {
                    let rc = qc - q;
                    if rc.amax() < r.amax() {
                        (t, jac, r, accepted) = (cand, jc, rc, true);
                        break;
                    }
                }
                lambda *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        let tolerance = if damped { FK_TOLERANCE_M } else { 1e-10 };
        if r.amax() <= tolerance {
            Ok(t)
        } else {
            Err(not_converged(iterations, r.amax()))
        }
    }

    /// The documented FK starts of [`Self::fk_all`]: a 5 x 3 x 4 grid over x 0.4..2.4,
    /// y -0.4..0.4, z 0.3..1.5 (metres), after the guess itself.
    pub fn fk_starts(near: &Vec3) -> Vec<Vec3> {
        let mut starts = vec![*near];
        for x in [0.4, 0.9, 1.4, 1.9, 2.4] {
            for y in [-0.4, 0.0, 0.4] {
                for z in [0.3, 0.7, 1.1, 1.5] {
                    starts.push(Vec3::new(x, y, z));
                }
            }
        }
        starts
    }

    /// Every FK solution reached from [`Self::fk_starts`] (by damped Newton and by
    /// continuation, see [`Self::fk`]), distinct to 1e-8 m, nearest to the guess first.
    pub fn fk_all(&self, q: &Vec3, config: Config, near: Option<&Vec3>) -> Vec<FkSolution> {
        let guess = near
            .copied()
            .unwrap_or_else(|| Vec3::from(Self::DEFAULT_FK_START));
        let mut found: Vec<FkSolution> = Vec::new();
        if check_finite_point(q, "cart positions").is_err() {
            return found;
        }
        for start in Self::fk_starts(&guess) {
            let (direct, followed) = self.solve_from(&start, q, config);
            for t in [direct.ok(), followed].into_iter().flatten() {
                if found.iter().all(|s| (s.tcp - t).amax() > 1e-8) {
                    found.push(FkSolution {
                        tcp: t,
                        distance: (t - guess).norm(),
                    });
                }
            }
        }
        found.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        found
    }
}
