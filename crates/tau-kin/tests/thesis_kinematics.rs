//! Round trips and Jacobians of the thesis model, and its IK's two layouts against each other.

use tau_kin::thesis::{LANES, PoseBlock, PoseTerms, SENTINEL_M, thesis_invkin};
use tau_kin::{AngleReading, Config, Mat3, ThesisModel, Vec3};

/// A grid over the thesis workspace (x 0.6..2.2, y -0.2..0.5, z 0.5..1.5), metres.
fn grid() -> Vec<Vec3> {
    let mut pts = Vec::new();
    for i in 0..9 {
        for j in 0..5 {
            for k in 0..6 {
                pts.push(Vec3::new(
                    0.6 + 0.2 * i as f64,
                    -0.2 + 0.175 * j as f64,
                    0.5 + 0.2 * k as f64,
                ));
            }
        }
    }
    pts
}

/// splitmix64, for seeded offsets without a dependency.
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn ik_of_fk_is_q_over_a_grid_in_all_configurations_and_both_readings() {
    let mut cases = 0;
    for angles in [AngleReading::Radians, AngleReading::ThesisDegrees] {
        let m = ThesisModel::thesis(angles);
        for config in Config::all() {
            for t in grid() {
                let Ok(q) = m.ik(&t, config) else { continue };
                let sols = m.fk_all(&q, config, Some(&t));
                assert!(
                    !sols.is_empty(),
                    "no FK solution for q = {q:?} ({angles}, {config})"
                );
                for s in &sols {
                    let back = m.ik(&s.tcp, config).unwrap();
                    assert!(
                        (back - q).amax() < 1e-10,
                        "{angles} {config} t {t:?}: {back:?} vs {q:?}"
                    );
                }
                // FK from a guess 1 cm away.
                let near = t + Vec3::new(0.006, -0.005, 0.006);
                if let Ok(s) = m.fk(&q, config, Some(&near)) {
                    assert!((m.ik(&s, config).unwrap() - q).amax() < 1e-10);
                }
                cases += 1;
            }
        }
    }
    // Most of the grid is reachable in most configurations: the test is not vacuous.
    assert!(cases > 2000, "only {cases} reachable cases");
}

#[test]
fn fk_of_ik_is_t_from_a_guess_within_1_cm_in_the_radian_reading() {
    let m = ThesisModel::thesis(AngleReading::Radians);
    let mut seed = 7u64;
    let mut cases = 0;
    for config in Config::all() {
        for t in grid() {
            let Ok(q) = m.ik(&t, config) else { continue };
            // Skip poses near a singularity (smallest singular value of dq/dt below 1e-3 of
            // the largest), where t is not determined to 1e-10 by q.
            let (_, jac, _) = m.ik_jacobians(&t, config).unwrap();
            let sv = jac.singular_values();
            if sv.min() < 1e-3 * sv.max() {
                continue;
            }
            // Where another assembly mode lies within 2 cm, a guess 1 cm away does not say
            // which of the two is meant.
            let modes = m.fk_all(&q, config, Some(&t));
            if modes
                .iter()
                .any(|x| (x.tcp - t).norm() > 1e-8 && (x.tcp - t).norm() < 0.02)
            {
                continue;
            }
            let dir = Vec3::new(
                splitmix(&mut seed) - 0.5,
                splitmix(&mut seed) - 0.5,
                splitmix(&mut seed) - 0.5,
            );
            let near = t + dir.normalize() * 0.01 * splitmix(&mut seed);
            let s = m.fk(&q, config, Some(&near)).unwrap();
            assert!((s - t).amax() < 1e-10, "{config} t {t:?} -> {s:?}");
            let all = m.fk_all(&q, config, Some(&near));
            assert!(
                all.iter().any(|x| (x.tcp - t).amax() < 1e-10),
                "{config} {t:?} not in --all"
            );
            assert!(
                (all[0].tcp - t).amax() < 1e-10,
                "the nearest solution comes first"
            );
            cases += 1;
        }
    }
    assert!(cases > 1000, "only {cases} cases");
}

#[test]
fn fk_all_finds_the_several_assembly_modes_of_the_thesis_reading() {
    // In the thesis-degrees reading the platform turns through many radians across the
    // workspace, and most q have several TCPs in the same configuration (measured: 234 of
    // 235 random reachable poses with a dense grid of starts; in the radian reading none of
    // 292 in x 0.6..2.2, y -0.2..0.5, z 0.5..1.5). `fk_all` must find more than one of them.
    let m = ThesisModel::thesis(AngleReading::ThesisDegrees);
    let mut several = 0;
    let mut total = 0;
    for t in grid() {
        let Ok(q) = m.ik(&t, Config::THESIS_DEFAULT) else {
            continue;
        };
        total += 1;
        if m.fk_all(&q, Config::THESIS_DEFAULT, Some(&t)).len() > 1 {
            several += 1;
        }
    }
    assert!(several * 2 > total, "{several} of {total}");
}

/// Central differences of IK in the TCP position; `None` where IK is undefined nearby.
fn central_difference(m: &ThesisModel, t: &Vec3, config: Config, h: f64) -> Option<Mat3> {
    let mut j = Mat3::zeros();
    for k in 0..3 {
        let mut tp = *t;
        let mut tm = *t;
        tp[k] += h;
        tm[k] -= h;
        let d = (m.ik(&tp, config).ok()? - m.ik(&tm, config).ok()?) / (2.0 * h);
        j.set_column(k, &d);
    }
    Some(j)
}

/// Central differences of IK in the lengths `[L1, L2_1, L3_1]`.
fn length_difference(m: &ThesisModel, t: &Vec3, config: Config, h: f64) -> Option<Mat3> {
    let mut j = Mat3::zeros();
    for k in 0..3 {
        let mut lp = m.lengths();
        let mut lm = m.lengths();
        lp[k] += h;
        lm[k] -= h;
        let d = (m.with_lengths(lp).ik(t, config).ok()? - m.with_lengths(lm).ik(t, config).ok()?)
            / (2.0 * h);
        j.set_column(k, &d);
    }
    Some(j)
}

#[test]
fn jacobians_match_central_differences() {
    let mut checked = 0;
    for angles in [AngleReading::Radians, AngleReading::ThesisDegrees] {
        let m = ThesisModel::thesis(angles);
        // The thesis reading turns the platform 57 times faster: a smaller step keeps the
        // truncation error of the difference below the tolerance.
        let h = match angles {
            AngleReading::Radians => 1e-6,
            AngleReading::ThesisDegrees => 1e-7,
        };
        for config in Config::all() {
            for t in grid() {
                let Ok((_, jt, jl)) = m.ik_jacobians(&t, config) else {
                    continue;
                };
                // Differences need a neighbourhood where the IK is defined and smooth.
                if jt.amax() > 1e3 {
                    continue;
                }
                let (Some(fd), Some(fl)) = (
                    central_difference(&m, &t, config, h),
                    length_difference(&m, &t, config, h),
                ) else {
                    continue;
                };
                for (a, b) in [(jt, fd), (jl, fl)] {
                    let scale = a.amax().max(1.0);
                    assert!(
                        (a - b).amax() <= 1e-6 * scale,
                        "{angles} {config} t {t:?}\nanalytic {a}\nfinite difference {b}"
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 2000, "only {checked} poses checked");
}

#[test]
fn the_one_pose_and_blocked_layouts_of_the_ik_agree_bit_for_bit() {
    // The grid, plus points where LauxXZ is imaginary (|Y - Db.y| > 1.248 m) with the platform
    // angle real once the listing clamps LauxXZ to 0 (Z near Db.z) and not real (Z far from it).
    let mut pts = grid();
    pts.extend([
        Vec3::new(1.2, 1.4, 0.2),
        Vec3::new(1.5, -1.15, 0.17),
        Vec3::new(1.2, 1.4, 1.0),
    ]);
    let (mut reached, mut failed, mut clamped) = (0, 0, 0);
    for angles in [AngleReading::Radians, AngleReading::ThesisDegrees] {
        let nominal = ThesisModel::thesis(angles);
        for lengths in [
            [1.25, 1.09, 1.25],
            [1.16, 1.00, 1.16],
            [1.34, 1.18, 1.34],
            [1.0, 0.9, 1.0],
        ] {
            let m = nominal.with_lengths(lengths);
            let terms = m.terms();
            let reach_sq = terms.reach_sq(lengths[2]);
            for config in Config::all() {
                let poses: Vec<PoseTerms> = pts.iter().map(|t| terms.pose(t, config)).collect();
                let blocks = PoseBlock::pack(&poses);
                assert_eq!(blocks.len(), poses.len().div_ceil(LANES));
                for clamp in [false, true] {
                    for (b, block) in blocks.iter().enumerate() {
                        let q = block.q(terms, &lengths, reach_sq, clamp);
                        for lane in 0..block.poses() {
                            let i = b * LANES + lane;
                            let (one, fail) = terms.pose_q(&poses[i], &lengths, reach_sq, clamp);
                            for k in 0..3 {
                                assert_eq!(q[k][lane].to_bits(), one[k].to_bits(), "{:?}", pts[i]);
                                assert_eq!(fail & (1 << k) != 0, one[k] == SENTINEL_M);
                            }
                        }
                    }
                }
                for (t, p) in pts.iter().zip(&poses) {
                    let (one, fail) = terms.pose_q(p, &lengths, reach_sq, false);
                    let (listing, not_real) = thesis_invkin(&m, t, config);
                    match m.ik(t, config) {
                        Ok(q) => {
                            reached += 1;
                            assert_eq!(fail, 0);
                            assert_eq!(not_real, [false; 3]);
                            for k in 0..3 {
                                assert_eq!(q[k].to_bits(), one[k].to_bits(), "{t:?}");
                                assert_eq!(q[k].to_bits(), listing[k].to_bits(), "{t:?}");
                            }
                        }
                        Err(_) => {
                            failed += 1;
                            assert_ne!(fail, 0, "{t:?}");
                            if listing != one {
                                clamped += 1;
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(
        reached > 5000 && failed > 1000 && clamped > 0,
        "{reached} {failed} {clamped}"
    );
}
