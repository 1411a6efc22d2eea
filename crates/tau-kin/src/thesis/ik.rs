//! Inverse kinematics of the thesis model (Eq. 3.6-3.9, 3.21-3.26, the appendix `invkin`),
//! written once and laid out two ways.
//!
//! The arithmetic is a handful of steps (below, private, always inlined):
//!
//! ```text
//! a    = L3_1^2 - L4^2 - (Y - Db.y)^2                 LauxXZ^2 (appendix `betafunction`)
//! c    = (Z - Db.z) / (sqrt(a) + L5)                  cos of the angle of Eq. 3.26
//! cb, sb                                              cos/sin of the beta used (AngleReading)
//! x, z = (cb p.x + sb p.z) + X, (-sb p.x + cb p.z) + Z   pin of arm i (Eq. 3.9, `pinpoint`)
//! r    = L_i^2 - (b_y - (p.y + Y))^2 - (b_z - z)^2    under the root of Eq. 3.6-3.8
//! q_i  = x + s_i sqrt(r)                              s_i = -1 for bit 1, +1 for bit 0
//! ```
//!
//! Two layouts drive the same steps in the same order, so that every layout gives the same
//! bits (tested):
//!
//! - one pose: [`ModelTerms::pose_q`] on a [`PoseTerms`], with early returns; it is
//!   [`ThesisModel::ik`] (with typed errors) and [`thesis_invkin`] (with the listing's
//!   sentinel);
//! - [`LANES`] poses side by side: [`PoseBlock::q`] on a structure of arrays, without
//!   branches, so that the square roots of several poses run in the same SIMD registers (the
//!   thesis fitness evaluates its path this way, see `docs/performance.md`).
//!
//! The terms that depend on neither the lengths nor the pose ([`ModelTerms`]) and those that
//! depend on the pose only ([`PoseTerms`]) are computed once, outside the evaluation.

use super::{AngleReading, ThesisGeometry, ThesisModel, check_finite_point, trig};
use crate::{Config, KinError, Point, Vec3};

/// The value the appendix code puts in place of a cart position that is not real, metres.
pub const SENTINEL_M: f64 = 9e9;

/// Poses per block of the structure-of-arrays layout ([`PoseBlock`]): two AVX2 registers, or
/// four SSE2 ones, per step, so that two independent chains overlap (the 8-point line is one
/// block; docs/performance.md).
pub const LANES: usize = 8;

/// The sign bit of a double.
const SIGN_BIT: u64 = 1 << 63;

/// `LauxXZ^2 = (L3_1^2 - L4^2) - (Y - Db.y)^2`.
#[inline(always)]
fn laux_sq(reach_sq: f64, aux_dy_sq: f64) -> f64 {
    reach_sq - aux_dy_sq
}

/// `c = (Z - Db.z) / (LauxXZ + L5)` (Eq. 3.26).
#[inline(always)]
fn cos_beta(aux_dz: f64, laux: f64, l5: f64) -> f64 {
    aux_dz / (laux + l5)
}

/// Whether `acos(c)` is not real (Eq. 3.26 has no solution).
#[inline(always)]
fn angle_not_real(c: f64) -> bool {
    c.is_nan() || c.abs() > 1.0
}

/// `cos(beta)`, `sin(beta)` with `beta = acos(c)`: `c` and `sqrt(1 - c^2)`, no trigonometry.
#[inline(always)]
fn rotation_radians(c: f64) -> (f64, f64) {
    (c, (1.0 - c * c).max(0.0).sqrt())
}

/// The angle fed to `RotY` in the thesis-degrees reading: `acosd(c)`, used as radians.
#[inline(always)]
fn beta_thesis_degrees(c: f64) -> f64 {
    trig::acos(c).to_degrees()
}

/// `cos(b)`, `sin(b)` with `b = acosd(c)` used as radians, as the appendix does; through the
/// branch-free [`trig`] routines, so that a block of poses vectorises.
#[inline(always)]
fn rotation_thesis_degrees(c: f64) -> (f64, f64) {
    let (sin, cos) = trig::sin_cos(beta_thesis_degrees(c));
    (cos, sin)
}

/// [`rotation_thesis_degrees`] for `c` in `(1/2, 1]`, bit for bit, through [`trig::acos`]'s one
/// case there.
#[inline(always)]
fn rotation_thesis_degrees_above_half(c: f64) -> (f64, f64) {
    let (sin, cos) = trig::sin_cos(trig::acos_above_half_degrees(c));
    (cos, sin)
}

/// `cos`, `sin` of the angle fed to `RotY` in reading `angles`.
#[inline(always)]
fn rotation(angles: AngleReading, c: f64) -> (f64, f64) {
    match angles {
        AngleReading::Radians => rotation_radians(c),
        AngleReading::ThesisDegrees => rotation_thesis_degrees(c),
    }
}

/// x and z of a platform pin with offset `(px, pz)` at the TCP `(tx, tz)`: `RotY(beta) p + TCP`
/// (Eq. 3.9, 3.15; y does not turn).
#[inline(always)]
fn pin_xz(cb: f64, sb: f64, [px, pz]: [f64; 2], tx: f64, tz: f64) -> (f64, f64) {
    ((cb * px + sb * pz) + tx, (-sb * px + cb * pz) + tz)
}

/// `b_y - P_y` of an arm: cart pin y minus platform pin y (`p.y + Y`).
#[inline(always)]
fn arm_dy(cart_y: f64, pin_y: f64, ty: f64) -> f64 {
    cart_y - (pin_y + ty)
}

/// `dz = b_z - P_z` and `r = L^2 - dy^2 - dz^2` of an arm (Eq. 3.6-3.8 under the root).
#[inline(always)]
fn arm(l_sq: f64, dy_sq: f64, cart_z: f64, pin_z: f64) -> (f64, f64) {
    let dz = cart_z - pin_z;
    (dz, l_sq - dy_sq - dz * dz)
}

/// The error of an arm that cannot reach: it needs `sqrt(dy^2 + dz^2)`.
pub(super) fn unreachable(arm: usize, tcp: &Vec3, dy_sq: f64, dz: f64, length_m: f64) -> KinError {
    KinError::Unreachable {
        arm: arm + 1,
        tcp: Point::from(tcp),
        needed_m: (dy_sq + dz * dz).sqrt(),
        length_m,
    }
}

/// The terms of the IK that depend on neither the pose nor the lengths: the angle reading,
/// `L4^2`, `L5` and the pins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelTerms {
    angles: AngleReading,
    /// `L4^2`, computed as `L4 * L4`.
    l4sq: f64,
    l5: f64,
    /// y and z of the cart pin `Db` (the base of the auxiliary link).
    aux_yz: [f64; 2],
    /// Platform pin offsets `(x, z)` at beta = 0, per arm.
    pin_xz: [[f64; 2]; 3],
    /// Platform pin offsets y, per arm.
    pin_y: [f64; 3],
    /// Cart pin y, per arm.
    cart_y: [f64; 3],
    /// Cart pin z, per arm.
    cart_z: [f64; 3],
}

impl ModelTerms {
    /// The terms of `geometry` read with `angles`, with `L4`, `L5` of Eq. 3.21-3.22.
    pub(super) fn new(geometry: &ThesisGeometry, angles: AngleReading, l4: f64, l5: f64) -> Self {
        let g = geometry;
        let carts = [g.ab, g.bb, g.db];
        let pins = [g.ap, g.bp, g.dp];
        ModelTerms {
            angles,
            l4sq: l4 * l4,
            l5,
            aux_yz: [g.db[1], g.db[2]],
            pin_xz: pins.map(|p| [p[0], p[2]]),
            pin_y: pins.map(|p| p[1]),
            cart_y: carts.map(|c| c[1]),
            cart_z: carts.map(|c| c[2]),
        }
    }

    /// The angle reading.
    #[inline]
    pub fn angles(&self) -> AngleReading {
        self.angles
    }

    /// `L5` of Eq. 3.22, metres.
    pub(super) fn l5(&self) -> f64 {
        self.l5
    }

    /// `L3_1^2 - L4^2`, the part of `LauxXZ^2` that depends on the lengths only.
    #[inline(always)]
    pub fn reach_sq(&self, l31: f64) -> f64 {
        l31 * l31 - self.l4sq
    }

    /// `Y - Db.y` and `Z - Db.z` at the TCP (the auxiliary link's offsets).
    #[inline(always)]
    pub(super) fn aux(&self, ty: f64, tz: f64) -> (f64, f64) {
        (ty - self.aux_yz[0], tz - self.aux_yz[1])
    }

    /// The terms of one pose: TCP position and configuration.
    pub fn pose(&self, tcp: &Vec3, config: Config) -> PoseTerms {
        let t = [tcp.x, tcp.y, tcp.z];
        let (aux_dy, aux_dz) = self.aux(t[1], t[2]);
        PoseTerms {
            tcp: t,
            aux_dy_sq: aux_dy * aux_dy,
            aux_dz,
            dy_sq: std::array::from_fn(|k| {
                let dy = arm_dy(self.cart_y[k], self.pin_y[k], t[1]);
                dy * dy
            }),
            sign: std::array::from_fn(|k| config.sign(k)),
        }
    }

    /// `q` of one pose with lengths `l` (`reach_sq = self.reach_sq(l[2])`), [`SENTINEL_M`] in
    /// the cells that are not real, and the bit mask of those cells (bit k for arm k + 1; all
    /// three where the platform angle is not real). `clamp_laux` applies the listing's
    /// `LauxXZ = real(LauxXZ)` (0 where imaginary) instead of failing.
    #[inline(always)]
    pub fn pose_q(
        &self,
        p: &PoseTerms,
        l: &[f64; 3],
        reach_sq: f64,
        clamp_laux: bool,
    ) -> ([f64; 3], u8) {
        let a = laux_sq(reach_sq, p.aux_dy_sq);
        let laux = if a >= 0.0 {
            a.sqrt()
        } else if clamp_laux && !a.is_nan() {
            0.0
        } else {
            return ([SENTINEL_M; 3], 7);
        };
        let c = cos_beta(p.aux_dz, laux, self.l5);
        if angle_not_real(c) {
            return ([SENTINEL_M; 3], 7);
        }
        let (cb, sb) = rotation(self.angles, c);
        let mut q = [SENTINEL_M; 3];
        let mut fail = 0u8;
        for k in 0..3 {
            let (x, z) = pin_xz(cb, sb, self.pin_xz[k], p.tcp[0], p.tcp[2]);
            let (_, r) = arm(l[k] * l[k], p.dy_sq[k], self.cart_z[k], z);
            if r >= 0.0 {
                q[k] = x + p.sign[k] * r.sqrt();
            } else {
                fail |= 1 << k;
            }
        }
        (q, fail)
    }
}

/// The terms of one pose that do not depend on the lengths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseTerms {
    tcp: [f64; 3],
    /// `(Y - Db.y)^2`.
    aux_dy_sq: f64,
    /// `Z - Db.z`.
    aux_dz: f64,
    /// `(b_y - (p.y + Y))^2` per arm.
    dy_sq: [f64; 3],
    /// `-1` or `+1` per arm (configuration).
    sign: [f64; 3],
}

/// [`LANES`] poses as arrays (structure of arrays); the last block of a path is padded with
/// copies of its last pose.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseBlock {
    poses: usize,
    aux_dy_sq: [f64; LANES],
    aux_dz: [f64; LANES],
    tx: [f64; LANES],
    tz: [f64; LANES],
    dy_sq: [[f64; LANES]; 3],
    /// The sign bit of `-1` or `+1` per arm and lane: `s * root` is `root` with this bit
    /// flipped, exactly, for the roots `>= +0` the IK takes.
    sign_bit: [[u64; LANES]; 3],
}

/// Three values per pose (one per arm), in blocks of [`LANES`] poses, `[arm][lane]`, padded as
/// [`PoseBlock::pack`] pads.
pub fn lanes(rows: &[[f64; 3]]) -> Vec<[[f64; LANES]; 3]> {
    rows.chunks(LANES)
        .map(|r| std::array::from_fn(|k| std::array::from_fn(|l| r[l.min(r.len() - 1)][k])))
        .collect()
}

impl PoseBlock {
    /// The poses in blocks of [`LANES`], in order.
    pub fn pack(poses: &[PoseTerms]) -> Vec<PoseBlock> {
        let dy_sq: Vec<[f64; 3]> = poses.iter().map(|p| p.dy_sq).collect();
        let sign: Vec<[f64; 3]> = poses.iter().map(|p| p.sign).collect();
        poses
            .chunks(LANES)
            .zip(lanes(&dy_sq).into_iter().zip(lanes(&sign)))
            .map(|(p, (dy_sq, sign))| {
                let at = |l: usize| l.min(p.len() - 1);
                PoseBlock {
                    poses: p.len(),
                    aux_dy_sq: std::array::from_fn(|l| p[at(l)].aux_dy_sq),
                    aux_dz: std::array::from_fn(|l| p[at(l)].aux_dz),
                    tx: std::array::from_fn(|l| p[at(l)].tcp[0]),
                    tz: std::array::from_fn(|l| p[at(l)].tcp[2]),
                    dy_sq,
                    sign_bit: sign.map(|a| a.map(|v| v.to_bits() & SIGN_BIT)),
                }
            })
            .collect()
    }

    /// Number of poses in the block (the lanes after them are padding).
    #[inline]
    pub fn poses(&self) -> usize {
        self.poses
    }

    /// `q[arm][lane]` with lengths `l`, [`SENTINEL_M`] where not real: the steps of
    /// [`ModelTerms::pose_q`], lane by lane and without branches.
    #[inline(always)]
    pub fn q(
        &self,
        m: &ModelTerms,
        l: &[f64; 3],
        reach_sq: f64,
        clamp_laux: bool,
    ) -> [[f64; LANES]; 3] {
        // Where a lane is not real, as a mask of all-ones bits: one comparison each instead of
        // a NaN test and an order test on booleans.
        let mut bad = [0u64; LANES];
        let mut c = [0.0f64; LANES];
        for i in 0..LANES {
            let a = laux_sq(reach_sq, self.aux_dy_sq[i]);
            // sqrt(max(a, 0)) is sqrt(a) where a >= 0 and the listing's real part 0 elsewhere.
            let laux = a.max(0.0).sqrt();
            bad[i] = if clamp_laux {
                mask(a.is_nan())
            } else {
                negative_or_nan(a)
            };
            c[i] = cos_beta(self.aux_dz[i], laux, m.l5);
            bad[i] |= outside_unit_or_nan(c[i]);
        }
        let mut cb = [0.0f64; LANES];
        let mut sb = [0.0f64; LANES];
        // One loop per reading, each without calls or branches, so that both vectorise.
        match m.angles {
            AngleReading::Radians => {
                for i in 0..LANES {
                    (cb[i], sb[i]) = rotation_radians(c[i]);
                }
            }
            // The lines' angles all have c > 1/2: one test per block then spares every lane
            // the two cases of acos it does not use (the same bits, tested in `trig`).
            AngleReading::ThesisDegrees if c.iter().all(|&c| c > 0.5) => {
                for i in 0..LANES {
                    (cb[i], sb[i]) = rotation_thesis_degrees_above_half(c[i]);
                }
            }
            AngleReading::ThesisDegrees => {
                for i in 0..LANES {
                    (cb[i], sb[i]) = rotation_thesis_degrees(c[i]);
                }
            }
        }
        let mut q = [[0.0f64; LANES]; 3];
        for k in 0..3 {
            let lk = l[k] * l[k];
            for i in 0..LANES {
                let (x, z) = pin_xz(cb[i], sb[i], m.pin_xz[k], self.tx[i], self.tz[i]);
                let (_, r) = arm(lk, self.dy_sq[k][i], m.cart_z[k], z);
                let root = r.max(0.0).sqrt();
                let qi = x + f64::from_bits(root.to_bits() ^ self.sign_bit[k][i]);
                let fail = bad[i] | negative_or_nan(r);
                q[k][i] = select_bits(fail, SENTINEL_M, qi);
            }
        }
        q
    }
}

/// All-ones bits for `true`, zeros for `false`.
#[inline(always)]
fn mask(b: bool) -> u64 {
    0u64.wrapping_sub(u64::from(b))
}

/// All-ones where `v < 0` or `v` is NaN (`a.is_nan() || a < 0`), in one comparison.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // the negation is the point: NaN fails `v >= 0`
fn negative_or_nan(v: f64) -> u64 {
    mask(!(v >= 0.0))
}

/// All-ones where `|c| > 1` or `c` is NaN ([`angle_not_real`]), in one comparison.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // the negation is the point: NaN fails `|c| <= 1`
fn outside_unit_or_nan(c: f64) -> u64 {
    mask(!(c.abs() <= 1.0))
}

/// `a` where `fail` is all-ones, `b` where it is zeros: a bit mask instead of a branch. The
/// compiler kept a branch around a scalar square root per lane; with the mask the lanes' roots
/// are packed (`sqrtpd`). The value is `a` or `b` exactly.
#[inline(always)]
fn select_bits(fail: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((b.to_bits() & !fail) | (a.to_bits() & fail))
}

/// The appendix `invkin` with its sentinel: cart positions of `model` at `tcp` in `config`,
/// [`SENTINEL_M`] where a value is not real, and which ones are not real. An imaginary
/// `LauxXZ` is replaced by its real part 0, as `betafunction` does.
///
/// Where [`ThesisModel::ik`] succeeds the values are equal to it bit for bit.
pub fn thesis_invkin(model: &ThesisModel, tcp: &Vec3, config: Config) -> ([f64; 3], [bool; 3]) {
    let m = model.terms();
    let l = model.lengths();
    let (q, fail) = m.pose_q(&m.pose(tcp, config), &l, m.reach_sq(l[2]), true);
    (q, [fail & 1 != 0, fail & 2 != 0, fail & 4 != 0])
}

impl ThesisModel {
    /// Inverse kinematics: cart positions `[q1, q2, q3]` for a TCP position and configuration
    /// (Eq. 3.6-3.8 as the appendix `invkin` computes them), metres.
    pub fn ik(&self, tcp: &Vec3, config: Config) -> Result<Vec3, KinError> {
        check_finite_point(tcp, "TCP position")?;
        let m = self.terms();
        let l = self.lengths();
        let p = m.pose(tcp, config);
        let (q, fail) = m.pose_q(&p, &l, m.reach_sq(l[2]), false);
        if fail != 0 {
            return Err(self.ik_failure(tcp, &p, fail));
        }
        Ok(Vec3::from(q))
    }

    /// Why [`ModelTerms::pose_q`] failed at `tcp`: the platform angle, or the first arm in
    /// `fail` that cannot reach.
    #[cold]
    fn ik_failure(&self, tcp: &Vec3, p: &PoseTerms, fail: u8) -> KinError {
        let (cb, sb) = match self.platform(tcp) {
            Ok((_, c)) => rotation(self.angles(), c),
            Err(e) => return e,
        };
        let m = self.terms();
        let i = fail.trailing_zeros() as usize;
        let l = self.lengths()[i];
        let (_, z) = pin_xz(cb, sb, m.pin_xz[i], p.tcp[0], p.tcp[2]);
        let (dz, _) = arm(l * l, p.dy_sq[i], m.cart_z[i], z);
        unreachable(i, tcp, p.dy_sq[i], dz, l)
    }

    /// `LauxXZ` and `c = (Z - Db.z)/(LauxXZ + L5)` at the TCP, or why they are not real.
    pub(super) fn platform(&self, tcp: &Vec3) -> Result<(f64, f64), KinError> {
        let m = self.terms();
        let (aux_dy, aux_dz) = m.aux(tcp.y, tcp.z);
        let reach_sq = m.reach_sq(self.lengths()[2]);
        let a = laux_sq(reach_sq, aux_dy * aux_dy);
        if a.is_nan() || a < 0.0 {
            return Err(KinError::AuxiliaryLink {
                tcp: Point::from(tcp),
                dy_m: aux_dy.abs(),
                reach_m: reach_sq.max(0.0).sqrt(),
            });
        }
        let laux = a.sqrt();
        let c = cos_beta(aux_dz, laux, m.l5);
        if angle_not_real(c) {
            return Err(KinError::PlatformAngle {
                tcp: Point::from(tcp),
                cos_beta: c,
            });
        }
        Ok((laux, c))
    }

    /// `cos`, `sin` of the angle fed to `RotY` at the TCP, with `LauxXZ` and `c`.
    pub(super) fn rotation_at(&self, tcp: &Vec3) -> Result<(f64, f64, f64, f64), KinError> {
        let (laux, c) = self.platform(tcp)?;
        let (cb, sb) = rotation(self.angles(), c);
        Ok((cb, sb, laux, c))
    }

    /// The angle beta fed to `RotY` at the TCP position (radians in the radian reading; in the
    /// thesis reading the degree value, used as radians).
    pub fn beta(&self, tcp: &Vec3) -> Result<f64, KinError> {
        let c = self.platform(tcp)?.1;
        Ok(match self.angles() {
            AngleReading::Radians => c.acos(),
            AngleReading::ThesisDegrees => beta_thesis_degrees(c),
        })
    }

    /// The three platform pins at the TCP position (appendix `pinpoint`), metres.
    pub fn platform_pins(&self, tcp: &Vec3) -> Result<[Vec3; 3], KinError> {
        let (cb, sb, _, _) = self.rotation_at(tcp)?;
        let m = self.terms();
        Ok(std::array::from_fn(|k| {
            let (x, z) = pin_xz(cb, sb, m.pin_xz[k], tcp.x, tcp.z);
            Vec3::new(x, m.pin_y[k] + tcp.y, z)
        }))
    }

    /// The per-arm terms the Jacobians need at the TCP: pin x, `dy = b_y - P_y`, `dz`, `r`.
    pub(super) fn arm_terms(&self, cb: f64, sb: f64, tcp: &Vec3, i: usize) -> [f64; 4] {
        let m = self.terms();
        let l = self.lengths()[i];
        let (x, z) = pin_xz(cb, sb, m.pin_xz[i], tcp.x, tcp.z);
        let dy = arm_dy(m.cart_y[i], m.pin_y[i], tcp.y);
        let (dz, r) = arm(l * l, dy * dy, m.cart_z[i], z);
        [x, dy, dz, r]
    }

    /// The platform pin offset `(x, z)` of arm `i` at beta = 0.
    pub(super) fn pin_offset_xz(&self, i: usize) -> [f64; 2] {
        self.terms().pin_xz[i]
    }
}

#[cfg(test)]
mod tests {
    use super::{mask, negative_or_nan, outside_unit_or_nan, select_bits};

    #[test]
    fn the_masks_are_the_tests_of_the_one_pose_form() {
        // One comparison each in the blocked form, a NaN test and an order test in pose_q.
        let values = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 + f64::EPSILON,
            -1.0 - f64::EPSILON,
            f64::MIN_POSITIVE / 4.0,
            -f64::MIN_POSITIVE / 4.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for v in values {
            assert_eq!(negative_or_nan(v), mask(v.is_nan() || v < 0.0), "{v}");
            assert_eq!(
                outside_unit_or_nan(v),
                mask(super::angle_not_real(v)),
                "{v}"
            );
        }
        assert_eq!(mask(true), u64::MAX);
        assert_eq!(mask(false), 0);
    }

    #[test]
    fn the_mask_select_is_the_branch_bit_for_bit() {
        let values = [
            0.0,
            -0.0,
            1.5,
            -2.25e-300,
            f64::MIN_POSITIVE / 4.0,
            f64::INFINITY,
            f64::NAN,
            super::SENTINEL_M,
        ];
        for a in values {
            for b in values {
                for fail in [false, true] {
                    let want = if fail { a } else { b };
                    assert_eq!(select_bits(mask(fail), a, b).to_bits(), want.to_bits());
                }
            }
        }
    }
}
