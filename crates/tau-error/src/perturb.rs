//! Seeded perturbed machines for simulation: the nominal 6-link geometry with uniform errors.
//!
//! Every error is drawn uniform in `[-h, h]` for its half-width `h` from one seeded stream, in
//! a fixed order that does not depend on the half-widths (a zero half-width draws and adds
//! zero): per link 1..6 its length, then base and platform joint per axis (`base.x`,
//! `platform.x`, `base.y`, ...); per track 1..3 its encoder offset; then per track its origin
//! (x, y, z) and its raw direction (x, y, z). `tau demo` measures such a machine, so this order
//! and the stream ([`tau_opt::Stream::splitmix`]) are part of its output.

use tau_kin::links::LinkGeometry;
use tau_opt::Stream;

/// Half-widths of the uniform errors of a perturbed machine (metres; all zero by default).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Perturbation {
    /// Half-width of each link length's error, metres.
    pub length: f64,
    /// Whether the links of one arm share one length error (the assumption of `arm3`): the
    /// error drawn for the arm's first link.
    pub equal_lengths_per_arm: bool,
    /// Half-width of each joint coordinate's error (base and platform, per axis), metres.
    pub joint: f64,
    /// Half-width of each encoder offset's error, metres.
    pub encoder_offset: f64,
    /// Half-width of each track origin coordinate's error, metres.
    pub track_origin: f64,
    /// Half-width of each component's error of a track's raw direction vector.
    pub track_direction: f64,
}

impl Perturbation {
    /// The errors of `tau demo`'s machine: lengths +-2 mm, joints +-1 mm, encoder offsets
    /// +-0.5 mm.
    pub const DEMO: Perturbation = Perturbation {
        length: 2e-3,
        equal_lengths_per_arm: false,
        joint: 1e-3,
        encoder_offset: 0.5e-3,
        track_origin: 0.0,
        track_direction: 0.0,
    };
}

/// The nominal 6-link geometry with the seeded errors `errors` (see the module docs for the
/// order of the draws); the name is the nominal's.
pub fn perturbed_machine(seed: u64, errors: &Perturbation) -> LinkGeometry {
    let mut u = Stream::splitmix(seed);
    let mut g = LinkGeometry::nominal();
    let mut arm_length_error: [Option<f64>; 3] = [None; 3];
    for l in g.links.iter_mut() {
        let mut dl = u.symmetric(errors.length);
        if errors.equal_lengths_per_arm {
            dl = *arm_length_error[l.arm - 1].get_or_insert(dl);
        }
        l.length += dl;
        for k in 0..3 {
            l.base[k] += u.symmetric(errors.joint);
            l.platform[k] += u.symmetric(errors.joint);
        }
    }
    for t in g.tracks.iter_mut() {
        t.encoder_offset += u.symmetric(errors.encoder_offset);
    }
    for t in g.tracks.iter_mut() {
        for k in 0..3 {
            t.origin[k] += u.symmetric(errors.track_origin);
        }
        for k in 0..3 {
            t.direction[k] += u.symmetric(errors.track_direction);
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_stay_within_their_half_widths_and_zero_means_nominal() {
        let nominal = LinkGeometry::nominal();
        for seed in 0..20 {
            let g = perturbed_machine(seed, &Perturbation::DEMO);
            for (l, n) in g.links.iter().zip(&nominal.links) {
                assert!((l.length - n.length).abs() <= 2e-3);
                assert!((l.length - n.length).abs() > 0.0);
                for k in 0..3 {
                    assert!((l.base[k] - n.base[k]).abs() <= 1e-3);
                    assert!((l.platform[k] - n.platform[k]).abs() <= 1e-3);
                }
            }
            for (t, n) in g.tracks.iter().zip(&nominal.tracks) {
                assert!((t.encoder_offset - n.encoder_offset).abs() <= 0.5e-3);
                assert_eq!(t.origin, n.origin);
                assert_eq!(t.direction, n.direction);
            }
        }
        assert_eq!(perturbed_machine(3, &Perturbation::default()), nominal);
    }

    #[test]
    fn equal_lengths_per_arm_share_the_first_links_error_and_keep_the_stream() {
        let nominal = LinkGeometry::nominal();
        let free = Perturbation {
            length: 2e-3,
            joint: 1e-3,
            ..Perturbation::default()
        };
        let shared = Perturbation {
            equal_lengths_per_arm: true,
            ..free
        };
        let a = perturbed_machine(9, &free);
        let b = perturbed_machine(9, &shared);
        for arm in 1..=3 {
            let first = nominal.links.iter().position(|l| l.arm == arm).unwrap();
            let want = a.links[first].length - nominal.links[first].length;
            for (j, l) in b.links.iter().enumerate().filter(|(_, l)| l.arm == arm) {
                assert_eq!(l.length - nominal.links[j].length, want);
                assert_eq!(l.base, a.links[j].base);
                assert_eq!(l.platform, a.links[j].platform);
            }
        }
    }
}
