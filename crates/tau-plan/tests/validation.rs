//! A machine with joint errors, noisy measurements: `full` brings the validation RMS on 40
//! other poses within 1.3 times what the true geometry achieves with the same noise, while
//! `link6` does not. The figures are printed (and recorded in docs/calibration.md).

use crate::common::*;
use tau_error::identify;
use tau_error::simulate;
use tau_error::{
    ErrorModel, ErrorModelKind, IdentifyOptions, Noise, Perturbation, ResidualKind,
    perturbed_machine,
};
use tau_kin::Machine;
use tau_plan::validate;

#[test]
fn full_reaches_the_noise_floor_and_link6_does_not() {
    let e = Perturbation {
        length: 2e-3,
        joint: 1e-3,
        encoder_offset: 0.5e-3,
        ..Perturbation::default()
    };
    let noise = Noise::isotropic(10e-6, 1e-6);
    for seed in 0..2u64 {
        let truth = links(perturbed_machine(60 + seed, &e));
        let calib = simulate(&truth, &box_poses(70 + seed, 100), &noise, 80 + seed).unwrap();
        let check = simulate(&truth, &box_poses(90 + seed, 40), &noise, 100 + seed).unwrap();
        let nominal = Machine::links_nominal();
        let perfect = validate(&truth, &check).unwrap().rms_um;
        let before = validate(&nominal, &check).unwrap().rms_um;
        let mut rms = Vec::new();
        for kind in [ErrorModelKind::Link6, ErrorModelKind::Full] {
            let model = ErrorModel::new(kind, &nominal).unwrap();
            let opts = IdentifyOptions {
                residual: ResidualKind::Joint,
                noise: Some(noise),
                ..IdentifyOptions::default()
            };
            let cal = identify(&model, &calib, &opts).unwrap();
            let v = validate(&cal.kinematics(&model).unwrap(), &check).unwrap();
            eprintln!(
                "seed {seed} {kind}: rank {}, rounds {}, evaluations {}, calibration rms {:.2} um \
                 -> {:.2} um, sigma2 {:.2}; validation rms {:.2} um (max {:.2} um)",
                cal.rank,
                cal.stats.rank_rounds,
                cal.stats.evaluations,
                cal.rms_before * 1e6,
                cal.rms_after * 1e6,
                cal.sigma2,
                v.rms_um,
                v.max_um
            );
            rms.push(v.rms_um);
        }
        eprintln!(
            "seed {seed}: validation rms nominal {before:.2} um, link6 {:.2} um ({:.2}x), full \
             {:.2} um ({:.3}x), true geometry {perfect:.2} um",
            rms[0],
            rms[0] / perfect,
            rms[1],
            rms[1] / perfect
        );
        assert!(rms[1] <= 1.3 * perfect, "full: {} vs {perfect}", rms[1]);
        assert!(rms[0] > 1.3 * perfect, "link6: {} vs {perfect}", rms[0]);
    }
}
