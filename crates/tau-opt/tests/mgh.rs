//! The Moré-Garbow-Hillstrom least-squares test problems.
//!
//! Source for every residual, starting point and minimum value below: J. J. Moré, B. S. Garbow
//! and K. E. Hillstrom, "Testing unconstrained optimization software", ACM Transactions on
//! Mathematical Software 7(1), 17-41, 1981 (numbered as in the paper). f = sum_i f_i(x)^2.
//! Published minima are given there to 6 significant digits ("8.21487...e-3"), so a value
//! passes when it is within one unit of the last printed digit (the paper truncates some
//! values and rounds others); a published f = 0 passes below 1e-20. The linear problems 32-34
//! have closed-form minima, checked to 1e-10 relative.
//!
//! Exceptions (several published minima; the test accepts any of them and states which one
//! LM reaches from the standard start in `EXPECTED_MINIMUM`): 2 Freudenstein-Roth (0 or
//! 48.9842), 8 Bard (8.21487e-3 or 17.4286 at infinity), 15 Kowalik-Osborne (3.07505e-4 or
//! 1.02734e-3 at infinity), 18 Biggs EXP6 (5.65565e-3 or 0), 26 trigonometric (0 or
//! 2.79506e-5), 27 Brown almost-linear (0 or 1; f = 1 is exact, at (0, ..., 0, n + 1), where
//! the Jacobian has rank n - 1 and convergence is linear, so it is accepted to 1e-9 relative).
//! From the standard starts LM reaches 48.9842, 8.21487e-3, 3.07505e-4, 5.65565e-3 (0 with
//! central differences), 2.79506e-5 and 1 respectively.

use std::f64::consts::PI;

use tau_opt::{
    Bounds, ComplexRfOptions, EvalError, GaussNewtonStep, GlobalMethod, HybridOptions,
    LeastSquares, LinearizedProblem, LmOptions, OptError, RoundsOptions, SolverResult, StopReason,
    gauss_newton_rounds, hybrid, levenberg_marquardt, numerical_jacobian,
};

/// One MGH problem: residuals and analytic Jacobian (row-major m x n); n = x.len() and
/// m = r.len() inside the functions.
struct Mgh {
    number: u32,
    name: &'static str,
    m: usize,
    x0: Vec<f64>,
    res: fn(&[f64], &mut [f64]),
    jac: fn(&[f64], &mut [f64]),
    /// Published minimum values (several where the paper lists several).
    minima: Vec<f64>,
    /// Tolerance of each nonzero minimum: one unit of its last printed digit, or a relative
    /// 1e-10 for a closed-form minimum.
    tol: Vec<f64>,
    /// Whether `minima` are exact (closed form): then |value - f| <= tol.
    exact: bool,
}

impl LeastSquares for Mgh {
    fn dim(&self) -> usize {
        self.x0.len()
    }
    fn residual_count(&self) -> usize {
        self.m
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        (self.res)(x, r);
        Ok(())
    }
    fn jacobian(&self, x: &[f64], j: &mut [f64]) -> Option<Result<(), EvalError>> {
        j.fill(0.0);
        (self.jac)(x, j);
        Some(Ok(()))
    }
}

/// The same residuals without the analytic Jacobian (LM then uses central differences).
struct NoJacobian<'a>(&'a Mgh);
impl LeastSquares for NoJacobian<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn residual_count(&self) -> usize {
        self.0.m
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        self.0.residuals(x, r)
    }
}

// ---- 1 Rosenbrock, n = m = 2, x0 = (-1.2, 1), f = 0 at (1, 1) ----
fn rosenbrock_r(x: &[f64], r: &mut [f64]) {
    r[0] = 10.0 * (x[1] - x[0] * x[0]);
    r[1] = 1.0 - x[0];
}
fn rosenbrock_j(x: &[f64], j: &mut [f64]) {
    j.copy_from_slice(&[-20.0 * x[0], 10.0, -1.0, 0.0]);
}

// ---- 2 Freudenstein and Roth, n = m = 2, x0 = (0.5, -2) ----
fn freudenstein_roth_r(x: &[f64], r: &mut [f64]) {
    r[0] = -13.0 + x[0] + ((5.0 - x[1]) * x[1] - 2.0) * x[1];
    r[1] = -29.0 + x[0] + ((x[1] + 1.0) * x[1] - 14.0) * x[1];
}
fn freudenstein_roth_j(x: &[f64], j: &mut [f64]) {
    let y = x[1];
    j.copy_from_slice(&[
        1.0,
        10.0 * y - 3.0 * y * y - 2.0,
        1.0,
        3.0 * y * y + 2.0 * y - 14.0,
    ]);
}

// ---- 3 Powell badly scaled, n = m = 2, x0 = (0, 1) ----
fn powell_bs_r(x: &[f64], r: &mut [f64]) {
    r[0] = 1e4 * x[0] * x[1] - 1.0;
    r[1] = (-x[0]).exp() + (-x[1]).exp() - 1.0001;
}
fn powell_bs_j(x: &[f64], j: &mut [f64]) {
    j.copy_from_slice(&[1e4 * x[1], 1e4 * x[0], -(-x[0]).exp(), -(-x[1]).exp()]);
}

// ---- 4 Brown badly scaled, n = 2, m = 3, x0 = (1, 1) ----
fn brown_bs_r(x: &[f64], r: &mut [f64]) {
    r[0] = x[0] - 1e6;
    r[1] = x[1] - 2e-6;
    r[2] = x[0] * x[1] - 2.0;
}
fn brown_bs_j(x: &[f64], j: &mut [f64]) {
    j.copy_from_slice(&[1.0, 0.0, 0.0, 1.0, x[1], x[0]]);
}

// ---- 5 Beale, n = 2, m = 3, x0 = (1, 1) ----
const BEALE_Y: [f64; 3] = [1.5, 2.25, 2.625];
fn beale_r(x: &[f64], r: &mut [f64]) {
    for i in 0..3 {
        r[i] = BEALE_Y[i] - x[0] * (1.0 - x[1].powi(i as i32 + 1));
    }
}
fn beale_j(x: &[f64], j: &mut [f64]) {
    for i in 0..3 {
        let k = i as i32 + 1;
        j[2 * i] = -(1.0 - x[1].powi(k));
        j[2 * i + 1] = x[0] * k as f64 * x[1].powi(k - 1);
    }
}

// ---- 6 Jennrich and Sampson, n = 2, m = 10, x0 = (0.3, 0.4) ----
fn jennrich_sampson_r(x: &[f64], r: &mut [f64]) {
    for (i, ri) in r.iter_mut().enumerate() {
        let k = (i + 1) as f64;
        *ri = 2.0 + 2.0 * k - ((k * x[0]).exp() + (k * x[1]).exp());
    }
}
fn jennrich_sampson_j(x: &[f64], j: &mut [f64]) {
    for i in 0..j.len() / 2 {
        let k = (i + 1) as f64;
        j[2 * i] = -k * (k * x[0]).exp();
        j[2 * i + 1] = -k * (k * x[1]).exp();
    }
}

// ---- 7 Helical valley, n = m = 3, x0 = (-1, 0, 0) ----
/// theta = atan(x2/x1)/(2 pi), + 0.5 if x1 < 0 (the paper's definition; x1 = 0 is not used).
fn helical_theta(x: &[f64]) -> f64 {
    let t = (x[1] / x[0]).atan() / (2.0 * PI);
    if x[0] < 0.0 { t + 0.5 } else { t }
}
fn helical_r(x: &[f64], r: &mut [f64]) {
    r[0] = 10.0 * (x[2] - 10.0 * helical_theta(x));
    r[1] = 10.0 * ((x[0] * x[0] + x[1] * x[1]).sqrt() - 1.0);
    r[2] = x[2];
}
fn helical_j(x: &[f64], j: &mut [f64]) {
    let q = x[0] * x[0] + x[1] * x[1];
    let rho = q.sqrt();
    // d theta/dx1 = -x2 / (2 pi q), d theta/dx2 = x1 / (2 pi q)
    j[0] = 100.0 * x[1] / (2.0 * PI * q);
    j[1] = -100.0 * x[0] / (2.0 * PI * q);
    j[2] = 10.0;
    j[3] = 10.0 * x[0] / rho;
    j[4] = 10.0 * x[1] / rho;
    j[8] = 1.0;
}

// ---- 8 Bard, n = 3, m = 15, x0 = (1, 1, 1) ----
const BARD_Y: [f64; 15] = [
    0.14, 0.18, 0.22, 0.25, 0.29, 0.32, 0.35, 0.39, 0.37, 0.58, 0.73, 0.96, 1.34, 2.10, 4.39,
];
fn bard_uvw(i: usize) -> (f64, f64, f64) {
    let u = (i + 1) as f64;
    let v = 16.0 - u;
    (u, v, u.min(v))
}
fn bard_r(x: &[f64], r: &mut [f64]) {
    for i in 0..15 {
        let (u, v, w) = bard_uvw(i);
        r[i] = BARD_Y[i] - (x[0] + u / (v * x[1] + w * x[2]));
    }
}
fn bard_j(x: &[f64], j: &mut [f64]) {
    for i in 0..15 {
        let (u, v, w) = bard_uvw(i);
        let d = v * x[1] + w * x[2];
        j[3 * i] = -1.0;
        j[3 * i + 1] = u * v / (d * d);
        j[3 * i + 2] = u * w / (d * d);
    }
}

// ---- 9 Gaussian, n = 3, m = 15, x0 = (0.4, 1, 0) ----
const GAUSS_Y: [f64; 15] = [
    0.0009, 0.0044, 0.0175, 0.0540, 0.1295, 0.2420, 0.3521, 0.3989, 0.3521, 0.2420, 0.1295, 0.0540,
    0.0175, 0.0044, 0.0009,
];
fn gaussian_r(x: &[f64], r: &mut [f64]) {
    for i in 0..15 {
        let t = (7.0 - i as f64) / 2.0;
        r[i] = x[0] * (-x[1] * (t - x[2]).powi(2) / 2.0).exp() - GAUSS_Y[i];
    }
}
fn gaussian_j(x: &[f64], j: &mut [f64]) {
    for i in 0..15 {
        let t = (7.0 - i as f64) / 2.0;
        let d = t - x[2];
        let e = (-x[1] * d * d / 2.0).exp();
        j[3 * i] = e;
        j[3 * i + 1] = -x[0] * e * d * d / 2.0;
        j[3 * i + 2] = x[0] * e * x[1] * d;
    }
}

// ---- 10 Meyer, n = 3, m = 16, x0 = (0.02, 4000, 250) ----
const MEYER_Y: [f64; 16] = [
    34780.0, 28610.0, 23650.0, 19630.0, 16370.0, 13720.0, 11540.0, 9744.0, 8261.0, 7030.0, 6005.0,
    5147.0, 4427.0, 3820.0, 3307.0, 2872.0,
];
fn meyer_r(x: &[f64], r: &mut [f64]) {
    for i in 0..16 {
        let t = 45.0 + 5.0 * (i + 1) as f64;
        r[i] = x[0] * (x[1] / (t + x[2])).exp() - MEYER_Y[i];
    }
}
fn meyer_j(x: &[f64], j: &mut [f64]) {
    for i in 0..16 {
        let t = 45.0 + 5.0 * (i + 1) as f64;
        let d = t + x[2];
        let e = (x[1] / d).exp();
        j[3 * i] = e;
        j[3 * i + 1] = x[0] * e / d;
        j[3 * i + 2] = -x[0] * e * x[1] / (d * d);
    }
}

// ---- 11 Gulf research and development, n = 3, m = 99, x0 = (5, 2.5, 0.15) ----
fn gulf_ty(i: usize) -> (f64, f64) {
    let t = (i + 1) as f64 / 100.0;
    (t, 25.0 + (-50.0 * t.ln()).powf(2.0 / 3.0))
}
fn gulf_r(x: &[f64], r: &mut [f64]) {
    for (i, ri) in r.iter_mut().enumerate() {
        let (t, y) = gulf_ty(i);
        *ri = (-(y - x[1]).abs().powf(x[2]) / x[0]).exp() - t;
    }
}
fn gulf_j(x: &[f64], j: &mut [f64]) {
    for i in 0..j.len() / 3 {
        let (_, y) = gulf_ty(i);
        let a = (y - x[1]).abs();
        let p = a.powf(x[2]);
        let e = (-p / x[0]).exp();
        j[3 * i] = e * p / (x[0] * x[0]);
        j[3 * i + 1] = e * x[2] * a.powf(x[2] - 1.0) * (y - x[1]).signum() / x[0];
        j[3 * i + 2] = -e * p * a.ln() / x[0];
    }
}

// ---- 12 Box three-dimensional, n = 3, m = 10, x0 = (0, 10, 20) ----
fn box3d_r(x: &[f64], r: &mut [f64]) {
    for (i, ri) in r.iter_mut().enumerate() {
        let t = 0.1 * (i + 1) as f64;
        *ri = (-t * x[0]).exp() - (-t * x[1]).exp() - x[2] * ((-t).exp() - (-10.0 * t).exp());
    }
}
fn box3d_j(x: &[f64], j: &mut [f64]) {
    for i in 0..j.len() / 3 {
        let t = 0.1 * (i + 1) as f64;
        j[3 * i] = -t * (-t * x[0]).exp();
        j[3 * i + 1] = t * (-t * x[1]).exp();
        j[3 * i + 2] = -((-t).exp() - (-10.0 * t).exp());
    }
}

// ---- 13 Powell singular, n = m = 4, x0 = (3, -1, 0, 1); 22 extended (blocks of 4) ----
fn powell_singular_r(x: &[f64], r: &mut [f64]) {
    for b in 0..x.len() / 4 {
        let (x1, x2, x3, x4) = (x[4 * b], x[4 * b + 1], x[4 * b + 2], x[4 * b + 3]);
        r[4 * b] = x1 + 10.0 * x2;
        r[4 * b + 1] = 5f64.sqrt() * (x3 - x4);
        r[4 * b + 2] = (x2 - 2.0 * x3).powi(2);
        r[4 * b + 3] = 10f64.sqrt() * (x1 - x4).powi(2);
    }
}
fn powell_singular_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for b in 0..n / 4 {
        let (x1, x2, x3, x4) = (x[4 * b], x[4 * b + 1], x[4 * b + 2], x[4 * b + 3]);
        let c = 4 * b;
        let row = |k: usize| (4 * b + k) * n;
        j[row(0) + c] = 1.0;
        j[row(0) + c + 1] = 10.0;
        j[row(1) + c + 2] = 5f64.sqrt();
        j[row(1) + c + 3] = -5f64.sqrt();
        j[row(2) + c + 1] = 2.0 * (x2 - 2.0 * x3);
        j[row(2) + c + 2] = -4.0 * (x2 - 2.0 * x3);
        j[row(3) + c] = 2.0 * 10f64.sqrt() * (x1 - x4);
        j[row(3) + c + 3] = -2.0 * 10f64.sqrt() * (x1 - x4);
    }
}

// ---- 14 Wood, n = 4, m = 6, x0 = (-3, -1, -3, -1) ----
fn wood_r(x: &[f64], r: &mut [f64]) {
    r[0] = 10.0 * (x[1] - x[0] * x[0]);
    r[1] = 1.0 - x[0];
    r[2] = 90f64.sqrt() * (x[3] - x[2] * x[2]);
    r[3] = 1.0 - x[2];
    r[4] = 10f64.sqrt() * (x[1] + x[3] - 2.0);
    r[5] = (x[1] - x[3]) / 10f64.sqrt();
}
fn wood_j(x: &[f64], j: &mut [f64]) {
    let (s90, s10) = (90f64.sqrt(), 10f64.sqrt());
    j.copy_from_slice(&[
        -20.0 * x[0],
        10.0,
        0.0,
        0.0,
        -1.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -2.0 * s90 * x[2],
        s90,
        0.0,
        0.0,
        -1.0,
        0.0,
        0.0,
        s10,
        0.0,
        s10,
        0.0,
        1.0 / s10,
        0.0,
        -1.0 / s10,
    ]);
}

// ---- 15 Kowalik and Osborne, n = 4, m = 11, x0 = (0.25, 0.39, 0.415, 0.39) ----
const KO_Y: [f64; 11] = [
    0.1957, 0.1947, 0.1735, 0.1600, 0.0844, 0.0627, 0.0456, 0.0342, 0.0323, 0.0235, 0.0246,
];
const KO_U: [f64; 11] = [
    4.0, 2.0, 1.0, 0.5, 0.25, 0.167, 0.125, 0.1, 0.0833, 0.0714, 0.0625,
];
fn kowalik_osborne_r(x: &[f64], r: &mut [f64]) {
    for i in 0..11 {
        let u = KO_U[i];
        r[i] = KO_Y[i] - x[0] * (u * u + u * x[1]) / (u * u + u * x[2] + x[3]);
    }
}
fn kowalik_osborne_j(x: &[f64], j: &mut [f64]) {
    for i in 0..11 {
        let u = KO_U[i];
        let num = u * u + u * x[1];
        let den = u * u + u * x[2] + x[3];
        j[4 * i] = -num / den;
        j[4 * i + 1] = -x[0] * u / den;
        j[4 * i + 2] = x[0] * num * u / (den * den);
        j[4 * i + 3] = x[0] * num / (den * den);
    }
}

// ---- 16 Brown and Dennis, n = 4, m = 20, x0 = (25, 5, -5, -1) ----
fn brown_dennis_r(x: &[f64], r: &mut [f64]) {
    for (i, ri) in r.iter_mut().enumerate() {
        let t = (i + 1) as f64 / 5.0;
        let a = x[0] + t * x[1] - t.exp();
        let b = x[2] + x[3] * t.sin() - t.cos();
        *ri = a * a + b * b;
    }
}
fn brown_dennis_j(x: &[f64], j: &mut [f64]) {
    for i in 0..j.len() / 4 {
        let t = (i + 1) as f64 / 5.0;
        let a = x[0] + t * x[1] - t.exp();
        let b = x[2] + x[3] * t.sin() - t.cos();
        j[4 * i..4 * i + 4].copy_from_slice(&[2.0 * a, 2.0 * a * t, 2.0 * b, 2.0 * b * t.sin()]);
    }
}

// ---- 17 Osborne 1, n = 5, m = 33, x0 = (0.5, 1.5, -1, 0.01, 0.02) ----
const OSB1_Y: [f64; 33] = [
    0.844, 0.908, 0.932, 0.936, 0.925, 0.908, 0.881, 0.850, 0.818, 0.784, 0.751, 0.718, 0.685,
    0.658, 0.628, 0.603, 0.580, 0.558, 0.538, 0.522, 0.506, 0.490, 0.478, 0.467, 0.457, 0.448,
    0.438, 0.431, 0.424, 0.420, 0.414, 0.411, 0.406,
];
fn osborne1_r(x: &[f64], r: &mut [f64]) {
    for i in 0..33 {
        let t = 10.0 * i as f64;
        r[i] = OSB1_Y[i] - (x[0] + x[1] * (-t * x[3]).exp() + x[2] * (-t * x[4]).exp());
    }
}
fn osborne1_j(x: &[f64], j: &mut [f64]) {
    for i in 0..33 {
        let t = 10.0 * i as f64;
        let (e4, e5) = ((-t * x[3]).exp(), (-t * x[4]).exp());
        j[5 * i..5 * i + 5].copy_from_slice(&[-1.0, -e4, -e5, t * x[1] * e4, t * x[2] * e5]);
    }
}

// ---- 18 Biggs EXP6, n = 6, m = 13, x0 = (1, 2, 1, 1, 1, 1) ----
fn biggs_r(x: &[f64], r: &mut [f64]) {
    for (i, ri) in r.iter_mut().enumerate() {
        let t = 0.1 * (i + 1) as f64;
        let y = (-t).exp() - 5.0 * (-10.0 * t).exp() + 3.0 * (-4.0 * t).exp();
        *ri = x[2] * (-t * x[0]).exp() - x[3] * (-t * x[1]).exp() + x[5] * (-t * x[4]).exp() - y;
    }
}
fn biggs_j(x: &[f64], j: &mut [f64]) {
    for i in 0..j.len() / 6 {
        let t = 0.1 * (i + 1) as f64;
        let (e1, e2, e5) = ((-t * x[0]).exp(), (-t * x[1]).exp(), (-t * x[4]).exp());
        j[6 * i..6 * i + 6].copy_from_slice(&[
            -t * x[2] * e1,
            t * x[3] * e2,
            e1,
            -e2,
            -t * x[5] * e5,
            e5,
        ]);
    }
}

// ---- 19 Osborne 2, n = 11, m = 65 ----
const OSB2_Y: [f64; 65] = [
    1.366, 1.191, 1.112, 1.013, 0.991, 0.885, 0.831, 0.847, 0.786, 0.725, 0.746, 0.679, 0.608,
    0.655, 0.616, 0.606, 0.602, 0.626, 0.651, 0.724, 0.649, 0.649, 0.694, 0.644, 0.624, 0.661,
    0.612, 0.558, 0.533, 0.495, 0.500, 0.423, 0.395, 0.375, 0.372, 0.391, 0.396, 0.405, 0.428,
    0.429, 0.523, 0.562, 0.607, 0.653, 0.672, 0.708, 0.633, 0.668, 0.645, 0.632, 0.591, 0.559,
    0.597, 0.625, 0.739, 0.710, 0.729, 0.720, 0.636, 0.581, 0.428, 0.292, 0.162, 0.098, 0.054,
];
fn osborne2_r(x: &[f64], r: &mut [f64]) {
    for i in 0..65 {
        let t = i as f64 / 10.0;
        r[i] = OSB2_Y[i]
            - (x[0] * (-t * x[4]).exp()
                + x[1] * (-(t - x[8]).powi(2) * x[5]).exp()
                + x[2] * (-(t - x[9]).powi(2) * x[6]).exp()
                + x[3] * (-(t - x[10]).powi(2) * x[7]).exp());
    }
}
fn osborne2_j(x: &[f64], j: &mut [f64]) {
    for i in 0..65 {
        let t = i as f64 / 10.0;
        let row = &mut j[11 * i..11 * i + 11];
        let e1 = (-t * x[4]).exp();
        row[0] = -e1;
        row[4] = t * x[0] * e1;
        // Gaussian terms k = 1, 2, 3: amplitude x[k], width x[4 + k], centre x[7 + k].
        for k in 1..4 {
            let d = t - x[7 + k];
            let e = (-d * d * x[4 + k]).exp();
            row[k] = -e;
            row[4 + k] = x[k] * d * d * e;
            row[7 + k] = -2.0 * x[k] * x[4 + k] * d * e;
        }
    }
}

// ---- 20 Watson, 2 <= n <= 31, m = 31, x0 = 0 ----
fn watson_r(x: &[f64], r: &mut [f64]) {
    for i in 0..29 {
        let t = (i + 1) as f64 / 29.0;
        let (mut s1, mut s2, mut tp) = (0.0, 0.0, 1.0);
        for (k, &xk) in x.iter().enumerate() {
            if k >= 1 {
                s1 += k as f64 * xk * tp / t; // (j-1) x_j t^(j-2) with j = k+1, tp = t^k
            }
            s2 += xk * tp;
            tp *= t;
        }
        r[i] = s1 - s2 * s2 - 1.0;
    }
    r[29] = x[0];
    r[30] = x[1] - x[0] * x[0] - 1.0;
}
fn watson_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for i in 0..29 {
        let t = (i + 1) as f64 / 29.0;
        let s2: f64 = x
            .iter()
            .enumerate()
            .map(|(k, &xk)| xk * t.powi(k as i32))
            .sum();
        for k in 0..n {
            let lin = if k >= 1 {
                k as f64 * t.powi(k as i32 - 1)
            } else {
                0.0
            };
            j[i * n + k] = lin - 2.0 * s2 * t.powi(k as i32);
        }
    }
    j[29 * n] = 1.0;
    j[30 * n] = -2.0 * x[0];
    j[30 * n + 1] = 1.0;
}

// ---- 21 Extended Rosenbrock, n even, m = n, x0 = (-1.2, 1, ...) ----
fn ext_rosenbrock_r(x: &[f64], r: &mut [f64]) {
    for b in 0..x.len() / 2 {
        r[2 * b] = 10.0 * (x[2 * b + 1] - x[2 * b] * x[2 * b]);
        r[2 * b + 1] = 1.0 - x[2 * b];
    }
}
fn ext_rosenbrock_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for b in 0..n / 2 {
        j[2 * b * n + 2 * b] = -20.0 * x[2 * b];
        j[2 * b * n + 2 * b + 1] = 10.0;
        j[(2 * b + 1) * n + 2 * b] = -1.0;
    }
}

// ---- 23 Penalty I, m = n + 1, x0_j = j ----
const PENALTY_A: f64 = 1e-5;
fn penalty1_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    for i in 0..n {
        r[i] = PENALTY_A.sqrt() * (x[i] - 1.0);
    }
    r[n] = x.iter().map(|v| v * v).sum::<f64>() - 0.25;
}
fn penalty1_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for i in 0..n {
        j[i * n + i] = PENALTY_A.sqrt();
        j[n * n + i] = 2.0 * x[i];
    }
}

// ---- 24 Penalty II, m = 2n, x0 = 1/2 ----
fn penalty2_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    let sa = PENALTY_A.sqrt();
    r[0] = x[0] - 0.2;
    for i in 1..n {
        let y = ((i + 1) as f64 / 10.0).exp() + (i as f64 / 10.0).exp();
        r[i] = sa * ((x[i] / 10.0).exp() + (x[i - 1] / 10.0).exp() - y);
    }
    for i in n..2 * n - 1 {
        r[i] = sa * ((x[i - n + 1] / 10.0).exp() - (-0.1f64).exp());
    }
    r[2 * n - 1] = x
        .iter()
        .enumerate()
        .map(|(k, v)| (n - k) as f64 * v * v)
        .sum::<f64>()
        - 1.0;
}
fn penalty2_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    let sa = PENALTY_A.sqrt();
    j[0] = 1.0;
    for i in 1..n {
        j[i * n + i] = sa * (x[i] / 10.0).exp() / 10.0;
        j[i * n + i - 1] = sa * (x[i - 1] / 10.0).exp() / 10.0;
    }
    for i in n..2 * n - 1 {
        j[i * n + i - n + 1] = sa * (x[i - n + 1] / 10.0).exp() / 10.0;
    }
    for k in 0..n {
        j[(2 * n - 1) * n + k] = 2.0 * (n - k) as f64 * x[k];
    }
}

// ---- 25 Variably dimensioned, m = n + 2, x0_j = 1 - j/n ----
fn var_dim_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    let s: f64 = x
        .iter()
        .enumerate()
        .map(|(k, v)| (k + 1) as f64 * (v - 1.0))
        .sum();
    for i in 0..n {
        r[i] = x[i] - 1.0;
    }
    r[n] = s;
    r[n + 1] = s * s;
}
fn var_dim_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    let s: f64 = x
        .iter()
        .enumerate()
        .map(|(k, v)| (k + 1) as f64 * (v - 1.0))
        .sum();
    for i in 0..n {
        j[i * n + i] = 1.0;
        j[n * n + i] = (i + 1) as f64;
        j[(n + 1) * n + i] = 2.0 * s * (i + 1) as f64;
    }
}

// ---- 26 Trigonometric, m = n, x0 = 1/n ----
fn trig_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    let c: f64 = x.iter().map(|v| v.cos()).sum();
    for i in 0..n {
        r[i] = n as f64 - c + (i + 1) as f64 * (1.0 - x[i].cos()) - x[i].sin();
    }
}
fn trig_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for i in 0..n {
        for k in 0..n {
            j[i * n + k] = x[k].sin();
        }
        j[i * n + i] += (i + 1) as f64 * x[i].sin() - x[i].cos();
    }
}

// ---- 27 Brown almost-linear, m = n, x0 = 1/2 ----
fn brown_al_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    let s: f64 = x.iter().sum();
    for i in 0..n - 1 {
        r[i] = x[i] + s - (n + 1) as f64;
    }
    r[n - 1] = x.iter().product::<f64>() - 1.0;
}
fn brown_al_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for i in 0..n - 1 {
        for k in 0..n {
            j[i * n + k] = if i == k { 2.0 } else { 1.0 };
        }
    }
    for k in 0..n {
        j[(n - 1) * n + k] = (0..n).filter(|&l| l != k).map(|l| x[l]).product();
    }
}

// ---- 28 Discrete boundary value, m = n, x0_j = t_j (t_j - 1) ----
fn dbv_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    let h = 1.0 / (n + 1) as f64;
    for i in 0..n {
        let t = (i + 1) as f64 * h;
        let left = if i > 0 { x[i - 1] } else { 0.0 };
        let right = if i + 1 < n { x[i + 1] } else { 0.0 };
        r[i] = 2.0 * x[i] - left - right + h * h * (x[i] + t + 1.0).powi(3) / 2.0;
    }
}
fn dbv_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    let h = 1.0 / (n + 1) as f64;
    for i in 0..n {
        let t = (i + 1) as f64 * h;
        j[i * n + i] = 2.0 + 1.5 * h * h * (x[i] + t + 1.0).powi(2);
        if i > 0 {
            j[i * n + i - 1] = -1.0;
        }
        if i + 1 < n {
            j[i * n + i + 1] = -1.0;
        }
    }
}

// ---- 29 Discrete integral equation, m = n, x0_j = t_j (t_j - 1) ----
fn die_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    let h = 1.0 / (n + 1) as f64;
    let t = |k: usize| (k + 1) as f64 * h;
    for i in 0..n {
        let s1: f64 = (0..=i).map(|k| t(k) * (x[k] + t(k) + 1.0).powi(3)).sum();
        let s2: f64 = (i + 1..n)
            .map(|k| (1.0 - t(k)) * (x[k] + t(k) + 1.0).powi(3))
            .sum();
        r[i] = x[i] + h * ((1.0 - t(i)) * s1 + t(i) * s2) / 2.0;
    }
}
fn die_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    let h = 1.0 / (n + 1) as f64;
    let t = |k: usize| (k + 1) as f64 * h;
    for i in 0..n {
        for k in 0..n {
            let d = 3.0 * (x[k] + t(k) + 1.0).powi(2);
            let w = if k <= i {
                (1.0 - t(i)) * t(k)
            } else {
                t(i) * (1.0 - t(k))
            };
            j[i * n + k] = h * w * d / 2.0 + if i == k { 1.0 } else { 0.0 };
        }
    }
}

// ---- 30 Broyden tridiagonal, m = n, x0 = -1 ----
fn btri_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    for i in 0..n {
        let left = if i > 0 { x[i - 1] } else { 0.0 };
        let right = if i + 1 < n { x[i + 1] } else { 0.0 };
        r[i] = (3.0 - 2.0 * x[i]) * x[i] - left - 2.0 * right + 1.0;
    }
}
fn btri_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for i in 0..n {
        j[i * n + i] = 3.0 - 4.0 * x[i];
        if i > 0 {
            j[i * n + i - 1] = -1.0;
        }
        if i + 1 < n {
            j[i * n + i + 1] = -2.0;
        }
    }
}

// ---- 31 Broyden banded, m = n, x0 = -1, ml = 5, mu = 1 ----
fn bband_set(i: usize, n: usize) -> impl Iterator<Item = usize> {
    (i.saturating_sub(5)..(i + 2).min(n)).filter(move |&k| k != i)
}
fn bband_r(x: &[f64], r: &mut [f64]) {
    let n = x.len();
    for i in 0..n {
        let s: f64 = bband_set(i, n).map(|k| x[k] * (1.0 + x[k])).sum();
        r[i] = x[i] * (2.0 + 5.0 * x[i] * x[i]) + 1.0 - s;
    }
}
fn bband_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for i in 0..n {
        j[i * n + i] = 2.0 + 15.0 * x[i] * x[i];
        for k in bband_set(i, n) {
            j[i * n + k] = -(1.0 + 2.0 * x[k]);
        }
    }
}

// ---- 32 Linear function, full rank, m >= n, x0 = 1; f* = m - n ----
fn lin_full_r(x: &[f64], r: &mut [f64]) {
    let (n, m) = (x.len(), r.len());
    let s: f64 = x.iter().sum();
    for i in 0..m {
        r[i] = if i < n { x[i] } else { 0.0 } - 2.0 * s / m as f64 - 1.0;
    }
}
fn lin_full_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    let m = j.len() / n;
    for i in 0..m {
        for k in 0..n {
            j[i * n + k] = if i == k { 1.0 } else { 0.0 } - 2.0 / m as f64;
        }
    }
}

// ---- 33 Linear function, rank 1, x0 = 1; f* = m (m - 1) / (2 (2m + 1)) ----
fn lin_r1_r(x: &[f64], r: &mut [f64]) {
    let s: f64 = x.iter().enumerate().map(|(k, v)| (k + 1) as f64 * v).sum();
    for (i, ri) in r.iter_mut().enumerate() {
        *ri = (i + 1) as f64 * s - 1.0;
    }
}
fn lin_r1_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    for i in 0..j.len() / n {
        for k in 0..n {
            j[i * n + k] = ((i + 1) * (k + 1)) as f64;
        }
    }
}

// ---- 34 Linear function, rank 1 with zero columns and rows;
//      f* = (m² + 3m - 6) / (2 (2m - 3)) ----
fn lin_r1z_r(x: &[f64], r: &mut [f64]) {
    let (n, m) = (x.len(), r.len());
    let s: f64 = (1..n - 1).map(|k| (k + 1) as f64 * x[k]).sum();
    for (i, ri) in r.iter_mut().enumerate() {
        *ri = if i == 0 || i == m - 1 {
            -1.0
        } else {
            i as f64 * s - 1.0
        };
    }
}
fn lin_r1z_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    let m = j.len() / n;
    for i in 1..m - 1 {
        for k in 1..n - 1 {
            j[i * n + k] = (i * (k + 1)) as f64;
        }
    }
}

// ---- 35 Chebyquad, m = n, x0_j = j / (n + 1) ----
/// Shifted Chebyshev polynomials T_i(2x - 1), i = 1..m, and their x-derivatives.
fn chebyshev(x: f64, m: usize) -> (Vec<f64>, Vec<f64>) {
    let y = 2.0 * x - 1.0;
    let (mut t, mut d) = (vec![1.0, y], vec![0.0, 2.0]);
    for k in 1..m {
        t.push(2.0 * y * t[k] - t[k - 1]);
        d.push(4.0 * t[k] + 2.0 * y * d[k] - d[k - 1]);
    }
    (t, d)
}
fn chebyquad_r(x: &[f64], r: &mut [f64]) {
    let (n, m) = (x.len(), r.len());
    for (i, ri) in r.iter_mut().enumerate() {
        let k = i + 1;
        // integral over [0, 1] of T_k(2x - 1): 0 for odd k, -1 / (k² - 1) for even k.
        *ri = if k % 2 == 0 {
            -1.0 / (k * k - 1) as f64
        } else {
            0.0
        };
    }
    for &xj in x {
        let (t, _) = chebyshev(xj, m);
        for (i, ri) in r.iter_mut().enumerate() {
            *ri -= t[i + 1] / n as f64;
        }
    }
}
fn chebyquad_j(x: &[f64], j: &mut [f64]) {
    let n = x.len();
    let m = j.len() / n;
    for (k, &xk) in x.iter().enumerate() {
        let (_, d) = chebyshev(xk, m);
        for i in 0..m {
            j[i * n + k] = -d[i + 1] / n as f64;
        }
    }
}

/// One unit in the last of 6 significant digits of `v`.
fn unit6(v: f64) -> f64 {
    10f64.powi(v.abs().log10().floor() as i32 - 5)
}

fn problem(
    number: u32,
    name: &'static str,
    m: usize,
    x0: Vec<f64>,
    res: fn(&[f64], &mut [f64]),
    jac: fn(&[f64], &mut [f64]),
    minima: &[f64],
) -> Mgh {
    Mgh {
        number,
        name,
        m,
        x0,
        res,
        jac,
        minima: minima.to_vec(),
        tol: minima
            .iter()
            .map(|&v| if v == 0.0 { 0.0 } else { unit6(v) })
            .collect(),
        exact: false,
    }
}

/// Closed-form minimum, checked to 1e-10 relative.
fn exact(mut p: Mgh) -> Mgh {
    p.tol = p.minima.iter().map(|v| 1e-10 * v.abs()).collect();
    p.exact = true;
    p
}

fn problems() -> Vec<Mgh> {
    let n10 = 10usize;
    let h = 1.0 / 11.0;
    let t_start: Vec<f64> = (1..=n10)
        .map(|j| j as f64 * h * (j as f64 * h - 1.0))
        .collect();
    let (m32, n32) = (10usize, 5usize);
    let (mf, m32f) = (m32 as f64, m32 as f64);
    vec![
        problem(
            1,
            "Rosenbrock",
            2,
            vec![-1.2, 1.0],
            rosenbrock_r,
            rosenbrock_j,
            &[0.0],
        ),
        problem(
            2,
            "Freudenstein and Roth",
            2,
            vec![0.5, -2.0],
            freudenstein_roth_r,
            freudenstein_roth_j,
            &[0.0, 48.9842],
        ),
        problem(
            3,
            "Powell badly scaled",
            2,
            vec![0.0, 1.0],
            powell_bs_r,
            powell_bs_j,
            &[0.0],
        ),
        problem(
            4,
            "Brown badly scaled",
            3,
            vec![1.0, 1.0],
            brown_bs_r,
            brown_bs_j,
            &[0.0],
        ),
        problem(5, "Beale", 3, vec![1.0, 1.0], beale_r, beale_j, &[0.0]),
        problem(
            6,
            "Jennrich and Sampson (m = 10)",
            10,
            vec![0.3, 0.4],
            jennrich_sampson_r,
            jennrich_sampson_j,
            &[124.362],
        ),
        problem(
            7,
            "Helical valley",
            3,
            vec![-1.0, 0.0, 0.0],
            helical_r,
            helical_j,
            &[0.0],
        ),
        problem(
            8,
            "Bard",
            15,
            vec![1.0; 3],
            bard_r,
            bard_j,
            &[8.21487e-3, 17.4286],
        ),
        problem(
            9,
            "Gaussian",
            15,
            vec![0.4, 1.0, 0.0],
            gaussian_r,
            gaussian_j,
            &[1.12793e-8],
        ),
        problem(
            10,
            "Meyer",
            16,
            vec![0.02, 4000.0, 250.0],
            meyer_r,
            meyer_j,
            &[87.9458],
        ),
        problem(
            11,
            "Gulf research (m = 99)",
            99,
            vec![5.0, 2.5, 0.15],
            gulf_r,
            gulf_j,
            &[0.0],
        ),
        problem(
            12,
            "Box 3-D (m = 10)",
            10,
            vec![0.0, 10.0, 20.0],
            box3d_r,
            box3d_j,
            &[0.0],
        ),
        problem(
            13,
            "Powell singular",
            4,
            vec![3.0, -1.0, 0.0, 1.0],
            powell_singular_r,
            powell_singular_j,
            &[0.0],
        ),
        problem(
            14,
            "Wood",
            6,
            vec![-3.0, -1.0, -3.0, -1.0],
            wood_r,
            wood_j,
            &[0.0],
        ),
        problem(
            15,
            "Kowalik and Osborne",
            11,
            vec![0.25, 0.39, 0.415, 0.39],
            kowalik_osborne_r,
            kowalik_osborne_j,
            &[3.07505e-4, 1.02734e-3],
        ),
        problem(
            16,
            "Brown and Dennis (m = 20)",
            20,
            vec![25.0, 5.0, -5.0, -1.0],
            brown_dennis_r,
            brown_dennis_j,
            &[85822.2],
        ),
        problem(
            17,
            "Osborne 1",
            33,
            vec![0.5, 1.5, -1.0, 0.01, 0.02],
            osborne1_r,
            osborne1_j,
            &[5.46489e-5],
        ),
        problem(
            18,
            "Biggs EXP6 (m = 13)",
            13,
            vec![1.0, 2.0, 1.0, 1.0, 1.0, 1.0],
            biggs_r,
            biggs_j,
            &[5.65565e-3, 0.0],
        ),
        problem(
            19,
            "Osborne 2",
            65,
            vec![1.3, 0.65, 0.65, 0.7, 0.6, 3.0, 5.0, 7.0, 2.0, 4.5, 5.5],
            osborne2_r,
            osborne2_j,
            &[4.01377e-2],
        ),
        problem(
            20,
            "Watson (n = 6)",
            31,
            vec![0.0; 6],
            watson_r,
            watson_j,
            &[2.28767e-3],
        ),
        problem(
            20,
            "Watson (n = 9)",
            31,
            vec![0.0; 9],
            watson_r,
            watson_j,
            &[1.39976e-6],
        ),
        problem(
            20,
            "Watson (n = 12)",
            31,
            vec![0.0; 12],
            watson_r,
            watson_j,
            &[4.72238e-10],
        ),
        problem(
            21,
            "Extended Rosenbrock (n = 10)",
            10,
            [-1.2, 1.0].repeat(5),
            ext_rosenbrock_r,
            ext_rosenbrock_j,
            &[0.0],
        ),
        problem(
            22,
            "Extended Powell singular (n = 8)",
            8,
            [3.0, -1.0, 0.0, 1.0].repeat(2),
            powell_singular_r,
            powell_singular_j,
            &[0.0],
        ),
        problem(
            23,
            "Penalty I (n = 4)",
            5,
            vec![1.0, 2.0, 3.0, 4.0],
            penalty1_r,
            penalty1_j,
            &[2.24997e-5],
        ),
        problem(
            23,
            "Penalty I (n = 10)",
            11,
            (1..=10).map(f64::from).collect(),
            penalty1_r,
            penalty1_j,
            &[7.08765e-5],
        ),
        problem(
            24,
            "Penalty II (n = 4)",
            8,
            vec![0.5; 4],
            penalty2_r,
            penalty2_j,
            &[9.37629e-6],
        ),
        problem(
            24,
            "Penalty II (n = 10)",
            20,
            vec![0.5; 10],
            penalty2_r,
            penalty2_j,
            &[2.93660e-4],
        ),
        problem(
            25,
            "Variably dimensioned (n = 10)",
            12,
            (1..=n10).map(|j| 1.0 - j as f64 / n10 as f64).collect(),
            var_dim_r,
            var_dim_j,
            &[0.0],
        ),
        problem(
            26,
            "Trigonometric (n = 10)",
            10,
            vec![0.1; 10],
            trig_r,
            trig_j,
            &[0.0, 2.79506e-5],
        ),
        problem(
            27,
            "Brown almost-linear (n = 10)",
            10,
            vec![0.5; 10],
            brown_al_r,
            brown_al_j,
            &[0.0, 1.0],
        ),
        problem(
            28,
            "Discrete boundary value (n = 10)",
            10,
            t_start.clone(),
            dbv_r,
            dbv_j,
            &[0.0],
        ),
        problem(
            29,
            "Discrete integral equation (n = 10)",
            10,
            t_start,
            die_r,
            die_j,
            &[0.0],
        ),
        problem(
            30,
            "Broyden tridiagonal (n = 10)",
            10,
            vec![-1.0; 10],
            btri_r,
            btri_j,
            &[0.0],
        ),
        problem(
            31,
            "Broyden banded (n = 10)",
            10,
            vec![-1.0; 10],
            bband_r,
            bband_j,
            &[0.0],
        ),
        exact(problem(
            32,
            "Linear full rank (n = 5, m = 10)",
            m32,
            vec![1.0; n32],
            lin_full_r,
            lin_full_j,
            &[(m32 - n32) as f64],
        )),
        exact(problem(
            33,
            "Linear rank 1 (n = 5, m = 10)",
            m32,
            vec![1.0; n32],
            lin_r1_r,
            lin_r1_j,
            &[mf * (mf - 1.0) / (2.0 * (2.0 * mf + 1.0))],
        )),
        exact(problem(
            34,
            "Linear rank 1, zero columns and rows (n = 5, m = 10)",
            m32,
            vec![1.0; n32],
            lin_r1z_r,
            lin_r1z_j,
            &[(m32f * m32f + 3.0 * m32f - 6.0) / (2.0 * (2.0 * m32f - 3.0))],
        )),
        problem(
            35,
            "Chebyquad (n = 8)",
            8,
            (1..=8).map(|j| j as f64 / 9.0).collect(),
            chebyquad_r,
            chebyquad_j,
            &[3.51687e-3],
        ),
    ]
}

/// Which published minimum LM reaches from the standard start, where there are several.
const EXPECTED_MINIMUM: &[(&str, f64)] = &[
    ("Freudenstein and Roth", 48.9842),
    ("Bard", 8.21487e-3),
    ("Kowalik and Osborne", 3.07505e-4),
    ("Biggs EXP6 (m = 13)", 5.65565e-3),
    ("Trigonometric (n = 10)", 2.79506e-5),
    ("Brown almost-linear (n = 10)", 1.0),
];

/// A published f = 0 passes below this.
const ZERO_TOLERANCE: f64 = 1e-20;

/// The published minimum that `value` matches, if any.
fn matched(p: &Mgh, value: f64) -> Option<f64> {
    p.minima
        .iter()
        .zip(&p.tol)
        .find(|&(&f, &tol)| {
            if f == 0.0 {
                value <= ZERO_TOLERANCE
            } else if p.exact {
                (value - f).abs() <= tol
            } else if p.number == 27 {
                // Brown almost-linear's second minimum is the exact value f = 1 at
                // (0, ..., 0, n + 1), where the Jacobian has rank n - 1 and convergence is
                // linear: accepted to 1e-9 relative.
                (value - f).abs() <= 1e-9 * f
            } else {
                // Within one unit of the last printed digit: the paper truncates some values
                // (Bard 8.2148773e-3 is printed 8.21487) and rounds others (Biggs 5.6556499e-3
                // is printed 5.65565).
                (value - f).abs() <= tol
            }
        })
        .map(|(&f, _)| f)
}

#[test]
fn analytic_jacobians_match_central_differences() {
    for p in problems() {
        let n = p.x0.len();
        // At the standard start and at a point moved off it (to avoid special structure).
        let shifted: Vec<f64> =
            p.x0.iter()
                .enumerate()
                .map(|(k, v)| v + 0.05 * (1.0 + v.abs()) * if k % 2 == 0 { 1.0 } else { -0.7 })
                .collect();
        for x in [p.x0.clone(), shifted] {
            let mut analytic = vec![0.0; p.m * n];
            p.jacobian(&x, &mut analytic).unwrap().unwrap();
            let step = f64::EPSILON.cbrt();
            let numeric = numerical_jacobian(&p, &x, None, step).unwrap();
            let mut r = vec![0.0; p.m];
            p.residuals(&x, &mut r).unwrap();
            for i in 0..p.m {
                // Central-difference error model: truncation O(h²) against the row's scale,
                // plus rounding of about eps |r_i| / h (h >= step); both with a wide margin.
                let scale = 1.0
                    + (0..n)
                        .map(|k| analytic[i * n + k].abs())
                        .fold(0.0, f64::max);
                let tol = 1e-6 * scale + 100.0 * f64::EPSILON * r[i].abs() / step;
                for k in 0..n {
                    let (a, b) = (analytic[i * n + k], numeric[i * n + k]);
                    assert!(
                        (a - b).abs() <= tol,
                        "{} #{}: J[{i}][{k}] analytic {a} vs central {b} at {x:?}",
                        p.name,
                        p.number
                    );
                }
            }
        }
    }
}

#[test]
fn levenberg_marquardt_reaches_the_published_minima() {
    let opts = LmOptions {
        max_evaluations: 20_000,
        ..LmOptions::default()
    };
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for p in problems() {
        let res = levenberg_marquardt(&p, &p.x0, None, &opts).unwrap();
        let s = &res.solution;
        let hit = matched(&p, s.value);
        report.push(format!(
            "{:>2} {:<50} f = {:<24e} stop {:?}, {} evaluations, {} Jacobians, rank {}",
            p.number,
            p.name,
            s.value,
            s.stop,
            s.evaluations,
            res.jacobian_evaluations,
            s.covariance.as_ref().unwrap().rank
        ));
        let expected = EXPECTED_MINIMUM.iter().find(|(name, _)| *name == p.name);
        match (hit, expected) {
            (Some(f), Some(&(_, want))) if f != want => {
                failures.push(format!("{}: reached {f}, expected {want}", p.name));
            }
            (Some(_), _) => {}
            (None, _) => failures.push(format!(
                "{}: f = {:e} matches none of {:?}",
                p.name, s.value, p.minima
            )),
        }
        assert_ne!(s.stop, StopReason::MaxEvaluations, "{}", p.name);
    }
    println!("{}", report.join("\n"));
    assert!(
        failures.is_empty(),
        "{}\n{}",
        failures.join("\n"),
        report.join("\n")
    );
}

#[test]
fn levenberg_marquardt_with_central_differences_reaches_the_published_minima() {
    let opts = LmOptions {
        max_evaluations: 50_000,
        ..LmOptions::default()
    };
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for p in problems() {
        let res = levenberg_marquardt(&NoJacobian(&p), &p.x0, None, &opts).unwrap();
        let s = &res.solution;
        assert_eq!(res.jacobian_evaluations, 0);
        report.push(format!(
            "{:>2} {:<50} f = {:<24e} stop {:?}, {} evaluations",
            p.number, p.name, s.value, s.stop, s.evaluations
        ));
        if matched(&p, s.value).is_none() {
            failures.push(p.name);
        }
    }
    println!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{failures:?}\n{}", report.join("\n"));
}

#[test]
fn hybrid_reaches_the_osborne_1_minimum_from_a_box() {
    // Osborne 1 inside [0, 1] x [0, 3] x [-3, 0] x [0, 0.1] x [0, 0.1], which contains the
    // published minimiser (0.3754, 1.9358, -1.4647, 0.01287, 0.02212): short Complex-RF
    // restarts, then LM, must reach f = 5.46489e-5 (one unit of the last digit).
    let p = problems().into_iter().find(|p| p.number == 17).unwrap();
    let b = Bounds::new(
        vec![0.0, 0.0, -3.0, 0.0, 0.0],
        vec![1.0, 3.0, 0.0, 0.1, 0.1],
    )
    .unwrap();
    let opts = HybridOptions {
        global: GlobalMethod::ComplexRf(ComplexRfOptions {
            max_evaluations: 1000,
            record_trace: false,
            ..ComplexRfOptions::default()
        }),
        runs: 4,
        master_seed: 11,
        ..HybridOptions::default()
    };
    let res = hybrid(&p, &b, &opts).unwrap();
    let f = res.local.solution.value;
    assert!((f - 5.46489e-5).abs() <= 1e-10, "{f:e}");
    assert!(res.local.solution.value <= res.global.best.value);
    assert_eq!(res.local.solution.covariance.as_ref().unwrap().rank, 5);
}

/// Gauss-Newton rounds ([`gauss_newton_rounds`]) on an MGH problem's own dense linearisation:
/// the linear fit by the normal equations `N d = -Jᵀ r`, `N = JᵀJ`; the residuals' standard
/// deviation `σ² = |r|² / (m - n)` at the linearisation, so the parameters' variances are
/// `σ² (N⁻¹)_jj` and the departure from the linear model is `max_i |r_i - p_i| / σ`; LM
/// ([`levenberg_marquardt`]) from the estimate where the rounds ask for it. Nothing changes
/// the problem between rounds.
struct DenseRounds<'a> {
    p: &'a Mgh,
    x: Vec<f64>,
    r: Vec<f64>,
    jac: Vec<f64>,
    /// The residuals the last linear fit predicts at `x`.
    predicted: Vec<f64>,
}

impl<'a> DenseRounds<'a> {
    /// Round 0: linearised at the problem's start, the first Gauss-Newton step taken.
    fn start(p: &'a Mgh) -> Self {
        let mut d = DenseRounds {
            p,
            x: p.x0.clone(),
            r: Vec::new(),
            jac: Vec::new(),
            predicted: Vec::new(),
        };
        d.linearize().unwrap();
        d.advance(false).unwrap();
        d
    }

    fn sigma2(&self) -> f64 {
        self.r.iter().map(|v| v * v).sum::<f64>() / (self.p.m - self.x.len()) as f64
    }

    /// `(x + d, r + J d, N⁻¹)` of the linear fit at the linearisation; `None` when N is
    /// singular (Gauss-Jordan with partial pivoting).
    fn fit(&self) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        let (m, n) = (self.p.m, self.x.len());
        let j = |i: usize, c: usize| self.jac[i * n + c];
        let mut a = vec![0.0; n * n];
        let mut inv = vec![0.0; n * n];
        for r in 0..n {
            for c in 0..n {
                a[r * n + c] = (0..m).map(|i| j(i, r) * j(i, c)).sum();
            }
            inv[r * n + r] = 1.0;
        }
        for col in 0..n {
            let piv =
                (col..n).max_by(|&u, &v| a[u * n + col].abs().total_cmp(&a[v * n + col].abs()))?;
            let pv = a[piv * n + col];
            if !(pv.abs() > 0.0 && pv.is_finite()) {
                return None;
            }
            for c in 0..n {
                a.swap(col * n + c, piv * n + c);
                inv.swap(col * n + c, piv * n + c);
            }
            for c in 0..n {
                a[col * n + c] /= pv;
                inv[col * n + c] /= pv;
            }
            for r in (0..n).filter(|&r| r != col) {
                let f = a[r * n + col];
                for c in 0..n {
                    a[r * n + c] -= f * a[col * n + c];
                    inv[r * n + c] -= f * inv[col * n + c];
                }
            }
        }
        let g: Vec<f64> = (0..n)
            .map(|c| (0..m).map(|i| j(i, c) * self.r[i]).sum())
            .collect();
        let d: Vec<f64> = (0..n)
            .map(|r| -(0..n).map(|c| inv[r * n + c] * g[c]).sum::<f64>())
            .collect();
        let x = self.x.iter().zip(&d).map(|(a, b)| a + b).collect();
        let p = (0..m)
            .map(|i| self.r[i] + (0..n).map(|c| j(i, c) * d[c]).sum::<f64>())
            .collect();
        Some((x, p, inv))
    }
}

impl LinearizedProblem for DenseRounds<'_> {
    type Error = OptError;
    fn linearize(&mut self) -> Result<(), OptError> {
        let (m, n) = (self.p.m, self.x.len());
        self.r = vec![0.0; m];
        self.jac = vec![0.0; m * n];
        self.p
            .residuals(&self.x, &mut self.r)
            .map_err(|source| OptError::StartNotEvaluable { source })?;
        self.p.jacobian(&self.x, &mut self.jac).unwrap().unwrap();
        Ok(())
    }
    fn departure(&self) -> f64 {
        let sigma = self.sigma2().sqrt();
        self.r
            .iter()
            .zip(&self.predicted)
            .map(|(r, p)| (r - p).abs() / sigma)
            .fold(0.0, f64::max)
    }
    fn gauss_newton_step(&self) -> Option<GaussNewtonStep> {
        let (to, _, inv) = self.fit()?;
        let n = self.x.len();
        let s2 = self.sigma2();
        Some(GaussNewtonStep {
            from: self.x.clone(),
            to,
            variance: (0..n).map(|c| s2 * inv[c * n + c]).collect(),
        })
    }
    fn adjust(&mut self, _round: usize) -> Result<bool, OptError> {
        Ok(false)
    }
    fn accept(&mut self) -> Result<(), OptError> {
        Ok(())
    }
    fn advance(&mut self, _changed: bool) -> Result<(), OptError> {
        match self.fit() {
            Some((x, p, _)) => (self.x, self.predicted) = (x, p),
            None => self.predicted = self.r.clone(),
        }
        Ok(())
    }
    fn polish(&mut self) -> Result<SolverResult, OptError> {
        let opts = LmOptions {
            max_evaluations: 20_000,
            ..LmOptions::default()
        };
        let run = levenberg_marquardt(self.p, &self.x, None, &opts)?.solution;
        self.x.clone_from(&run.x);
        Ok(run)
    }
}

/// `sum r_i(x)^2`.
fn value_at(p: &Mgh, x: &[f64]) -> f64 {
    let mut r = vec![0.0; p.m];
    p.residuals(x, &mut r).unwrap();
    r.iter().map(|v| v * v).sum()
}

#[test]
fn gauss_newton_rounds_on_a_linear_problem_stop_after_one_round() {
    // 32, linear full rank: the residuals are linear, so the caller's first step goes to the
    // closed-form minimiser x = -1 (f = m - n = 5); round 1 linearises there once, the
    // residuals are those predicted (departure at rounding level), the next step is at
    // rounding level: the estimate stands, without LM.
    let p = problems().into_iter().find(|p| p.number == 32).unwrap();
    let mut d = DenseRounds::start(&p);
    let r = gauss_newton_rounds(&mut d, &RoundsOptions::default()).unwrap();
    assert_eq!(r.stop, StopReason::StepBelowTolerance);
    assert_eq!((r.rounds, r.linearizations, r.polishes), (1, 1, 0));
    assert_eq!((r.evaluations, r.iterations, r.polish_stop), (0, 0, None));
    assert!(r.trace.is_empty());
    for v in &d.x {
        assert!((v + 1.0).abs() < 1e-12, "{:?}", d.x);
    }
    assert_eq!(matched(&p, value_at(&p, &d.x)), Some(5.0));
}

#[test]
fn gauss_newton_rounds_reach_the_published_minima() {
    // The problems with a residual at the minimum (the rounds measure steps in standard
    // deviations of the residuals, sigma^2 = |r|^2 / (m - n)) where the rounds end on their
    // step test. From the standard start Gaussian converges by Gauss-Newton alone; on the others
    // the first step leaves the linear model, LM goes on from there and the next round
    // stands. Left out: 6 (the first step overflows the exponentials), 11 and 18 (the rounds
    // are used up; LM then finishes), 15 (LM from where the first step lands converges to a
    // local minimum that is not one of the paper's, f = 4.23675e-4, where the step test rightly
    // stands), 33 and 34 (rank-deficient: no Gauss-Newton step), the zero-residual ones.
    let chosen = [8, 9, 10, 16, 17, 19, 20, 23, 24];
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for p in problems()
        .into_iter()
        .filter(|p| chosen.contains(&p.number))
    {
        let mut d = DenseRounds::start(&p);
        let r = gauss_newton_rounds(&mut d, &RoundsOptions::default()).unwrap();
        let f = value_at(&p, &d.x);
        report.push(format!(
            "{:>2} {:<40} f = {f:<24e} {:?}, {} rounds, {} linearisations, {} LM runs, {} evaluations",
            p.number, p.name, r.stop, r.rounds, r.linearizations, r.polishes, r.evaluations
        ));
        let expected = EXPECTED_MINIMUM.iter().find(|(name, _)| *name == p.name);
        let ok = match (matched(&p, f), expected) {
            (Some(got), Some(&(_, want))) => got == want,
            (hit, _) => hit.is_some(),
        };
        // One round (two linearisations around one LM run) where the first step left the
        // linear model; Gaussian's step from its start stays in it.
        let counts = if p.number == 9 { (1, 1, 0) } else { (1, 2, 1) };
        if !ok
            || r.stop != StopReason::StepBelowTolerance
            || (r.rounds, r.linearizations, r.polishes) != counts
        {
            failures.push(p.name);
        }
    }
    println!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{failures:?}\n{}", report.join("\n"));
}
