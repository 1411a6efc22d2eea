//! Uncertainty of a least-squares estimate: variance factor, covariance, numerical rank and
//! the singular values of the column-equilibrated Jacobian.
//!
//! With `J` the Jacobian (m x n) of the residuals `r` at the estimate:
//!
//! ```text
//! σ² = |r|² / (m - n)                                  variance factor (NaN when m <= n)
//! E = diag(|J_j|)  (1 for a zero column)               column norms
//! J E⁻¹ = U S Vᵀ                                       thin SVD (faer)
//! k = #{ s_i > rank_rtol s_1, s_i > 0 }                numerical rank
//! Cov = σ² E⁻¹ V_k S_k⁻² V_kᵀ E⁻¹
//! ```
//!
//! At full rank `Cov = σ² (JᵀJ)⁻¹` exactly; at lower rank it is the pseudo-inverse on the
//! numerical range of the equilibrated Jacobian, which does not depend on the parameters'
//! units (`rank_rtol = 0` keeps every non-zero singular value). With whitened residuals
//! (`W r`, `W J`) σ² should be close to 1 when the model fits and the noise is as stated.
//!
//! The column norms are summed in a fixed order: eight interleaved partial sums over the rows
//! (row i goes to sum `i mod 8` while eight rows remain), added as `s0 + s4`, `s1 + s5`,
//! `s2 + s6`, `s3 + s7` in turn, then the remaining rows one by one. It is the order of
//! nalgebra's `norm`, with which tau-error computed its statistics before they moved here, so
//! their last bits did not change.

use serde::{Deserialize, Serialize};

/// The uncertainty of an estimate (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Covariance {
    /// `σ² = |r|² / (m - n)`; NaN when m <= n.
    pub sigma2: f64,
    /// `σ² E⁻¹ V_k S_k⁻² V_kᵀ E⁻¹`, n x n row-major; `None` when the rank is 0, σ² is not
    /// finite or the SVD failed.
    pub matrix: Option<Vec<f64>>,
    /// Numerical rank k of the equilibrated Jacobian `J E⁻¹`.
    pub rank: usize,
    /// All `min(m, n)` singular values of `J E⁻¹`, largest first (empty if the SVD failed).
    pub scaled_singular_values: Vec<f64>,
}

/// `σ² = rss / (m - n)`, NaN when `m <= n`.
pub fn variance_factor(rss: f64, m: usize, n: usize) -> f64 {
    if m > n {
        rss / (m - n) as f64
    } else {
        f64::NAN
    }
}

/// Norm of column `j` of the row-major m x n matrix `a`, in the order of the module docs.
fn column_norm(a: &[f64], m: usize, n: usize, j: usize) -> f64 {
    let sq = |i: usize| a[i * n + j] * a[i * n + j];
    let mut acc = [0.0f64; 8];
    let mut i = 0;
    while m - i >= 8 {
        for (l, s) in acc.iter_mut().enumerate() {
            *s += sq(i + l);
        }
        i += 8;
    }
    let mut sum = 0.0;
    sum += acc[0] + acc[4];
    sum += acc[1] + acc[5];
    sum += acc[2] + acc[6];
    sum += acc[3] + acc[7];
    for k in i..m {
        sum += sq(k);
    }
    sum.sqrt()
}

/// The uncertainty at an estimate with Jacobian `jac` (m x n, row-major) and residual sum of
/// squares `rss` (see the module docs).
pub fn covariance(jac: &[f64], m: usize, n: usize, rss: f64, rank_rtol: f64) -> Covariance {
    covariance_with_factor(jac, m, n, variance_factor(rss, m, n), rank_rtol)
}

/// [`covariance`] with the variance factor `sigma2` given: `jac` (`rows x n`, row-major) may
/// then be any matrix with the Jacobian's Gram matrix `JᵀJ`, such as its triangular factor
/// from [`r_factor`](crate::r_factor), whose `rows` say nothing of the residuals' count.
pub fn covariance_with_factor(
    jac: &[f64],
    m: usize,
    n: usize,
    sigma2: f64,
    rank_rtol: f64,
) -> Covariance {
    let e: Vec<f64> = (0..n)
        .map(|j| {
            let c = column_norm(jac, m, n, j);
            if c > 0.0 { c } else { 1.0 }
        })
        .collect();
    // The SVD of the triangular factor has the singular values and right vectors of the
    // scaled Jacobian ([`tall`](crate::tall)).
    let scaled = crate::tall::r_factor(m, n, |i, j| jac[i * n + j] / e[j]);
    let Ok(svd) = scaled.thin_svd() else {
        return Covariance {
            sigma2,
            matrix: None,
            rank: 0,
            scaled_singular_values: Vec::new(),
        };
    };
    let (s, v) = (svd.S().column_vector(), svd.V());
    let sv: Vec<f64> = (0..m.min(n)).map(|i| s[i]).collect();
    let cut = sv.first().copied().unwrap_or(0.0) * rank_rtol;
    let rank = sv.iter().take_while(|&&si| si > cut && si > 0.0).count();
    let matrix = (rank > 0 && sigma2.is_finite()).then(|| {
        let mut cov = vec![0.0; n * n];
        for l in 0..rank {
            let w = sigma2 / (sv[l] * sv[l]);
            for a in 0..n {
                let va = v[(a, l)] / e[a];
                for b in 0..n {
                    cov[a * n + b] += w * va * v[(b, l)] / e[b];
                }
            }
        }
        cov
    });
    Covariance {
        sigma2,
        matrix,
        rank,
        scaled_singular_values: sv,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_fit_covariance_is_sigma2_times_the_normal_inverse() {
        // y = x0 + x1 t at t = 0..3 (rows (1, t)): JᵀJ = [[4, 6], [6, 14]], det 20,
        // (JᵀJ)⁻¹ = [[14, -6], [-6, 4]] / 20. With |r|² = 1.8, σ² = 1.8 / 2 = 0.9 and
        // Cov = [[0.63, -0.27], [-0.27, 0.18]].
        let jac = [1.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0];
        let c = covariance(&jac, 4, 2, 1.8, 0.0);
        assert!((c.sigma2 - 0.9).abs() < 1e-15);
        assert_eq!(c.rank, 2);
        let cov = c.matrix.unwrap();
        for (got, want) in cov.iter().zip([0.63, -0.27, -0.27, 0.18]) {
            assert!((got - want).abs() < 1e-12, "{cov:?}");
        }
        // Columns (1,1,1,1)/2 and (0,1,2,3)/sqrt(14): equilibrated JᵀJ = [[1, c], [c, 1]],
        // c = 6 / (2 sqrt(14)), singular values sqrt(1 ± c).
        let cc = 6.0 / (2.0 * 14f64.sqrt());
        assert!((c.scaled_singular_values[0] - (1.0 + cc).sqrt()).abs() < 1e-12);
        assert!((c.scaled_singular_values[1] - (1.0 - cc).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn rank_deficient_jacobian_gets_the_pseudo_inverse_and_its_rank() {
        // Two equal columns (1, 1, 2): rank 1, equilibrated pseudo-inverse of
        // JᵀJ = 6 [[1, 1], [1, 1]] is [[1, 1], [1, 1]] / 24; with |r|² = 5, m - n = 1.
        let jac = [1.0, 1.0, 1.0, 1.0, 2.0, 2.0];
        let c = covariance(&jac, 3, 2, 5.0, 1e-10);
        assert_eq!(c.rank, 1);
        for v in c.matrix.unwrap() {
            assert!((v - 5.0 / 24.0).abs() < 1e-12);
        }
        // m <= n: σ² is NaN and there is no matrix, but the rank is still reported.
        let c = covariance(&[1.0, 0.0, 0.0, 2.0], 2, 2, 1.0, 0.0);
        assert!(c.sigma2.is_nan());
        assert!(c.matrix.is_none());
        assert_eq!(c.rank, 2);
    }

    #[test]
    fn column_norm_sums_in_eight_lanes_then_the_tail() {
        // 19 rows: lanes over rows 0..16, then rows 16, 17, 18 one by one.
        let m = 19;
        let a: Vec<f64> = (0..m).map(|i| 1.0 / (i as f64 + 1.0)).collect();
        let mut lanes = [0.0f64; 8];
        for i in 0..16 {
            lanes[i % 8] += a[i] * a[i];
        }
        let mut want = (lanes[0] + lanes[4]) + (lanes[1] + lanes[5]);
        want += lanes[2] + lanes[6];
        want += lanes[3] + lanes[7];
        for v in &a[16..] {
            want += v * v;
        }
        assert_eq!(column_norm(&a, m, 1, 0), want.sqrt());
        // Below eight rows it is the plain sum.
        assert_eq!(column_norm(&[3.0, 4.0], 2, 1, 0), 5.0);
    }
}
