//! Small dense linear algebra shared by the models and the error models: condition numbers,
//! LU solves that report the condition number when they fail, and the `Vec3 -> Point`
//! conversion of the error messages.
//!
//! The condition number is `kappa(A) = sigma_max / sigma_min` (ratio of the largest to the
//! smallest singular value, dimensionless), infinite when `sigma_min = 0`.

use crate::{Mat3, Point, Vec3};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Matrix6, OMatrix, SMatrix, U6};

impl From<&Vec3> for Point {
    /// The point of a 3-vector, for messages.
    fn from(v: &Vec3) -> Point {
        Point([v.x, v.y, v.z])
    }
}

fn ratio(max: f64, min: f64) -> f64 {
    if min > 0.0 { max / min } else { f64::INFINITY }
}

/// Condition number `sigma_max / sigma_min` of a 6x6 matrix (infinite if rank-deficient).
fn condition6(m: &Matrix6<f64>) -> f64 {
    let sv = m.svd_unordered(false, false).singular_values;
    ratio(sv.max(), sv.min())
}

/// Condition number `sigma_max / sigma_min` of a 3x3 matrix (infinite if rank-deficient).
pub fn condition3(m: &Mat3) -> f64 {
    let sv = m.svd_unordered(false, false).singular_values;
    ratio(sv.max(), sv.min())
}

/// Solves `a x = b` for a 6x6 `a` by LU. Fails with the condition number of `a` when `a` is
/// singular, the solution is not finite, or the condition number reaches `max_condition`
/// (`f64::INFINITY`: no limit, only exactly singular `a` fail).
pub fn solve6<const C: usize>(
    a: &Matrix6<f64>,
    b: &SMatrix<f64, 6, C>,
    max_condition: f64,
) -> Result<SMatrix<f64, 6, C>, f64> {
    let lu = factor6(a, max_condition)?;
    solve_factored6(a, &lu, b)
}

/// [`solve6`] for two right-hand sides of any number of columns, with one factorisation of
/// `a`; the condition number of `a` when either fails. The LU solve treats each column on
/// its own, so a column's solution is the same bits whatever columns stand beside it, and the
/// same as from two [`solve6`] calls.
pub fn solve6_both<C: Dim, D: Dim>(
    a: &Matrix6<f64>,
    b: &Rhs6<C>,
    c: &Rhs6<D>,
    max_condition: f64,
) -> Result<(Rhs6<C>, Rhs6<D>), f64>
where
    DefaultAllocator: Allocator<U6, C> + Allocator<U6, D>,
{
    let lu = factor6(a, max_condition)?;
    Ok((solve_factored6(a, &lu, b)?, solve_factored6(a, &lu, c)?))
}

/// The LU factors of `a`, or its condition number when `a` is singular or the condition
/// number reaches `max_condition`.
fn factor6(a: &Matrix6<f64>, max_condition: f64) -> Result<Lu6, f64> {
    let lu = a.lu();
    let d = lu.u().diagonal().abs();
    // The pivot ratio under-estimates the condition number; only when it is large is the
    // SVD (ten times the cost of the LU) worth computing.
    let (pmax, pmin) = (d.max(), d.min());
    if pmin.is_nan() || pmin <= 0.0 || pmax / pmin > 1e-3 * max_condition {
        let c = condition6(a);
        if c.is_nan() || c >= max_condition {
            return Err(c);
        }
    }
    Ok(lu)
}

/// `a x = b` from the factors of `a`; the condition number of `a` when `x` is not finite.
fn solve_factored6<C: Dim>(a: &Matrix6<f64>, lu: &Lu6, b: &Rhs6<C>) -> Result<Rhs6<C>, f64>
where
    DefaultAllocator: Allocator<U6, C>,
{
    match lu.solve(b) {
        Some(x) if x.iter().all(|v| v.is_finite()) => Ok(x),
        _ => Err(condition6(a)),
    }
}

/// Right-hand sides (and solutions) of a 6x6 system, `C` columns.
pub type Rhs6<C> = OMatrix<f64, U6, C>;

/// The LU factors of a 6x6 matrix.
type Lu6 = nalgebra::LU<f64, U6, U6>;

/// Solves `a x = b` for a 3x3 `a` by LU. Fails with the condition number of `a` when `a` is
/// singular or the solution is not finite.
pub fn solve3(a: &Mat3, b: &Mat3) -> Result<Mat3, f64> {
    match a.lu().solve(b) {
        Some(x) if x.iter().all(|v| v.is_finite()) => Ok(x),
        _ => Err(condition3(a)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn condition_of_a_diagonal_matrix_is_the_ratio_of_its_entries() {
        let m = Mat3::from_diagonal(&Vec3::new(4.0, -0.5, 2.0));
        let kappa = condition3(&m);
        assert!((kappa - 8.0).abs() < 1e-14, "{kappa}");
        assert_eq!(condition3(&Mat3::zeros()), f64::INFINITY);
    }

    #[test]
    fn solves_return_the_solution_or_the_condition_number() {
        let a = Matrix6::from_diagonal(&nalgebra::Vector6::new(1.0, 2.0, 4.0, 8.0, 16.0, 32.0));
        let b = SMatrix::<f64, 6, 1>::repeat(32.0);
        let x = solve6(&a, &b, f64::INFINITY).unwrap();
        assert_eq!(x.as_slice(), &[32.0, 16.0, 8.0, 4.0, 2.0, 1.0]);
        // kappa = 32: refused at a limit below it, accepted above it.
        let kappa = solve6(&a, &b, 31.0).unwrap_err();
        assert!((kappa - 32.0).abs() < 1e-12, "{kappa}");
        assert_eq!(solve6(&a, &b, 33.0), Ok(x));
        let mut s = a;
        s[(5, 5)] = 0.0;
        assert_eq!(solve6(&s, &b, f64::INFINITY), Err(f64::INFINITY));

        // Two right-hand sides on one factorisation: the bits of two solves, the same errors.
        let dense =
            Matrix6::from_fn(|r, c| 1.0 / (1.0 + r as f64 + c as f64) + (r == c) as u8 as f64);
        let b2 = SMatrix::<f64, 6, 2>::from_fn(|r, c| r as f64 - 2.5 * c as f64 + 0.3);
        let (x1, x2) = solve6_both(&dense, &b, &b2, f64::INFINITY).unwrap();
        assert_eq!(x1, solve6(&dense, &b, f64::INFINITY).unwrap());
        assert_eq!(x2, solve6(&dense, &b2, f64::INFINITY).unwrap());
        assert!((dense * x2 - b2).norm() < 1e-12);
        // A column's solution does not depend on the columns beside it.
        let one = nalgebra::Matrix6xX::from_fn(1, |r, _| b2[(r, 1)]);
        let (y, _) = solve6_both(&dense, &one, &b, f64::INFINITY).unwrap();
        assert_eq!(y.column(0), x2.column(1));
        assert_eq!(solve6_both(&a, &b, &b2, 31.0), Err(kappa));
        assert_eq!(solve6_both(&s, &b, &b2, f64::INFINITY), Err(f64::INFINITY));

        let m = Mat3::from_diagonal(&Vec3::new(2.0, 4.0, 8.0));
        assert_eq!(solve3(&m, &Mat3::identity()).unwrap()[(2, 2)], 0.125);
        assert_eq!(
            solve3(&Mat3::zeros(), &Mat3::identity()),
            Err(f64::INFINITY)
        );
    }

    #[test]
    fn a_point_keeps_the_coordinates() {
        assert_eq!(
            Point::from(&Vec3::new(1.0, -2.5, 3.0)),
            Point([1.0, -2.5, 3.0])
        );
    }
}
