//! Bounded, rank-aware Levenberg-Marquardt for `min sum_i r_i(x)^2`.
//!
//! The iteration is Moré's trust-region form of Levenberg-Marquardt as in MINPACK `lmder`
//! (Moré, "The Levenberg-Marquardt algorithm: implementation and theory", Lecture Notes in
//! Mathematics 630, 1978; Moré, Garbow and Hillstrom, MINPACK-1, ANL-80-74, 1980):
//!
//! - Marquardt scaling: `D = diag(d_j)`, `d_j` the largest Euclidean norm of Jacobian column j
//!   seen so far (1 for a zero column), so the method does not depend on the parameters' units;
//! - step: `p = -(JᵀJ + λ DᵀD)⁺ Jᵀ r` with λ >= 0 chosen so that `|D p| ≈ Δ` (within 10 %,
//!   MINPACK's rule) or λ = 0 when the Gauss-Newton step is already inside the trust region.
//!   The step is computed from the SVD `J D⁻¹ = U S Vᵀ` (faer):
//!   `D p = -Σ_i v_i s_i (u_iᵀ r) / (s_i² + λ)`, summed over the singular values
//!   `s_i > rank_rtol * s_1` only (truncated SVD: the rank-aware step; faer's plain SVD solve
//!   has no such cut-off), and λ solves the secular equation by safeguarded Newton on
//!   `1/|D p(λ)| - 1/Δ` (Hebden 1973; Moré 1978);
//! - acceptance and radius update: MINPACK's ratio of actual to predicted reduction
//!   (`ρ >= 1e-4` accepts; `ρ <= 1/4` shrinks Δ; `ρ >= 3/4` or λ = 0 sets `Δ = 2 |D p|`);
//! - stopping (MINPACK's tests): ftol on the relative actual and predicted reduction of `|r|²`,
//!   xtol on `Δ <= xtol |D x|`, gtol on `max_j |J_jᵀ r| / (|J_j| |r|)`, and the evaluation budget.
//!
//! Bounds (an addition to MINPACK): an active-set projection. A coordinate on a bound whose
//! gradient `(Jᵀ r)_j` points out of the box is held fixed for the iteration, the subproblem
//! is solved in the free coordinates, the trial point is projected onto the box, and the
//! predicted reduction is that of the projected step `|r|² - |r + J p|²`.
//!
//! A residual evaluation that fails ([`EvalError`](crate::EvalError)) or returns a non-finite
//! entry is a rejected step (`|r(x + p)| = +∞`): Δ shrinks tenfold and the solver goes on.
//!
//! Jacobians: the problem's analytic Jacobian where it provides one, else central differences
//! with step `h_j = fd_step * max(|x_j|, 1)`, one-sided (or shortened) at the bounds.
//!
//! At the solution: the covariance `σ² (JᵀJ)⁻¹` and the numerical rank by
//! [`covariance`](crate::covariance()) (σ² = |r|² / (m - n); the pseudo-inverse on the
//! numerical range of the column-equilibrated Jacobian, cut at `rank_rtol`), carried in the
//! result's [`SolverResult::covariance`]; the singular values of the unscaled Jacobian are
//! reported beside it so the caller can decide what a rank deficiency means.

use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::counter::Counter;
use crate::covariance::{Covariance, covariance, variance_factor};
use crate::error::{EvalError, OptError};
use crate::problem::{Bounds, LeastSquares, clamp1, sum_sq};
use crate::result::{SolverResult, StopReason};

/// Options of [`levenberg_marquardt`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LmOptions {
    /// Relative reduction tolerance of `|r|²` (actual and predicted).
    pub ftol: f64,
    /// Relative step tolerance: stop when `Δ <= xtol |D x|`.
    pub xtol: f64,
    /// Gradient tolerance on the cosine between r and each Jacobian column.
    pub gtol: f64,
    /// Budget of residual-vector evaluations (finite-difference ones included). The solver
    /// never starts a trial or a finite-difference Jacobian that would exceed it; the final
    /// Jacobian for the covariance (2n evaluations by finite differences, after the stop) may.
    pub max_evaluations: usize,
    /// Relative cut-off for singular values (step and covariance).
    pub rank_rtol: f64,
    /// Initial trust radius factor: `Δ₀ = step_bound |D x₀|` (or `step_bound` if that is 0).
    pub step_bound: f64,
    /// Marquardt scaling by the Jacobian column norms (`false`: D = I).
    pub scale: bool,
    /// Relative step of the central differences.
    pub fd_step: f64,
    /// Stop as soon as `|r|² <= target`.
    pub target: Option<f64>,
    /// Record one trace entry per trial point.
    pub record_trace: bool,
}

impl Default for LmOptions {
    /// ftol = xtol = 1e-12, gtol = 1e-12, 10 000 evaluations, rank_rtol = 1e-10,
    /// step_bound = 100 (MINPACK's factor), scaling on, fd_step = ε^(1/3) ≈ 6.06e-6.
    fn default() -> Self {
        Self {
            ftol: 1e-12,
            xtol: 1e-12,
            gtol: 1e-12,
            max_evaluations: 10_000,
            rank_rtol: 1e-10,
            step_bound: 100.0,
            scale: true,
            fd_step: f64::EPSILON.cbrt(),
            target: None,
            record_trace: true,
        }
    }
}

/// What [`levenberg_marquardt`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LmResult {
    /// Best point, `|r|²`, counts, stop reason, trace and covariance. `evaluations` counts
    /// residual-vector evaluations, finite-difference ones and the final Jacobian included;
    /// `iterations` counts Jacobian evaluations (outer iterations); the trace has one entry per
    /// trial point (x₀ first), not per finite-difference evaluation. The covariance
    /// (`σ² (JᵀJ)⁻¹`, pseudo-inverse on the numerical range, with σ² and the numerical rank of
    /// the equilibrated Jacobian) is always `Some`; its matrix is `None` when m <= n or the
    /// Jacobian is zero or could not be computed at the solution.
    pub solution: SolverResult,
    /// Singular values of the unscaled Jacobian at the solution, largest first.
    pub singular_values: Vec<f64>,
    /// Jacobian at the solution, m x n row-major (empty if it could not be computed).
    pub jacobian: Vec<f64>,
    /// Residuals at the solution.
    pub residuals: Vec<f64>,
    /// Calls of the problem's analytic Jacobian.
    pub jacobian_evaluations: usize,
}

/// Central-difference Jacobian (row-major m x n) of `p` at `x`, step
/// `h_j = rel_step * max(|x_j|, 1)`. Inside `bounds` the two points are clipped to the box
/// (one-sided difference at a bound, zero column for a fixed coordinate).
pub fn numerical_jacobian(
    p: &impl LeastSquares,
    x: &[f64],
    bounds: Option<&Bounds>,
    rel_step: f64,
) -> Result<Vec<f64>, EvalError> {
    let m = p.residual_count();
    let mut r0 = vec![0.0; m];
    p.residuals(x, &mut r0)?;
    check_finite(&r0)?;
    let mut jac = vec![0.0; m * x.len()];
    fd_jacobian(
        p,
        x,
        &r0,
        bounds,
        rel_step,
        &mut jac,
        &mut Counter::new(0, false),
    )?;
    Ok(jac)
}

fn check_finite(v: &[f64]) -> Result<(), EvalError> {
    match v.iter().position(|a| !a.is_finite()) {
        Some(index) => Err(EvalError::NonFinite { index }),
        None => Ok(()),
    }
}

fn fd_jacobian(
    p: &impl LeastSquares,
    x: &[f64],
    r0: &[f64],
    bounds: Option<&Bounds>,
    rel_step: f64,
    jac: &mut [f64],
    counter: &mut Counter,
) -> Result<(), EvalError> {
    let n = x.len();
    let m = r0.len();
    let mut xt = x.to_vec();
    let mut rp = vec![0.0; m];
    let mut rm = vec![0.0; m];
    for j in 0..n {
        let h = rel_step * x[j].abs().max(1.0);
        let (mut a, mut b) = (x[j] - h, x[j] + h);
        if let Some(bd) = bounds {
            a = a.max(bd.lower()[j]);
            b = b.min(bd.upper()[j]);
        }
        // Evaluate at the representable points actually used, so the divisor is exact.
        let (ra, rb): (&[f64], &[f64]) = match (a < x[j], b > x[j]) {
            (true, true) => {
                xt[j] = a;
                p.residuals(&xt, &mut rm)?;
                xt[j] = b;
                p.residuals(&xt, &mut rp)?;
                counter.count(2);
                (&rm, &rp)
            }
            (false, true) => {
                a = x[j];
                xt[j] = b;
                p.residuals(&xt, &mut rp)?;
                counter.count(1);
                (r0, &rp)
            }
            (true, false) => {
                b = x[j];
                xt[j] = a;
                p.residuals(&xt, &mut rm)?;
                counter.count(1);
                (&rm, r0)
            }
            (false, false) => {
                for i in 0..m {
                    jac[i * n + j] = 0.0;
                }
                continue;
            }
        };
        check_finite(ra)?;
        check_finite(rb)?;
        let d = b - a;
        for i in 0..m {
            jac[i * n + j] = (rb[i] - ra[i]) / d;
        }
        xt[j] = x[j];
    }
    Ok(())
}

/// Dispatches evaluations of the problem and counts them in the run's [`Counter`].
struct Evaluator<'a, P> {
    p: &'a P,
    bounds: Option<&'a Bounds>,
    fd_step: f64,
    counter: Counter,
    /// Whether the problem has an analytic Jacobian; known after the first call.
    analytic: Option<bool>,
}

impl<P: LeastSquares> Evaluator<'_, P> {
    fn residuals(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        self.counter.count(1);
        self.p.residuals(x, r)?;
        check_finite(r)
    }

    /// Residual evaluations so far.
    fn evaluations(&self) -> usize {
        self.counter.evaluations
    }

    /// Residual evaluations the next Jacobian will cost: 2n by finite differences, 0 with an
    /// analytic Jacobian (unknown before the first call, then taken as 0).
    fn jacobian_cost(&self) -> usize {
        if self.analytic == Some(false) {
            2 * self.p.dim()
        } else {
            0
        }
    }

    /// The analytic Jacobian if the problem has one, else central differences around `r`.
    fn jacobian(&mut self, x: &[f64], r: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        let analytic = self.p.jacobian(x, jac);
        self.analytic = Some(analytic.is_some());
        match analytic {
            Some(res) => {
                self.counter.count_jacobian();
                res?;
                check_finite(jac)
            }
            None => fd_jacobian(
                self.p,
                x,
                r,
                self.bounds,
                self.fd_step,
                jac,
                &mut self.counter,
            ),
        }
    }
}

/// Truncated SVD of an m x q matrix given column by column through `entry`.
struct TruncSvd {
    /// Singular values kept (`s_i > rtol s_1`, `s_i > 0`).
    s: Vec<f64>,
    /// Left vectors kept, column-major m x k.
    u: Vec<f64>,
    /// Right vectors kept, column-major q x k.
    v: Vec<f64>,
}

fn truncated_svd(
    m: usize,
    q: usize,
    rtol: f64,
    entry: impl Fn(usize, usize) -> f64,
) -> Option<TruncSvd> {
    let a = Mat::<f64>::from_fn(m, q, entry);
    let svd = a.thin_svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let p = m.min(q);
    let mut all: Vec<f64> = (0..p).map(|i| s[i]).collect();
    let cut = all.first().copied().unwrap_or(0.0) * rtol;
    let k = all.iter().take_while(|&&si| si > cut && si > 0.0).count();
    let mut uu = Vec::with_capacity(m * k);
    let mut vv = Vec::with_capacity(q * k);
    for l in 0..k {
        uu.extend((0..m).map(|i| u[(i, l)]));
        vv.extend((0..q).map(|i| v[(i, l)]));
    }
    all.truncate(k);
    Some(TruncSvd {
        s: all,
        u: uu,
        v: vv,
    })
}

/// Solves the trust-region subproblem in scaled variables: returns (λ, z) with
/// `z = -Σ v_i a_i / (s_i² + λ)`, `a_i = s_i (u_iᵀ r)`, and `|z|` within 10 % of Δ unless
/// λ = 0 (Gauss-Newton step inside the region).
fn lm_parameter(svd: &TruncSvd, a: &[f64], delta: f64, lambda_prev: f64) -> f64 {
    let psi = |lam: f64| -> f64 {
        svd.s
            .iter()
            .zip(a)
            .map(|(&s, &ai)| {
                let t = ai / (s * s + lam);
                t * t
            })
            .sum::<f64>()
            .sqrt()
    };
    // d|z|/dλ = -Σ a_i² / (s_i² + λ)³ / |z|
    let dpsi = |lam: f64, ps: f64| -> f64 {
        -svd.s
            .iter()
            .zip(a)
            .map(|(&s, &ai)| ai * ai / (s * s + lam).powi(3))
            .sum::<f64>()
            / ps
    };
    let psi0 = psi(0.0);
    if psi0 <= 1.1 * delta {
        return 0.0;
    }
    // Upper bound: |z(λ)| <= |Jₛᵀ r| / λ, so λ = |Jₛᵀ r| / Δ gives |z| <= Δ.
    let mut hi = a.iter().map(|t| t * t).sum::<f64>().sqrt() / delta;
    // Lower bound: one Newton step on 1/|z| - 1/Δ from λ = 0 (1/|z| is concave in λ).
    let mut lo = (psi0 / -dpsi(0.0, psi0)) * (psi0 / delta - 1.0);
    if !(lo.is_finite() && lo > 0.0) {
        lo = 0.0;
    }
    let mut lam = lambda_prev;
    if !(lam > lo && lam < hi) {
        lam = if lo > 0.0 { lo } else { 1e-3 * hi };
    }
    for _ in 0..60 {
        let ps = psi(lam);
        let phi = ps - delta;
        if phi.abs() <= 0.1 * delta {
            break;
        }
        if phi < 0.0 {
            hi = hi.min(lam);
        } else {
            lo = lo.max(lam);
        }
        let step = (ps / -dpsi(lam, ps)) * (ps / delta - 1.0);
        let next = lam + step;
        lam = if next > lo && next < hi && next.is_finite() {
            next
        } else if lo > 0.0 {
            (lo * hi).sqrt()
        } else {
            1e-3 * hi
        };
    }
    lam
}

/// Minimises `sum r_i(x)^2` from `x0` by Levenberg-Marquardt (see the module docs), inside
/// `bounds` if given (`x0` must then lie in the box).
pub fn levenberg_marquardt(
    p: &impl LeastSquares,
    x0: &[f64],
    bounds: Option<&Bounds>,
    opts: &LmOptions,
) -> Result<LmResult, OptError> {
    let n = p.dim();
    let m = p.residual_count();
    if n == 0 {
        return Err(OptError::ZeroDimension);
    }
    if m == 0 {
        return Err(OptError::DimensionMismatch {
            what: "residual count",
            expected: 1,
            got: 0,
        });
    }
    if x0.len() != n {
        return Err(OptError::DimensionMismatch {
            what: "start point",
            expected: n,
            got: x0.len(),
        });
    }
    if let Some(b) = bounds {
        if b.dim() != n {
            return Err(OptError::DimensionMismatch {
                what: "bounds",
                expected: n,
                got: b.dim(),
            });
        }
        b.check_point(x0, 0)?;
    } else if let Some((index, &value)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(OptError::NonFiniteStart { index, value });
    }
    for (name, v) in [
        ("ftol", opts.ftol),
        ("xtol", opts.xtol),
        ("gtol", opts.gtol),
        ("rank_rtol", opts.rank_rtol),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(OptError::InvalidOption {
                name,
                reason: format!("must be finite and >= 0, got {v}"),
            });
        }
    }
    for (name, v) in [("step_bound", opts.step_bound), ("fd_step", opts.fd_step)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(OptError::InvalidOption {
                name,
                reason: format!("must be finite and > 0, got {v}"),
            });
        }
    }
    crate::common::check_target(opts.target)?;
    if opts.max_evaluations == 0 {
        return Err(OptError::BudgetTooSmall {
            max_evaluations: 0,
            population: 1,
        });
    }

    let mut ev = Evaluator {
        p,
        bounds,
        fd_step: opts.fd_step,
        counter: Counter::new(0, opts.record_trace),
        analytic: None,
    };
    let mut x = x0.to_vec();
    let mut r = vec![0.0; m];
    if let Err(source) = ev.residuals(&x, &mut r) {
        return Err(OptError::StartNotEvaluable { source });
    }
    let mut fnorm = sum_sq(&r).sqrt();
    ev.counter.record(fnorm * fnorm);

    let epsmch = f64::EPSILON;
    let mut jac = vec![0.0; m * n];
    let mut jac_current = false;
    let mut diag = vec![1.0; n];
    let mut delta = 0.0;
    let mut xnorm = 0.0;
    let mut lambda = 0.0;
    let mut iterations = 0;
    let mut x_trial = vec![0.0; n];
    let mut r_trial = vec![0.0; m];
    let mut step = vec![0.0; n];
    let mut jp = vec![0.0; m];

    let stop = 'outer: loop {
        if opts.target.is_some_and(|t| fnorm * fnorm <= t) {
            break StopReason::TargetReached;
        }
        if ev.evaluations() + ev.jacobian_cost() >= opts.max_evaluations {
            break StopReason::MaxEvaluations;
        }
        if ev.jacobian(&x, &r, &mut jac).is_err() {
            break StopReason::EvaluationFailed;
        }
        jac_current = true;
        iterations += 1;

        // Gradient of |r|²/2 and the active set.
        let mut g = vec![0.0; n];
        for i in 0..m {
            for j in 0..n {
                g[j] += jac[i * n + j] * r[i];
            }
        }
        let free: Vec<usize> = (0..n)
            .filter(|&j| match bounds {
                None => true,
                Some(b) => {
                    let (lo, hi) = (b.lower()[j], b.upper()[j]);
                    !(lo == hi || (x[j] <= lo && g[j] > 0.0) || (x[j] >= hi && g[j] < 0.0))
                }
            })
            .collect();
        let colnorm: Vec<f64> = (0..n)
            .map(|j| (0..m).map(|i| jac[i * n + j].powi(2)).sum::<f64>().sqrt())
            .collect();
        if iterations == 1 {
            if opts.scale {
                for j in 0..n {
                    diag[j] = if colnorm[j] == 0.0 { 1.0 } else { colnorm[j] };
                }
            }
            xnorm = scaled_norm(&diag, &x);
            delta = opts.step_bound * xnorm;
            if delta == 0.0 {
                delta = opts.step_bound;
            }
        }
        // Scaled gradient norm over the free columns (MINPACK's gnorm).
        let gnorm = if fnorm == 0.0 {
            0.0
        } else {
            free.iter()
                .filter(|&&j| colnorm[j] != 0.0)
                .map(|&j| (g[j] / (fnorm * colnorm[j])).abs())
                .fold(0.0, f64::max)
        };
        if gnorm <= opts.gtol {
            break StopReason::GtolConverged;
        }
        if opts.scale {
            for j in 0..n {
                diag[j] = diag[j].max(colnorm[j]);
            }
        }
        let nf = free.len();
        // [J D⁻¹ | r] = Q [R | c] ([`tall`](crate::tall)): the SVD of R has the singular values
        // and right vectors of J D⁻¹, and uᵀ(Qᵀr) = (Q u)ᵀ r, so the step needs only R and c.
        let rc = crate::tall::r_factor(m, nf + 1, |i, c| {
            if c < nf {
                let j = free[c];
                jac[i * n + j] / diag[j]
            } else {
                r[i]
            }
        });
        let rows = rc.nrows();
        let Some(svd) = truncated_svd(rows, nf, opts.rank_rtol, |i, c| rc[(i, c)]) else {
            break StopReason::LinearAlgebraFailure;
        };
        let k = svd.s.len();
        // a_l = s_l u_lᵀ c = s_l (Q u_l)ᵀ r: the components of (J D⁻¹)ᵀ r along v_l.
        let a: Vec<f64> = (0..k)
            .map(|l| {
                svd.s[l]
                    * (0..rows)
                        .map(|i| svd.u[l * rows + i] * rc[(i, nf)])
                        .sum::<f64>()
            })
            .collect();

        loop {
            lambda = lm_parameter(&svd, &a, delta, lambda);
            // z = -Σ v_l a_l / (s_l² + λ); p_j = z_j / d_j on the free coordinates.
            step.fill(0.0);
            for (l, (&al, &sl)) in a.iter().zip(&svd.s).enumerate() {
                let coef = -al / (sl * sl + lambda);
                for (c, &j) in free.iter().enumerate() {
                    step[j] += coef * svd.v[l * nf + c];
                }
            }
            let mut projected = false;
            for j in 0..n {
                step[j] /= diag[j];
                let mut t = x[j] + step[j];
                if let Some(b) = bounds {
                    let c = clamp1(t, b.lower()[j], b.upper()[j]);
                    projected |= c != t;
                    t = c;
                }
                x_trial[j] = t;
                step[j] = t - x[j];
            }
            let pnorm = scaled_norm(&diag, &step);
            if pnorm == 0.0 {
                break 'outer StopReason::NoFurtherProgress;
            }
            if iterations == 1 {
                delta = delta.min(pnorm);
            }
            if ev.evaluations() >= opts.max_evaluations {
                break 'outer StopReason::MaxEvaluations;
            }
            let fnorm1 = match ev.residuals(&x_trial, &mut r_trial) {
                Ok(()) => sum_sq(&r_trial).sqrt(),
                Err(_) => f64::INFINITY,
            };
            ev.counter.record(fnorm1 * fnorm1);
            let actred = if 0.1 * fnorm1 < fnorm {
                1.0 - (fnorm1 / fnorm).powi(2)
            } else {
                -1.0
            };
            for i in 0..m {
                jp[i] = (0..n).map(|j| jac[i * n + j] * step[j]).sum();
            }
            let temp1 = (sum_sq(&jp).sqrt() / fnorm).powi(2);
            let (prered, dirder) = if projected {
                // Direct model reduction of the projected step.
                let rjp: f64 = r.iter().zip(&jp).map(|(a, b)| a * b).sum::<f64>() / fnorm.powi(2);
                (-(2.0 * rjp + temp1), rjp)
            } else {
                // MINPACK's cancellation-free form for the exact LM step.
                let temp2 = (lambda.sqrt() * pnorm / fnorm).powi(2);
                (temp1 + 2.0 * temp2, -(temp1 + temp2))
            };
            let ratio = if prered > 0.0 { actred / prered } else { 0.0 };
            if ratio <= 0.25 {
                let mut temp = if actred >= 0.0 {
                    0.5
                } else {
                    0.5 * dirder / (dirder + 0.5 * actred)
                };
                // `temp.is_nan()` guards 0/0 when dirder and actred both vanish.
                if 0.1 * fnorm1 >= fnorm || temp < 0.1 || temp.is_nan() {
                    temp = 0.1;
                }
                delta = temp * delta.min(pnorm / 0.1);
                lambda /= temp;
            } else if lambda == 0.0 || ratio >= 0.75 {
                delta = pnorm / 0.5;
                lambda *= 0.5;
            }
            let accepted = ratio >= 1e-4;
            if accepted {
                x.copy_from_slice(&x_trial);
                r.copy_from_slice(&r_trial);
                fnorm = fnorm1;
                xnorm = scaled_norm(&diag, &x);
                jac_current = false;
            }
            if actred.abs() <= opts.ftol && prered <= opts.ftol && 0.5 * ratio <= 1.0 {
                break 'outer StopReason::FtolConverged;
            }
            if delta <= opts.xtol * xnorm {
                break 'outer StopReason::XtolConverged;
            }
            if opts.target.is_some_and(|t| fnorm * fnorm <= t) {
                break 'outer StopReason::TargetReached;
            }
            if ev.evaluations() >= opts.max_evaluations {
                break 'outer StopReason::MaxEvaluations;
            }
            if (actred.abs() <= epsmch && prered <= epsmch && 0.5 * ratio <= 1.0)
                || delta <= epsmch * xnorm
                || gnorm <= epsmch
            {
                break 'outer StopReason::NoFurtherProgress;
            }
            if accepted {
                break;
            }
        }
    };

    let jac_ok = jac_current || ev.jacobian(&x, &r, &mut jac).is_ok();
    let value = fnorm * fnorm;
    let (cov, singular_values) = if jac_ok {
        // The triangular factor has the Jacobian's singular values: blocked, in parallel,
        // without a second m x n copy and the SVD's m x n workspace.
        let raw = crate::tall::r_factor(m, n, |i, j| jac[i * n + j])
            .singular_values()
            .unwrap_or_default();
        (covariance(&jac, m, n, value, opts.rank_rtol), raw)
    } else {
        let none = Covariance {
            sigma2: variance_factor(value, m, n),
            matrix: None,
            rank: 0,
            scaled_singular_values: Vec::new(),
        };
        (none, Vec::new())
    };
    Ok(LmResult {
        solution: SolverResult {
            x,
            value,
            evaluations: ev.counter.evaluations,
            iterations,
            stop,
            trace: ev.counter.trace,
            covariance: Some(cov),
        },
        singular_values,
        jacobian: if jac_ok { jac } else { Vec::new() },
        residuals: r,
        jacobian_evaluations: ev.counter.jacobian_evaluations,
    })
}

fn scaled_norm(d: &[f64], v: &[f64]) -> f64 {
    d.iter()
        .zip(v)
        .map(|(a, b)| (a * b).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Straight-line fit y = x0 + x1 t, with or without an analytic Jacobian.
    struct Line {
        t: Vec<f64>,
        y: Vec<f64>,
        analytic: bool,
    }
    impl LeastSquares for Line {
        fn dim(&self) -> usize {
            2
        }
        fn residual_count(&self) -> usize {
            self.t.len()
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
            for ((ri, t), y) in r.iter_mut().zip(&self.t).zip(&self.y) {
                *ri = x[0] + x[1] * t - y;
            }
            Ok(())
        }
        fn jacobian(&self, _x: &[f64], jac: &mut [f64]) -> Option<Result<(), EvalError>> {
            if !self.analytic {
                return None;
            }
            for i in 0..self.t.len() {
                jac[2 * i] = 1.0;
                jac[2 * i + 1] = self.t[i];
            }
            Some(Ok(()))
        }
    }

    #[test]
    fn line_fit_matches_the_closed_form_and_its_covariance() {
        // t = 0,1,2,3, y = 1,3,4,8. Normal equations: n = 4, St = 6, Stt = 14, Sy = 16,
        // Sty = 0 + 3 + 8 + 24 = 35. det = 4*14 - 36 = 20.
        // slope = (4*35 - 6*16)/20 = 44/20 = 2.2; intercept = (16 - 2.2*6)/4 = 0.7.
        // residuals: 0.7-1 = -0.3, 2.9-3 = -0.1, 5.1-4 = 1.1, 7.3-8 = -0.7;
        // |r|² = 0.09 + 0.01 + 1.21 + 0.49 = 1.8; σ² = 1.8/2 = 0.9.
        // (AᵀA)⁻¹ = [[14, -6], [-6, 4]] / 20 -> cov = 0.9 * that = [[0.63, -0.27], [-0.27, 0.18]].
        for analytic in [true, false] {
            let p = Line {
                t: vec![0.0, 1.0, 2.0, 3.0],
                y: vec![1.0, 3.0, 4.0, 8.0],
                analytic,
            };
            let res = levenberg_marquardt(&p, &[0.0, 0.0], None, &LmOptions::default()).unwrap();
            let s = &res.solution;
            assert!(
                (s.x[0] - 0.7).abs() < 1e-10 && (s.x[1] - 2.2).abs() < 1e-10,
                "{:?}",
                s.x
            );
            assert!((s.value - 1.8).abs() < 1e-12);
            let cov = s.covariance.as_ref().unwrap();
            assert!((cov.sigma2 - 0.9).abs() < 1e-12);
            assert_eq!(cov.rank, 2);
            let c = cov.matrix.clone().unwrap();
            for (got, want) in c.iter().zip([0.63, -0.27, -0.27, 0.18]) {
                assert!((got - want).abs() < 1e-10, "{c:?}");
            }
        }
    }

    /// r = (x0 + x1 - 2, x0 + x1 - 4, 2 x0 + 2 x1 - 3): only x0 + x1 is identifiable.
    struct Collinear;
    impl LeastSquares for Collinear {
        fn dim(&self) -> usize {
            2
        }
        fn residual_count(&self) -> usize {
            3
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
            let s = x[0] + x[1];
            r[0] = s - 2.0;
            r[1] = s - 4.0;
            r[2] = 2.0 * s - 3.0;
            Ok(())
        }
        fn jacobian(&self, _x: &[f64], jac: &mut [f64]) -> Option<Result<(), EvalError>> {
            jac.copy_from_slice(&[1.0, 1.0, 1.0, 1.0, 2.0, 2.0]);
            Some(Ok(()))
        }
    }

    #[test]
    fn rank_deficient_problem_gets_the_minimum_norm_step_and_pseudo_inverse() {
        // With a = (1,1,2): s = x0 + x1 minimises (s-2)² + (s-4)² + (2s-3)²:
        // 2(s-2) + 2(s-4) + 4(2s-3) = 0 -> 12 s = 24 -> s = 2; |r|² = 0 + 4 + 1 = 5.
        // From x = 0 the truncated-SVD step is the minimum-norm one: x = (1, 1).
        // σ² = 5 / (3 - 2) = 5. J = a (1,1); equilibrated columns are equal, so the
        // pseudo-inverse of JᵀJ = 6 [[1,1],[1,1]] is [[1,1],[1,1]] / 24 -> cov = 5/24 [[1,1],[1,1]].
        // Unscaled singular values: |a| |(1,1)| = sqrt(6) sqrt(2) = sqrt(12), and 0.
        let res =
            levenberg_marquardt(&Collinear, &[0.0, 0.0], None, &LmOptions::default()).unwrap();
        let s = &res.solution;
        assert!(
            (s.x[0] - 1.0).abs() < 1e-12 && (s.x[1] - 1.0).abs() < 1e-12,
            "{:?}",
            s.x
        );
        assert!((s.value - 5.0).abs() < 1e-12);
        let cov = s.covariance.as_ref().unwrap();
        assert_eq!(cov.rank, 1);
        assert!((res.singular_values[0] - 12f64.sqrt()).abs() < 1e-12);
        assert!(res.singular_values[1].abs() < 1e-12);
        let c = cov.matrix.clone().unwrap();
        for v in c {
            assert!((v - 5.0 / 24.0).abs() < 1e-12);
        }
    }

    /// r = x - c, a distance to a point partly outside the box.
    struct Shift(Vec<f64>);
    impl LeastSquares for Shift {
        fn dim(&self) -> usize {
            self.0.len()
        }
        fn residual_count(&self) -> usize {
            self.0.len()
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
            for i in 0..x.len() {
                r[i] = x[i] - self.0[i];
            }
            Ok(())
        }
    }

    #[test]
    fn bounded_solution_is_the_projection_of_the_unconstrained_one() {
        // min |x - c|² over [0,1]³ with c = (2, 0.5, -3): x* = clamp(c) = (1, 0.5, 0),
        // f* = 1² + 0 + 3² = 10.
        let b = Bounds::uniform(3, 0.0, 1.0).unwrap();
        let p = Shift(vec![2.0, 0.5, -3.0]);
        let res =
            levenberg_marquardt(&p, &[0.5, 0.5, 0.5], Some(&b), &LmOptions::default()).unwrap();
        let s = &res.solution;
        assert_eq!(s.x, vec![1.0, 0.5, 0.0]);
        assert!((s.value - 10.0).abs() < 1e-12);
    }

    /// Rosenbrock residuals (10 (x2 - x1²), 1 - x1) with the analytic Jacobian.
    struct Rosen;
    impl LeastSquares for Rosen {
        fn dim(&self) -> usize {
            2
        }
        fn residual_count(&self) -> usize {
            2
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
            r[0] = 10.0 * (x[1] - x[0] * x[0]);
            r[1] = 1.0 - x[0];
            Ok(())
        }
        fn jacobian(&self, x: &[f64], jac: &mut [f64]) -> Option<Result<(), EvalError>> {
            jac.copy_from_slice(&[-20.0 * x[0], 10.0, -1.0, 0.0]);
            Some(Ok(()))
        }
    }

    #[test]
    fn bounded_rosenbrock_stops_on_the_active_bound() {
        // With x1 <= 0.5: for fixed x1 the best x2 is x1², leaving (1 - x1)², decreasing up to
        // the bound, so x* = (0.5, 0.25) and f* = 0.25. There d f/d x1 = -2 (1 - 0.5) = -1 < 0
        // points out of the box (KKT), so x1 is held on the bound.
        let b = Bounds::new(vec![-2.0, -2.0], vec![0.5, 2.0]).unwrap();
        let res =
            levenberg_marquardt(&Rosen, &[-1.2, 1.0], Some(&b), &LmOptions::default()).unwrap();
        let s = &res.solution;
        assert_eq!(s.x[0], 0.5);
        assert!((s.x[1] - 0.25).abs() < 1e-12, "{:?}", s.x);
        assert!((s.value - 0.25).abs() < 1e-14, "{}", s.value);
        assert!(s.trace.best.windows(2).all(|w| w[1] <= w[0]));
    }

    /// r = exp(x) - e, undefined for x > 5.
    struct ExpInfeasible;
    impl LeastSquares for ExpInfeasible {
        fn dim(&self) -> usize {
            1
        }
        fn residual_count(&self) -> usize {
            1
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
            if x[0] > 5.0 {
                return Err(EvalError::Infeasible {
                    reason: "x > 5".into(),
                });
            }
            r[0] = x[0].exp() - 1f64.exp();
            Ok(())
        }
        fn jacobian(&self, x: &[f64], jac: &mut [f64]) -> Option<Result<(), EvalError>> {
            jac[0] = x[0].exp();
            Some(Ok(()))
        }
    }

    #[test]
    fn failed_evaluations_are_rejected_steps() {
        // From x = -3 the Gauss-Newton step lands at -3 - 1 + e^4 = 50.6 (infeasible), so the
        // first trial fails; the solver must shrink and still reach the root x = 1.
        let res =
            levenberg_marquardt(&ExpInfeasible, &[-3.0], None, &LmOptions::default()).unwrap();
        let s = &res.solution;
        assert!((s.x[0] - 1.0).abs() < 1e-10, "{:?}", s.x);
        assert!(s.trace.evaluated.contains(&f64::INFINITY));
    }

    #[test]
    fn bad_input_gives_typed_errors() {
        let p = Shift(vec![1.0, 2.0]);
        let o = LmOptions::default();
        assert!(matches!(
            levenberg_marquardt(&p, &[0.0], None, &o),
            Err(OptError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            levenberg_marquardt(&p, &[f64::NAN, 0.0], None, &o),
            Err(OptError::NonFiniteStart { index: 0, .. })
        ));
        let b = Bounds::uniform(2, 0.0, 1.0).unwrap();
        assert!(matches!(
            levenberg_marquardt(&p, &[2.0, 0.0], Some(&b), &o),
            Err(OptError::StartOutOfBounds { index: 0, .. })
        ));
        assert!(matches!(
            levenberg_marquardt(&ExpInfeasible, &[6.0], None, &o),
            Err(OptError::StartNotEvaluable { .. })
        ));
        let bad = LmOptions {
            ftol: f64::NAN,
            ..LmOptions::default()
        };
        assert!(matches!(
            levenberg_marquardt(&p, &[0.0, 0.0], None, &bad),
            Err(OptError::InvalidOption { name: "ftol", .. })
        ));
    }

    #[test]
    fn central_differences_are_exact_for_a_quadratic_up_to_rounding() {
        // r = (x0², x0 x1): J = [[2 x0, 0], [x1, x0]] = [[3, 0], [-2, 1.5]] at (1.5, -2).
        struct Q;
        impl LeastSquares for Q {
            fn dim(&self) -> usize {
                2
            }
            fn residual_count(&self) -> usize {
                2
            }
            fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
                r[0] = x[0] * x[0];
                r[1] = x[0] * x[1];
                Ok(())
            }
        }
        let j = numerical_jacobian(&Q, &[1.5, -2.0], None, 1e-4).unwrap();
        for (got, want) in j.iter().zip([3.0, 0.0, -2.0, 1.5]) {
            assert!((got - want).abs() < 1e-9, "{j:?}");
        }
        // At the upper bound of x0 the difference is one-sided: (x0² - (x0-h)²)/h = 2 x0 - h.
        let b = Bounds::new(vec![0.0, -5.0], vec![1.5, 5.0]).unwrap();
        let h = 1e-4 * 1.5;
        let j = numerical_jacobian(&Q, &[1.5, -2.0], Some(&b), 1e-4).unwrap();
        assert!((j[0] - (3.0 - h)).abs() < 1e-9, "{j:?}");
    }
}
