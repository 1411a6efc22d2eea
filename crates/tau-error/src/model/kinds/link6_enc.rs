//! `link6-enc`: the six link lengths of `link6` (`link1.length` .. `link6.length`) and the
//! three encoder offsets, `track1.encoder_offset` .. `track3.encoder_offset` (the zero points
//! of the carts).

use super::{Build, Spec, link6};
use crate::model::{Params, raw};
use tau_kin::links::{LinkGeometry, N_ARMS};

pub(super) const SPEC: Spec = Spec {
    name: "link6-enc",
    build: Build::Links(parameters),
};

fn parameters(g: &LinkGeometry, p: &mut Params) {
    link6::lengths(g, p);
    for arm in 0..N_ARMS {
        p.raw(raw::encoder_offset(arm));
    }
}
