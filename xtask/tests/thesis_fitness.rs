//! The thesis fitness (appendix `fitness_function`) against an independent computation through
//! `ThesisModel::ik`, its sentinel semantics on the circle path, and its least-squares form.

use tau_kin::thesis::{SENTINEL_M, thesis_invkin};
use tau_kin::{AngleReading, Config, KinError, ThesisModel, Vec3};
use tau_opt::{LeastSquares, Objective, Stream, numerical_jacobian};
use xtask::thesis::{
    NOMINAL_LENGTHS, PathKind, Pose, SIMULATIONS, Sentinel, ThesisFitness, ThesisLeastSquares,
};

const READINGS: [AngleReading; 2] = [AngleReading::Radians, AngleReading::ThesisDegrees];

/// Uniforms from tau-opt's counter stream `splitmix64(s + 1), splitmix64(s + 2), ...` (a
/// fixed, documented stream), three per point of a box.
struct Uniform(Stream);
impl Uniform {
    fn new(s: u64) -> Uniform {
        Uniform(Stream::counter(s + 1))
    }
    fn in_box(&mut self, lo: [f64; 3], hi: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|j| self.0.uniform_in(lo[j], hi[j]))
    }
}

/// The widest bounds of Tables 6.1-6.3 (Simulations 7-9).
const WIDE_LO: [f64; 3] = [1.16, 1.00, 1.16];
const WIDE_HI: [f64; 3] = [1.34, 1.18, 1.34];

/// The fitness written out from its definition: `sum_j sqrt(mean_i (z_ij - zhat_ij)^2)` with
/// both `z` and `zhat` from `ThesisModel::ik`; `None` where a trial cannot reach a pose.
fn direct_fitness(angles: AngleReading, poses: &[Vec3], x: [f64; 3]) -> Option<f64> {
    let nominal = ThesisModel::thesis(angles);
    let trial = nominal.with_lengths(x);
    let mut sum = [0.0; 3];
    for p in poses {
        let z = nominal.ik(p, Config::THESIS_DEFAULT).ok()?;
        let zhat = trial.ik(p, Config::THESIS_DEFAULT).ok()?;
        for j in 0..3 {
            sum[j] += (z[j] - zhat[j]).powi(2);
        }
    }
    Some(
        sum.iter()
            .map(|s| (s / poses.len() as f64).sqrt())
            .sum::<f64>(),
    )
}

#[test]
fn invkin_with_sentinel_equals_thesis_model_ik_bit_for_bit() {
    // Random lengths inside the widest bounds and random TCPs around the paths, both readings:
    // where ik succeeds the values are identical; where it fails, the arm it names (or all
    // three, for a platform angle) carries the sentinel.
    let mut u = Uniform::new(11);
    let (mut reached, mut unreachable, mut angle) = (0, 0, 0);
    for angles in READINGS {
        let nominal = ThesisModel::thesis(angles);
        for _ in 0..4000 {
            let l = u.in_box(WIDE_LO, WIDE_HI);
            let t = u.in_box([0.7, 0.0, 0.3], [2.1, 0.54, 1.45]);
            let tcp = Vec3::new(t[0], t[1], t[2]);
            let model = nominal.with_lengths(l);
            let (q, not_real) = thesis_invkin(&model, &tcp, Config::THESIS_DEFAULT);
            match model.ik(&tcp, Config::THESIS_DEFAULT) {
                Ok(expected) => {
                    reached += 1;
                    assert_eq!(not_real, [false; 3]);
                    for k in 0..3 {
                        assert_eq!(q[k].to_bits(), expected[k].to_bits(), "{l:?} {t:?}");
                    }
                }
                Err(KinError::Unreachable { arm, .. }) => {
                    unreachable += 1;
                    // ik stops at the first arm that cannot reach; the arms before it are real.
                    assert!(not_real[arm - 1], "{l:?} {t:?}");
                    assert_eq!(q[arm - 1], SENTINEL_M);
                    assert!(not_real[..arm - 1].iter().all(|b| !b));
                }
                Err(KinError::PlatformAngle { .. }) => {
                    angle += 1;
                    assert_eq!(not_real, [true; 3]);
                    assert_eq!(q, [SENTINEL_M; 3]);
                }
                Err(other) => panic!("unexpected {other}"),
            }
        }
    }
    // The sample covers every case.
    assert!(
        reached > 1000 && unreachable > 100 && angle > 100,
        "{reached} {unreachable} {angle}"
    );
}

#[test]
fn fitness_equals_the_direct_formula_at_random_points() {
    let mut u = Uniform::new(5);
    let mut compared = 0;
    for angles in READINGS {
        for kind in [PathKind::Line, PathKind::Circle] {
            let poses = kind.poses();
            let f =
                ThesisFitness::simulated(&ThesisModel::thesis(angles), &poses, Sentinel::Exclude)
                    .unwrap();
            // Honest mode keeps only the poses the nominal machine reaches.
            let kept: Vec<Vec3> = f.kept().iter().map(|&i| poses[i].tcp).collect();
            for _ in 0..500 {
                let x = u.in_box(WIDE_LO, WIDE_HI);
                match direct_fitness(angles, &kept, x) {
                    Some(expected) => {
                        compared += 1;
                        let v = f.value(&x);
                        assert!(
                            (v - expected).abs() <= 1e-14 * expected.max(1e-300),
                            "{angles} {kind} {x:?}: {v} vs {expected}"
                        );
                        assert_eq!(Objective::value(&f, &x), v);
                        assert_eq!(f.thesis_fitness(&x), -v);
                    }
                    // Unreachable trial: the sentinel in zhat, at least 9e9 / sqrt(8).
                    None => assert!(f.value(&x) > 3e9, "{x:?}"),
                }
            }
        }
    }
    assert!(compared > 300, "{compared}");
}

#[test]
fn fitness_is_exactly_zero_at_the_nominal_lengths() {
    for angles in READINGS {
        for kind in [PathKind::Line, PathKind::Circle] {
            for sentinel in [Sentinel::Thesis9e9, Sentinel::Exclude] {
                let f =
                    ThesisFitness::simulated(&ThesisModel::thesis(angles), &kind.poses(), sentinel)
                        .unwrap();
                assert_eq!(f.value(&NOMINAL_LENGTHS), 0.0, "{angles} {kind} {sentinel}");
            }
        }
    }
}

/// The length arm 2 needs at the circle's 4th point (1.2, 0, 0.3) for a trial L3_1 (the
/// platform angle depends on L3_1).
fn arm2_needs(angles: AngleReading, l31: f64) -> f64 {
    let m = ThesisModel::thesis(angles).with_lengths([1.25, 0.5, l31]);
    match m.ik(&Vec3::new(1.2, 0.0, 0.3), Config::THESIS_DEFAULT) {
        Err(KinError::Unreachable {
            arm: 2, needed_m, ..
        }) => needed_m,
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_sentinel_hides_arm_2_at_the_circles_fourth_point() {
    let circle = PathKind::Circle.poses();
    for angles in READINGS {
        let f =
            ThesisFitness::simulated(&ThesisModel::thesis(angles), &circle, Sentinel::Thesis9e9)
                .unwrap();
        assert_eq!(f.hidden_cells(), &[(3, 1)]);
        assert_eq!(f.measured()[3][1], SENTINEL_M);
        assert!(arm2_needs(angles, 1.25) > 1.09);
        let need = arm2_needs(angles, 1.249);

        // A trial L2_1 that cannot reach either: the cell drops out, and the fitness is the
        // direct formula with actuator 2 summed over the 3 reachable points, still divided by 4.
        let x = [1.251, need - 0.01, 1.249];
        let nominal = ThesisModel::thesis(angles);
        let trial = nominal.with_lengths(x);
        let mut s = [0.0; 3];
        for (i, p) in circle.iter().enumerate() {
            for k in 0..3 {
                if (i, k) == (3, 1) {
                    continue;
                }
                let z = nominal.ik(&p.tcp, p.config);
                let zhat = trial.ik(&p.tcp, p.config);
                let (z, zhat) = if i == 3 {
                    // ik stops at arm 2 here; arm 3 through a model with a reaching arm 2.
                    let reach = |m: &ThesisModel| {
                        let mut l = m.lengths();
                        l[1] = 2.0;
                        m.with_lengths(l).ik(&p.tcp, p.config).unwrap()[k]
                    };
                    (reach(&nominal), reach(&trial))
                } else {
                    (z.unwrap()[k], zhat.unwrap()[k])
                };
                s[k] += (z - zhat).powi(2);
            }
        }
        let expected: f64 = s.iter().map(|v| (v / 4.0).sqrt()).sum();
        let v = f.value(&x);
        assert!(v.is_finite() && v < 1.0, "{v}");
        assert!((v - expected).abs() <= 1e-14, "{v} vs {expected}");

        // A trial L2_1 that reaches: zhat is finite against z = 9e9, E_2 ~ 9e9 / sqrt(4).
        let reach = [1.251, need + 0.01, 1.249];
        let v = f.value(&reach);
        assert!((v / (SENTINEL_M / 2.0) - 1.0).abs() < 1e-6, "{v}");

        // The honest mode leaves the point out and sees no cliff.
        let honest =
            ThesisFitness::simulated(&ThesisModel::thesis(angles), &circle, Sentinel::Exclude)
                .unwrap();
        assert_eq!(honest.kept(), &[0, 1, 2]);
        assert_eq!(honest.excluded().len(), 1);
        assert!(matches!(
            honest.excluded()[0].reason,
            KinError::Unreachable { arm: 2, .. }
        ));
        assert!(honest.value(&reach) < 1.0);
    }
}

#[test]
fn on_the_line_both_modes_are_the_same_fitness() {
    // Nothing is unreachable with the nominal lengths, so nothing is hidden or excluded, and
    // a trial that cannot reach gets the sentinel penalty in both modes.
    let mut u = Uniform::new(9);
    for angles in READINGS {
        let line = PathKind::Line.poses();
        let model = ThesisModel::thesis(angles);
        let a = ThesisFitness::simulated(&model, &line, Sentinel::Thesis9e9).unwrap();
        let b = ThesisFitness::simulated(&model, &line, Sentinel::Exclude).unwrap();
        assert!(a.hidden_cells().is_empty() && b.excluded().is_empty());
        assert_eq!(a.measured(), b.measured());
        let mut penalised = 0;
        for _ in 0..400 {
            let x = u.in_box(SIMULATIONS[0].lower, SIMULATIONS[0].upper);
            let (va, vb) = (a.value(&x), b.value(&x));
            assert_eq!(va, vb);
            if va > 3e9 {
                penalised += 1;
            }
        }
        assert!(penalised > 0, "{angles}");
    }
}

#[test]
fn least_squares_residuals_and_jacobian() {
    let mut u = Uniform::new(3);
    for angles in READINGS {
        for (kind, m) in [(PathKind::Line, 24), (PathKind::Circle, 9)] {
            let ls =
                ThesisLeastSquares::simulated(&ThesisModel::thesis(angles), &kind.poses()).unwrap();
            assert_eq!(ls.residual_count(), m);
            let mut r = vec![1.0; m];
            ls.residuals(&NOMINAL_LENGTHS, &mut r).unwrap();
            assert!(r.iter().all(|&v| v == 0.0));
            let mut checked = 0;
            while checked < 20 {
                let x = u.in_box([1.23, 1.07, 1.23], [1.27, 1.11, 1.27]);
                if ls.residuals(&x, &mut r).is_err() {
                    continue;
                }
                checked += 1;
                // sum r^2 = n sum_j E_j^2.
                let e = ls.fitness().rmse(&x);
                let n = ls.fitness().len() as f64;
                let ss: f64 = r.iter().map(|v| v * v).sum();
                let expected = n * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
                assert!((ss - expected).abs() <= 1e-13 * expected, "{ss} {expected}");
                // Analytic Jacobian against central differences (a small step: near the first
                // line point cos(beta) is close to 1 and the thesis reading multiplies
                // d(beta)/dL3_1 by 180/pi, so the curvature is large).
                let mut jac = vec![0.0; m * 3];
                ls.jacobian(&x, &mut jac).unwrap().unwrap();
                let fd = numerical_jacobian(&ls, &x, None, 1e-8).unwrap();
                let scale = jac.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for (a, b) in jac.iter().zip(&fd) {
                    assert!(
                        (a - b).abs() <= 1e-5 * scale.max(1.0),
                        "{angles} {kind}: {a} vs {b}"
                    );
                }
            }
        }
    }
}

#[test]
fn blocked_evaluation_equals_the_scalar_one_bit_for_bit_at_every_path_length() {
    // 1 to 20 poses: one partial block, one full block, a full block and a partial one, and
    // more; means over a power of two (1, 2, 4, 8, 16, a multiplication) and over other counts
    // (a division). The poses mix the line's and the circle's.
    let mixed: Vec<Pose> = PathKind::Line
        .poses()
        .into_iter()
        .chain(PathKind::Circle.poses())
        .chain(PathKind::Line.poses())
        .collect();
    let mut u = Uniform::new(23);
    for angles in READINGS {
        let model = ThesisModel::thesis(angles);
        for n in 1..=mixed.len() {
            for sentinel in [Sentinel::Thesis9e9, Sentinel::Exclude] {
                let Ok(f) = ThesisFitness::simulated(&model, &mixed[..n], sentinel) else {
                    panic!("{angles}: {n} poses refused");
                };
                for _ in 0..200 {
                    let x = u.in_box([1.0, 0.9, 1.0], [1.5, 1.3, 1.5]);
                    let (a, b) = (f.rmse(&x), f.rmse_scalar(&x));
                    assert_eq!(
                        a.map(f64::to_bits),
                        b.map(f64::to_bits),
                        "{angles} {n} {x:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn blocked_evaluation_equals_the_scalar_one_bit_for_bit() {
    // rmse() evaluates LANES poses at a time without branches (through AVX2 where the CPU has
    // it); rmse_scalar() pose by pose through the IK with early returns. Inside and outside the
    // reachable region, both modes.
    let mut u = Uniform::new(21);
    for angles in READINGS {
        for kind in [PathKind::Line, PathKind::Circle] {
            for sentinel in [Sentinel::Thesis9e9, Sentinel::Exclude] {
                let f =
                    ThesisFitness::simulated(&ThesisModel::thesis(angles), &kind.poses(), sentinel)
                        .unwrap();
                for _ in 0..2000 {
                    let x = u.in_box([1.0, 0.9, 1.0], [1.5, 1.3, 1.5]);
                    let (a, b) = (f.rmse(&x), f.rmse_scalar(&x));
                    for k in 0..3 {
                        assert_eq!(a[k].to_bits(), b[k].to_bits(), "{angles} {kind} {x:?}");
                    }
                }
            }
        }
    }
}
