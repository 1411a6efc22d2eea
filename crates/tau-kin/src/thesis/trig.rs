//! `acos` and `sin`/`cos` of the thesis-degrees reading without branches, so that the
//! structure-of-arrays IK ([`super::PoseBlock`]) runs them on several poses in the same SIMD
//! registers instead of one libm call per pose and function (docs/performance.md, issue 17).
//!
//! The reading needs `cos(b)`, `sin(b)` with `b = acosd(c)` used as radians, so `b` lies in
//! `[0, 180]`: libm reduces such arguments by pi/2 one call at a time. Here:
//!
//! ```text
//! acos(c):  |c| <= 1/2:  pi/2 - (c + c R(c^2))                     (pi/2 as hi + lo)
//!           |c| >  1/2:  z = (1 - |c|)/2, s = sqrt(z) = df + cc      (df: s to 21 bits)
//!                        c > 0: 2 (df + (s R(z) + cc))
//!                        c < 0: 2 (pi/2 - df - cc - s R(z))          (pi/2 as hi + lo)
//! sin, cos of x:  n = round(x 2/pi), r = x - n pi/2 as r0 + r1       (pi/2 in 3 x 33 bits)
//!           sin x, cos x = (sin r, cos r) turned by n quarter turns  (kernels on |r| <= pi/4)
//! ```
//!
//! `R(z) = (asin(sqrt z) - sqrt z)/sqrt z^3 * z` is the rational minimax fit of fdlibm's
//! `e_acos.c`, and the kernels' polynomials are fdlibm's `k_sin.c`/`k_cos.c` (Sun
//! Microsystems, 1993: "Permission to use, copy, modify, and distribute this software is
//! freely granted, provided that this notice is preserved"; the same coefficients as musl and
//! the Rust `libm` crate). Unlike fdlibm, `pi/2 - ...` is summed with the rounding error of the
//! first subtraction kept (an exact two-sum) and the square root is split into `df + cc` on both
//! sides of zero, so that `acos` is rounded once at the end; `R`'s polynomials are evaluated in
//! Estrin's order, not Horner's; and every case is computed and selected instead of branched
//! to ([`acos_above_half_degrees`] is the one case a block of lanes in `(1/2, 1]` needs).
//!
//! Accuracy (tests below, against the platform libm, seeded): `acos` within 1 ulp over
//! `[-1, 1]`, `sin`/`cos` within 1 ulp over `|x| <= 200` (n pi/2 is taken in three 33-bit
//! parts, so `n pi/2` is exact to about 2^-150 and the reduction loses nothing there).
//! libm is not correctly rounded either: glibc's own FMA and SSE2 builds, which it picks by
//! CPU, differ from each other in about 0.02 % of `acos` and 0.1 % of `sin`/`cos` results.

/// pi/2 rounded to double (its leading part).
const PIO2_HI: f64 = f64::from_bits(0x3FF9_21FB_5444_2D18);
/// pi/2 - PIO2_HI.
const PIO2_LO: f64 = f64::from_bits(0x3C91_A626_3314_5C07);
/// The coefficients of `R(z) = P(z)/Q(z)`, numerator (fdlibm `pS0..pS5`).
const PS: [f64; 6] = [
    f64::from_bits(0x3FC5_5555_5555_5555),
    f64::from_bits(0xBFD4_D612_03EB_6F7D),
    f64::from_bits(0x3FC9_C155_0E88_4455),
    f64::from_bits(0xBFA4_8228_B568_8F3B),
    f64::from_bits(0x3F49_EFE0_7501_B288),
    f64::from_bits(0x3F02_3DE1_0DFD_F709),
];
/// Denominator of `R(z)`, without its leading 1 (fdlibm `qS1..qS4`).
const QS: [f64; 4] = [
    f64::from_bits(0xC003_3A27_1C8A_2D4B),
    f64::from_bits(0x4000_2AE5_9C59_8AC8),
    f64::from_bits(0xBFE6_066C_1B8D_0159),
    f64::from_bits(0x3FB3_B8C5_B12E_9282),
];
/// `sin r = r + r^3 (S1 + r^2 S2 + ...)` on `|r| <= pi/4` (fdlibm `k_sin.c`).
const SIN: [f64; 6] = [
    f64::from_bits(0xBFC5_5555_5555_5549),
    f64::from_bits(0x3F81_1111_1110_F8A6),
    f64::from_bits(0xBF2A_01A0_19C1_61D5),
    f64::from_bits(0x3EC7_1DE3_57B1_FE7D),
    f64::from_bits(0xBE5A_E5E6_8A2B_9CEB),
    f64::from_bits(0x3DE5_D93A_5ACF_D57C),
];
/// `cos r = 1 - r^2/2 + r^4 (C1 + r^2 C2 + ...)` on `|r| <= pi/4` (fdlibm `k_cos.c`).
const COS: [f64; 6] = [
    f64::from_bits(0x3FA5_5555_5555_554C),
    f64::from_bits(0xBF56_C16C_16C1_5177),
    f64::from_bits(0x3EFA_01A0_19CB_1590),
    f64::from_bits(0xBE92_7E4F_809C_52AD),
    f64::from_bits(0x3E21_EE9E_BDB4_B1C4),
    f64::from_bits(0xBDA8_FAE9_BE88_38D4),
];
/// `2 * (180/pi)`, twice the factor of `f64::to_degrees` (exact).
const TWO_DEGREES_PER_RADIAN: f64 = 2.0 * (180.0f64 / std::f64::consts::PI);
/// 2/pi rounded to double.
const FRAC_2_PI: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
/// 1.5 * 2^52: `x + TOINT - TOINT` rounds `x` to an integer, whose low bits are then those of
/// `x + TOINT`.
const TOINT: f64 = 6_755_399_441_055_744.0;
/// pi/2 in three parts of 33 bits (so `n * part` is exact for `|n| < 2^20`) and the tails
/// after the first, second and third part.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
/// The mask that keeps the upper 32 bits of a double (21 bits of its significand).
const HIGH_WORD: u64 = 0xFFFF_FFFF_0000_0000;

/// `a + b` as `(s, e)` with `s + e == a + b` exactly, for `|a| >= |b|` (Dekker's fast two-sum).
#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// `R(z)`, so that `asin(x) = x + x R(x^2)` for `|x| <= 1/2`. The numerator and denominator
/// are evaluated in Estrin's order (powers `z^2`, `z^4` and pairs of terms) rather than
/// fdlibm's Horner chain: half the latency, within the same 1 ulp (tested).
#[inline(always)]
fn asin_ratio(z: f64) -> f64 {
    let z2 = z * z;
    let z4 = z2 * z2;
    let p = z * ((PS[0] + z * PS[1]) + z2 * (PS[2] + z * PS[3]) + z4 * (PS[4] + z * PS[5]));
    let q = (1.0 + z * QS[0]) + z2 * ((QS[1] + z * QS[2]) + z2 * QS[3]);
    p / q
}

/// `sqrt(z)` rounded, and as `df + cc` with `df` its leading 21 bits (so that `df * df` is
/// exact) and `cc` the rest, to more than double precision.
#[inline(always)]
fn split_sqrt(z: f64) -> (f64, f64, f64) {
    let s = z.sqrt();
    let df = f64::from_bits(s.to_bits() & HIGH_WORD);
    // den is 0 only where z is (then z - df * df is 0 too, and so is cc); the least normal
    // double in its place is the same guard with one instruction instead of a compare and a
    // select.
    let den = (s + df).max(f64::MIN_POSITIVE);
    let cc = (z - df * df) / den;
    (s, df, cc)
}

/// `acos(x) / 2` for `x` in `(1/2, 1]` from `R(z)` and `sqrt(z) = s = df + cc`,
/// `z = (1 - x)/2`: the third case below, before its exact doubling.
#[inline(always)]
fn half_acos_positive(r: f64, s: f64, df: f64, cc: f64) -> f64 {
    df + (r * s + cc)
}

/// `acos(x)` in radians for `x` in `[-1, 1]`, within 1 ulp of libm (NaN or garbage outside:
/// callers select such lanes away). No branches: all three cases are computed.
#[inline(always)]
pub(super) fn acos(x: f64) -> f64 {
    let ax = x.abs();
    let big = ax > 0.5;
    let z = if big { (1.0 - ax) * 0.5 } else { x * x };
    let r = asin_ratio(z);
    let (s, df, cc) = split_sqrt(z);
    let (u, e) = fast_two_sum(PIO2_HI, -x);
    let small = u + ((e + PIO2_LO) - x * r);
    let (u, e) = fast_two_sum(PIO2_HI, -df);
    let negative = 2.0 * (u + (((e + PIO2_LO) - cc) - r * s));
    let positive = 2.0 * half_acos_positive(r, s, df, cc);
    if !big {
        small
    } else if x < 0.0 {
        negative
    } else {
        positive
    }
}

/// `acos(x).to_degrees()` for `x` in `(1/2, 1]`, bit for bit, through [`acos`]'s third case
/// alone, for blocks whose lanes all lie there (the thesis's line path), and with one
/// multiplication fewer: `acos` there is `2 y` and `to_degrees` multiplies by `K = 180/pi`;
/// `2 y` and `2 K` are exact, so `(2 y) K` and `y (2 K)` are the same real number, rounded
/// once.
#[inline(always)]
pub(super) fn acos_above_half_degrees(x: f64) -> f64 {
    let z = (1.0 - x) * 0.5;
    let (s, df, cc) = split_sqrt(z);
    half_acos_positive(asin_ratio(z), s, df, cc) * TWO_DEGREES_PER_RADIAN
}

/// `sin(r0 + r1)` for `|r0| <= pi/4`, `|r1|` below half an ulp of `r0`.
#[inline(always)]
fn sin_kernel(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = SIN[1] + z * (SIN[2] + z * SIN[3]) + z * w * (SIN[4] + z * SIN[5]);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * SIN[0])
}

/// `cos(r0 + r1)` for `|r0| <= pi/4`, `|r1|` below half an ulp of `r0`.
#[inline(always)]
fn cos_kernel(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (COS[0] + z * (COS[1] + z * COS[2])) + w * w * (COS[3] + z * (COS[4] + z * COS[5]));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    one_minus + (((1.0 - one_minus) - hz) + (z * r - x * y))
}

/// One step of the reduction: `(r, w)` with `r - w = t - n * (part + tail)`, `r` rounded.
#[inline(always)]
fn reduce_step(t: f64, n: f64, part: f64, tail: f64) -> (f64, f64) {
    let w = n * part;
    let r = t - w;
    (r, n * tail - ((t - r) - w))
}

/// `(sin x, cos x)` for `|x| <= 2^19`, within 1 ulp of libm (tested on `|x| <= 200`). No
/// branches: the quadrant is applied by swapping and negating bits.
#[inline(always)]
pub(super) fn sin_cos(x: f64) -> (f64, f64) {
    let t = x * FRAC_2_PI + TOINT;
    let quadrant = t.to_bits();
    let n = t - TOINT;
    // x - n * PIO2_1 is exact: n * PIO2_1 has at most 53 bits and lies within pi/4 of x.
    let r = x - n * PIO2_1;
    let (r, _) = reduce_step(r, n, PIO2_2, PIO2_2T);
    let (r, w) = reduce_step(r, n, PIO2_3, PIO2_3T);
    let r0 = r - w;
    let r1 = (r - r0) - w;
    let s = sin_kernel(r0, r1);
    let c = cos_kernel(r0, r1);
    let (s, c) = if quadrant & 1 == 0 { (s, c) } else { (c, s) };
    // Quadrants 2, 3 negate the sine; 1, 2 the cosine.
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(s.to_bits() ^ sin_sign),
        f64::from_bits(c.to_bits() ^ cos_sign),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64: a fixed-seed source of test points that needs no crate.
    struct SplitMix(u64);

    impl SplitMix {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// Uniform in `[lo, hi)`.
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    /// Distance in units in the last place of `want` (the spacing of doubles at `want`).
    fn ulps(got: f64, want: f64) -> f64 {
        let spacing = f64::from_bits(want.abs().to_bits() + 1) - want.abs();
        (got - want).abs() / spacing
    }

    /// Largest error in ulps against libm and the share of results that differ from it.
    fn against_libm(
        xs: impl Iterator<Item = f64>,
        ours: impl Fn(f64) -> f64,
        libm: impl Fn(f64) -> f64,
    ) -> (f64, f64) {
        let (mut worst, mut differ, mut n) = (0.0f64, 0usize, 0usize);
        for x in xs {
            let (a, b) = (ours(x), libm(x));
            worst = worst.max(ulps(a, b));
            differ += usize::from(a != b);
            n += 1;
        }
        (worst, differ as f64 / n as f64)
    }

    /// Seeded uniform points in `[lo, hi)` plus the points just around `special`.
    fn points(seed: u64, n: usize, lo: f64, hi: f64, special: &[f64]) -> Vec<f64> {
        let mut rng = SplitMix(seed);
        let mut v: Vec<f64> = (0..n).map(|_| rng.uniform(lo, hi)).collect();
        for &s in special {
            let mut up = s;
            let mut down = s;
            for _ in 0..64 {
                v.extend([up, down]);
                up =
                    f64::from_bits(
                        up.to_bits()
                            .wrapping_add(if up >= 0.0 { 1 } else { u64::MAX }),
                    );
                down = f64::from_bits(down.to_bits().wrapping_sub(if down > 0.0 {
                    1
                } else {
                    u64::MAX
                }));
            }
        }
        v.retain(|x| (lo..=hi).contains(x));
        v
    }

    #[test]
    fn acos_is_within_one_ulp_of_libm_on_the_whole_domain() {
        let xs = points(17, 1_000_000, -1.0, 1.0, &[-1.0, -0.5, 0.0, 0.5, 1.0]);
        let (worst, share) = against_libm(xs.into_iter(), acos, f64::acos);
        // Measured: 1 ulp at worst, 0.8 % of the results differ from glibc 2.36 (x86-64, FMA).
        assert!(worst <= 1.0, "acos: {worst} ulp");
        assert!(
            share < 0.02,
            "acos differs from libm in {:.3} %",
            100.0 * share
        );
        assert_eq!(acos(1.0), 0.0);
        assert_eq!(acos(-1.0), std::f64::consts::PI);
        assert_eq!(acos(0.0), std::f64::consts::FRAC_PI_2);
        assert!(acos(f64::NAN).is_nan());
    }

    #[test]
    fn acos_above_half_degrees_is_acos_to_degrees_bit_for_bit() {
        let xs = points(31, 1_000_000, 0.5, 1.0, &[0.5, 0.75, 1.0]);
        let mut checked = 0;
        for x in xs.into_iter().filter(|&x| x > 0.5) {
            let want = acos(x).to_degrees();
            assert_eq!(
                acos_above_half_degrees(x).to_bits(),
                want.to_bits(),
                "{x:e}"
            );
            checked += 1;
        }
        assert!(checked > 999_000, "{checked}");
        assert_eq!(acos_above_half_degrees(1.0), 0.0);
        // Above 1 (a lane the IK selects away) both are NaN.
        assert!(acos_above_half_degrees(1.0 + 1e-12).is_nan() && acos(1.0 + 1e-12).is_nan());
    }

    #[test]
    fn sin_cos_are_within_one_ulp_of_libm_up_to_200() {
        // Near the multiples of pi/2 the reduction has to carry all three parts of pi/2.
        let quarter: Vec<f64> = (0..128)
            .map(|k| k as f64 * std::f64::consts::FRAC_PI_2)
            .collect();
        let xs = points(29, 1_000_000, -200.0, 200.0, &quarter);
        let (worst_sin, share_sin) = against_libm(xs.iter().copied(), |x| sin_cos(x).0, f64::sin);
        let (worst_cos, share_cos) = against_libm(xs.iter().copied(), |x| sin_cos(x).1, f64::cos);
        // Measured: 1 ulp at worst; about 15 % of the results differ from glibc by that ulp.
        assert!(worst_sin <= 1.0, "sin: {worst_sin} ulp");
        assert!(worst_cos <= 1.0, "cos: {worst_cos} ulp");
        assert!(
            share_sin < 0.25 && share_cos < 0.25,
            "{share_sin} {share_cos}"
        );
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn the_degree_values_of_acos_turn_within_one_ulp_of_libm() {
        // The reading's composition on its own arguments: b = acosd(c) in [0, 180].
        let cs = points(41, 300_000, -1.0, 1.0, &[-1.0, 0.0, 1.0]);
        let bs = cs.iter().map(|c| c.acos().to_degrees());
        let (worst, _) = against_libm(bs.clone(), |b| sin_cos(b).0, f64::sin);
        let (worst_c, _) = against_libm(bs, |b| sin_cos(b).1, f64::cos);
        assert!(worst <= 1.0 && worst_c <= 1.0, "{worst} {worst_c}");
    }

    #[test]
    fn sine_and_cosine_stay_on_the_unit_circle() {
        let mut rng = SplitMix(53);
        for _ in 0..100_000 {
            let x = rng.uniform(0.0, 200.0);
            let (s, c) = sin_cos(x);
            assert!((s * s + c * c - 1.0).abs() < 4.0 * f64::EPSILON, "{x}");
        }
    }
}
