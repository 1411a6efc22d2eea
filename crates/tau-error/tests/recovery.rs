//! Noise-free simulated data: every error model recovers the true parameters of a perturbed
//! machine with `lm` from nominal (to 1e-9 m), and `full` reproduces the true machine's cart
//! positions on other poses (to 1e-8 m: the class prior's pull, see the test).

use crate::common::*;
use tau_error::identify;
use tau_error::simulate;
use tau_error::{
    ErrorModel, ErrorModelKind, IdentifyOptions, Noise, Perturbation, ResidualKind,
    perturbed_machine,
};
use tau_kin::Machine;
use tau_kin::links::LinkGeometry;
use tau_kin::{AngleReading, ThesisModel};

fn options(residual: ResidualKind) -> IdentifyOptions {
    IdentifyOptions {
        residual,
        ..IdentifyOptions::default()
    }
}

/// The model's parameters of a 6-link geometry, read by name.
fn truth_of(model: &ErrorModel, g: &LinkGeometry) -> Vec<f64> {
    let raw = g.params();
    let raw_names = LinkGeometry::param_names();
    let nominal = LinkGeometry::nominal();
    model
        .param_names()
        .iter()
        .enumerate()
        .map(|(i, name)| {
            if let Some(k) = raw_names.iter().position(|r| r == name) {
                return raw[k];
            }
            // The raw names cover every model but arm3, whose names are the arms' L1, L2, L3.
            assert_eq!(model.kind(), ErrorModelKind::Arm3, "{name}");
            let arm: usize = name[1..].parse().unwrap();
            let j = g.links_of_arm(arm)[0];
            model.nominal()[i] + g.links[j].length - nominal.links[j].length
        })
        .collect()
}

fn check_recovery(kind: ErrorModelKind, errors: Perturbation, residual: ResidualKind, seed: u64) {
    let g = perturbed_machine(seed, &errors);
    let truth = links(g.clone());
    let poses = box_poses(seed + 100, 30);
    let ms = simulate(&truth, &poses, &Noise::none(), 1).unwrap();
    let model = ErrorModel::new(kind, &Machine::links_nominal()).unwrap();
    let cal = identify(&model, &ms, &options(residual)).unwrap();
    let want = truth_of(&model, &g);
    assert_eq!(cal.rank, model.len(), "{kind}: fixed {:?}", cal.fixed);
    for (p, w) in cal.parameters.iter().zip(&want) {
        assert!(
            (p.estimate - w).abs() < 1e-9,
            "{kind} {residual} seed {seed}: {} = {} but truth {} (diff {:e})",
            p.name,
            p.estimate,
            w,
            p.estimate - w
        );
    }
    assert!(
        cal.rms_after < 1e-11,
        "{kind}: rms after {:e}",
        cal.rms_after
    );
    assert!(
        cal.rms_before > 1e-4,
        "{kind}: rms before {:e}",
        cal.rms_before
    );
}

#[test]
fn arm3_recovers_per_arm_lengths() {
    let e = Perturbation {
        length: 2e-3,
        equal_lengths_per_arm: true,
        ..Perturbation::default()
    };
    for seed in 0..4 {
        check_recovery(ErrorModelKind::Arm3, e, ResidualKind::Joint, seed);
        check_recovery(ErrorModelKind::Arm3, e, ResidualKind::Cartesian, seed);
    }
}

#[test]
fn link6_recovers_six_lengths() {
    let e = Perturbation {
        length: 2e-3,
        ..Perturbation::default()
    };
    for seed in 0..4 {
        check_recovery(ErrorModelKind::Link6, e, ResidualKind::Joint, seed);
        check_recovery(ErrorModelKind::Link6, e, ResidualKind::Cartesian, seed);
    }
}

#[test]
fn link6_enc_recovers_lengths_and_encoder_offsets() {
    let e = Perturbation {
        length: 2e-3,
        encoder_offset: 0.5e-3,
        ..Perturbation::default()
    };
    for seed in 0..4 {
        check_recovery(ErrorModelKind::Link6Enc, e, ResidualKind::Joint, seed);
        check_recovery(ErrorModelKind::Link6Enc, e, ResidualKind::Cartesian, seed);
    }
}

#[test]
fn thesis3_recovers_the_three_lengths() {
    for seed in 0..4 {
        let (truth, want) = thesis_perturbed(seed, 2e-3);
        let poses = thesis_poses(&truth, seed + 50, 20);
        let ms = simulate(&Machine::Thesis(truth), &poses, &Noise::none(), 1).unwrap();
        let model = ErrorModel::new(
            ErrorModelKind::Thesis3,
            &Machine::Thesis(ThesisModel::thesis(AngleReading::Radians)),
        )
        .unwrap();
        for residual in [ResidualKind::Joint, ResidualKind::Cartesian] {
            let cal = identify(&model, &ms, &options(residual)).unwrap();
            for (p, w) in cal.parameters.iter().zip(&want) {
                assert!(
                    (p.estimate - w).abs() < 1e-9,
                    "{residual} {}: {} vs {w}",
                    p.name,
                    p.estimate
                );
            }
        }
    }
}

#[test]
fn full_reproduces_the_true_machine_on_other_poses() {
    // With the default class prior (MAP) the parameters seen only through second-order
    // effects join the base set (42-45 free, condition number about 5e8). The prior pulls
    // each parameter towards nominal by the fraction std^2 / s^2 of its deviation; on
    // noise-free data the estimated noise is about 1e-11 m and that pull about 1e-9 m, so
    // the reproduction holds to 1e-8 m, not the 1e-9 m of plain least squares (which on
    // these sets takes up to 8000 evaluations, 20 s a seed, to converge).
    // Seed 1 passes too but takes 6700 evaluations (15 s); left out for time.
    let e = all_errors();
    for seed in [0, 2, 3, 4] {
        let (prior, tol) = (tau_error::PriorKind::default(), 1e-8);
        let g = perturbed_machine(seed, &e);
        let truth = links(g);
        let ms = simulate(&truth, &box_poses(seed + 200, 60), &Noise::none(), 1).unwrap();
        let model = ErrorModel::new(ErrorModelKind::Full, &Machine::links_nominal()).unwrap();
        for residual in [ResidualKind::Joint] {
            let cal = identify(
                &model,
                &ms,
                &IdentifyOptions {
                    prior,
                    ..options(residual)
                },
            )
            .unwrap();
            eprintln!(
                "full {residual} seed {seed}: rank {} of {}, rms {:e} -> {:e}, cond {:e}, stop {:?} iters {}",
                cal.rank,
                model.len(),
                cal.rms_before,
                cal.rms_after,
                cal.condition_number,
                cal.stats.stop,
                cal.stats.iterations
            );
            if seed == 0 && residual == ResidualKind::Joint {
                for f in &cal.fixed {
                    eprintln!("  fixed {}: {}", f.name, f.reason);
                }
            }
            let calibrated = cal.kinematics(&model).unwrap();
            let check = simulate(&truth, &box_poses(seed + 300, 100), &Noise::none(), 1).unwrap();
            let mut worst: f64 = 0.0;
            for m in &check {
                let q = calibrated.ik(&m.tcp, m.config).unwrap();
                let reading = calibrated.encoder_readings(&q);
                worst = worst.max((reading - m.q).amax());
            }
            assert!(
                worst < tol,
                "full {residual} seed {seed} prior {prior}: q differs by {worst:e} m"
            );
        }
    }
}
