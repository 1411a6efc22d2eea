//! `link6`: the six link lengths, named by arm: `L{a}` for the one link of an arm, `L{a}_{k}`
//! for the k-th link (in link order) of an arm with several; on the Gantry-Tau's 3-2-1
//! arrangement `L1`, `L2_1`, `L2_2`, `L3_1`, `L3_2`, `L3_3`.

use super::{Build, Spec};
use crate::model::{Params, raw};
use tau_kin::links::{LinkGeometry, N_LINKS};

pub(super) const SPEC: Spec = Spec {
    name: "link6",
    build: Build::Links(lengths),
};

/// The six lengths, in link order.
pub(super) fn lengths(g: &LinkGeometry, p: &mut Params) {
    let arms: Vec<usize> = g.links.iter().map(|l| l.arm).collect();
    for (j, name) in names(&arms).into_iter().enumerate() {
        p.shift(name, g.links[j].length, vec![raw::link_length(j)]);
    }
}

/// The names of the lengths of links on arms `arms`, in link order.
fn names(arms: &[usize]) -> Vec<String> {
    (0..N_LINKS)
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
    fn names_are_by_arm_in_link_order() {
        assert_eq!(
            names(&[1, 2, 2, 3, 3, 3]),
            ["L1", "L2_1", "L2_2", "L3_1", "L3_2", "L3_3"]
        );
        assert_eq!(
            names(&[1, 2, 3, 1, 2, 3]),
            ["L1_1", "L2_1", "L3_1", "L1_2", "L2_2", "L3_2"]
        );
    }
}
