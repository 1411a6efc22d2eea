//! Seeded random streams: every random number of the workspace is drawn from a [`Stream`].
//!
//! A stream is fixed by its generator and a `u64` seed; nothing random happens without one.
//! Three generators are kept, each because outputs that are compared byte for byte were made
//! with it, so swapping one for another would change them:
//!
//! - [`Stream::chacha8`]: ChaCha8 (`rand_chacha::ChaCha8Rng::seed_from_u64(seed)`), uniforms
//!   by `rand`'s `(next_u64 >> 11) 2^-53`. The solvers' stream (Complex, Complex-RF and the
//!   random Levenberg-Marquardt starts of the identification), the simulated measurement
//!   noise, the random poses of the planner, and the calibration tests.
//! - [`Stream::splitmix`]: the SplitMix64 generator (Steele, Lea and Flood, "Fast splittable
//!   pseudorandom number generators", OOPSLA 2014): state `s_k = seed + k γ` (wrapping,
//!   `γ = 0x9E3779B97F4A7C15`), output k = `splitmix64(s_k)` for k = 1, 2, ... The demo's
//!   perturbed machine; [`run_seed`]`(seed, i)` is its output i + 1.
//! - [`Stream::counter`]: the SplitMix64 finaliser of consecutive counters, output k =
//!   `splitmix64(seed + k)` for k = 0, 1, ... (increment 1 instead of γ). The reproduction's
//!   Levenberg-Marquardt starts and box samples (three uniforms per run seed) and the thesis
//!   fitness tests.
//!
//! The two SplitMix64 streams turn a 64-bit output into a uniform in [0, 1) the way `rand`
//! does: `(z >> 11) 2^-53`, the 53 high bits.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The SplitMix64 increment γ, `2^64` divided by the golden ratio, made odd.
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64 (Steele, Lea and Flood, OOPSLA 2014): the finaliser of the generator's state.
pub fn splitmix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Seed of run `index`: the `(index + 1)`-th output of a SplitMix64 generator started at
/// `master_seed`, i.e. `splitmix64(master_seed + (index + 1) * 0x9E3779B97F4A7C15)` (wrapping).
/// Distinct indices give distinct seeds (the map is a bijection of the state).
pub fn run_seed(master_seed: u64, index: usize) -> u64 {
    splitmix64(master_seed.wrapping_add((index as u64).wrapping_add(1).wrapping_mul(GOLDEN_GAMMA)))
}

/// The 53 high bits of `z` as a uniform in [0, 1).
#[inline]
fn unit(z: u64) -> f64 {
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// A seeded stream of uniform numbers in [0, 1) (see the module docs for the generators).
#[derive(Debug, Clone)]
pub struct Stream(Generator);

#[derive(Debug, Clone)]
enum Generator {
    ChaCha8(Box<ChaCha8Rng>),
    /// Output `splitmix64(state += increment)`.
    SplitMix {
        state: u64,
        increment: u64,
    },
}

impl Stream {
    /// ChaCha8 seeded by `ChaCha8Rng::seed_from_u64(seed)`: the solvers', the simulation's
    /// and the planner's stream.
    pub fn chacha8(seed: u64) -> Stream {
        Stream(Generator::ChaCha8(Box::new(ChaCha8Rng::seed_from_u64(
            seed,
        ))))
    }

    /// The SplitMix64 generator started at `seed`: outputs `splitmix64(seed + k γ)`,
    /// k = 1, 2, ... (the demo's stream; [`run_seed`] gives single outputs of it).
    pub fn splitmix(seed: u64) -> Stream {
        Stream(Generator::SplitMix {
            state: seed,
            increment: GOLDEN_GAMMA,
        })
    }

    /// The SplitMix64 finaliser of the counters `seed, seed + 1, ...` (the reproduction's
    /// stream for LM starts and box samples).
    pub fn counter(seed: u64) -> Stream {
        Stream(Generator::SplitMix {
            state: seed.wrapping_sub(1),
            increment: 1,
        })
    }

    /// The next uniform in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        match &mut self.0 {
            Generator::ChaCha8(rng) => rng.random::<f64>(),
            Generator::SplitMix { state, increment } => {
                *state = state.wrapping_add(*increment);
                unit(splitmix64(*state))
            }
        }
    }

    /// The next uniform in [lo, hi): `lo + (hi - lo) u`.
    #[inline]
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// The next uniform in [-h, h): `(2 u - 1) h`.
    #[inline]
    pub fn symmetric(&mut self, h: f64) -> f64 {
        (2.0 * self.uniform() - 1.0) * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_stream() {
        // Reference: SplitMix64 seeded with 0 yields 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4,
        // 0x06C45D188009454F (the published first outputs of the Java/C reference code).
        assert_eq!(run_seed(0, 0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(run_seed(0, 1), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(run_seed(0, 2), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn splitmix_stream_is_the_generator_behind_run_seed() {
        // Output i + 1 of the generator from 0 is the reference stream above, in [0, 1).
        let mut s = Stream::splitmix(0);
        let want = [
            0xE220_A839_7B1D_CDAFu64,
            0x6E78_9E6A_A1B9_65F4,
            0x06C4_5D18_8009_454F,
        ];
        for w in want {
            assert_eq!(s.uniform(), (w >> 11) as f64 / 9_007_199_254_740_992.0);
        }
        let mut s = Stream::splitmix(77);
        for i in 0..5 {
            assert_eq!(s.uniform(), unit(run_seed(77, i)));
        }
    }

    #[test]
    fn counter_stream_finalises_consecutive_counters() {
        // 0xE220A8397B1DCDAF = splitmix64(γ): the counter stream from γ starts there.
        let mut s = Stream::counter(GOLDEN_GAMMA);
        assert_eq!(
            s.uniform(),
            (0xE220_A839_7B1D_CDAFu64 >> 11) as f64 / 9_007_199_254_740_992.0
        );
        let mut s = Stream::counter(u64::MAX);
        assert_eq!(s.uniform(), unit(splitmix64(u64::MAX)));
        assert_eq!(s.uniform(), unit(splitmix64(0)));
        assert_eq!(s.uniform(), unit(splitmix64(1)));
    }

    #[test]
    fn chacha8_stream_is_rand_chacha_seeded_from_u64() {
        let mut rng = ChaCha8Rng::seed_from_u64(2026);
        let mut s = Stream::chacha8(2026);
        for _ in 0..100 {
            assert_eq!(s.uniform().to_bits(), rng.random::<f64>().to_bits());
        }
    }

    #[test]
    fn derived_draws_follow_their_formulas() {
        let (mut a, mut b) = (Stream::splitmix(5), Stream::splitmix(5));
        let u = b.uniform();
        assert_eq!(a.uniform_in(-2.0, 3.0), -2.0 + 5.0 * u);
        let u = b.uniform();
        assert_eq!(a.symmetric(0.5), (2.0 * u - 1.0) * 0.5);
        for _ in 0..1000 {
            let v = a.uniform();
            assert!((0.0..1.0).contains(&v));
        }
    }
}
