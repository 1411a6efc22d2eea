//! `thesis3`: the thesis's three lengths on the thesis model, named as the thesis names them,
//! `L1`, `L2_1`, `L3_1` (the reproduction of its tables prints them so).

use super::{Build, Spec};
use crate::model::Params;
use tau_kin::ThesisModel;

pub(super) const SPEC: Spec = Spec {
    name: "thesis3",
    build: Build::Thesis(parameters),
};

fn parameters(m: &ThesisModel, p: &mut Params) {
    let l = m.lengths();
    for (k, name) in ["L1", "L2_1", "L3_1"].into_iter().enumerate() {
        p.thesis_length(name, l[k], k);
    }
}
