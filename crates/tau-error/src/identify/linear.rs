//! The identification linearised at one estimate: every measurement's residual and Jacobian
//! computed once, then any number of weighted fits of the linear model without the
//! kinematics.
//!
//! The noise estimate ([`super::noise`]) and the outlier test ([`super::robust`]) change the
//! weights and the measurements used many times; each change moves the estimate by a
//! fraction of the noise (micrometres on parameters of metres), where the residuals are linear
//! in the parameters to far below the noise (the second-order term of a kinematic residual is
//! of the order of `|dx|^2 / L`: 1e-8 m for a 100 um change on 1 m links). So those rounds
//! fit the linear model
//!
//! ```text
//! r_i(x0 + d) = r_i(x0) + J_i d
//! d = argmin  sum_i |W_i (r_i + J_i d)|^2 + sum_j ((x0_j + d_j - c_j) / s_j)^2     (Gauss-Newton)
//! ```
//!
//! at the linearisation point `x0` over the free parameters (prior rows with the prior),
//! which costs one pass over the measurements' stored Jacobians instead of a non-linear
//! least-squares run with a Jacobian per iteration; the last estimate is then polished by the
//! non-linear solver ([`super::run`]), and the linearisation is repeated there if the
//! polished residuals differ from the linear model's by more than a tenth of the noise.
//!
//! Normal matrix and gradient come from the triangular factor of `[W J | W r]`
//! ([`tau_opt::r_factor`]): fixed row blocks, the same bits on any number of threads.

use super::prior::Prior;
use super::problem::Problem;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use tau_kin::{Mat3, Vec3};
use tau_opt::EvalError;

/// Every measurement's residual and Jacobian over all parameters at one estimate.
pub(crate) struct Linearization {
    /// The estimate linearised at (all parameters).
    pub x: Vec<f64>,
    /// The residuals at `x`, every measurement.
    pub rs: Vec<Vec3>,
    /// Number of parameters.
    n: usize,
    /// Measurement `i`'s unweighted Jacobian, row `a` (0..3), column `c`, at
    /// `(3 i + a) n + c`.
    jac: Vec<f64>,
}

/// What one linear fit uses.
pub(crate) struct Spec<'a> {
    /// Weights `W_i` of every measurement.
    pub weights: &'a [Mat3],
    /// The measurements of the fit, in order.
    pub active: &'a [usize],
    /// The free parameters.
    pub free: &'a [usize],
    /// The prior, if any.
    pub prior: Option<&'a Prior>,
    /// Take the Gauss-Newton step (false: the residuals at the linearisation point as they
    /// are, for an estimate that does not depend on the weights, the Complex method's).
    pub step: bool,
}

/// One weighted fit of the linear model.
pub(crate) struct LinearFit {
    /// The estimate (all parameters).
    pub x: Vec<f64>,
    /// The residuals at `x` by the linear model, every measurement.
    pub rs: Vec<Vec3>,
    /// `W_i r_i`, active measurements in order.
    pub whitened: Vec<Vec3>,
    /// Hat blocks `H_ii = B_i N^-1 B_i^T`, `B_i = W_i J_i` over the free parameters, same order.
    pub hats: Vec<Mat3>,
    /// `N^-1 = (B^T B + S^-2)^-1` over the free parameters.
    pub ninv: DMatrix<f64>,
}

impl Linearization {
    /// Residuals and Jacobians of every measurement at `x`, in parallel (one pass of the
    /// kinematics); the first measurement that fails is the error.
    pub fn at(problem: &Problem<'_>, x: &[f64]) -> Result<Self, EvalError> {
        let kin = problem.kinematics(x)?;
        let n = problem.model.len();
        let mut jac = vec![0.0; 3 * problem.measurements.len() * n];
        let rs: Vec<Result<Vec3, EvalError>> = jac
            .par_chunks_mut(3 * n)
            .zip(problem.measurements.par_iter())
            .enumerate()
            .map(|(i, (rows, m))| {
                let pj = problem
                    .model
                    .residual_jacobian(&kin, x, m, problem.kind)
                    .map_err(|e| EvalError::Infeasible {
                        reason: format!("{}: {e}", m.label(i)),
                    })?;
                for a in 0..3 {
                    for c in 0..n {
                        rows[a * n + c] = pj.jacobian[(a, c)];
                    }
                }
                Ok(pj.residual)
            })
            .collect();
        let rs = rs.into_iter().collect::<Result<Vec<_>, _>>()?;
        Ok(Linearization {
            x: x.to_vec(),
            rs,
            n,
            jac,
        })
    }

    /// Frees the stored Jacobian (3M x n values) once the estimate no longer needs this
    /// linearisation, so that the next pass of the kinematics does not hold two of them;
    /// only [`Linearization::at`] makes a new one to fit again.
    pub fn release(&mut self) {
        self.jac = Vec::new();
        self.rs = Vec::new();
    }

    /// `W J_i` over the columns `cols`: 3 x `cols.len()`.
    fn weighted_block(&self, i: usize, w: &Mat3, cols: &[usize]) -> DMatrix<f64> {
        let base = 3 * i * self.n;
        DMatrix::from_fn(3, cols.len(), |r, c| {
            (0..3)
                .map(|l| w[(r, l)] * self.jac[base + l * self.n + cols[c]])
                .sum()
        })
    }

    /// The hat block `B N^-1 B^T` of measurement `i`, `B = W J_i` over `cols`, with `ninv`
    /// row-major (`k x k`).
    fn hat(&self, i: usize, w: &Mat3, cols: &[usize], ninv: &[f64], scratch: &mut [f64]) -> Mat3 {
        let k = cols.len();
        let base = 3 * i * self.n;
        // Rows of B in scratch[0..3k], then c = b_r N^-1 in scratch[3k..4k].
        let (b, c) = scratch.split_at_mut(3 * k);
        for r in 0..3 {
            for (slot, &col) in b[r * k..(r + 1) * k].iter_mut().zip(cols) {
                *slot = w[(r, 0)] * self.jac[base + col]
                    + w[(r, 1)] * self.jac[base + self.n + col]
                    + w[(r, 2)] * self.jac[base + 2 * self.n + col];
            }
        }
        let mut h = Mat3::zeros();
        for r in 0..3 {
            c.iter_mut().for_each(|v| *v = 0.0);
            for (j, &bj) in b[r * k..(r + 1) * k].iter().enumerate() {
                let row = &ninv[j * k..(j + 1) * k];
                for (cv, nv) in c.iter_mut().zip(row) {
                    *cv += bj * nv;
                }
            }
            for s in r..3 {
                let v: f64 = c
                    .iter()
                    .zip(&b[s * k..(s + 1) * k])
                    .map(|(x, y)| x * y)
                    .sum();
                h[(r, s)] = v;
                h[(s, r)] = v;
            }
        }
        h
    }

    /// `J_i d` over the columns `cols`.
    fn apply(&self, i: usize, cols: &[usize], d: &[f64]) -> Vec3 {
        let base = 3 * i * self.n;
        Vec3::from_fn(|a, _| {
            cols.iter()
                .zip(d)
                .map(|(&c, v)| self.jac[base + a * self.n + c] * v)
                .sum()
        })
    }

    /// The triangular factor of the weighted Jacobian of every parameter at `x` over the
    /// measurements `active` (see [`Problem::reduced_jacobian`]), without the kinematics.
    pub fn reduced(&self, weights: &[Mat3], active: &[usize]) -> DMatrix<f64> {
        let all: Vec<usize> = (0..self.n).collect();
        let r = self.factor(weights, active, &all, None);
        DMatrix::from_fn(r.nrows(), self.n, |i, j| r[(i, j)])
    }

    /// The triangular factor of `[W J | W r]` over the columns `cols` (and `W r` as the last
    /// column when `with_rhs` holds residuals to use).
    fn factor(
        &self,
        weights: &[Mat3],
        active: &[usize],
        cols: &[usize],
        rhs: Option<&[Vec3]>,
    ) -> DMatrix<f64> {
        let k = cols.len();
        let ncols = k + usize::from(rhs.is_some());
        let n = self.n;
        // Each entry of `[W J | W r]` from the stored Jacobian as the factor asks for it:
        // no weighted copy of the 3M rows (which would double the peak memory of a large
        // session), and the factor's blocks are formed in parallel.
        let r = tau_opt::r_factor(3 * active.len(), ncols, |row, c| {
            let i = active[row / 3];
            let a = row % 3;
            let w = &weights[i];
            match rhs {
                Some(rhs) if c == k => {
                    let r = &rhs[i];
                    w[(a, 0)] * r.x + w[(a, 1)] * r.y + w[(a, 2)] * r.z
                }
                _ => {
                    let base = 3 * i * n + cols[c];
                    w[(a, 0)] * self.jac[base]
                        + w[(a, 1)] * self.jac[base + n]
                        + w[(a, 2)] * self.jac[base + 2 * n]
                }
            }
        });
        DMatrix::from_fn(r.nrows(), ncols, |i, j| r[(i, j)])
    }

    /// The weighted fit of the linear model (see the module docs); `None` when the normal
    /// matrix is singular.
    pub fn fit(&self, spec: &Spec<'_>) -> Option<LinearFit> {
        let free = spec.free;
        let k = free.len();
        let rf = self.factor(spec.weights, spec.active, free, Some(&self.rs));
        let ra = rf.columns(0, k);
        let mut nmat = ra.transpose() * ra;
        let mut g: DVector<f64> = ra.transpose() * rf.column(k);
        if let Some(p) = spec.prior {
            for (c, &j) in free.iter().enumerate() {
                let s = p.inv_sigma[j];
                nmat[(c, c)] += s * s;
                g[c] += s * p.residual(j, self.x[j]);
            }
        }
        let ch = nmat.cholesky()?;
        let ninv = ch.inverse();
        let d: Vec<f64> = if spec.step {
            (-ch.solve(&g)).iter().copied().collect()
        } else {
            vec![0.0; k]
        };
        let mut x = self.x.clone();
        for (c, &j) in free.iter().enumerate() {
            x[j] += d[c];
        }
        let rs: Vec<Vec3> = (0..self.rs.len())
            .into_par_iter()
            .map(|i| self.rs[i] + self.apply(i, free, &d))
            .collect();
        let flat: Vec<f64> = ninv.transpose().as_slice().to_vec();
        let (whitened, hats): (Vec<Vec3>, Vec<Mat3>) = spec
            .active
            .par_iter()
            .map_init(
                || vec![0.0; 4 * free.len()],
                |scratch, &i| {
                    let w = &spec.weights[i];
                    (w * rs[i], self.hat(i, w, free, &flat, scratch))
                },
            )
            .unzip();
        Some(LinearFit {
            x,
            rs,
            whitened,
            hats,
            ninv,
        })
    }

    /// The normal matrix `B^T B` and `B^T W r` at the linearisation point, `B = W J` over the
    /// free parameters of `spec` and its measurements (no prior rows).
    pub fn normal(&self, spec: &Spec<'_>) -> (DMatrix<f64>, DVector<f64>) {
        let k = spec.free.len();
        let rf = self.factor(spec.weights, spec.active, spec.free, Some(&self.rs));
        let ra = rf.columns(0, k);
        (ra.transpose() * ra, ra.transpose() * rf.column(k))
    }

    /// Measurement `i`'s block `W J_i` over `cols` (for the prediction test of a removed pose).
    pub fn block(&self, i: usize, w: &Mat3, cols: &[usize]) -> DMatrix<f64> {
        self.weighted_block(i, w, cols)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::solve::solve;
    use crate::identify::{IdentifyOptions, check_options};
    use crate::model::{ErrorModel, ErrorModelKind, ResidualKind};
    use crate::simulate::{Noise, simulate};
    use crate::workspace::{DEFAULT_MAX_CONDITION, Region, random};
    use tau_kin::{Config, Machine};

    /// `link6` measurements of a machine whose lengths are off by up to 2 mm, 10 um noise.
    fn problem_parts(seed: u64, n: usize) -> (ErrorModel, Vec<tau_data::Measurement>) {
        let nominal = Machine::links_nominal();
        let model = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
        let mut x = model.nominal().to_vec();
        for (j, v) in x.iter_mut().enumerate() {
            *v += 2e-3 * (((seed as usize + 7 * j) % 9) as f64 / 4.0 - 1.0);
        }
        let truth = model.apply(&x).unwrap();
        let poses = random(
            &nominal,
            &Region::links_default(),
            n,
            Config::THESIS_DEFAULT,
            DEFAULT_MAX_CONDITION,
            seed,
        )
        .unwrap();
        let ms = simulate(&truth, &poses, &Noise::isotropic(10e-6, 1e-6), seed ^ 5).unwrap();
        (model, ms)
    }

    /// Gauss-Newton on the linearisation, re-linearised, reaches LM's estimate of the same
    /// least-squares problem; the hat blocks are those of the dense hat matrix
    /// `B (B^T B)^-1 B^T`, and their traces sum to the number of free parameters.
    #[test]
    fn gauss_newton_reaches_lm_and_the_hat_blocks_are_the_dense_ones() {
        for seed in [1_u64, 2, 3] {
            let (model, ms) = problem_parts(seed, 40);
            let n = model.len();
            let problem = Problem {
                model: &model,
                measurements: &ms,
                kind: ResidualKind::Joint,
                free: (0..n).collect(),
                base: model.nominal().to_vec(),
                weights: vec![Mat3::identity() * 1e5; ms.len()],
                prior: None,
            };
            let opts = IdentifyOptions::default();
            let bounds = check_options(&opts, &model).unwrap();
            let lm = problem.full(&solve(&problem, &bounds, &opts).unwrap().xf);
            let active: Vec<usize> = (0..ms.len()).collect();
            let mut x = model.nominal().to_vec();
            let mut fit = None;
            for _ in 0..8 {
                let lin = Linearization::at(&problem, &x).unwrap();
                let f = lin
                    .fit(&Spec {
                        weights: &problem.weights,
                        active: &active,
                        free: &problem.free,
                        prior: None,
                        step: true,
                    })
                    .unwrap();
                x.clone_from(&f.x);
                fit = Some((lin, f));
            }
            for j in 0..n {
                assert!(
                    (x[j] - lm[j]).abs() < 1e-9,
                    "seed {seed} param {j}: {} vs {}",
                    x[j],
                    lm[j]
                );
            }
            let (lin, f) = fit.unwrap();
            let trace: f64 = f.hats.iter().map(|h| h.trace()).sum();
            assert!((trace - n as f64).abs() < 1e-9, "{trace}");
            // The dense whitened Jacobian and its hat matrix.
            let b = DMatrix::from_fn(3 * ms.len(), n, |r, c| {
                1e5 * lin.jac[(3 * (r / 3) + r % 3) * n + c]
            });
            let h = &b * (b.transpose() * &b).try_inverse().unwrap() * b.transpose();
            for (i, hb) in f.hats.iter().enumerate() {
                for r in 0..3 {
                    for c in 0..3 {
                        let d = h[(3 * i + r, 3 * i + c)];
                        assert!(
                            (hb[(r, c)] - d).abs() < 1e-9,
                            "pose {i}: {} vs {d}",
                            hb[(r, c)]
                        );
                    }
                }
            }
        }
    }
}
