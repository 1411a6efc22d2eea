//! Gross measurements (a beam break, a reflector seated wrong): a test on each pose's
//! whitened residual, the worst one removed and the rest re-fitted, one at a time.
//!
//! # The test
//!
//! At a fit with whitened residuals `v_i = W_i r_i` (unit covariance when the noise is right;
//! [`super::noise`]) and hat matrix blocks `H_ii`, a 3-D gross error in pose `i` alone shows in
//!
//! ```text
//! T_i = v_i^T (I - H_ii)^-1 v_i                       ~ sigma^2 chi^2(3) without one
//! s_(i)^2 = (sum_j |v_j|^2 - T_i) / (r - 3)            the variance without pose i
//! F_i = T_i / (3 s_(i)^2)                              ~ F(3, r - 3),  r = 3M - tr H
//! ```
//!
//! (the externally studentised residual, Baarda's data snooping in three dimensions with the
//! variance estimated without the pose: the test does not depend on the noise level being
//! known, nor on an outlier inflating it). A pose is flagged when `P(F(3, r-3) > F_i) <`
//! [`ALPHA`] = 1e-4, so a clean pose is flagged about once in 10,000 shots; a shot 1 mm off
//! among 10 um tracker noise has `F` of the order of `(1 mm / 10 um)^2 / 3 > 3000` where the
//! limit is about 7.
//!
//! # Masking
//!
//! Several gross errors pull the fit towards them and hide one another, so the poses are
//! removed in rounds: the worst half of those that fail the test (at least one: with three
//! gross shots among 60 poses, one at a time as before), the fit repeated on the linear model
//! (the `linear` module of `identify`), until no pose fails (at most [`MAX_OUTLIER_SHARE`] of the
//! measurements). Where every failing pose has a leverage `tr H_ii` below 0.01 (thousands of
//! poses over tens of parameters), one pose cannot hide another and all go in one round; the
//! rounds then grow with the logarithm of the number found, not with the number. Each removed
//! pose is then tested against the final fit as a prediction, `v^T (I + A_i N^-1 A_i^T)^-1 v /
//! (3 s^2) ~ F(3, r)`, and re-admitted if it passes, so a good pose removed while the fit was
//! still pulled by the others comes back.

use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use tau_kin::{Mat3, Vec3};

/// Significance of the test of one pose: the share of clean poses flagged.
pub const ALPHA: f64 = 1e-4;

/// The largest share of the measurements that may be removed as outliers.
pub const MAX_OUTLIER_SHARE: f64 = 0.3;

/// What the identification does with gross measurements.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum OutlierAction {
    /// No test.
    Off,
    /// Test and report them, but keep them in the fit.
    Flag,
    /// Test, report and leave them out of the fit (the default).
    #[default]
    Remove,
}

impl OutlierAction {
    /// The name on the command line and in files: `off`, `flag` or `remove`.
    pub fn as_str(self) -> &'static str {
        match self {
            OutlierAction::Off => "off",
            OutlierAction::Flag => "flag",
            OutlierAction::Remove => "remove",
        }
    }
}

impl fmt::Display for OutlierAction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for OutlierAction {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "off" => Ok(OutlierAction::Off),
            "flag" => Ok(OutlierAction::Flag),
            "remove" => Ok(OutlierAction::Remove),
            other => Err(format!(
                "unknown outlier action {other:?}; expected off, flag or remove"
            )),
        }
    }
}

/// A measurement the test found gross.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GrossMeasurement {
    /// The measurement, 1-based.
    pub measurement: usize,
    /// Its `id`, if the file gave one.
    pub id: Option<String>,
    /// `|r_i|` at the final estimate, micrometres (of cart position for joint residuals, of
    /// TCP position for Cartesian ones).
    pub residual_um: f64,
    /// The test value `F_i` when it was found (see the module docs); infinite for a pose the
    /// rest of the fit leaves no variance to test against (written `"inf"`).
    #[serde(with = "tau_data::json_number")]
    pub test: f64,
    /// `P(F > F_i)` for a clean pose.
    #[serde(with = "tau_data::json_number")]
    pub p_value: f64,
    /// `removed` or `flagged`.
    pub action: String,
}

/// The studentised test of each pose: `(F_i, p_i)` from whitened residuals and hat blocks,
/// in the same order (see the module docs), computed in parallel. A pose the fit depends on
/// alone (`I - H_ii` singular) cannot be tested and gets `(0, 1)`. The p-value is computed
/// only where `F_i` exceeds the test's critical value at `alpha` (elsewhere it is reported as
/// 1: the pose passes, and the incomplete beta function is the cost of the test at 100,000
/// poses).
pub(crate) fn studentized(whitened: &[Vec3], hats: &[Mat3], alpha: f64) -> Vec<(f64, f64)> {
    let rss: f64 = whitened.iter().map(|v| v.norm_squared()).sum();
    let r: f64 = hats.iter().map(|h| 3.0 - h.trace()).sum();
    let d2 = r - 3.0;
    let critical = (d2 > 0.0).then(|| f_critical(alpha, 3.0, d2));
    whitened
        .par_iter()
        .zip(hats)
        .map(|(v, h)| {
            let Some(critical) = critical else {
                return (0.0, 1.0);
            };
            // Testable when the smallest eigenvalue of I - H exceeds 1e-6: the shifted
            // matrix is positive definite.
            let rest = Mat3::identity() - h;
            if (rest - Mat3::identity() * 1e-6).cholesky().is_none() {
                return (0.0, 1.0);
            }
            let Some(ch) = rest.cholesky() else {
                return (0.0, 1.0);
            };
            let t = v.dot(&ch.solve(v));
            let s2 = ((rss - t) / d2).max(f64::MIN_POSITIVE);
            let f = t / (3.0 * s2);
            let p = if f > critical {
                f_survival(f, 3.0, d2)
            } else {
                1.0
            };
            (f, p)
        })
        .collect()
}

/// The critical value `F*` with `P(F(d1, d2) > F*) = alpha`, by bisection on the survival
/// function (to a relative 1e-12; a pose at the boundary itself gets its exact p-value).
pub(crate) fn f_critical(alpha: f64, d1: f64, d2: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    while f_survival(hi, d1, d2) > alpha && hi < 1e300 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f_survival(mid, d1, d2) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    // Below `lo` every pose passes: its p-value exceeds alpha.
    lo
}

/// The prediction test of a pose left out of a fit: whitened residual `v`, its whitened
/// Jacobian block `a` (3 x k), `ninv = (A^T A)^-1` of the fit, variance factor `s2` on
/// redundancy `r`: `(F, p)` (see the module docs).
pub(crate) fn predicted(
    v: &Vec3,
    a: &DMatrix<f64>,
    ninv: &DMatrix<f64>,
    s2: f64,
    r: f64,
) -> (f64, f64) {
    let c = a * ninv * a.transpose();
    let m = Mat3::identity() + Mat3::from_fn(|i, j| c[(i, j)]);
    let Some(inv) = m.try_inverse() else {
        return (0.0, 1.0);
    };
    let f = (v.transpose() * inv * v)[(0, 0)] / (3.0 * s2.max(f64::MIN_POSITIVE));
    (f, f_survival(f, 3.0, r))
}

/// `P(F(d1, d2) > f)`: the regularised incomplete beta `I_x(d2/2, d1/2)`, `x = d2/(d2 + d1 f)`.
pub fn f_survival(f: f64, d1: f64, d2: f64) -> f64 {
    if f <= 0.0 {
        return 1.0;
    }
    if !f.is_finite() {
        return 0.0;
    }
    incomplete_beta(d2 / (d2 + d1 * f), d2 / 2.0, d1 / 2.0)
}

/// `ln Gamma(x)`, x > 0 (Lanczos, g = 7, 9 terms; relative error about 1e-15). Public for
/// the report's chi-square interval, which needs the same function.
pub fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised incomplete beta `I_x(a, b)` by its continued fraction (modified Lentz).
pub fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    // The fraction converges fast for x < (a + 1) / (a + b + 2); use the symmetry otherwise.
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(1.0 - x, b, a);
    }
    let tiny = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < tiny {
        d = tiny;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = m as f64;
        let num = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        for (k, num) in [
            num,
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ]
        .into_iter()
        .enumerate()
        {
            d = 1.0 + num * d;
            if d.abs() < tiny {
                d = tiny;
            }
            c = 1.0 + num / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if k == 1 && (delta - 1.0).abs() < 1e-15 {
                return front * h / a;
            }
        }
    }
    front * h / a
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed forms: `P(F(2, d2) > f) = (1 + 2 f / d2)^(-d2/2)`; `I_x(a, 1) = x^a`;
    /// `I_x(1/2, 1/2) = (2/pi) asin(sqrt x)`; the chi-square(3) limit
    /// `P(chi2_3 > t) = erfc(sqrt(t/2)) + sqrt(2t/pi) e^(-t/2)` at t = 21.107513 (1e-4).
    #[test]
    fn the_critical_value_inverts_the_closed_form_tail() {
        // F(2, d2): P(F > f) = (1 + 2 f / d2)^(-d2 / 2), so f* = d2 / 2 (alpha^(-2/d2) - 1).
        for d2 in [5.0, 57.0, 3000.0, 3e5] {
            for alpha in [1e-2, 1e-4, 1e-7] {
                let exact = d2 / 2.0 * (f64::powf(alpha, -2.0 / d2) - 1.0);
                let got = f_critical(alpha, 2.0, d2);
                assert!(
                    (got / exact - 1.0).abs() < 1e-9,
                    "{d2} {alpha}: {got} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn the_f_tail_matches_closed_forms() {
        for &(f, d2) in &[(0.5f64, 10.0f64), (3.0, 7.5), (20.0, 130.0), (1e3, 50.0)] {
            let want = (1.0 + 2.0 * f / d2).powf(-d2 / 2.0);
            let got = f_survival(f, 2.0, d2);
            assert!(
                (got / want - 1.0).abs() < 1e-10,
                "{f} {d2}: {got} vs {want}"
            );
        }
        for &(x, a) in &[(0.3, 2.5), (0.9, 0.7)] {
            assert!((incomplete_beta(x, a, 1.0) - f64::powf(x, a)).abs() < 1e-13);
        }
        let x: f64 = 0.37;
        let want = 2.0 / std::f64::consts::PI * x.sqrt().asin();
        assert!((incomplete_beta(x, 0.5, 0.5) - want).abs() < 1e-13);
        // d2 -> infinity: 3 F -> chi-square(3); its 1e-4 quantile is 21.1075 (tables).
        let p = f_survival(21.107_513 / 3.0, 3.0, 1e7);
        assert!((p / 1e-4 - 1.0).abs() < 1e-3, "{p}");
    }
}
