//! The analytic identification Jacobians (implicit function theorem on the link equations)
//! against central differences of the residuals, for every error model and both residuals,
//! at perturbed parameter values and measurements of another perturbed machine.

use crate::common::*;
use tau_error::simulate;
use tau_error::{ErrorModel, ErrorModelKind, Noise, ResidualKind, perturbed_machine, residual};
use tau_kin::Machine;
use tau_kin::{AngleReading, ThesisModel};

/// Largest |analytic - central difference| over the Jacobian entries.
fn check(model: &ErrorModel, x: &[f64], ms: &[tau_data::Measurement], kind: ResidualKind) -> f64 {
    let kin = model.apply(x).unwrap();
    let h = 1e-5;
    let mut worst: f64 = 0.0;
    for m in ms {
        let pj = model.residual_jacobian(&kin, x, m, kind).unwrap();
        assert!((pj.residual - residual(&kin, m, kind).unwrap()).amax() < 1e-15);
        for i in 0..model.len() {
            let mut xp = x.to_vec();
            let mut xm = x.to_vec();
            xp[i] += h;
            xm[i] -= h;
            let rp = residual(&model.apply(&xp).unwrap(), m, kind).unwrap();
            let rm = residual(&model.apply(&xm).unwrap(), m, kind).unwrap();
            let fd = (rp - rm) / (2.0 * h);
            for row in 0..3 {
                let d = (pj.jacobian[(row, i)] - fd[row]).abs();
                assert!(
                    d < 1e-6 * (1.0 + pj.jacobian[(row, i)].abs()),
                    "{} {kind} {}: row {row}: analytic {} vs difference {}",
                    model.name(),
                    model.param_names()[i],
                    pj.jacobian[(row, i)],
                    fd[row]
                );
                worst = worst.max(d);
            }
        }
    }
    worst
}

fn perturbed_x(model: &ErrorModel, seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    (0..model.len())
        .map(|i| {
            // 1 mrad for a direction angle, 2 mm for a length or coordinate.
            let h = if model.unit(i) == "rad" { 1e-3 } else { 2e-3 };
            model.nominal()[i] + rng.uniform(-h, h)
        })
        .collect()
}

#[test]
fn six_link_jacobians_match_central_differences() {
    let e = all_errors();
    let data_machine = links(perturbed_machine(11, &e));
    let ms = simulate(&data_machine, &box_poses(12, 6), &Noise::none(), 0).unwrap();
    for kind in [
        ErrorModelKind::Arm3,
        ErrorModelKind::Link6,
        ErrorModelKind::Link6Enc,
        ErrorModelKind::Full,
    ] {
        let model = ErrorModel::new(kind, &Machine::links_nominal()).unwrap();
        for (s, residual) in [ResidualKind::Joint, ResidualKind::Cartesian]
            .into_iter()
            .enumerate()
        {
            let x = perturbed_x(&model, 20 + s as u64);
            let worst = check(&model, &x, &ms, residual);
            eprintln!("{kind} {residual}: worst difference {worst:.1e}");
        }
    }
}

#[test]
fn thesis_jacobians_match_central_differences() {
    let (truth, _) = thesis_perturbed(5, 2e-3);
    let ms = simulate(
        &Machine::Thesis(truth.clone()),
        &thesis_poses(&truth, 6, 8),
        &Noise::none(),
        0,
    )
    .unwrap();
    let model = ErrorModel::new(
        ErrorModelKind::Thesis3,
        &Machine::Thesis(ThesisModel::thesis(AngleReading::Radians)),
    )
    .unwrap();
    for residual in [ResidualKind::Joint, ResidualKind::Cartesian] {
        let x = perturbed_x(&model, 3);
        check(&model, &x, &ms, residual);
    }
}
