//! Shared helpers of the calibration tests: seeded poses and the seeded thesis machine (the
//! seeded 6-link machines are the library's `perturbed_machine`).

#![allow(dead_code)]

use tau_data::PoseSpec;
use tau_kin::Machine;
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

pub fn links(g: LinkGeometry) -> Machine {
    Machine::Links(LinkModel::new(g).expect("valid geometry"))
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

/// Every geometric error of the generator: lengths 2 mm, joints 1 mm, track origins and
/// directions 1 mm, encoder offsets 0.5 mm.
pub fn all_errors() -> tau_error::Perturbation {
    tau_error::Perturbation {
        length: 2e-3,
        joint: 1e-3,
        track_origin: 1e-3,
        track_direction: 1e-3,
        encoder_offset: 0.5e-3,
        ..tau_error::Perturbation::default()
    }
}
