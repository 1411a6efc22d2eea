//! `link6`: the six link lengths, under the raw geometry's names as `full` names them,
//! `link1.length` .. `link6.length` in link order.
//!
//! Files written before named them by arm ([`old_names`]); [`crate::renamed`] reads
//! those names as these.

use super::{Build, Spec};
use crate::model::{Params, raw};
use tau_kin::links::{LinkGeometry, N_LINKS};

pub(super) const SPEC: Spec = Spec {
    name: "link6",
    build: Build::Links(lengths),
};

/// The six lengths, in link order.
pub(super) fn lengths(_: &LinkGeometry, p: &mut Params) {
    for j in 0..N_LINKS {
        p.raw(raw::link_length(j));
    }
}

/// The names `link6` and `link6-enc` gave the lengths of links on arms `arms` (link order)
/// before they took the raw geometry's: `L{a}` for the one link of an arm, `L{a}_{k}` for
/// the k-th link (in link order) of an arm with several; on the Gantry-Tau's 3-2-1
/// arrangement `L1`, `L2_1`, `L2_2`, `L3_1`, `L3_2`, `L3_3`.
pub(in crate::model) fn old_names(arms: &[usize]) -> Vec<String> {
    (0..arms.len())
        .map(|j| {
            let arm = arms[j];
            if arms.iter().filter(|&&a| a == arm).count() == 1 {
                format!("L{arm}")
            } else {
                let k = arms[..j].iter().filter(|&&a| a == arm).count() + 1;
                format!("L{arm}_{k}")
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn old_names_are_by_arm_in_link_order() {
        assert_eq!(
            old_names(&[1, 2, 2, 3, 3, 3]),
            ["L1", "L2_1", "L2_2", "L3_1", "L3_2", "L3_3"]
        );
        assert_eq!(
            old_names(&[1, 2, 3, 1, 2, 3]),
            ["L1_1", "L2_1", "L3_1", "L1_2", "L2_2", "L3_2"]
        );
    }
}
