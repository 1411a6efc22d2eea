//! The identification as a least-squares problem over the free parameters, and the thesis's
//! fitness over the same parameters for the Complex method.

use super::linear::Linearization;
use super::prior::Prior;
use crate::model::{ErrorModel, ResidualKind};
use nalgebra::DMatrix;
use rayon::prelude::*;
use tau_data::Measurement;
use tau_kin::{Machine, Mat3, Vec3};
use tau_opt::{EvalError, LeastSquares, Objective};

/// The weighted residuals `W_i r_i(x)` of every measurement, as functions of the free
/// parameters (the fixed ones held at `base`).
pub(crate) struct Problem<'a> {
    pub model: &'a ErrorModel,
    pub measurements: &'a [Measurement],
    pub kind: ResidualKind,
    /// Indices of the free parameters.
    pub free: Vec<usize>,
    /// The full parameter vector the free ones are written into.
    pub base: Vec<f64>,
    /// Per measurement, the 3x3 weight `W_i = sqrt(w_i) L_i^-1` (`L_i L_i^T` the residual's
    /// covariance, or `I` without a noise model).
    pub weights: Vec<Mat3>,
    /// A prior on the parameters: one more residual per free parameter (see [`super::prior`]).
    pub prior: Option<Prior>,
}

fn infeasible(reason: String) -> EvalError {
    EvalError::Infeasible { reason }
}

impl Problem<'_> {
    /// The full parameter vector with the free ones set to `xf`.
    pub fn full(&self, xf: &[f64]) -> Vec<f64> {
        let mut x = self.base.clone();
        for (k, &i) in self.free.iter().enumerate() {
            x[i] = xf[k];
        }
        x
    }

    /// The machine at full parameters `x`.
    pub fn kinematics(&self, x: &[f64]) -> Result<Machine, EvalError> {
        self.model.apply(x).map_err(|e| infeasible(e.to_string()))
    }

    /// The unweighted residuals at full parameters `x`.
    pub fn raw_residuals(&self, x: &[f64]) -> Result<Vec<Vec3>, EvalError> {
        let kin = self.kinematics(x)?;
        // In parallel, collected in measurement order: the first failing measurement is the
        // error, as when computed one by one.
        let rs: Vec<Result<Vec3, EvalError>> = self
            .measurements
            .par_iter()
            .enumerate()
            .map(|(i, m)| {
                self.model
                    .residual(&kin, x, m, self.kind)
                    .map_err(|e| infeasible(format!("{}: {e}", m.label(i))))
            })
            .collect();
        rs.into_iter().collect()
    }

    /// The unweighted residuals and the triangular factor `R` (`min(3M, n) x n`) of the
    /// weighted Jacobian of every parameter at full parameters `x`: `RᵀR = JᵀWᵀWJ`, which is
    /// all the rank analysis and the statistics need ([`tau_opt::tall`]). One pass of the
    /// kinematics ([`Linearization::at`]); the 3M x n Jacobian exists only while it is
    /// reduced.
    pub fn reduced_jacobian(&self, x: &[f64]) -> Result<(Vec<Vec3>, DMatrix<f64>), EvalError> {
        let mut lin = Linearization::at(self, x)?;
        let all: Vec<usize> = (0..self.measurements.len()).collect();
        let r = lin.reduced(&self.weights, &all);
        let rs = std::mem::take(&mut lin.rs);
        Ok((rs, r))
    }
}

impl LeastSquares for Problem<'_> {
    fn dim(&self) -> usize {
        self.free.len()
    }

    fn residual_count(&self) -> usize {
        3 * self.measurements.len() + self.prior.as_ref().map_or(0, |_| self.free.len())
    }

    fn residuals(&self, xf: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        let rs = self.raw_residuals(&self.full(xf))?;
        for (i, ri) in rs.iter().enumerate() {
            let w = self.weights[i] * ri;
            r[3 * i..3 * i + 3].copy_from_slice(w.as_slice());
        }
        if let Some(p) = &self.prior {
            let m3 = 3 * rs.len();
            for (c, &j) in self.free.iter().enumerate() {
                r[m3 + c] = p.residual(j, xf[c]);
            }
        }
        Ok(())
    }

    fn jacobian(&self, xf: &[f64], jac: &mut [f64]) -> Option<Result<(), EvalError>> {
        let x = self.full(xf);
        let kin = match self.kinematics(&x) {
            Ok(k) => k,
            Err(e) => return Some(Err(e)),
        };
        // Each measurement's three rows written in place, in parallel (no 3M x n copy); the
        // first failing measurement is the error.
        let k = self.free.len();
        let m3 = 3 * self.measurements.len();
        let (data, prior_rows) = jac.split_at_mut(m3 * k);
        let failed: Option<EvalError> = data
            .par_chunks_mut(3 * k)
            .zip(self.measurements.par_iter())
            .enumerate()
            .map(|(i, (rows, m))| {
                let pj = self
                    .model
                    .residual_jacobian(&kin, &x, m, self.kind)
                    .map_err(|e| infeasible(format!("{}: {e}", m.label(i))))?;
                let wj = self.weights[i] * pj.jacobian;
                for a in 0..3 {
                    for (c, &p) in self.free.iter().enumerate() {
                        rows[a * k + c] = wj[(a, p)];
                    }
                }
                Ok(())
            })
            .collect::<Vec<Result<(), EvalError>>>()
            .into_iter()
            .find_map(Result::err);
        if let Some(p) = &self.prior {
            // The prior's rows: d((x_j - c_j) / s_j) / dx_j = 1 / s_j.
            for (c, &j) in self.free.iter().enumerate() {
                for c2 in 0..k {
                    prior_rows[c * k + c2] = if c2 == c { p.inv_sigma[j] } else { 0.0 };
                }
            }
        }
        Some(failed.map_or(Ok(()), Err))
    }
}

/// The thesis's fitness over the free parameters: the sum over the three residual components
/// (actuators in joint space, axes in Cartesian space) of their weighted RMS over the poses,
///
/// ```text
/// f(x) = sum_a sqrt( sum_i w_i r_ia(x)^2 / sum_i w_i )      metres
/// ```
///
/// A trial point where a residual cannot be computed (an unreachable pose, an unusable
/// geometry) has `f = +infinity`; the thesis's `9e9` sentinel is not used.
pub(crate) struct ThesisFitness<'a>(pub &'a Problem<'a>);

impl Objective for ThesisFitness<'_> {
    fn dim(&self) -> usize {
        self.0.free.len()
    }

    fn value(&self, xf: &[f64]) -> f64 {
        let Ok(rs) = self.0.raw_residuals(&self.0.full(xf)) else {
            return f64::INFINITY;
        };
        fitness(&rs, self.0.measurements)
    }
}

/// `sum_a sqrt(sum_i w_i r_ia^2 / sum_i w_i)`.
pub(crate) fn fitness(rs: &[Vec3], ms: &[Measurement]) -> f64 {
    let wsum: f64 = ms.iter().map(|m| m.weight).sum();
    let f: f64 = (0..3)
        .map(|a| {
            let s: f64 = rs.iter().zip(ms).map(|(r, m)| m.weight * r[a] * r[a]).sum();
            (s / wsum).sqrt()
        })
        .sum();
    if f.is_nan() { f64::INFINITY } else { f }
}
