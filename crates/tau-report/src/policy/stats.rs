//! The chi-square distribution, for the confidence interval of an RMS and the test of a
//! variance factor: its distribution function by the regularised lower incomplete gamma
//! function `P(k/2, x/2)` (series below `a + 1`, continued fraction above; Numerical Recipes,
//! 2nd ed., section 6.2) and its quantile by bisection on it.

use tau_error::ln_gamma;

/// The regularised lower incomplete gamma function `P(a, x)`, `a > 0`, `x >= 0`.
fn lower_gamma(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let front = (-x + a * x.ln() - ln_gamma(a)).exp();
    if x < a + 1.0 {
        // sum_n x^n / (a (a+1) ... (a+n))
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (sum * front).min(1.0)
    } else {
        // Q(a, x) by its continued fraction (modified Lentz).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (1.0 - front * h).max(0.0)
    }
}

/// `P(chi2_k <= x)`, `k > 0` degrees of freedom (not necessarily whole).
pub fn chi2_cdf(x: f64, k: f64) -> f64 {
    lower_gamma(k / 2.0, x / 2.0)
}

/// The `p` quantile of the chi-square distribution with `k > 0` degrees of freedom,
/// `0 < p < 1`: `x` with `P(chi2_k <= x) = p`, to a relative 1e-12.
pub fn chi2_quantile(p: f64, k: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, k.max(1.0));
    while chi2_cdf(hi, k) < p && hi < 1e300 {
        hi *= 2.0;
    }
    for _ in 0..400 {
        let mid = 0.5 * (lo + hi);
        if chi2_cdf(mid, k) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Printed tables (Abramowitz and Stegun, table 26.8; NIST/SEMATECH e-Handbook 1.3.6.7.4),
    /// to the digits printed.
    #[test]
    fn quantiles_match_the_printed_tables() {
        for (p, k, table) in [
            (0.025, 1.0, 0.000_982),
            (0.975, 1.0, 5.024),
            (0.025, 10.0, 3.247),
            (0.975, 10.0, 20.483),
            (0.025, 30.0, 16.791),
            (0.975, 30.0, 46.979),
            (0.025, 100.0, 74.222),
            (0.975, 100.0, 129.561),
            (0.999, 20.0, 45.315),
            (0.001, 20.0, 5.921),
            (0.95, 3.0, 7.815),
            (0.99, 50.0, 76.154),
        ] {
            let q = chi2_quantile(p, k);
            let digits = if table < 0.01 { 1e-6 } else { 1e-3 };
            assert!(
                (q - table).abs() <= 0.6 * digits,
                "chi2({k}) {p}: {q} vs {table}"
            );
        }
    }

    /// Closed forms: `P(chi2_2 <= x) = 1 - exp(-x/2)`; `P(chi2_1 <= x) = erf(sqrt(x/2))`,
    /// checked through `chi2_4`: `1 - exp(-x/2) (1 + x/2)`.
    #[test]
    fn the_distribution_matches_closed_forms() {
        for i in 1..200 {
            let x = i as f64 * 0.25;
            let two = 1.0 - (-x / 2.0).exp();
            assert!((chi2_cdf(x, 2.0) - two).abs() < 1e-13, "{x}");
            let four = 1.0 - (-x / 2.0).exp() * (1.0 + x / 2.0);
            assert!((chi2_cdf(x, 4.0) - four).abs() < 1e-13, "{x}");
            let p = i as f64 / 200.0;
            let q = chi2_quantile(p, 2.0);
            assert!((q / (-2.0 * (1.0 - p).ln()) - 1.0).abs() < 1e-10, "{p}");
        }
    }
}
