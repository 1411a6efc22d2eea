//! The analytic Jacobians of the 6-link model against central finite differences, the
//! kinematic Jacobian against the closed form and against finite differences of the IK, and the
//! conditioning and validity check.

use tau_kin::links::{LinkGeometry, LinkModel, N_PARAMS, Pose};
use tau_kin::{Config, KinError, Vec3};

use crate::common::Rng;

/// Lengths perturbed by up to 2 mm, joints by up to 1 mm; tracks shifted, slightly skewed and
/// of non-unit direction, with encoder offsets, so that every parameter column is exercised.
fn perturbed(rng: &mut Rng) -> LinkGeometry {
    let mut g = LinkGeometry::nominal();
    for l in g.links.iter_mut() {
        l.length += rng.uniform(-2e-3, 2e-3);
        l.base += rng.vec(1e-3);
        l.platform += rng.vec(1e-3);
    }
    for tr in g.tracks.iter_mut() {
        tr.origin = rng.vec(2e-3);
        tr.direction = rng.uniform(0.5, 2.0) * (Vec3::x() + rng.vec(1e-3));
        tr.encoder_offset = rng.uniform(-0.01, 0.01);
    }
    g
}

const C111: Config = Config::THESIS_DEFAULT;

/// Central-difference step: truncation ~h^2 |r'''| ~ 1e-10, rounding ~1e-16 / h ~ 1e-11.
const H: f64 = 1e-5;

/// `|analytic - fd| <= 1e-6 |analytic| + 1e-9`: 1e-6 relative, with an absolute floor (in the
/// units of the entry, m/m or m/rad) for entries that are zero.
fn close(analytic: f64, fd: f64) -> bool {
    (analytic - fd).abs() <= 1e-6 * analytic.abs() + 1e-9
}

fn diff(a: &[f64; 6], b: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|j| (a[j] - b[j]) / (2.0 * H))
}

/// A few reachable poses of perturbed geometries, with their IK solution.
fn cases(seed: u64, n: usize) -> Vec<(LinkModel, Vec3, Pose)> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let m = LinkModel::new(perturbed(&mut rng)).unwrap();
            let t = rng.tcp();
            let (q, pose) = m.ik(&t, C111).unwrap();
            (m, q, pose)
        })
        .collect()
}

#[test]
fn pose_and_q_jacobians_match_finite_differences() {
    for (m, q, pose) in cases(11, 40) {
        let jac = m.jacobians(&pose, &q);
        assert_eq!(jac.residuals, m.residuals(&pose, &q));
        for k in 0..6 {
            let mut e = [Vec3::zeros(), Vec3::zeros()];
            e[k / 3][k % 3] = H;
            let plus = m.residuals(&pose.perturbed(&e[0], &e[1]), &q);
            let minus = m.residuals(&pose.perturbed(&-e[0], &-e[1]), &q);
            let fd = diff(&plus, &minus);
            for j in 0..6 {
                assert!(
                    close(jac.pose[(j, k)], fd[j]),
                    "pose ({j},{k}): {} vs {}",
                    jac.pose[(j, k)],
                    fd[j]
                );
            }
        }
        for a in 0..3 {
            let mut dq = Vec3::zeros();
            dq[a] = H;
            let fd = diff(
                &m.residuals(&pose, &(q + dq)),
                &m.residuals(&pose, &(q - dq)),
            );
            for j in 0..6 {
                assert!(close(jac.q[(j, a)], fd[j]), "q ({j},{a})");
            }
        }
    }
}

#[test]
fn parameter_jacobian_matches_finite_differences() {
    let names = LinkGeometry::param_names();
    for (m, q, pose) in cases(12, 12) {
        let jac = m.jacobians(&pose, &q);
        let p = m.geometry().params();
        for i in 0..N_PARAMS {
            let at = |s: f64| {
                let mut pp = p.clone();
                pp[i] += s;
                LinkModel::new(m.geometry().with_params(&pp).unwrap())
                    .unwrap()
                    .residuals(&pose, &q)
            };
            let fd = diff(&at(H), &at(-H));
            for j in 0..6 {
                assert!(
                    close(jac.params[(j, i)], fd[j]),
                    "{} row {j}: {} vs {}",
                    names[i],
                    jac.params[(j, i)],
                    fd[j]
                );
            }
            if names[i].ends_with("encoder_offset") {
                assert!(jac.params.column(i).iter().all(|&x| x == 0.0));
            }
        }
    }
}

#[test]
fn kinematic_jacobian_matches_finite_differences_of_the_ik() {
    // The IK is solved to ~1e-15 m; a larger step keeps its noise well below the tolerance.
    let h = 1e-4;
    for (m, q, pose) in cases(13, 25) {
        let jm = m.motion_jacobian(&pose, &q).unwrap();
        assert_eq!(
            m.kinematic_jacobian(&pose, &q).unwrap(),
            jm.fixed_rows::<3>(0)
        );
        for k in 0..3 {
            let mut dt = Vec3::zeros();
            dt[k] = h;
            let (qp, pp) = m.ik(&(pose.t + dt), C111).unwrap();
            let (qm, pm) = m.ik(&(pose.t - dt), C111).unwrap();
            let dq = (qp - qm) / (2.0 * h);
            // R(t + h) R(t - h)^T = exp(2 h [dδ/dt]x) + O(h^3) for R <- exp([δ]x) R.
            let dd = Pose::new(Vec3::zeros(), pp.r * pm.r.inverse()).rotation_vector() / (2.0 * h);
            for a in 0..3 {
                assert!(
                    (jm[(a, k)] - dq[a]).abs() <= 1e-6 * jm[(a, k)].abs() + 1e-8,
                    "dq{a}/dt{k}: {} vs {}",
                    jm[(a, k)],
                    dq[a]
                );
                assert!(
                    (jm[(3 + a, k)] - dd[a]).abs() <= 1e-6 * jm[(3 + a, k)].abs() + 1e-8,
                    "ddelta{a}/dt{k}: {} vs {}",
                    jm[(3 + a, k)],
                    dd[a]
                );
            }
        }
    }
}

#[test]
fn nominal_kinematic_jacobian_is_the_closed_form() {
    // Nominal, tracks along x: q_a = w_x + s sqrt(L^2 - w_y^2 - w_z^2), w = t + p - b, so
    // dq_a/dt = (1, -s w_y / root, -s w_z / root); the rotation does not move (R = I).
    let m = LinkModel::nominal();
    let mut rng = Rng(14);
    for _ in 0..100 {
        let t = rng.tcp();
        let (q, pose) = m.ik(&t, C111).unwrap();
        let jm = m.motion_jacobian(&pose, &q).unwrap();
        for a in 0..3 {
            let l = &m.geometry().links[m.geometry().links_of_arm(a + 1)[0]];
            let w = t + l.platform - l.base;
            let root = (l.length.powi(2) - w.y * w.y - w.z * w.z).sqrt();
            let s = C111.sign(a);
            let expected = [1.0, -s * w.y / root, -s * w.z / root];
            for k in 0..3 {
                assert!((jm[(a, k)] - expected[k]).abs() < 1e-12 * (1.0 + expected[k].abs()));
                assert!(jm[(3 + a, k)].abs() < 1e-12);
            }
        }
    }
}

#[test]
fn condition_is_that_of_dq_dt_by_finite_differences() {
    let h = 1e-4;
    for (m, _, pose) in cases(16, 20) {
        // dq/dt by central differences of the IK, then its singular values.
        let mut j = tau_kin::Mat3::zeros();
        for k in 0..3 {
            let mut dt = Vec3::zeros();
            dt[k] = h;
            let qp = m.ik(&(pose.t + dt), C111).unwrap().0;
            let qm = m.ik(&(pose.t - dt), C111).unwrap().0;
            j.set_column(k, &((qp - qm) / (2.0 * h)));
        }
        let sv = j.svd(false, false).singular_values;
        let expected = sv.max() / sv.min();
        let c = m.condition(&pose.t, C111).unwrap();
        assert!((c - expected).abs() < 1e-6 * expected, "{c} vs {expected}");
        assert!(c >= 1.0);
    }
}

/// A TCP whose arm-3 platform joints lie `margin` (metres) inside the reach of their links
/// (above the box, towards the end of the thesis line, where arm 3 runs out first).
fn near_reach_limit(m: &LinkModel, margin: f64) -> Vec3 {
    let l = &m.geometry().links[3];
    // w = t + p - b; with w_y fixed, choose w_z so that sqrt(w_y^2 + w_z^2) = L - margin.
    let wy = 0.175;
    let wz = ((l.length - margin).powi(2) - wy * wy).sqrt();
    Vec3::new(1.4, wy, wz) - l.platform + l.base
}

#[test]
fn condition_grows_towards_the_reach_limit_and_check_pose_rejects_it() {
    let m = LinkModel::nominal();
    let mut previous = 0.0;
    for margin in [1e-1, 1e-2, 1e-3, 1e-4, 1e-5] {
        let t = near_reach_limit(&m, margin);
        let c = m.condition(&t, C111).unwrap();
        assert!(c > previous, "margin {margin}: {c} <= {previous}");
        previous = c;
    }
    assert!(previous > 1e2, "{previous}");
    let t = near_reach_limit(&m, 1e-5);
    match m.check_pose(&t, C111, 50.0) {
        Err(KinError::IllConditioned {
            condition, limit, ..
        }) => {
            assert_eq!(limit, 50.0);
            assert!((condition - m.condition(&t, C111).unwrap()).abs() < 1e-9 * condition);
        }
        other => panic!("{other:?}"),
    }
    // Beyond the limit it is unreachable, with the distance it would need.
    match m.check_pose(&near_reach_limit(&m, -1e-3), C111, f64::INFINITY) {
        Err(KinError::Unreachable {
            arm,
            needed_m,
            length_m,
            ..
        }) => {
            assert_eq!(arm, 3);
            assert!((needed_m - (length_m + 1e-3)).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn check_pose_applies_ranges_and_the_condition_limit() {
    let mut g = LinkGeometry::nominal();
    let m0 = LinkModel::new(g.clone()).unwrap();
    let t = Vec3::new(1.5, 0.2, 1.2);
    let (q, pose) = m0.ik(&t, C111).unwrap();
    let c = m0.condition(&t, C111).unwrap();
    assert_eq!(m0.check_pose(&t, C111, c * 1.001).unwrap(), (q, pose));
    assert!(matches!(
        m0.check_pose(&t, C111, c * 0.999),
        Err(KinError::IllConditioned { .. })
    ));
    assert!(matches!(
        m0.check_pose(&t, C111, f64::NAN),
        Err(KinError::NotFinite { .. })
    ));

    g.tracks[1].range = Some([q[1] - 0.1, q[1] + 0.1]);
    let m = LinkModel::new(g.clone()).unwrap();
    assert!(m.check_pose(&t, C111, f64::INFINITY).is_ok());
    g.tracks[1].range = Some([q[1] + 1e-6, q[1] + 0.5]);
    let m = LinkModel::new(g).unwrap();
    match m.check_pose(&t, C111, f64::INFINITY) {
        Err(KinError::OutOfRange {
            arm, q_m, min_m, ..
        }) => {
            assert_eq!(arm, 2);
            assert_eq!(q_m, q[1]);
            assert_eq!(min_m, q[1] + 1e-6);
        }
        other => panic!("{other:?}"),
    }
}
