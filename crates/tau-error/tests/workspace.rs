//! Paths: the general line, circle and grid against their closed forms, the thesis's paths
//! against tau-kin's point lists, and seeded random valid poses.

use tau_error::PathError;
use tau_error::workspace::{circle, grid, keep_valid, line, random, thesis_circle, thesis_line};
use tau_error::{DEFAULT_MAX_CONDITION, Region};
use tau_kin::thesis::{thesis_circle_points, thesis_line_points};
use tau_kin::{AngleReading, Config, Machine, ThesisModel, Vec3};

const C111: Config = Config::THESIS_DEFAULT;

#[test]
fn line_is_evenly_spaced_with_both_ends() {
    let a = Vec3::new(1.0, 0.0, 1.0);
    let b = Vec3::new(1.6, 0.3, 1.3);
    let p = line(a, b, 7, C111).unwrap();
    assert_eq!(p.len(), 7);
    assert_eq!(p[0].tcp, a);
    assert!((p[6].tcp - b).amax() < 1e-15);
    for w in p.windows(2) {
        // |b - a| / 6 = sqrt(0.36 + 0.09 + 0.09) / 6.
        assert!(((w[1].tcp - w[0].tcp).norm() - 0.54f64.sqrt() / 6.0).abs() < 1e-15);
    }
    assert!(matches!(
        line(a, b, 1, C111),
        Err(PathError::InvalidCount { least: 2, .. })
    ));
}

#[test]
fn circle_points_lie_on_the_circle_in_the_plane() {
    let c = Vec3::new(1.4, 0.15, 1.1);
    let normal = Vec3::new(0.0, 1.0, 1.0);
    let p = circle(c, 0.2, normal, 12, C111).unwrap();
    let u = normal.normalize();
    for (i, s) in p.iter().enumerate() {
        let d = s.tcp - c;
        assert!((d.norm() - 0.2).abs() < 1e-15, "{i}");
        assert!(d.dot(&u).abs() < 1e-15, "{i}");
    }
    // Evenly spaced: chord 2 r sin(pi / 12).
    let chord = 2.0 * 0.2 * (std::f64::consts::PI / 12.0).sin();
    for i in 0..12 {
        let d = (p[(i + 1) % 12].tcp - p[i].tcp).norm();
        assert!((d - chord).abs() < 1e-14);
    }
    // e1 is x (least aligned with the normal, first on ties), so the first point is c + r x.
    assert!((p[0].tcp - (c + Vec3::new(0.2, 0.0, 0.0))).amax() < 1e-15);
    assert!(circle(c, -1.0, normal, 12, C111).is_err());
    assert!(circle(c, 0.1, Vec3::zeros(), 12, C111).is_err());
}

#[test]
fn grid_covers_the_box_x_fastest() {
    let r = Region::new([1.0, 0.0, 1.0], [1.5, 0.2, 1.2]).unwrap();
    let g = grid(&r, [3, 2, 1], C111).unwrap();
    assert_eq!(g.len(), 6);
    let want = [
        (1.0, 0.0),
        (1.25, 0.0),
        (1.5, 0.0),
        (1.0, 0.2),
        (1.25, 0.2),
        (1.5, 0.2),
    ];
    for (p, (x, y)) in g.iter().zip(want) {
        assert!((p.tcp - Vec3::new(x, y, 1.1)).amax() < 1e-15, "{:?}", p.tcp);
    }
    assert!(Region::new([1.0, 0.0, 1.0], [0.5, 1.0, 2.0]).is_err());
    assert!(Region::new([f64::NAN, 0.0, 1.0], [0.5, 1.0, 2.0]).is_err());
}

#[test]
fn thesis_paths_are_the_listings_points_with_the_thesis_configurations() {
    let m = ThesisModel::thesis(AngleReading::ThesisDegrees);
    let p = thesis_line(&m, 10).unwrap();
    let pts = thesis_line_points(10);
    for (s, t) in p.iter().zip(&pts) {
        assert_eq!(s.tcp, *t);
        assert_eq!(s.config, m.thesis_configuration(t).unwrap().0);
    }
    let c = thesis_circle();
    assert_eq!(
        c.iter().map(|s| s.tcp).collect::<Vec<_>>(),
        thesis_circle_points()
    );
    assert!(c.iter().all(|s| s.config == C111));
}

#[test]
fn random_poses_are_valid_in_the_box_and_seeded() {
    let kin = Machine::links_nominal();
    let r = Region::links_default();
    let a = random(&kin, &r, 50, C111, DEFAULT_MAX_CONDITION, 9).unwrap();
    let b = random(&kin, &r, 50, C111, DEFAULT_MAX_CONDITION, 9).unwrap();
    let c = random(&kin, &r, 50, C111, DEFAULT_MAX_CONDITION, 10).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    for p in &a {
        for k in 0..3 {
            assert!(r.min[k] <= p.tcp[k] && p.tcp[k] <= r.max[k]);
        }
        assert!(kin.check_pose(&p.tcp, C111, DEFAULT_MAX_CONDITION).is_ok());
    }
    let (kept, rejected) = keep_valid(&kin, &a, DEFAULT_MAX_CONDITION);
    assert_eq!((kept.len(), rejected.len()), (50, 0));
    // Out of reach: z = 3 m is above every link's reach.
    let far = Region::new([1.0, 0.0, 3.0], [1.1, 0.1, 3.1]).unwrap();
    assert!(matches!(
        random(&kin, &far, 5, C111, DEFAULT_MAX_CONDITION, 1),
        Err(PathError::TooFewValid { found: 0, .. })
    ));
}

#[test]
fn the_default_box_is_well_conditioned() {
    let kin = Machine::links_nominal();
    let r = Region::links_default();
    let p = random(&kin, &r, 500, C111, f64::INFINITY, 3).unwrap();
    let mut c: Vec<f64> = p
        .iter()
        .map(|s| {
            let (_, j) = kin.kinematic_jacobian(&s.tcp, C111).unwrap();
            let sv = j.singular_values();
            sv.max() / sv.min()
        })
        .collect();
    c.sort_by(f64::total_cmp);
    eprintln!(
        "condition numbers of dq/dt in the default box: min {:.2}, median {:.2}, 99 % {:.2}, max {:.2}",
        c[0], c[250], c[495], c[499]
    );
    assert!(c[499] < DEFAULT_MAX_CONDITION);
}

#[test]
fn counts_beyond_the_path_limit_and_spans_beyond_f64_are_refused_before_allocating() {
    let region = Region::links_default();
    // 10^18 nodes, each axis below the limit: refused on the product, nothing allocated.
    let n = 1_000_000usize;
    match grid(&region, [n, n, n], C111) {
        Err(PathError::TooMany { value, limit, .. }) => {
            assert_eq!(value, 1_000_000_000_000_000_000);
            assert_eq!(limit, tau_error::workspace::MAX_PATH_POSES);
        }
        other => panic!("{other:?}"),
    }
    let a = Vec3::new(1.0, 0.0, 1.0);
    let b = Vec3::new(1.6, 0.3, 1.3);
    assert!(matches!(
        line(a, b, usize::MAX, C111),
        Err(PathError::TooMany { .. })
    ));
    // Ends near +-1e308: b - a is infinite, so the points would be inf and NaN.
    let e = line(
        Vec3::new(1e308, 0.0, 1.0),
        Vec3::new(-1e308, 0.3, 1.3),
        3,
        C111,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("end minus start must be finite"),
        "{e}"
    );
}
