//! `full`: every geometry parameter of the 6-link model, 60, under the raw geometry's names
//! ([`LinkGeometry::param_names`]): `link{j}.length`, `link{j}.base.{x,y,z}`,
//! `link{j}.platform.{x,y,z}` for j = 1..6, then per track a = 1..3 `track{a}.origin.{x,y,z}`,
//! `track{a}.dir.a`, `track{a}.dir.b`, `track{a}.encoder_offset`. The direction of track `a`
//! with nominal raw direction `v0` (unit `u0 = v0 / |v0|`) is turned by the two angles:
//!
//! ```text
//! u(a, b) = cos a cos b u0 + cos a sin b e1 - sin a e2           (a unit vector; radians)
//! raw direction = cos a (cos b v0 + sin b |v0| e1) - sin a |v0| e2   (= v0 at a = b = 0)
//! ```
//!
//! where `e1` is the world axis least aligned with `u0` (the first such, in x, y, z order) made
//! perpendicular to it and `e2 = u0 x e1`. For a track along x: `e1 = y`, `e2 = z`, so `dir.a`
//! turns the track about y (towards -z) and `dir.b` about z (towards +y). The Jacobian columns
//! of the raw direction follow by the chain rule.

use super::{Build, Spec};
use crate::model::{Params, raw};
use tau_kin::links::{LinkGeometry, N_ARMS, TRACK_PARAMS_START};

pub(super) const SPEC: Spec = Spec {
    name: "full",
    build: Build::Links(parameters),
};

fn parameters(g: &LinkGeometry, p: &mut Params) {
    // Every link parameter: 7 per link, first in the raw vector.
    for k in 0..TRACK_PARAMS_START {
        p.raw(k);
    }
    for arm in 0..N_ARMS {
        for c in 0..3 {
            p.raw(raw::track_origin(arm, c));
        }
        p.direction(arm, g.tracks[arm].direction);
        p.raw(raw::encoder_offset(arm));
    }
}
