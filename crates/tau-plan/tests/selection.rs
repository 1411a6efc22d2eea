//! Observability indices against an independent computation, and D-optimal pose selection:
//! planned sets have higher O1 than random sets of the same size.

use nalgebra::DMatrix;
use tau_data::Measurement;
use tau_error::sensitivity::TYPICAL_ERROR;
use tau_error::workspace::random;
use tau_error::{DEFAULT_MAX_CONDITION, Region};
use tau_error::{ErrorModel, ErrorModelKind, ResidualKind};
use tau_kin::{Config, Machine};
use tau_plan::{PlanError, indices, observability, plan, select_poses};

const C111: Config = Config::THESIS_DEFAULT;

#[test]
fn indices_are_the_closed_forms() {
    // sigma = 4, 2, 1 over 4 poses: O1 = (8)^(1/3) / 2 = 1, O2 = 1/4, O3 = 1, O4 = 1/4.
    let (o1, o2, o3, o4) = indices(&[4.0, 2.0, 1.0], 4);
    assert!((o1 - 1.0).abs() < 1e-15);
    assert_eq!((o2, o3, o4), (0.25, 1.0, 0.25));
}

#[test]
fn link6_observability_is_that_of_the_scaled_jacobian() {
    let kin = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &kin).unwrap();
    let poses = random(
        &kin,
        &Region::links_default(),
        15,
        C111,
        DEFAULT_MAX_CONDITION,
        4,
    )
    .unwrap();
    let obs = observability(&model, &poses, ResidualKind::Joint).unwrap();
    // Independently: exact measurements, the model's Jacobian, nalgebra's SVD.
    let mut j = DMatrix::zeros(45, 6);
    for (i, p) in poses.iter().enumerate() {
        let q = kin.ik(&p.tcp, p.config).unwrap();
        let m = Measurement::new(p.tcp, kin.encoder_readings(&q), p.config);
        let pj = model
            .residual_jacobian(&kin, model.nominal(), &m, ResidualKind::Joint)
            .unwrap();
        j.view_mut((3 * i, 0), (3, 6))
            .copy_from(&(pj.jacobian * TYPICAL_ERROR));
    }
    let mut sv: Vec<f64> = j.singular_values().iter().copied().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    assert_eq!(obs.rank, 6);
    for (a, b) in obs.singular_values.iter().zip(&sv) {
        assert!((a - b).abs() < 1e-12 * sv[0], "{a} vs {b}");
    }
    let o1 = sv.iter().product::<f64>().powf(1.0 / 6.0) / 15f64.sqrt();
    assert!((obs.o1 - o1).abs() < 1e-12 * o1);
    assert!((obs.o2 - sv[5] / sv[0]).abs() < 1e-12);
    assert!((obs.o4 - sv[5] * sv[5] / sv[0]).abs() < 1e-12 * sv[5]);
}

#[test]
fn full_observability_reports_the_nominal_base_set() {
    let kin = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Full, &kin).unwrap();
    let poses = random(
        &kin,
        &Region::links_default(),
        40,
        C111,
        DEFAULT_MAX_CONDITION,
        5,
    )
    .unwrap();
    let obs = observability(&model, &poses, ResidualKind::Joint).unwrap();
    // At nominal (parallel equal links, platform never turning) 27 of the 60 are
    // identifiable to first order; the rest are named with their reason.
    assert_eq!(obs.rank, 27);
    assert_eq!(obs.rank + obs.fixed.len(), 60);
    assert!(
        obs.fixed
            .iter()
            .all(|f| f.reason.starts_with("linear combination of"))
    );
    assert!(obs.o1 > 0.0 && obs.o3 > 0.0);
}

/// O1 of `reps` random sets of `count` poses, and of the planned set of the same size.
fn planned_vs_random(kind: ErrorModelKind, count: usize, reps: u64) -> (f64, f64, f64) {
    let kin = Machine::links_nominal();
    let model = ErrorModel::new(kind, &kin).unwrap();
    let region = Region::links_default();
    let sel = plan(
        &model,
        &region,
        400,
        count,
        C111,
        DEFAULT_MAX_CONDITION,
        1,
        ResidualKind::Joint,
    )
    .unwrap();
    assert_eq!(sel.poses.len(), count);
    assert_eq!(sel.config, [1, 1, 1]);
    let randoms: Vec<f64> = (0..reps)
        .map(|s| {
            let p = random(&kin, &region, count, C111, DEFAULT_MAX_CONDITION, 100 + s).unwrap();
            observability(&model, &p, ResidualKind::Joint).unwrap().o1
        })
        .collect();
    let best = randoms.iter().copied().fold(0.0, f64::max);
    let mean = randoms.iter().sum::<f64>() / randoms.len() as f64;
    eprintln!(
        "{kind}, {count} poses: planned O1 {:.4e} m (exchanges {}), random sets mean {mean:.4e} m, best {best:.4e} m, ratio to mean {:.2}",
        sel.observability.o1,
        sel.exchanges,
        sel.observability.o1 / mean
    );
    (sel.observability.o1, best, mean)
}

#[test]
fn planned_sets_have_higher_o1_than_random_sets() {
    for (kind, count) in [
        (ErrorModelKind::Arm3, 5),
        (ErrorModelKind::Link6, 10),
        (ErrorModelKind::Link6Enc, 12),
        (ErrorModelKind::Full, 30),
    ] {
        let (planned, best, _) = planned_vs_random(kind, count, 20);
        assert!(
            planned > best,
            "{kind}: planned {planned} vs best random {best}"
        );
    }
}

#[test]
fn selection_is_deterministic_and_checks_its_inputs() {
    let kin = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &kin).unwrap();
    let cands = random(
        &kin,
        &Region::links_default(),
        60,
        C111,
        DEFAULT_MAX_CONDITION,
        2,
    )
    .unwrap();
    let a = select_poses(&model, &cands, 8, ResidualKind::Joint).unwrap();
    let b = select_poses(&model, &cands, 8, ResidualKind::Joint).unwrap();
    assert_eq!(a, b);
    assert!(a.indices.windows(2).all(|w| w[0] < w[1]));
    for (i, p) in a.indices.iter().zip(&a.poses) {
        assert_eq!(cands[*i].tcp, tau_kin::Vec3::from(*p));
    }
    assert!(matches!(
        select_poses(&model, &cands, 61, ResidualKind::Joint),
        Err(PlanError::NoConfiguration {
            count: 61,
            largest: 60
        })
    ));
    assert!(matches!(
        select_poses(&model, &cands, 1, ResidualKind::Joint),
        Err(PlanError::TooFewPoses { .. })
    ));
}

#[test]
fn a_plan_is_refused_exactly_where_its_calibration_would_be() {
    // `calibrate` needs more residuals than identifiable parameters (3M > n), so a plan of
    // M = n / 3 poses, whose calibration would be refused, is refused too; one pose more is
    // planned. The boundary 3M = n exists only where n is a multiple of 3: at least one model
    // must have such an n, or this test would not test the equality.
    let kin = Machine::links_nominal();
    let cands = random(
        &kin,
        &Region::links_default(),
        80,
        C111,
        DEFAULT_MAX_CONDITION,
        5,
    )
    .unwrap();
    let mut boundary = 0;
    for kind in [
        ErrorModelKind::Link6,
        ErrorModelKind::Link6Enc,
        ErrorModelKind::Full,
    ] {
        let model = ErrorModel::new(kind, &kin).unwrap();
        let n = observability(&model, &cands, ResidualKind::Joint)
            .unwrap()
            .rank;
        let needed = n / 3 + 1;
        match select_poses(&model, &cands, needed - 1, ResidualKind::Joint) {
            Err(PlanError::TooFewPoses { poses, parameters }) => {
                assert_eq!((poses, parameters), (needed - 1, n), "{kind}");
            }
            other => panic!("{kind}: {} poses for {n} parameters: {other:?}", needed - 1),
        }
        let e = select_poses(&model, &cands, needed - 1, ResidualKind::Joint)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("at least {needed} poses are needed")),
            "{kind}: {e}"
        );
        let chosen = select_poses(&model, &cands, needed, ResidualKind::Joint).unwrap();
        assert_eq!(chosen.poses.len(), needed, "{kind}");
        if n.is_multiple_of(3) {
            boundary += 1;
        }
    }
    assert!(boundary > 0, "no model has 3M = n at its boundary");
}
