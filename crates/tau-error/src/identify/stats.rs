//! Uncertainty of a least-squares estimate: variance factor, covariance, correlation,
//! singular values and condition number of the scaled Jacobian.
//!
//! With `J` the weighted Jacobian of the free parameters (m x k) and `r` the weighted
//! residuals at the estimate, the variance factor, the covariance and the singular values of
//! the column-scaled Jacobian are [`tau_opt::covariance`]'s (one formula for the workspace),
//! at full rank only:
//!
//! ```text
//! s^2 = |r|^2 / (m - k)                               variance factor (a posteriori)
//! J E^-1 = U S V^T,  E = diag(|J_j|)                  column-scaled SVD
//! Cov  = s^2 (J^T J)^-1 = s^2 E^-1 V S^-2 V^T E^-1    (None unless every s_i > 0)
//! std_i = sqrt(Cov_ii),  corr_ij = Cov_ij / (std_i std_j)
//! ```
//!
//! With a noise model the weights whiten the residuals (`W_i = L_i^-1`, `L_i L_i^T` the
//! residual's covariance), so `s^2` should be close to 1 when the model fits and the noise
//! is as stated; without one `s^2` is the mean squared residual (m^2).

use nalgebra::DMatrix;

/// The statistics of one estimate.
pub(crate) struct Stats {
    /// `s^2`.
    pub sigma2: f64,
    /// `Cov` (k x k), `None` when `J E^-1` is singular.
    pub covariance: Option<DMatrix<f64>>,
    /// Singular values of `J E^-1`, largest first.
    pub singular_values: Vec<f64>,
}

/// Singular values (largest first) of `a`, or `None` when the SVD fails.
pub fn singular_values(a: &DMatrix<f64>) -> Option<Vec<f64>> {
    let (m, n) = a.shape();
    if m == 0 || n == 0 {
        return Some(Vec::new());
    }
    // The triangular factor has the same singular values (tau_opt::tall).
    let f = tau_opt::r_factor(m, n, |i, j| a[(i, j)]);
    let s = f.singular_values().ok()?;
    Some(s)
}

/// The columns of `a` scaled to unit norm (zero columns stay zero).
pub(crate) fn unit_columns(a: &DMatrix<f64>) -> DMatrix<f64> {
    let mut s = a.clone();
    for j in 0..a.ncols() {
        let c = a.column(j).norm();
        if c > 0.0 {
            s.column_mut(j).unscale_mut(c);
        }
    }
    s
}

/// The statistics of the estimate with `residuals` weighted residuals of norm squared `rss`
/// and weighted Jacobian `J` (`residuals x k`) given by `jac`, any matrix with the Gram
/// matrix `JᵀJ` (`J` itself or its triangular factor; see the module docs).
pub(crate) fn stats(jac: &DMatrix<f64>, residuals: usize, rss: f64) -> Stats {
    let (m, k) = jac.shape();
    let rows: Vec<f64> = (0..m)
        .flat_map(|i| (0..k).map(move |j| jac[(i, j)]))
        .collect();
    // Relative cut-off 0: the inverse on the full space, or no covariance at all.
    let sigma2 = tau_opt::variance_factor(rss, residuals, k);
    let c = tau_opt::covariance_with_factor(&rows, m, k, sigma2, 0.0);
    let covariance = match c.matrix {
        Some(cov) if c.rank == k => Some(DMatrix::from_row_slice(k, k, &cov)),
        _ => None,
    };
    Stats {
        sigma2: c.sigma2,
        covariance,
        singular_values: c.scaled_singular_values,
    }
}
