//! Simulation (noise statistics, rounding, determinism) and validation (closed-form errors).

use crate::common::*;
use tau_data::PoseSpec;
use tau_error::simulate;
use tau_error::{EncoderNoise, Noise, TrackerNoise};
use tau_kin::{Machine, Vec3};
use tau_plan::ValidateError;
use tau_plan::validate;

#[test]
fn noise_has_the_stated_standard_deviations_and_the_seed_decides() {
    let truth = Machine::links_nominal();
    let poses: Vec<PoseSpec> = box_poses(1, 4000);
    let noise = Noise::isotropic(10e-6, 2e-6);
    let ms = simulate(&truth, &poses, &noise, 5).unwrap();
    assert_eq!(ms, simulate(&truth, &poses, &noise, 5).unwrap());
    assert_ne!(ms, simulate(&truth, &poses, &noise, 6).unwrap());
    let n = (3 * ms.len()) as f64;
    let mut st = 0.0;
    let mut sq = 0.0;
    for (m, p) in ms.iter().zip(&poses) {
        let q = truth.ik(&p.tcp, p.config).unwrap();
        st += (m.tcp - p.tcp).norm_squared();
        sq += (m.q - q).norm_squared();
    }
    // 12 000 samples each: the sample standard deviation is within 2 % (3.2 standard errors).
    assert!(((st / n).sqrt() / 10e-6 - 1.0).abs() < 0.02);
    assert!(((sq / n).sqrt() / 2e-6 - 1.0).abs() < 0.02);
}

#[test]
fn readings_are_rounded_to_the_resolution_and_carry_the_offsets() {
    let mut g = tau_kin::links::LinkGeometry::nominal();
    g.tracks[1].encoder_offset = 3.3e-4;
    let truth = links(g);
    let noise = Noise {
        tracker: TrackerNoise::Isotropic { sigma: 0.0 },
        encoder: EncoderNoise {
            sigma: 0.0,
            resolution: 1e-5,
        },
    };
    let poses = box_poses(2, 50);
    let ms = simulate(&truth, &poses, &noise, 0).unwrap();
    for (m, p) in ms.iter().zip(&poses) {
        assert_eq!(m.tcp, p.tcp);
        let q = truth.ik(&p.tcp, p.config).unwrap();
        let exact = q + Vec3::new(0.0, 3.3e-4, 0.0);
        for a in 0..3 {
            let steps = m.q[a] / 1e-5;
            assert!((steps - steps.round()).abs() < 1e-6, "{}", m.q[a]);
            assert!((m.q[a] - exact[a]).abs() <= 0.5e-5 + 1e-15);
        }
    }
}

#[test]
fn distance_dependent_noise_grows_with_the_distance() {
    let truth = Machine::links_nominal();
    let tracker = [5.0, 0.0, 1.0];
    let noise = Noise {
        tracker: TrackerNoise::Distance {
            a: 2e-6,
            b: 5e-6,
            tracker,
        },
        encoder: EncoderNoise {
            sigma: 0.0,
            resolution: 0.0,
        },
    };
    let poses = box_poses(3, 4000);
    let ms = simulate(&truth, &poses, &noise, 1).unwrap();
    // E |e|^2 = 3 sigma(t)^2: the mean of |e|^2 / (3 sigma^2) is 1 (standard error 0.013).
    let ratio = ms
        .iter()
        .zip(&poses)
        .map(|(m, p)| {
            let s = 2e-6 + 5e-6 * (p.tcp - Vec3::from(tracker)).norm();
            (m.tcp - p.tcp).norm_squared() / (3.0 * s * s)
        })
        .sum::<f64>()
        / ms.len() as f64;
    assert!((ratio - 1.0).abs() < 0.05, "{ratio}");
}

#[test]
fn validation_of_a_shifted_machine_is_the_shift() {
    // Moving every track origin by d moves the TCP by d at the same cart positions.
    let truth = Machine::links_nominal();
    let ms = simulate(&truth, &box_poses(4, 25), &Noise::none(), 0).unwrap();
    assert!(validate(&truth, &ms).unwrap().rms_um < 1e-6);
    let d = Vec3::new(30e-6, -40e-6, 120e-6);
    let mut g = tau_kin::links::LinkGeometry::nominal();
    for t in g.tracks.iter_mut() {
        t.origin += d;
    }
    let v = validate(&links(g), &ms).unwrap();
    assert_eq!(v.poses, 25);
    assert!((v.rms_um - 130.0).abs() < 1e-6, "{}", v.rms_um);
    assert!((v.max_um - 130.0).abs() < 1e-6);
    for a in 0..3 {
        assert!((v.per_axis_rms_um[a] - d[a].abs() * 1e6).abs() < 1e-6);
    }
    for e in &v.per_pose_um {
        assert!((Vec3::from(*e) - d * 1e6).amax() < 1e-6);
    }
    assert_eq!(
        validate(&truth, &[]).unwrap_err(),
        ValidateError::NoMeasurements
    );
}

/// `f` run on a pool of `threads` rayon threads.
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn simulation_and_validation_give_the_same_bits_on_1_and_2_threads() {
    let truth = Machine::links_nominal();
    let poses = box_poses(5, 3000);
    let noise = Noise::isotropic(10e-6, 1e-6);
    let ms = on_threads(1, || simulate(&truth, &poses, &noise, 9).unwrap());
    let ms2 = on_threads(2, || simulate(&truth, &poses, &noise, 9).unwrap());
    // Debug prints every f64 in its shortest exact form, so equal text is equal bits.
    assert_eq!(format!("{ms:?}"), format!("{ms2:?}"));
    // The noise is drawn in pose order: a prefix of the poses gets a prefix of the result.
    let head = on_threads(2, || simulate(&truth, &poses[..1234], &noise, 9).unwrap());
    assert_eq!(head[..], ms[..1234]);

    let mut g = tau_kin::links::LinkGeometry::nominal();
    g.tracks[0].origin += Vec3::new(20e-6, 0.0, -50e-6);
    let model = links(g);
    let v1 = on_threads(1, || validate(&model, &ms).unwrap());
    let v2 = on_threads(2, || validate(&model, &ms).unwrap());
    assert_eq!(format!("{v1:?}"), format!("{v2:?}"));
    assert!(v1.rms_um > 10.0, "{}", v1.rms_um);
}

#[test]
fn the_first_failing_pose_is_the_error_on_2_threads() {
    let truth = Machine::links_nominal();
    let mut poses = box_poses(6, 3000);
    for k in [2500, 1000] {
        poses[k].tcp = Vec3::new(10.0, 10.0, 10.0);
    }
    let e = on_threads(2, || {
        simulate(&truth, &poses, &Noise::none(), 0).unwrap_err()
    });
    assert!(e.to_string().starts_with("pose 1001 at "), "{e}");

    let mut ms = simulate(&truth, &box_poses(6, 3000), &Noise::none(), 0).unwrap();
    for k in [2900, 1700] {
        ms[k].q = Vec3::new(50.0, -50.0, 50.0);
    }
    ms[1700].id = Some("P1701".into());
    let e = on_threads(2, || validate(&truth, &ms).unwrap_err());
    assert!(
        e.to_string().starts_with("measurement 1701 (id P1701): "),
        "{e}"
    );
}
