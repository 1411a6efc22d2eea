//! 6-link IK and FK: equal to the closed form on nominal geometry, round trips on many seeded
//! perturbed geometries, residuals checked against the link equations written out here, and
//! the error cases.

use nalgebra::Rotation3;
use tau_kin::links::{ClusterModel, LinkGeometry, LinkModel, Pose};
use tau_kin::{Config, KinError, Vec3};

use crate::common::Rng;

/// Every length perturbed by up to 2 mm and every joint coordinate by up to 1 mm.
fn perturbed(rng: &mut Rng) -> LinkGeometry {
    let mut g = LinkGeometry::nominal();
    for l in g.links.iter_mut() {
        l.length += rng.uniform(-2e-3, 2e-3);
        l.base += rng.vec(1e-3);
        l.platform += rng.vec(1e-3);
    }
    g
}

/// The six link equations written out independently of the crate:
/// `|o_a + q_a u_a + b_j - t - R p_j| - L_j`.
fn link_equations(g: &LinkGeometry, pose: &Pose, q: &Vec3) -> [f64; 6] {
    std::array::from_fn(|j| {
        let l = &g.links[j];
        let tr = &g.tracks[l.arm - 1];
        let u = tr.direction / tr.direction.norm();
        let base = tr.origin + q[l.arm - 1] * u + l.base;
        let platform = pose.t + pose.r * l.platform;
        (base - platform).norm() - l.length
    })
}

fn max_abs(r: &[f64; 6]) -> f64 {
    r.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The angle between two orientations, radians, accurate near zero.
fn angle(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    Pose::new(Vec3::zeros(), a.inverse() * b)
        .rotation_vector()
        .norm()
}

const C111: Config = Config::THESIS_DEFAULT;

#[test]
fn nominal_ik_is_the_closed_form_with_r_identity() {
    let m = LinkModel::nominal();
    let g = m.geometry().clone();
    let mut rng = Rng(1);
    for case in 0..500 {
        let t = rng.tcp();
        let config = Config::all()[case % 8];
        let (q, pose) = match m.ik(&t, config) {
            Ok(x) => x,
            Err(KinError::Unreachable { .. }) if config != C111 => continue,
            Err(e) => panic!("{t} {config}: {e}"),
        };
        assert_eq!(pose.t, t);
        assert!(pose.tilt() < 1e-12, "tilt {}", pose.tilt());
        // Tracks along x from the origin: q = t_x + p_x - b_x ± sqrt(L^2 - dy^2 - dz^2), the
        // same value for every link of a cluster.
        for (j, l) in g.links.iter().enumerate() {
            let a = l.arm - 1;
            let w = t + l.platform - l.base;
            let closed = w.x + config.sign(a) * (l.length.powi(2) - w.y * w.y - w.z * w.z).sqrt();
            assert!(
                (q[a] - closed).abs() < 1e-12,
                "link {}: {} vs {closed}",
                j + 1,
                q[a]
            );
        }
        assert!(max_abs(&link_equations(&g, &pose, &q)) < 1e-12);
    }
}

#[test]
fn cluster_model_equals_six_link_model_on_nominal_geometry() {
    let m = LinkModel::nominal();
    let c = ClusterModel::from_geometry(m.geometry()).unwrap();
    let mut rng = Rng(2);
    for _ in 0..300 {
        let t = rng.tcp();
        let qc = c.ik(&t, C111).unwrap();
        let (q, _) = m.ik(&t, C111).unwrap();
        assert!((qc - q).amax() < 1e-12, "{qc} {q}");
        let tc = c.fk(&qc, C111, None).unwrap();
        let p = m.fk(&qc, C111, None).unwrap();
        assert!((tc - t).amax() < 1e-11, "{tc} vs {t}");
        assert!((p.t - tc).amax() < 1e-12, "{} vs {tc}", p.t);
        assert!(p.tilt() < 1e-12);
    }
}

#[test]
fn cluster_closed_forms_satisfy_the_sphere_equations() {
    let mut rng = Rng(3);
    let g = perturbed(&mut rng);
    let c = ClusterModel::from_geometry(&g).unwrap();
    let centre = |a: usize, q: &Vec3| Vec3::new(q[a], 0.0, 0.0) + c.offsets()[a];
    for _ in 0..300 {
        let t = rng.tcp();
        let q = c.ik(&t, C111).unwrap();
        for a in 0..3 {
            let d = centre(a, &q) - t;
            assert!((d.norm() - c.lengths()[a]).abs() < 1e-12);
            assert!(d.x < 0.0, "bit 1: cart behind the platform joint");
        }
        let roots = c.fk_roots(&q).unwrap();
        for r in &roots {
            for a in 0..3 {
                assert!(((centre(a, &q) - r).norm() - c.lengths()[a]).abs() < 1e-12);
            }
        }
        assert!(roots.iter().any(|r| (r - t).norm() < 1e-10));
        let all = c.fk_all(&q, C111, Some(&t)).unwrap();
        assert!(all[0].1 < 1e-10);
    }
}

#[test]
fn perturbed_fk_of_ik_returns_the_tcp() {
    let mut rng = Rng(4);
    let mut tilt_max: f64 = 0.0;
    let mut cases = 0;
    for _ in 0..250 {
        let g = perturbed(&mut rng);
        let m = LinkModel::new(g.clone()).unwrap();
        for _ in 0..4 {
            let t = rng.tcp();
            let (q, pose) = m.ik(&t, C111).unwrap();
            assert!(max_abs(&link_equations(&g, &pose, &q)) < 1e-12);
            assert_eq!(m.config_of(&pose, &q), Some(C111));
            tilt_max = tilt_max.max(pose.tilt());
            let near = t + rng.vec(0.01 / 3f64.sqrt());
            let f = m.fk(&q, C111, Some(&near)).unwrap();
            assert!((f.t - t).norm() < 1e-10, "{} vs {t}", f.t);
            assert!(angle(&f.r, &pose.r) < 1e-10);
            assert!(max_abs(&link_equations(&g, &f, &q)) < 1e-12);
            cases += 1;
        }
    }
    assert_eq!(cases, 1000);
    // Unequal links inside a cluster do tilt the platform (mm over 0.1-0.2 m arms).
    assert!(tilt_max > 1e-3, "largest tilt {tilt_max}");
}

#[test]
fn perturbed_ik_of_fk_returns_the_cart_positions() {
    let nominal = LinkModel::nominal();
    let mut rng = Rng(5);
    for _ in 0..250 {
        let g = perturbed(&mut rng);
        let m = LinkModel::new(g.clone()).unwrap();
        for _ in 0..4 {
            let t = rng.tcp();
            let q = nominal.ik(&t, C111).unwrap().0 + rng.vec(5e-3);
            let f = m.fk(&q, C111, Some(&t)).unwrap();
            assert!(max_abs(&link_equations(&g, &f, &q)) < 1e-12);
            let (q2, p2) = m.ik(&f.t, C111).unwrap();
            assert!((q2 - q).amax() < 1e-10, "{q2} vs {q}");
            assert!(angle(&p2.r, &f.r) < 1e-10);
            assert!(max_abs(&link_equations(&g, &p2, &q2)) < 1e-12);
        }
    }
}

#[test]
fn general_tracks_and_every_configuration_round_trip() {
    // Non-unit, slightly skew directions and shifted origins exercise the normalisation.
    let mut rng = Rng(6);
    let mut reached = [0usize; 8];
    let mut ill = 0;
    for _ in 0..100 {
        let mut g = perturbed(&mut rng);
        for tr in g.tracks.iter_mut() {
            let scale = rng.uniform(0.5, 2.0);
            tr.origin = rng.vec(5e-3);
            tr.direction = scale * (Vec3::x() + rng.vec(2e-3));
        }
        let m = LinkModel::new(g.clone()).unwrap();
        for (k, config) in Config::all().into_iter().enumerate() {
            let t = rng.tcp();
            let Ok((q, pose)) = m.ik(&t, config) else {
                continue;
            };
            reached[k] += 1;
            // Near a singularity (condition > 100, a pose path planning rejects) roots of the
            // 6-link equations crowd together and FK may rightly return another one; so they do
            // where the orientation is weakly held (millimetre errors tilting the platform by
            // more than 0.1 rad, seen in the unusual assembly modes), and the guess, taken at
            // R = I, lies in another root's basin.
            if m.condition(&t, config).unwrap() > 100.0 || pose.tilt() > 0.1 {
                ill += 1;
                continue;
            }
            assert!(max_abs(&link_equations(&g, &pose, &q)) < 1e-12);
            assert_eq!(m.config_of(&pose, &q), Some(config));
            let all = m.fk_all(&q, config, Some(&t)).unwrap();
            assert!(
                (all[0].0.t - t).norm() < 1e-10,
                "{config}: {} vs {t}",
                all[0].0.t
            );
            assert!(all.windows(2).all(|w| w[0].1 <= w[1].1));
            for (p, d) in &all {
                assert!((d - (p.t - t).norm()).abs() < 1e-15);
                assert!(max_abs(&link_equations(&g, p, &q)) < 1e-12);
            }
        }
    }
    assert!(reached.iter().all(|&n| n > 50), "{reached:?}");
    assert!(ill < 120, "{ill} ill-conditioned poses of 800");
}

#[test]
fn fk_roots_are_the_two_mirror_solutions() {
    let m = LinkModel::nominal();
    let t = Vec3::new(1.4, 0.15, 1.2);
    let (q, _) = m.ik(&t, C111).unwrap();
    let roots = m.fk_roots(&q).unwrap();
    assert_eq!(roots.len(), 2);
    let c = m.cluster().fk_roots(&q).unwrap();
    for (k, (p, config)) in roots.iter().enumerate() {
        assert!((p.t - c[k]).norm() < 1e-12);
        assert_eq!(*config, m.config_of(p, &q));
    }
    // The other root is the mirror image: for tracks along x, all carts equal would put it
    // at the same y, z; here it must at least be a different assembly.
    assert!((roots[0].0.t - roots[1].0.t).norm() > 0.1);
    assert_ne!(roots[0].1, roots[1].1);
    // Asking for the other root's configuration returns it.
    let other = roots.iter().find(|(_, c)| *c != Some(C111)).unwrap();
    if let Some(c) = other.1 {
        let p = m.fk(&q, c, None).unwrap();
        assert!((p.t - other.0.t).norm() < 1e-12);
    }
    // A configuration neither root is in is an error that lists the roots.
    let wrong = Config::all()
        .into_iter()
        .find(|c| roots.iter().all(|(_, rc)| *rc != Some(*c)))
        .unwrap();
    match m.fk(&q, wrong, None) {
        Err(KinError::WrongConfiguration { detail, .. }) => {
            assert!(detail.contains("roots found"), "{detail}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn line_path_of_the_thesis_is_reachable_where_the_closed_form_is() {
    let m = LinkModel::nominal();
    let mut reachable = 0;
    for i in 0..=100 {
        let f = i as f64 / 100.0;
        let t = Vec3::new(0.84 + f * 1.26, 0.54 * f, 0.865 + f * 0.585);
        let closed = m.cluster().ik(&t, C111);
        match (m.ik(&t, C111), closed) {
            (Ok((q, _)), Ok(qc)) => {
                reachable += 1;
                assert!((q - qc).amax() < 1e-12);
            }
            (
                Err(KinError::Unreachable {
                    arm,
                    needed_m,
                    length_m,
                    ..
                }),
                Err(_),
            ) => {
                // Independent value: distance of the platform joint from the track line.
                let l = &m.geometry().links[m.geometry().links_of_arm(arm)[0]];
                let w = t + l.platform - l.base;
                assert!(((w.y * w.y + w.z * w.z).sqrt() - needed_m).abs() < 1e-12);
                assert_eq!(length_m, l.length);
                assert!(needed_m > length_m);
            }
            (a, b) => panic!("{t}: {a:?} vs {b:?}"),
        }
    }
    assert!(reachable > 90, "{reachable}");
}

#[test]
fn box_workspace_is_reachable_in_config_111() {
    let m = LinkModel::nominal();
    let mut rng = Rng(7);
    for _ in 0..1000 {
        let t = rng.tcp();
        assert!(m.ik(&t, C111).is_ok(), "{t}");
    }
}

#[test]
fn errors_are_typed() {
    let m = LinkModel::nominal();
    match m.ik(&Vec3::new(1.0, 0.2, 3.0), C111) {
        Err(KinError::Unreachable {
            arm,
            needed_m,
            length_m,
            ..
        }) => {
            assert_eq!(arm, 1);
            assert!(needed_m > length_m);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        m.ik(&Vec3::new(f64::NAN, 0.0, 1.0), C111),
        Err(KinError::NotFinite { .. })
    ));
    assert!(matches!(
        m.fk(&Vec3::new(0.0, f64::INFINITY, 1.0), C111, None),
        Err(KinError::NotFinite { .. })
    ));
    // Carts 3 m apart: the link spheres cannot meet.
    match m.fk(&Vec3::new(-1.5, 0.0, 1.5), C111, None) {
        Err(KinError::NoAssembly { gap_m, .. }) => assert!(gap_m > 0.0),
        other => panic!("{other:?}"),
    }
}

#[test]
fn rotation_vector_and_increment_side() {
    let theta = Vec3::new(0.01, -0.02, 0.03);
    let p = Pose::from_rotation_vector(Vec3::zeros(), theta);
    assert!((p.rotation_vector() - theta).norm() < 1e-15);
    // R <- exp([delta]x) R: the increment is applied in the world frame, on the left.
    let delta = Vec3::new(0.0, 0.0, 0.1);
    let q = p.perturbed(&Vec3::zeros(), &delta);
    let expected = Rotation3::new(delta) * Rotation3::new(theta);
    assert!((q.r.matrix() - expected.matrix()).norm() < 1e-15);
}
