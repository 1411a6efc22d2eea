//! Shared helpers of the calibration tests: seeded perturbed machines and seeded poses.

#![allow(dead_code)]

use tau_error::{Kinematics, PoseSpec};
use tau_kin::links::{LinkGeometry, LinkModel};
use tau_kin::{AngleReading, Config, ThesisModel, Vec3};
use tau_opt::Stream;

/// A seeded generator of uniform numbers (tau-opt's ChaCha8 stream).
pub struct Rng(pub Stream);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(Stream::chacha8(seed))
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform_in(lo, hi)
    }
    pub fn vec(&mut self, half: f64) -> Vec3 {
        Vec3::new(
            self.uniform(-half, half),
            self.uniform(-half, half),
            self.uniform(-half, half),
        )
    }
}

/// What to perturb in a 6-link machine (half-widths of uniform errors; metres, radians).
#[derive(Clone, Copy, Default)]
pub struct Errors {
    pub lengths: f64,
    pub cluster_equal: bool,
    pub joints: f64,
    pub origins: f64,
    pub directions: f64,
    pub encoders: f64,
}

/// The nominal 6-link machine with seeded errors.
pub fn perturbed(seed: u64, e: Errors) -> LinkGeometry {
    let mut rng = Rng::new(seed);
    let mut g = LinkGeometry::nominal();
    let arm_dl: [f64; 3] = std::array::from_fn(|_| rng.uniform(-e.lengths, e.lengths));
    for l in g.links.iter_mut() {
        if e.cluster_equal {
            l.length += arm_dl[l.arm - 1];
        } else {
            l.length += rng.uniform(-e.lengths, e.lengths);
        }
        l.base += rng.vec(e.joints);
        l.platform += rng.vec(e.joints);
    }
    for t in g.tracks.iter_mut() {
        t.origin += rng.vec(e.origins);
        t.direction += rng.vec(e.directions);
        t.encoder_offset += rng.uniform(-e.encoders, e.encoders);
    }
    g
}

pub fn links(g: LinkGeometry) -> Kinematics {
    Kinematics::Links(LinkModel::new(g).expect("valid geometry"))
}

/// `n` seeded poses in the test box x 0.9..1.9, y -0.1..0.4, z 0.9..1.4, configuration 1,1,1.
pub fn box_poses(seed: u64, n: usize) -> Vec<PoseSpec> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            PoseSpec::new(
                Vec3::new(
                    rng.uniform(0.9, 1.9),
                    rng.uniform(-0.1, 0.4),
                    rng.uniform(0.9, 1.4),
                ),
                Config::THESIS_DEFAULT,
            )
        })
        .collect()
}

/// The thesis machine with seeded length errors of up to `dl` metres.
pub fn thesis_perturbed(seed: u64, dl: f64) -> (ThesisModel, [f64; 3]) {
    let mut rng = Rng::new(seed);
    let m = ThesisModel::thesis(AngleReading::Radians);
    let l = m.lengths();
    let t = std::array::from_fn(|i| l[i] + rng.uniform(-dl, dl));
    (m.with_lengths(t), t)
}

/// `n` seeded poses the thesis machine `m` reaches in configuration 1,1,1, in the box
/// x 0.9..1.9, y 0.0..0.4, z 0.9..1.3.
pub fn thesis_poses(m: &ThesisModel, seed: u64, n: usize) -> Vec<PoseSpec> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let t = Vec3::new(
            rng.uniform(0.9, 1.9),
            rng.uniform(0.0, 0.4),
            rng.uniform(0.9, 1.3),
        );
        if m.ik(&t, Config::THESIS_DEFAULT).is_ok() {
            out.push(PoseSpec::new(t, Config::THESIS_DEFAULT));
        }
    }
    out
}
