//! `arm3`: one length per arm, `L{a}` (a = 1..3), that drives the lengths of all the links of
//! arm `a`. Its nominal value is the mean of their lengths and a change moves each by the same
//! amount, so the links of a cluster keep their nominal differences (none on the nominal
//! machine) and `apply(nominal)` is the nominal geometry.

use super::{Build, Spec};
use crate::model::{Params, raw};
use tau_kin::links::{LinkGeometry, N_ARMS};

pub(super) const SPEC: Spec = Spec {
    name: "arm3",
    build: Build::Links(parameters),
};

fn parameters(g: &LinkGeometry, p: &mut Params) {
    for arm in 1..=N_ARMS {
        let js = g.links_of_arm(arm);
        let mean = js.iter().map(|&j| g.links[j].length).sum::<f64>() / js.len() as f64;
        p.shift(
            format!("L{arm}"),
            mean,
            js.iter().map(|&j| raw::link_length(j)).collect(),
        );
    }
}
