//! Identification on simulated sessions like project issue 14's.

mod session_common;

use session_common::*;
use tau_error::{IdentifyOptions, Noise, ResidualKind};

#[test]
#[ignore]
fn table() {
    for seed in [2026u64, 1, 2] {
        let mut s = Session::new(seed, 60);
        let nominal = s.accuracy_of(&tau_kin::Machine::links_nominal());
        eprintln!("nominal {nominal:?}");
        let t0 = std::time::Instant::now();
        let (cal, a) = s.run(&IdentifyOptions::default());
        eprintln!(
            "defaults {a:?} rank {} in {:?} noise {:?} out {:?}",
            cal.rank,
            t0.elapsed(),
            cal.noise_estimate,
            cal.outliers
        );
        let (cal, a) = s.run(&IdentifyOptions {
            noise: Some(Noise::isotropic(TRACKER_SIGMA, ENCODER_SIGMA)),
            ..IdentifyOptions::default()
        });
        eprintln!("sigmas {a:?} rank {}", cal.rank);
        let (cal, a) = s.run(&IdentifyOptions {
            prior: false,
            outliers: tau_error::OutlierAction::Off,
            noise: Some(Noise::isotropic(TRACKER_SIGMA, ENCODER_SIGMA)),
            ..IdentifyOptions::default()
        });
        eprintln!("old sigmas {a:?} rank {}", cal.rank);
        let (cal, a) = s.run(&IdentifyOptions {
            residual: ResidualKind::Cartesian,
            ..IdentifyOptions::default()
        });
        eprintln!("cartesian {a:?} rank {}", cal.rank);
        let bad = s.corrupt(6, seed);
        let t0 = std::time::Instant::now();
        let (cal, a) = s.run(&IdentifyOptions::default());
        let found: Vec<usize> = cal.outliers.iter().map(|o| o.measurement - 1).collect();
        eprintln!(
            "6 bad {bad:?}: {a:?} rank {} found {found:?} in {:?}",
            cal.rank,
            t0.elapsed()
        );
    }
}
