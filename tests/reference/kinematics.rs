//! Inverse and forward kinematics of the 6-link machine, formulated apart from tau-kin.
//!
//! Metres and radians. Notation of [`geometry`](super::geometry): cart `c_a = o_a + q u_a`,
//! link j of arm a closes when `|c_a + b_j - t - R p_j| = L_j`; configuration bit 0 of arm a
//! means `u_a . d_j > 0` with `d_j = c_a + b_j - t - R p_j`, bit 1 means `< 0`.
//!
//! **One link, closed form.** For a known platform pose `(t, R)`, link j meets its track where
//! the sphere of radius `L_j` about the platform joint cuts the line of the base joint:
//!
//! ```text
//! e_j   = o_a + b_j - t - R p_j,      e_perp = e_j - (u_a . e_j) u_a
//! q_j   = -(u_a . e_j) + s_a sqrt(L_j^2 - |e_perp|^2),   s_a = +1 (bit 0), -1 (bit 1)
//! ```
//!
//! so that `u_a . d_j = s_a sqrt(...)` carries the configuration by construction.
//!
//! **Inverse kinematics** of a platform point `P` with offset `p` (platform frame): the
//! orientation is the unknown, a rotation vector `w` with `R = exp([w]x)` (Rodrigues). For a
//! trial `w`, `t = P - R p` and every link's `q_j` follows in closed form; the links of one
//! arm must agree on their cart, which is three equations (`q_3 - q_2` for arm 2,
//! `q_5 - q_4`, `q_6 - q_4` for arm 3, in the file's link order):
//!
//! ```text
//! F(w) = [q_j(w) - q_first(arm j)(w)]  for every link j that is not its arm's first,  F(w) = 0
//! ```
//!
//! solved by Newton's method from `w = 0` with a central-difference Jacobian (step 1e-6 rad),
//! steps capped at 0.5 rad and halved until `|F|` decreases; converged when `max |F_i| < 1e-14` m or no step
//! lowers it, accepted below 1e-11 m. The cart of an arm is the mean of its links' `q_j`.
//!
//! **Forward kinematics** of true cart positions `q`: the six link equations
//!
//! ```text
//! r_j(t, w) = |c_a(q_a) + b_j - t - R0 exp([w]x) p_j| - L_j = 0
//! ```
//!
//! in the position `t` and a body-frame rotation vector `w` relative to the guess's
//! orientation `R0` (fixed for the whole solve), by damped Newton from the guess with a
//! central-difference Jacobian (step 1e-6), steps capped at 0.1 and halved until `|r|`
//! decreases, accepted below 1e-12 m. The solution is kept only if its configuration bits are
//! the requested ones; otherwise (or when Newton fails) the solver follows the carts in steps
//! of at most 1 cm from the inverse kinematics of the guess's position to `q`
//! (continuation), each step started from the previous solution.
//!
//! tau-kin solves the inverse kinematics as Newton on all six equations in `(q, rotation)` and
//! both solvers with analytic Jacobians, left rotation increments and cluster-model starts;
//! nothing here is taken from it.

use super::geometry::Machine;
use super::{M3, V3};
use nalgebra::{SMatrix, SVector};

/// Configuration bits of arms 1, 2, 3 (0: cart ahead of the platform joint, 1: behind).
pub type Bits = [u8; 3];

/// A platform pose: the TCP position `t` and the orientation `r` (platform to machine).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// TCP position, metres.
    pub t: V3,
    /// Orientation.
    pub r: M3,
}

impl Pose {
    /// The pose with orientation `I` at `t`.
    pub fn at(t: V3) -> Pose {
        Pose {
            t,
            r: M3::identity(),
        }
    }

    /// The machine coordinates of a platform point with offset `offset`: `t + R offset`.
    pub fn point(&self, offset: &V3) -> V3 {
        self.t + self.r * offset
    }
}

/// An inverse-kinematics solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution {
    /// True cart positions (not encoder readings), metres.
    pub q: [f64; 3],
    /// The platform pose.
    pub pose: Pose,
}

/// The rotation `exp([w]x)` of a rotation vector `w` (axis times angle, radians), by
/// Rodrigues' formula `I + (sin a / a) K + ((1 - cos a) / a^2) K^2`, `K = [w]x`, `a = |w|`.
pub fn rotation_from_vector(w: &V3) -> M3 {
    let a = w.norm();
    // (1 - cos a)/a^2 written as 2 sin^2(a/2)/a^2 has no cancellation; below 1e-8 both
    // coefficients equal their limits to double precision.
    let (s, c) = if a < 1e-8 {
        (1.0, 0.5)
    } else {
        let h = (0.5 * a).sin();
        (a.sin() / a, 2.0 * h * h / (a * a))
    };
    let k = w.cross_matrix();
    M3::identity() + s * k + c * (k * k)
}

fn root_sign(bit: u8) -> f64 {
    if bit == 0 { 1.0 } else { -1.0 }
}

/// The cart position at which link `j` closes for the platform pose `(t, r)` in the
/// configuration `bit` of its arm; `None` when its sphere misses the track's line.
pub fn link_cart(m: &Machine, j: usize, t: &V3, r: &M3, bit: u8) -> Option<f64> {
    let link = &m.links[j];
    let track = &m.tracks[link.arm];
    let e = track.origin + link.base - t - r * link.platform;
    let along = track.direction.dot(&e);
    let perp = e - along * track.direction;
    let disc = link.length * link.length - perp.norm_squared();
    (disc >= 0.0).then(|| -along + root_sign(bit) * disc.sqrt())
}

fn link_carts(m: &Machine, t: &V3, r: &M3, bits: Bits) -> Option<[f64; 6]> {
    let mut q = [0.0; 6];
    for j in 0..6 {
        q[j] = link_cart(m, j, t, r, bits[m.links[j].arm])?;
    }
    Some(q)
}

/// Arm agreement: each link's cart minus the cart of its arm's first link, for the three
/// links that are not first.
fn agreement(m: &Machine, q: &[f64; 6]) -> V3 {
    let mut first: [Option<f64>; 3] = [None; 3];
    let mut f = V3::zeros();
    let mut k = 0;
    for j in 0..6 {
        let a = m.links[j].arm;
        match first[a] {
            None => first[a] = Some(q[j]),
            Some(q0) => {
                f[k] = q[j] - q0;
                k += 1;
            }
        }
    }
    f
}

fn arm_means(m: &Machine, q: &[f64; 6]) -> [f64; 3] {
    let mut sum = [0.0; 3];
    let mut n = [0.0; 3];
    for j in 0..6 {
        sum[m.links[j].arm] += q[j];
        n[m.links[j].arm] += 1.0;
    }
    std::array::from_fn(|a| sum[a] / n[a])
}

fn inf_norm<const N: usize>(v: &SVector<f64, N>) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting; `None` when a pivot
/// vanishes.
fn solve<const N: usize>(
    mut a: SMatrix<f64, N, N>,
    mut b: SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    for k in 0..N {
        let p = (k..N).max_by(|&i, &j| a[(i, k)].abs().total_cmp(&a[(j, k)].abs()))?;
        if a[(p, k)] == 0.0 || !a[(p, k)].is_finite() {
            return None;
        }
        a.swap_rows(k, p);
        b.swap_rows(k, p);
        for i in k + 1..N {
            let f = a[(i, k)] / a[(k, k)];
            for c in k..N {
                a[(i, c)] -= f * a[(k, c)];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = SVector::<f64, N>::zeros();
    for k in (0..N).rev() {
        let tail: f64 = (k + 1..N).map(|c| a[(k, c)] * x[c]).sum();
        x[k] = (b[k] - tail) / a[(k, k)];
    }
    Some(x)
}

/// Damped Newton on `f(x) = 0` with a central-difference Jacobian of step `h`: steps capped
/// at `max_step` (Euclidean) and halved until the largest residual decreases. Returns the
/// point and its largest residual; stops below `tol` or when no step helps.
fn newton<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> Option<SVector<f64, N>>,
    mut x: SVector<f64, N>,
    h: f64,
    max_step: f64,
    tol: f64,
) -> Option<(SVector<f64, N>, f64)> {
    let mut fx = f(&x)?;
    let mut size = inf_norm(&fx);
    for _ in 0..100 {
        if size < tol {
            break;
        }
        let mut jac = SMatrix::<f64, N, N>::zeros();
        for k in 0..N {
            let mut xp = x;
            let mut xm = x;
            xp[k] += h;
            xm[k] -= h;
            let col = (f(&xp)? - f(&xm)?) / (2.0 * h);
            jac.set_column(k, &col);
        }
        let mut step = -solve(jac, fx)?;
        let len = step.norm();
        if len > max_step {
            step *= max_step / len;
        }
        let mut accepted = false;
        for _ in 0..40 {
            let trial = x + step;
            if let Some(ft) = f(&trial) {
                let s = inf_norm(&ft);
                if s < size {
                    (x, fx, size) = (trial, ft, s);
                    accepted = true;
                    break;
                }
            }
            step *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    Some((x, size))
}

/// Inverse kinematics: the true cart positions and the platform pose that put the platform
/// point with offset `offset` (platform frame) at `point` (machine frame) in configuration
/// `bits`.
pub fn ik(m: &Machine, point: &V3, offset: &V3, bits: Bits) -> Result<IkSolution, String> {
    let pose_of = |w: &V3| {
        let r = rotation_from_vector(w);
        Pose {
            t: point - r * offset,
            r,
        }
    };
    let f = |w: &V3| {
        let p = pose_of(w);
        link_carts(m, &p.t, &p.r, bits).map(|q| agreement(m, &q))
    };
    let unreachable = || {
        format!(
            "({:.4}, {:.4}, {:.4}) with offset ({:.4}, {:.4}, {:.4}) is out of reach in \
             configuration {bits:?}",
            point.x, point.y, point.z, offset.x, offset.y, offset.z
        )
    };
    let (w, size) = newton(f, V3::zeros(), 1e-6, 0.5, 1e-14).ok_or_else(unreachable)?;
    if size > 1e-11 {
        return Err(format!(
            "{}: the arms' carts disagree by {size:.3e} m",
            unreachable()
        ));
    }
    let pose = pose_of(&w);
    let q = link_carts(m, &pose.t, &pose.r, bits).ok_or_else(unreachable)?;
    Ok(IkSolution {
        q: arm_means(m, &q),
        pose,
    })
}

/// The configuration bits of a pose at true cart positions `q`, `None` when the links of one
/// arm disagree (or one is perpendicular to its track).
pub fn bits_of(m: &Machine, pose: &Pose, q: [f64; 3]) -> Option<Bits> {
    let mut bits: [Option<u8>; 3] = [None; 3];
    for link in &m.links {
        let a = link.arm;
        let d = m.cart(a, q[a]) + link.base - pose.point(&link.platform);
        let along = m.tracks[a].direction.dot(&d);
        let bit = if along > 0.0 {
            0
        } else if along < 0.0 {
            1
        } else {
            return None;
        };
        match bits[a] {
            None => bits[a] = Some(bit),
            Some(b) if b != bit => return None,
            Some(_) => {}
        }
    }
    Some([bits[0]?, bits[1]?, bits[2]?])
}

/// The largest link-length residual `| |d_j| - L_j |` of a pose at true cart positions `q`.
pub fn closure(m: &Machine, pose: &Pose, q: [f64; 3]) -> f64 {
    m.links
        .iter()
        .map(|l| {
            let d = m.cart(l.arm, q[l.arm]) + l.base - pose.point(&l.platform);
            (d.norm() - l.length).abs()
        })
        .fold(0.0, f64::max)
}

/// Newton on the six link equations from `start` (see the module documentation).
fn fk_newton(m: &Machine, q: [f64; 3], start: &Pose) -> Option<Pose> {
    let carts: [V3; 3] = std::array::from_fn(|a| m.cart(a, q[a]));
    let pose_of = |x: &SVector<f64, 6>| Pose {
        t: V3::new(x[0], x[1], x[2]),
        r: start.r * rotation_from_vector(&V3::new(x[3], x[4], x[5])),
    };
    let f = |x: &SVector<f64, 6>| {
        let p = pose_of(x);
        Some(SVector::<f64, 6>::from_fn(|j, _| {
            let l = &m.links[j];
            (carts[l.arm] + l.base - p.point(&l.platform)).norm() - l.length
        }))
    };
    let x0 = SVector::<f64, 6>::new(start.t.x, start.t.y, start.t.z, 0.0, 0.0, 0.0);
    let (x, size) = newton(f, x0, 1e-6, 0.1, 1e-14)?;
    (size < 1e-12).then(|| pose_of(&x))
}

/// Forward kinematics: the platform pose at true cart positions `q` in configuration `bits`,
/// found from `guess` (directly, else by continuation from the inverse kinematics of the
/// guess's position).
pub fn fk(m: &Machine, q: [f64; 3], bits: Bits, guess: &Pose) -> Result<Pose, String> {
    if let Some(p) = fk_newton(m, q, guess)
        && bits_of(m, &p, q) == Some(bits)
    {
        return Ok(p);
    }
    let fail = |why: &str| {
        format!(
            "no pose at carts ({:.6}, {:.6}, {:.6}) in configuration {bits:?} from the guess \
             ({:.3}, {:.3}, {:.3}): {why}",
            q[0], q[1], q[2], guess.t.x, guess.t.y, guess.t.z
        )
    };
    let start = ik(m, &guess.t, &V3::zeros(), bits).map_err(|e| fail(&e))?;
    let span = (0..3)
        .map(|a| (q[a] - start.q[a]).abs())
        .fold(0.0, f64::max);
    let steps = (span / 0.01).ceil().max(1.0) as usize;
    let mut pose = start.pose;
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        let qk = std::array::from_fn(|a| start.q[a] + s * (q[a] - start.q[a]));
        pose = fk_newton(m, qk, &pose)
            .ok_or_else(|| fail(&format!("continuation lost at step {k} of {steps}")))?;
    }
    match bits_of(m, &pose, q) {
        Some(b) if b == bits => Ok(pose),
        other => Err(fail(&format!(
            "continuation ends in configuration {other:?}"
        ))),
    }
}

/// Forward kinematics of encoder readings: [`fk`] of `reading - encoder_offset`.
pub fn fk_readings(
    m: &Machine,
    readings: [f64; 3],
    bits: Bits,
    guess: &Pose,
) -> Result<Pose, String> {
    fk(m, m.carts(readings), bits, guess)
}

/// `dq/dt`: the derivative of the true cart positions with respect to the position of the
/// platform point with offset `offset`, the orientation following (central differences of
/// [`ik`], step 1e-6 m).
pub fn dq_dpoint(m: &Machine, point: &V3, offset: &V3, bits: Bits) -> Result<M3, String> {
    let h = 1e-6;
    let mut j = M3::zeros();
    for k in 0..3 {
        let mut e = V3::zeros();
        e[k] = h;
        let qp = ik(m, &(point + e), offset, bits)?.q;
        let qm = ik(m, &(point - e), offset, bits)?.q;
        for a in 0..3 {
            j[(a, k)] = (qp[a] - qm[a]) / (2.0 * h);
        }
    }
    Ok(j)
}

/// The 2-norm condition number of a 3 x 3 matrix (largest over smallest singular value).
pub fn condition(j: &M3) -> f64 {
    let s = j.singular_values();
    s.max() / s.min()
}

#[cfg(test)]
mod tests {
    use super::super::draw;
    use super::super::session::{Perturbation, perturbed_machine};
    use super::*;

    const BOX_MIN: [f64; 3] = [0.9, -0.1, 0.9];
    const BOX_MAX: [f64; 3] = [1.9, 0.4, 1.4];

    fn random_point<R: rand::Rng>(rng: &mut R) -> V3 {
        V3::from_fn(|k, _| draw::between(rng, BOX_MIN[k], BOX_MAX[k]))
    }

    #[test]
    fn rodrigues_is_a_rotation_about_its_axis() {
        let w = V3::new(0.3, -0.2, 0.9);
        let r = rotation_from_vector(&w);
        assert!((r.transpose() * r - M3::identity()).abs().max() < 1e-15);
        assert!((r.determinant() - 1.0).abs() < 1e-15);
        assert!((r * w - w).norm() < 1e-15);
        // Rz(pi/2) by hand.
        let rz = rotation_from_vector(&V3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        assert!((rz * V3::x() - V3::y()).norm() < 1e-15);
        assert_eq!(rotation_from_vector(&V3::zeros()), M3::identity());
    }

    /// The nominal machine at (1.4, 0.2, 1.1), configuration 1,1,1, by hand: every cluster is
    /// parallel and equal, so R = I and each cart is `x - sqrt(L^2 - dy^2 - dz^2)` with
    /// `(x, dy, dz) = P + p_j - b_j` of any of the arm's links (the docs' example row).
    #[test]
    fn nominal_pose_by_hand() {
        let m = Machine::nominal();
        let s = ik(&m, &V3::new(1.4, 0.2, 1.1), &V3::zeros(), [1, 1, 1]).unwrap();
        assert!((s.pose.r - M3::identity()).abs().max() < 1e-14);
        let q1 = 1.2181 - (1.25f64 * 1.25 - 0.522 * 0.522 - 0.22 * 0.22).sqrt();
        let q2 = 1.4 - (1.09f64 * 1.09 - 0.075 * 0.075 - 0.282 * 0.282).sqrt();
        let q3 = 1.5126 - (1.25f64 * 1.25 - 0.075 * 0.075 - 0.847 * 0.847).sqrt();
        for (got, want) in s.q.iter().zip([q1, q2, q3]) {
            assert!((got - want).abs() < 1e-13, "{got} {want}");
        }
        // The printed example of docs/formats.md (noisy, to 1e-4).
        for (got, doc) in s.q.iter().zip([0.1038224, 0.3497861, 0.5963712]) {
            assert!((got - doc).abs() < 1e-4);
        }
        // Configuration 0 on arm 1: the other root, x + sqrt(...).
        let s0 = ik(&m, &V3::new(1.4, 0.2, 1.1), &V3::zeros(), [0, 1, 1]).unwrap();
        let q1_plus = 1.2181 + (1.25f64 * 1.25 - 0.522 * 0.522 - 0.22 * 0.22).sqrt();
        assert!((s0.q[0] - q1_plus).abs() < 1e-13);
    }

    #[test]
    fn nominal_machine_keeps_the_platform_level_everywhere() {
        let m = Machine::nominal();
        let mut rng = draw::stream(5, 0);
        for _ in 0..50 {
            let offset = V3::new(0.05, -0.03, -0.15);
            let p = random_point(&mut rng) + offset;
            let s = ik(&m, &p, &offset, [1, 1, 1]).unwrap();
            assert!((s.pose.r - M3::identity()).abs().max() < 1e-13);
            assert!((s.pose.t + offset - p).norm() < 1e-14);
        }
    }

    /// The nominal machine moved as a whole by a rigid motion `(Q, s)` (track origins and
    /// directions and base joints moved; platform joints are in the platform frame): the same
    /// carts reach `Q P + s` with `R = Q` exactly.
    #[test]
    fn a_machine_in_a_rotated_world_reaches_with_the_world_rotation() {
        let nominal = Machine::nominal();
        let q_world = rotation_from_vector(&V3::new(0.2, -0.5, 1.3));
        let s_world = V3::new(4.0, -2.0, 0.5);
        let mut moved = nominal.clone();
        for t in &mut moved.tracks {
            t.origin = q_world * t.origin + s_world;
            t.direction = q_world * t.direction;
        }
        for l in &mut moved.links {
            l.base = q_world * l.base;
        }
        let p = V3::new(1.3, 0.1, 1.2);
        let a = ik(&nominal, &p, &V3::zeros(), [1, 1, 1]).unwrap();
        let b = ik(&moved, &(q_world * p + s_world), &V3::zeros(), [1, 1, 1]).unwrap();
        assert!((b.pose.r - q_world).abs().max() < 1e-12);
        for k in 0..3 {
            assert!((a.q[k] - b.q[k]).abs() < 1e-12);
        }
    }

    /// FK after IK gives the pose back to 1e-10 m on perturbed machines, from a guess a few
    /// centimetres and degrees off (direct Newton) and from the middle of the box
    /// (continuation), for the TCP and for offset points.
    #[test]
    fn fk_after_ik_round_trip_on_perturbed_machines() {
        let mut rng = draw::stream(21, 0);
        let mut worst = 0.0f64;
        let mut tilt = 0.0f64;
        for machine_seed in 0..8 {
            let m = perturbed_machine(&Machine::nominal(), &Perturbation::default(), machine_seed);
            for _ in 0..25 {
                // The TCP near the box (the platform tilts a little), the point off it.
                let offset = V3::from_fn(|_, _| draw::symmetric(&mut rng, 0.15));
                let p = random_point(&mut rng) + offset;
                let s = ik(&m, &p, &offset, [1, 1, 1]).unwrap();
                assert_eq!(bits_of(&m, &s.pose, s.q), Some([1, 1, 1]));
                assert!(closure(&m, &s.pose, s.q) < 1e-12);
                tilt = tilt.max((s.pose.r - M3::identity()).abs().max());
                let near = Pose {
                    t: s.pose.t + V3::new(0.03, -0.02, 0.04),
                    r: rotation_from_vector(&V3::new(0.02, 0.03, -0.01)),
                };
                let centre = Pose::at(V3::new(1.4, 0.15, 1.15));
                for guess in [near, centre] {
                    let f = fk(&m, s.q, [1, 1, 1], &guess).unwrap();
                    let e = (f.point(&offset) - p).norm();
                    worst = worst.max(e).max((f.r - s.pose.r).abs().max());
                }
            }
        }
        eprintln!(
            "FK after IK: worst error {worst:.1e} m over 200 poses, largest tilt {tilt:.3} rad"
        );
        assert!(worst < 1e-10, "worst round-trip error {worst:e}");
        // The perturbed machines do tilt the platform: the test is not of R = I alone.
        assert!(tilt > 1e-3, "largest tilt {tilt}");
    }

    #[test]
    fn fk_finds_the_requested_configuration_or_refuses() {
        let m = Machine::nominal();
        let p = V3::new(1.4, 0.2, 1.1);
        let s = ik(&m, &p, &V3::zeros(), [0, 1, 1]).unwrap();
        // Started at a pose of configuration 1,1,1, Newton alone would find nothing of 0,1,1.
        let f = fk(&m, s.q, [0, 1, 1], &Pose::at(V3::new(1.3, 0.1, 1.0))).unwrap();
        assert!((f.t - p).norm() < 1e-10);
        assert!(ik(&m, &V3::new(1.4, 0.2, 4.0), &V3::zeros(), [1, 1, 1]).is_err());
        // Carts 3 m apart: no pose closes all six links.
        let e = fk(&m, [3.0, 0.0, 0.0], [1, 1, 1], &Pose::at(p)).unwrap_err();
        assert!(e.contains("no pose at carts"), "{e}");
    }

    /// The finite-difference `dq/dt` against the linearised closure equations: with
    /// `v_j = R (p_j - p)` and `d_j` the link vectors, a motion `dP` of the point moves the carts
    /// and the orientation (`dR = [dth]x R`) so that every `d_j . dd_j = 0`:
    /// `(d_j . u_a) dq_a - (v_j x d_j) . dth = d_j . dP`, six equations in `(dq, dth)`.
    #[test]
    fn finite_difference_jacobian_matches_the_linearised_closure() {
        let mut rng = draw::stream(33, 0);
        let m = perturbed_machine(&Machine::nominal(), &Perturbation::default(), 3);
        for _ in 0..20 {
            let offset = V3::new(0.0, 0.0, -0.15);
            let p = random_point(&mut rng) + offset;
            let s = ik(&m, &p, &offset, [1, 1, 1]).unwrap();
            let fd = dq_dpoint(&m, &p, &offset, [1, 1, 1]).unwrap();
            let mut a = SMatrix::<f64, 6, 6>::zeros();
            let mut b = SMatrix::<f64, 6, 3>::zeros();
            for (j, l) in m.links.iter().enumerate() {
                let d = m.cart(l.arm, s.q[l.arm]) + l.base - s.pose.point(&l.platform);
                let v = s.pose.r * (l.platform - offset);
                a[(j, l.arm)] = d.dot(&m.tracks[l.arm].direction);
                let c = v.cross(&d);
                for k in 0..3 {
                    a[(j, 3 + k)] = -c[k];
                    b[(j, k)] = d[k];
                }
            }
            let x = a.lu().solve(&b).unwrap();
            let analytic = x.fixed_view::<3, 3>(0, 0);
            let err = (fd - analytic).abs().max();
            assert!(err < 1e-7 * analytic.abs().max(), "{err:e}");
            // And a central difference of `ik` with a hundred times the step.
            let h = 1e-4;
            for k in 0..3 {
                let mut e = V3::zeros();
                e[k] = h;
                let qp = ik(&m, &(p + e), &offset, [1, 1, 1]).unwrap().q;
                let qm = ik(&m, &(p - e), &offset, [1, 1, 1]).unwrap().q;
                for a in 0..3 {
                    let wide = (qp[a] - qm[a]) / (2.0 * h);
                    assert!((fd[(a, k)] - wide).abs() < 1e-6, "{a} {k}");
                }
            }
            assert!(condition(&fd) >= 1.0);
        }
    }
}
