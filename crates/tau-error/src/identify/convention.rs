//! The machine frame's convention: which machine-side parameters are held at nominal when the
//! measurement frame is estimated.
//!
//! A rigid motion of the whole machine (every track, every base joint) changes every
//! predicted TCP exactly as a change of the measurement frame does, so with the frame's six
//! parameters free some machine-side combinations cannot be told apart from the frame. Their
//! number is `d = r_m + 6 - r_f`, `r_m` the rank of the machine's parameters alone and `r_f`
//! the rank with the frame (both by [`super::rank`], at nominal). The convention holds `d`
//! parameters at nominal, taken in the order of [`FRAME_CONVENTION`] (track 1's encoder
//! offset, then track 1's origin and direction, then link 1's base joint): a candidate is
//! taken when, held at nominal with the ones taken before, it leaves the rank with the frame
//! at `r_f` (the frame and the other parameters can do what it did). These parameters define
//! the machine frame; the frame's parameters are then always estimated (they come first in
//! the base set), and the rank analysis fixes whatever else the machine cannot tell apart.
//!
//! # The frame against the identity
//!
//! A parameter `c` held at nominal with the frame estimated (by the convention, or by the rank
//! analysis as a combination of the base set) may stand for a frame change: its column is
//! `J_c = J_f g_c + J_o a_c` over the frame's columns `J_f` and the other base-set columns
//! `J_o` (least squares; the base set's columns are independent, so the coefficients are
//! unique), and moving `c` by `dc` is moving the frame by `g_c dc` and the others by
//! `a_c dc`. The machine frame's model (`--frame machine`, no frame, such `c` free) is
//! therefore the frame's model restricted to frames `phi` with `phi - phi_I` in the span of
//! the `g_c` (`phi_I` the identity's parameters): with `L` an orthonormal basis of the
//! complement (`k` rows), the restriction is `L (phi - phi_I) = 0`, and `identity_test` is
//! its Wald test ([`IdentityTest`]) on `k` degrees of freedom. `k` is the rank the frame adds:
//! 6 for `link6`, whose lengths cannot move the frame; none for `full`, whose tracks and
//! joints can make every rigid motion.

use super::Calibration;
use super::rank::base_set;
use crate::model::ErrorModel;
#[cfg(doc)]
use crate::model::FRAME_CONVENTION;
use nalgebra::DMatrix;
use tau_data::{Frame, IdentityTest};

/// The reason of a parameter held at nominal by the convention.
pub const CONVENTION_REASON: &str = "defines the machine frame: with the measurement frame \
    estimated it cannot be told apart from a rigid motion of the machine (held at nominal by \
    the frame convention)";

/// `jac` with the columns `cols` set to zero.
pub(crate) fn masked(jac: &DMatrix<f64>, cols: &[usize]) -> DMatrix<f64> {
    let mut j = jac.clone();
    for &c in cols {
        j.column_mut(c).fill(0.0);
    }
    j
}

/// The parameters the convention holds at nominal (see the module docs), from the Jacobian
/// at nominal; empty for a model without a frame.
pub(crate) fn frame_convention(model: &ErrorModel, jac: &DMatrix<f64>, rtol: f64) -> Vec<usize> {
    let frame: Vec<usize> = model.frame_indices().collect();
    if frame.is_empty() {
        return Vec::new();
    }
    let names = model.param_names();
    let rank = |cols: &[usize], with_frame: bool| -> usize {
        let mut off = cols.to_vec();
        if !with_frame {
            off.extend(&frame);
        }
        base_set(&masked(jac, &off), names, rtol, &frame, None)
            .free
            .len()
    };
    let r_f = rank(&[], true);
    let r_m = rank(&[], false);
    let d = (r_m + frame.len()).saturating_sub(r_f);
    let mut taken: Vec<usize> = Vec::new();
    for c in model.frame_convention() {
        if taken.len() == d {
            break;
        }
        let mut trial = taken.clone();
        trial.push(c);
        if rank(&trial, true) == r_f {
            taken = trial;
        }
    }
    taken
}

/// The frame changes `g_c` that the held parameters `held` stand for (see the module docs),
/// 6 x d: the frame part of the least-squares coefficients of each held column of `jac` on
/// the columns `basis` (the base set with the frame); 6 x 0 without a frame or held
/// parameters.
pub(crate) fn rigid_directions(
    model: &ErrorModel,
    jac: &DMatrix<f64>,
    held: &[usize],
    basis: &[usize],
) -> DMatrix<f64> {
    let frame: Vec<usize> = model.frame_indices().collect();
    if frame.is_empty() || held.is_empty() {
        return DMatrix::zeros(frame.len(), 0);
    }
    let a = DMatrix::from_fn(jac.nrows(), basis.len(), |i, k| jac[(i, basis[k])]);
    let b = DMatrix::from_fn(jac.nrows(), held.len(), |i, k| jac[(i, held[k])]);
    let Ok(coef) = a.svd(true, true).solve(&b, 1e-12) else {
        return DMatrix::zeros(frame.len(), 0);
    };
    DMatrix::from_fn(frame.len(), held.len(), |r, c| {
        basis
            .iter()
            .position(|&j| j == frame[r])
            .map_or(0.0, |k| coef[(k, c)])
    })
}

/// The Wald test of `calibration`'s estimated frame against the identity, modulo the frame
/// changes `rigid` ([`rigid_directions`]) that the machine's own parameters can make (see
/// the module docs); `None` without a frame, with a frame parameter not estimated, without
/// the covariance, or when the machine's parameters can make every frame change (`k = 0`,
/// as in `full`).
pub(crate) fn identity_test(
    model: &ErrorModel,
    calibration: &Calibration,
    rigid: &DMatrix<f64>,
) -> Option<IdentityTest> {
    let frame: Vec<usize> = model.frame_indices().collect();
    let first = *frame.first()?;
    // The identity in the frame's parameters: t = 0 and Rz Ry Rx R0 = I, the angles those of
    // R0^T (R0 the start rotation: the frame at nominal angles).
    let r0 = model.frame(model.nominal()).rotation;
    let angles = Frame {
        rotation: r0.transpose(),
        translation: tau_kin::Vec3::zeros(),
    }
    .rpy();
    let x = calibration.estimate();
    let d = nalgebra::DVector::from_fn(6, |k, _| {
        x[first + k] - if k < 3 { 0.0 } else { angles[k - 3] }
    });
    let c = calibration.covariance(&frame)?;
    // L: the orthonormal complement of the span of `rigid` (its projector's unit eigenvalues).
    let p = if rigid.ncols() == 0 {
        DMatrix::identity(6, 6)
    } else {
        let svd = rigid.clone().svd(true, false);
        let u = svd.u?;
        let top = svd.singular_values.max();
        let mut p = DMatrix::identity(6, 6);
        for (k, &s) in svd.singular_values.iter().enumerate() {
            if s > 1e-9 * top {
                let uk = u.column(k);
                p -= uk * uk.transpose();
            }
        }
        p
    };
    let eig = p.symmetric_eigen();
    let rows: Vec<usize> = (0..6).filter(|&k| eig.eigenvalues[k] > 0.5).collect();
    if rows.is_empty() {
        return None;
    }
    let l = DMatrix::from_fn(rows.len(), 6, |r, k| eig.eigenvectors[(k, rows[r])]);
    let ld = &l * &d;
    let lcl = &l * &c * l.transpose();
    IdentityTest::new(ld.as_slice(), &lcl)
}
