//! Helpers shared by the 6-link integration tests.
// Each test crate uses its own subset of the helpers.
#![allow(dead_code)]

use tau_kin::Vec3;

/// splitmix64: a tiny deterministic generator, so every run draws the same cases.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn vec(&mut self, half: f64) -> Vec3 {
        Vec3::new(
            self.uniform(-half, half),
            self.uniform(-half, half),
            self.uniform(-half, half),
        )
    }
    /// A point of the test box x 0.9..1.9, y -0.1..0.4, z 0.9..1.4.
    pub fn tcp(&mut self) -> Vec3 {
        Vec3::new(
            self.uniform(0.9, 1.9),
            self.uniform(-0.1, 0.4),
            self.uniform(0.9, 1.4),
        )
    }
}
