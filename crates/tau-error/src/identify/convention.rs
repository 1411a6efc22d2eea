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

use super::rank::base_set;
use crate::model::ErrorModel;
#[cfg(doc)]
use crate::model::FRAME_CONVENTION;
use nalgebra::DMatrix;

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
