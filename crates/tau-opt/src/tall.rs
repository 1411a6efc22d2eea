//! A tall matrix reduced to its triangular factor: `A = Q R`, only `R` kept.
//!
//! Least squares, ranks, singular values and covariances of an `m x n` matrix with `m >> n`
//! depend on `A` only through the inner products of its columns, `AᵀA = RᵀR`: an SVD of `R`
//! gives the singular values and right vectors of `A`, a column-pivoted QR of `R` picks the
//! same pivots and the same `|R_ii|` as one of `A` (the pivot rule compares norms of projected
//! columns, which `Qᵀ` keeps), and for `[A | b]` the last column of `R` holds `Qᵀb`, the part
//! of `b` in the column space of `A`. So every `m x n` factorisation becomes one `n x n`
//! factorisation after this reduction, which costs `O(m n²)` once.
//!
//! The reduction is a two-level TSQR (tall-skinny QR): the rows are cut into blocks of
//! [`BLOCK_ROWS`] rows (a fixed size, whatever the number of threads), each block is
//! factorised on its own in parallel, and the stacked block factors are factorised again, in
//! block order. The blocks and their order do not depend on the thread count, and each block's
//! QR runs sequentially, so the result is bit-for-bit the same on 1 or 16 threads. The matrix
//! is read through a closure, so `A` need not exist as one array: a block of rows is built,
//! factorised and dropped (peak memory one block per thread plus the stacked factors).

use faer::Mat;
use rayon::prelude::*;

/// Rows per block of the first level.
pub const BLOCK_ROWS: usize = 2048;

/// The upper-trapezoidal factor of one small matrix: `min(m, n) x n`.
fn thin_r(a: &Mat<f64>) -> Mat<f64> {
    let (m, n) = (a.nrows(), a.ncols());
    if m == 0 {
        return Mat::zeros(0, n);
    }
    let qr = a.qr();
    let r = qr.thin_R();
    // Below the diagonal faer's R holds zeros; copy the trapezoid explicitly.
    Mat::from_fn(r.nrows(), n, |i, j| if j >= i { r[(i, j)] } else { 0.0 })
}

/// The factor `R` (`min(m, n) x n`, upper trapezoidal, `RᵀR = AᵀA`) of the `m x n` matrix
/// whose entry `(i, j)` is `entry(i, j)` (see the module docs). The signs of `R`'s rows are
/// those of the Householder QR; callers use only sign-invariant quantities.
pub fn r_factor(m: usize, n: usize, entry: impl Fn(usize, usize) -> f64 + Sync) -> Mat<f64> {
    reduce(m, n, &entry)
}

/// [`r_factor`] on a closure object (the second level calls it again on the stacked factors).
fn reduce(m: usize, n: usize, entry: &(dyn Fn(usize, usize) -> f64 + Sync)) -> Mat<f64> {
    if m <= BLOCK_ROWS {
        return thin_r(&Mat::from_fn(m, n, entry));
    }
    let blocks = m.div_ceil(BLOCK_ROWS);
    let factors: Vec<Mat<f64>> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let start = b * BLOCK_ROWS;
            let rows = BLOCK_ROWS.min(m - start);
            thin_r(&Mat::from_fn(rows, n, |i, j| entry(start + i, j)))
        })
        .collect();
    let total: usize = factors.iter().map(|f| f.nrows()).sum();
    let mut offsets = Vec::with_capacity(factors.len());
    let mut at = 0;
    for f in &factors {
        offsets.push(at);
        at += f.nrows();
    }
    let stacked = Mat::from_fn(total, n, |i, j| {
        let b = offsets.partition_point(|&o| o <= i) - 1;
        factors[b][(i - offsets[b], j)]
    });
    if total <= BLOCK_ROWS {
        thin_r(&stacked)
    } else {
        reduce(total, n, &|i, j| stacked[(i, j)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Stream;

    fn gram(m: usize, n: usize, a: &dyn Fn(usize, usize) -> f64) -> Vec<f64> {
        let mut g = vec![0.0; n * n];
        for i in 0..m {
            for p in 0..n {
                for q in 0..n {
                    g[p * n + q] += a(i, p) * a(i, q);
                }
            }
        }
        g
    }

    #[test]
    fn the_factor_has_the_matrix_s_gram_matrix_and_is_triangular() {
        // Sizes below, at and above one block, and one needing a second level of blocks.
        for (case, &(m, n)) in [
            (5, 3),
            (3, 5),
            (BLOCK_ROWS, 7),
            (BLOCK_ROWS + 1, 4),
            (3 * BLOCK_ROWS + 17, 9),
            (40 * BLOCK_ROWS + 5, 60),
        ]
        .iter()
        .enumerate()
        {
            let mut s = Stream::splitmix(case as u64 + 11);
            let data: Vec<f64> = (0..m * n).map(|_| s.uniform() - 0.5).collect();
            let a = |i: usize, j: usize| data[i * n + j];
            let r = r_factor(m, n, a);
            assert_eq!((r.nrows(), r.ncols()), (m.min(n), n));
            for i in 0..r.nrows() {
                for j in 0..i.min(n) {
                    assert_eq!(r[(i, j)], 0.0);
                }
            }
            let want = gram(m, n, &a);
            let got = gram(r.nrows(), n, &|i, j| r[(i, j)]);
            let scale = want.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for (w, g) in want.iter().zip(&got) {
                assert!((w - g).abs() <= 1e-12 * scale, "{m}x{n}: {w} vs {g}");
            }
        }
    }

    #[test]
    fn the_factor_is_the_same_on_one_thread_and_on_four() {
        let (m, n) = (5 * BLOCK_ROWS + 3, 12);
        let mut s = Stream::splitmix(3);
        let data: Vec<f64> = (0..m * n).map(|_| s.uniform()).collect();
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| r_factor(m, n, |i, j| data[i * n + j]))
        };
        let (a, b) = (run(1), run(4));
        for i in 0..a.nrows() {
            for j in 0..n {
                assert_eq!(a[(i, j)].to_bits(), b[(i, j)].to_bits());
            }
        }
    }
}
