//! Noisy simulated data (tracker sigma 10 um, encoder sigma 1 um, 60 random poses): `link6`
//! estimates lie within 3 reported standard deviations of the truth, and over 200 seeded
//! repetitions the spread of the estimates matches the reported standard deviations within
//! 20 %.

use crate::common::*;
use rayon::prelude::*;
use tau_error::identify;
use tau_error::simulate;
use tau_error::{
    Calibration, ErrorModel, ErrorModelKind, IdentifyOptions, Noise, Perturbation, ResidualKind,
    perturbed_machine,
};
use tau_kin::Machine;

const REPETITIONS: u64 = 200;

struct Spread {
    /// Sample standard deviation of the estimates over the repetitions, per parameter.
    empirical: Vec<f64>,
    /// Mean reported standard deviation, per parameter.
    reported: Vec<f64>,
    /// Fraction of (repetition, parameter) pairs within 3 reported standard deviations.
    within3: f64,
    /// Mean variance factor.
    sigma2: f64,
}

fn spread(residual: ResidualKind, weighted: bool) -> Spread {
    let e = Perturbation {
        length: 2e-3,
        ..Perturbation::default()
    };
    let g = perturbed_machine(41, &e);
    let truth_lengths: Vec<f64> = g.links.iter().map(|l| l.length).collect();
    let truth = links(g);
    let poses = box_poses(42, 60);
    let noise = Noise::isotropic(10e-6, 1e-6);
    let model = ErrorModel::new(ErrorModelKind::Link6, &Machine::links_nominal()).unwrap();
    let opts = IdentifyOptions {
        residual,
        noise: weighted.then_some(noise),
        ..IdentifyOptions::default()
    };
    let cals: Vec<Calibration> = (0..REPETITIONS)
        .into_par_iter()
        .map(|seed| {
            let ms = simulate(&truth, &poses, &noise, 1000 + seed).unwrap();
            identify(&model, &ms, &opts).unwrap()
        })
        .collect();
    let n = model.len();
    let k = cals.len() as f64;
    let mut empirical = vec![0.0; n];
    let mut reported = vec![0.0; n];
    let mut inside = 0usize;
    for i in 0..n {
        let mean = cals.iter().map(|c| c.parameters[i].estimate).sum::<f64>() / k;
        let var = cals
            .iter()
            .map(|c| (c.parameters[i].estimate - mean).powi(2))
            .sum::<f64>()
            / (k - 1.0);
        empirical[i] = var.sqrt();
        reported[i] = cals
            .iter()
            .map(|c| c.parameters[i].std.unwrap())
            .sum::<f64>()
            / k;
        inside += cals
            .iter()
            .filter(|c| {
                (c.parameters[i].estimate - truth_lengths[i]).abs()
                    < 3.0 * c.parameters[i].std.unwrap()
            })
            .count();
    }
    Spread {
        empirical,
        reported,
        within3: inside as f64 / (k * n as f64),
        sigma2: cals.iter().map(|c| c.sigma2).sum::<f64>() / k,
    }
}

fn report(what: &str, s: &Spread) -> Vec<f64> {
    let ratios: Vec<f64> = s
        .empirical
        .iter()
        .zip(&s.reported)
        .map(|(e, r)| e / r)
        .collect();
    eprintln!(
        "{what}: spread/reported std per parameter {:?}, within 3 std {:.4}, mean sigma2 {:.3}",
        ratios.iter().map(|r| format!("{r:.3}")).collect::<Vec<_>>(),
        s.within3,
        s.sigma2
    );
    eprintln!(
        "  reported std (um): {:?}",
        s.reported
            .iter()
            .map(|r| format!("{:.2}", r * 1e6))
            .collect::<Vec<_>>()
    );
    ratios
}

#[test]
fn link6_spread_matches_reported_std_with_the_noise_model() {
    for residual in [ResidualKind::Joint, ResidualKind::Cartesian] {
        let s = spread(residual, true);
        let ratios = report(&format!("link6 {residual}, noise-weighted"), &s);
        for r in &ratios {
            assert!((0.8..=1.2).contains(r), "{residual}: ratio {r}");
        }
        // 3-sigma coverage of a normal estimate is 99.73 %.
        assert!(s.within3 >= 0.99, "{residual}: {}", s.within3);
        // The variance factor of a fitting model with the stated noise is 1.
        assert!(
            (s.sigma2 - 1.0).abs() < 0.05,
            "{residual}: sigma2 {}",
            s.sigma2
        );
    }
}

#[test]
fn link6_unweighted_figures_for_the_record() {
    for residual in [ResidualKind::Joint, ResidualKind::Cartesian] {
        let s = spread(residual, false);
        report(&format!("link6 {residual}, unweighted"), &s);
    }
}
