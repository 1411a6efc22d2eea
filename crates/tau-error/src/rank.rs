//! The identifiable base set of parameters: QR with column pivoting on the scaled
//! identification Jacobian.
//!
//! The Jacobian `J` (residuals x parameters) is scaled column by column to unit Euclidean
//! norm, `Js = J E^-1` with `E = diag(|J_j|)`, so the test does not depend on the parameters'
//! units. A column with `|J_j| <= 1e-10 max_k |J_k|` is "no effect on the residuals" and left
//! out. The rest are factorised `Js P = Q R` (faer's `col_piv_qr`, Businger-Golub pivoting):
//! the numerical rank `k` is the number of leading pivots with `|R_ii| > rtol` (`|R_11| = 1`
//! for unit columns), and the base set is the first `k` pivoted columns.
//!
//! A base set can be grown from an earlier one (`prefer`): the preferred columns are
//! factorised first, the others are projected onto the orthogonal complement of the kept
//! preferred ones and factorised with pivoting in their turn. The identification uses this
//! to re-examine the rank at its estimate, where a perturbed machine's platform rotation tells
//! apart parameters that the nominal machine (all links of a cluster parallel, platform never
//! turning) cannot. Those parameters are seen only through second-order effects and are
//! poorly determined, so a grown column must also pass a noise test: on the
//! unscaled (weighted) columns, where the pivot `|R_ii|` is the residual change per unit of the
//! parameter not explained by the base set, the parameter joins only if
//! `|R_ii| > rtol |J_j|` and its predicted standard deviation `sigma / |R_ii|` is at most
//! `max_std` (`sigma` the residuals' standard deviation at the estimate).
//!
//! Every other parameter is fixed at its nominal value with the reason "linear combination of
//! ...": its scaled column is, to within the distance `rho` reported, `Js_p = sum_i c_i Js_i`
//! over the base set (least squares), and the reason lists the parameters with the largest
//! `|c_i|` and the physical coefficients `c_i |J_p| / |J_i|` (a change `dx_p` acts as the
//! changes `dx_i = c_i |J_p| / |J_i| dx_p`).

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Columns at most this fraction of the largest column norm have no effect on the residuals.
pub const NO_EFFECT_RTOL: f64 = 1e-10;

/// A parameter the identification does not estimate, with the reason.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FixedParameter {
    /// The parameter's name.
    pub name: String,
    /// The value it is held at (its nominal value, unless a later rank round found it
    /// dependent after an earlier one had moved it).
    pub value: f64,
    /// Why it is fixed.
    pub reason: String,
}

/// The result of the rank analysis.
#[derive(Clone, Debug)]
pub struct BaseSet {
    /// Indices of the identifiable parameters, in parameter order.
    pub free: Vec<usize>,
    /// The others, in parameter order, with the reason.
    pub fixed: Vec<(usize, String)>,
}

fn coefficient(c: f64) -> String {
    let s = format!("{c:+.4}");
    // Trim trailing zeros of the fixed-point form ("+1.0000" -> "+1").
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "+0" || s == "-0" {
        format!("{c:+.3e}")
    } else {
        s
    }
}

/// The columns `cols` of the unit-scaled Jacobian, minus their projection on the orthonormal
/// columns `q` (m x r) when given.
fn project(a: &Mat<f64>, cols: &[usize], q: Option<&Mat<f64>>) -> Mat<f64> {
    let mut b = Mat::<f64>::from_fn(a.nrows(), cols.len(), |i, k| a[(i, cols[k])]);
    if let Some(q) = q {
        let coef = q.transpose() * &b;
        b -= q * coef;
    }
    b
}

/// Pivoted QR of `b` (columns named by `cols`): the leading pivoted columns for which
/// `accept(column, |R_ii|)` holds, in pivot order, and an orthonormal basis of their span.
fn pivoted(
    b: &Mat<f64>,
    cols: &[usize],
    accept: impl Fn(usize, f64) -> bool,
) -> (Vec<usize>, Mat<f64>) {
    if cols.is_empty() {
        return (Vec::new(), Mat::zeros(b.nrows(), 0));
    }
    let qr = b.col_piv_qr();
    let (fwd, _) = qr.P().arrays();
    let r = qr.thin_R();
    let size = r.nrows().min(r.ncols());
    let k = (0..size)
        .take_while(|&i| accept(cols[fwd[i]], r[(i, i)].abs()))
        .count();
    let q = qr.compute_thin_Q();
    let basis = Mat::<f64>::from_fn(b.nrows(), k, |i, j| q[(i, j)]);
    (fwd[..k].iter().map(|&p| cols[p]).collect(), basis)
}

/// A limit on the predicted standard deviation of parameters added to a base set.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StdLimit {
    /// The residuals' standard deviation, in the units of the (weighted) Jacobian's rows.
    pub sigma: f64,
    /// The largest standard deviation a parameter may have, parameter units.
    pub max_std: f64,
}

/// The base set of `jac` (see the module docs), names for the reasons, threshold `rtol` on
/// the pivots, columns of `prefer` taken first, the others only within `limit` if given.
pub(crate) fn base_set(
    jac: &DMatrix<f64>,
    names: &[String],
    rtol: f64,
    prefer: &[usize],
    limit: Option<StdLimit>,
) -> BaseSet {
    // Every quantity below (column norms, pivots, projections, least-squares distances)
    // depends on the columns' inner products only: work on the triangular factor of the
    // Jacobian, n x n however many residuals (tau_opt::tall).
    let reduced = {
        let (m, n) = jac.shape();
        let r = tau_opt::r_factor(m, n, |i, j| jac[(i, j)]);
        DMatrix::from_fn(r.nrows(), n, |i, j| r[(i, j)])
    };
    let jac = &reduced;
    let (m, n) = jac.shape();
    let norms: Vec<f64> = (0..n).map(|j| jac.column(j).norm()).collect();
    let max = norms.iter().copied().fold(0.0, f64::max);
    let mut fixed: Vec<(usize, String)> = Vec::new();
    let mut cols: Vec<usize> = Vec::new();
    for (j, &c) in norms.iter().enumerate() {
        if !c.is_finite() || c <= NO_EFFECT_RTOL * max {
            fixed.push((j, "no effect on the residuals".to_string()));
        } else {
            cols.push(j);
        }
    }
    if cols.is_empty() || m == 0 {
        return BaseSet {
            free: Vec::new(),
            fixed,
        };
    }
    let a = Mat::<f64>::from_fn(m, n, |i, j| {
        if norms[j] > 0.0 {
            jac[(i, j)] / norms[j]
        } else {
            0.0
        }
    });
    let first: Vec<usize> = cols
        .iter()
        .copied()
        .filter(|j| prefer.contains(j))
        .collect();
    let (mut kept, q1) = pivoted(&project(&a, &first, None), &first, |_, r| r > rtol);
    let rest: Vec<usize> = cols.iter().copied().filter(|j| !kept.contains(j)).collect();
    let kept2 = match limit {
        None => pivoted(&project(&a, &rest, Some(&q1)), &rest, |_, r| r > rtol).0,
        Some(l) => {
            // Physical columns: the pivot is the information per unit parameter, so pivoting
            // takes the parameter of smallest predicted standard deviation first.
            let phys = Mat::<f64>::from_fn(m, n, |i, j| jac[(i, j)]);
            pivoted(&project(&phys, &rest, Some(&q1)), &rest, |j, r| {
                r > rtol * norms[j] && l.sigma <= l.max_std * r
            })
            .0
        }
    };
    kept.extend(kept2);
    kept.sort_unstable();
    let dropped: Vec<usize> = cols.iter().copied().filter(|j| !kept.contains(j)).collect();
    if !dropped.is_empty() {
        let ak = project(&a, &kept, None);
        let ad = project(&a, &dropped, None);
        let qr = ak.qr();
        let c = qr.solve_lstsq(&ad);
        for (d, &j) in dropped.iter().enumerate() {
            let mut res = 0.0;
            for i in 0..m {
                let fit: f64 = (0..kept.len()).map(|l| ak[(i, l)] * c[(l, d)]).sum();
                res += (ad[(i, d)] - fit).powi(2);
            }
            let rho = res.sqrt();
            let mut terms: Vec<(usize, f64, f64)> = (0..kept.len())
                .map(|l| {
                    let i = kept[l];
                    (i, c[(l, d)].abs(), c[(l, d)] * norms[j] / norms[i])
                })
                .collect();
            terms.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            let big = terms.first().map_or(0.0, |t| t.1);
            let significant: Vec<&(usize, f64, f64)> = terms
                .iter()
                .filter(|t| t.1 >= 1e-3 * big && t.1 > 0.0)
                .collect();
            let shown: Vec<String> = significant
                .iter()
                .take(6)
                .map(|t| format!("{} ({})", names[t.0], coefficient(t.2)))
                .collect();
            let mut combination = shown.join(", ");
            if significant.len() > shown.len() {
                combination.push_str(&format!(" and {} more", significant.len() - shown.len()));
            }
            let reason = match limit {
                Some(l) if rho > rtol => format!(
                    "not determined by these measurements: predicted standard deviation \
                     {:.1e} exceeds {:.0e} (nearly a linear combination of {combination}; \
                     distance {rho:.1e} from their span)",
                    l.sigma / (rho * norms[j]),
                    l.max_std
                ),
                _ => format!(
                    "linear combination of {combination} (distance {rho:.1e} from their span)"
                ),
            };
            fixed.push((j, reason));
        }
    }
    fixed.sort_by_key(|f| f.0);
    BaseSet { free: kept, fixed }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dependent_columns_are_named_with_their_combination() {
        // Columns: a, b = 2 a (in physical units), c independent, d = 0.
        let a = [1.0, 2.0, 0.5, -1.0];
        let c = [0.0, 1.0, -1.0, 3.0];
        let jac = DMatrix::from_fn(4, 4, |i, j| match j {
            0 => a[i],
            1 => 2.0 * a[i],
            2 => c[i],
            _ => 0.0,
        });
        let names: Vec<String> = ["a", "b", "c", "d"].iter().map(|s| s.to_string()).collect();
        let base = base_set(&jac, &names, 1e-8, &[], None);
        assert_eq!(base.free.len(), 2);
        assert!(base.free.contains(&2));
        let fixed: Vec<&(usize, String)> = base.fixed.iter().collect();
        assert_eq!(fixed.len(), 2);
        assert_eq!(
            fixed.iter().find(|f| f.0 == 3).unwrap().1,
            "no effect on the residuals"
        );
        // Whichever of a, b is kept, the other is +2 or +0.5 times it.
        let dep = fixed.iter().find(|f| f.0 < 2).unwrap();
        if dep.0 == 0 {
            assert!(
                dep.1.starts_with("linear combination of b (+0.5)"),
                "{}",
                dep.1
            );
        } else {
            assert!(
                dep.1.starts_with("linear combination of a (+2)"),
                "{}",
                dep.1
            );
        }
    }

    #[test]
    fn coefficients_print_short() {
        assert_eq!(coefficient(1.0), "+1");
        assert_eq!(coefficient(-0.25), "-0.25");
        assert_eq!(coefficient(1e-7), "+1.000e-7");
    }
}
