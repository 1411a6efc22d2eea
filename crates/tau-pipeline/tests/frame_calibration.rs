//! Calibration in a laser tracker's frame: the same simulated sessions expressed in seeded
//! random tracker frames (any heading, tilt up to 5 degrees, up to 20 m away) validate as in
//! the machine frame, for `link6`, `link6-enc` and `full`, with the session's frame and with
//! a frame registered on the validation set alone; the frame's Jacobian columns against
//! central differences.

use crate::common::*;
use nalgebra::{Rotation3, Unit};
use tau_data::{Frame, Measurement};
use tau_error::FRAME_PARAM_NAMES;
use tau_error::simulate;
use tau_error::{DEFAULT_MAX_CONDITION, Region};
use tau_error::{
    ErrorModel, ErrorModelKind, IdentifyOptions, Noise, Perturbation, ResidualKind, fit_frame,
    perturbed_machine,
};
use tau_kin::{Config, Machine, Vec3};
use tau_pipeline::{CalibrationRun, FrameMode, FramedModel, calibrate};

/// A seeded tracker frame: heading uniform in 0..360 degrees, a tilt of up to 5 degrees about
/// a random horizontal axis, a translation of up to 20 m in a random direction.
fn random_frame(seed: u64) -> Frame {
    let mut rng = Rng::new(seed);
    let heading = rng.uniform(0.0, std::f64::consts::TAU);
    let phi = rng.uniform(0.0, std::f64::consts::TAU);
    let tilt = rng.uniform(0.0, 5f64.to_radians());
    let axis = Unit::new_normalize(Vec3::new(phi.cos(), phi.sin(), 0.0));
    let r =
        Rotation3::from_axis_angle(&axis, tilt) * Rotation3::from_euler_angles(0.0, 0.0, heading);
    let dir = rng.vec(1.0).normalize();
    Frame {
        rotation: r.into_inner(),
        translation: dir * rng.uniform(0.0, 20.0),
    }
}

/// A simulated session in the machine frame: `n` calibration and 40 validation poses of a
/// perturbed machine, 10 um tracker and 1 um encoder noise.
fn session(seed: u64, errors: &Perturbation, n: usize) -> (Vec<Measurement>, Vec<Measurement>) {
    let truth = links(perturbed_machine(seed, errors));
    let nominal = Machine::links_nominal();
    let region = Region::links_default();
    let c = Config::THESIS_DEFAULT;
    let poses =
        tau_error::workspace::random(&nominal, &region, n, c, DEFAULT_MAX_CONDITION, seed ^ 11)
            .unwrap();
    let vposes =
        tau_error::workspace::random(&nominal, &region, 40, c, DEFAULT_MAX_CONDITION, seed ^ 12)
            .unwrap();
    let noise = Noise::isotropic(10e-6, 1e-6);
    (
        simulate(&truth, &poses, &noise, seed ^ 13).unwrap(),
        simulate(&truth, &vposes, &noise, seed ^ 14).unwrap(),
    )
}

/// Errors the model `kind` can explain: lengths (2 mm) for `link6`, lengths and encoder
/// offsets (0.5 mm) for `link6-enc`, every error for `full`.
fn errors_for(kind: ErrorModelKind) -> Perturbation {
    let lengths = Perturbation {
        length: 2e-3,
        ..Perturbation::default()
    };
    match kind {
        ErrorModelKind::Full => all_errors(),
        ErrorModelKind::Link6Enc => Perturbation {
            encoder_offset: 0.5e-3,
            ..lengths
        },
        _ => lengths,
    }
}

const KINDS: [ErrorModelKind; 3] = [
    ErrorModelKind::Link6,
    ErrorModelKind::Link6Enc,
    ErrorModelKind::Full,
];

/// The calibration of `kind` on `ms` validated on `vs`, with the frame estimated or not.
fn run(
    kind: ErrorModelKind,
    ms: &[Measurement],
    vs: &[Measurement],
    frame: bool,
) -> CalibrationRun {
    let model = ErrorModel::new(kind, &Machine::links_nominal()).unwrap();
    let mode = if frame {
        FrameMode::Estimate
    } else {
        FrameMode::Machine
    };
    let framed = FramedModel::new(model, mode, ms).unwrap();
    calibrate(framed, ms, Some(vs), &IdentifyOptions::default()).unwrap()
}

/// The calibration of `kind` on `ms` (a tracker's frame) validated on `vs`, `--frame auto`.
fn run_auto(kind: ErrorModelKind, ms: &[Measurement], vs: &[Measurement]) -> CalibrationRun {
    let framed = FramedModel::new(
        ErrorModel::new(kind, &Machine::links_nominal()).unwrap(),
        FrameMode::Auto,
        ms,
    )
    .unwrap();
    calibrate(framed, ms, Some(vs), &IdentifyOptions::default()).unwrap()
}

fn rms_after(r: &CalibrationRun) -> f64 {
    r.validation.as_ref().unwrap().1.rms_um
}

fn relative(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn any_tracker_frame_validates_as_the_machine_data_with_the_frame_estimated() {
    for kind in KINDS {
        let (ms, vs) = session(5, &errors_for(kind), 60);
        let identity = run(kind, &ms, &vs, true);
        let base = rms_after(&identity);
        let base_reg = fit_frame(&identity.calibrated, &vs).unwrap().rms_dof_um;
        // The convention's parameters, and how many the rank analysis fixes (which one of an
        // exactly redundant pair such as track3.origin.x / track3.encoder_offset is a tie).
        let convention = |r: &CalibrationRun| -> (Vec<String>, usize) {
            let c = &r.calibration;
            let names = c
                .fixed
                .iter()
                .filter(|f| f.reason.starts_with("defines the machine frame"));
            (names.map(|f| f.name.clone()).collect(), c.fixed.len())
        };
        let fixed = convention(&identity);
        for seed in 0..5 {
            let f = random_frame(100 + seed);
            let inv = f.inverse();
            let (ms_t, vs_t) = (inv.map_measurements(&ms), inv.map_measurements(&vs));
            let r = run(kind, &ms_t, &vs_t, true);
            // With the session's frame (calibrate's own validation) and with --register.
            let rms = rms_after(&r);
            let reg = fit_frame(&r.calibrated, &vs_t).unwrap();
            assert!(
                relative(rms, base) < 1e-3,
                "{kind} frame {seed}: {rms} vs {base} um"
            );
            assert!(
                relative(reg.rms_dof_um, base_reg) < 1e-3,
                "{kind} frame {seed}: registered {} vs {base_reg} um",
                reg.rms_dof_um
            );
            // The same parameters are fixed whatever the heading, and the estimated frame is
            // the machine-frame run's after the tracker's: F_t = F_id o f (to 50 um, 50 urad:
            // the solver's tolerance on `full`'s weakly determined directions;
            // the frame itself is determined to about 0.1 mm with `link6`'s lengths free).
            assert_eq!(convention(&r), fixed, "{kind} frame {seed}");
            let est = r.frame.as_ref().unwrap().frame();
            let want = identity.frame.as_ref().unwrap().frame().compose(&f);
            let rel = want.inverse().compose(&est);
            // In `full` the frame's translation is weakly determined (standard deviations of
            // 0.7-15 mm): LM stops (ftol) at points of the flat valley that differ by up to
            // 15 % of a standard deviation between the two equivalent runs (measured: x off by
            // 101 um at a std of 675 um), with the validated RMS equal to 0.1 %. The bound is
            // a fifth of the standard deviation: a real frame error would be far outside it.
            let sd = r.frame.as_ref().unwrap().std.unwrap();
            for a in 0..3 {
                let tol = 5e-5f64.max(0.2 * sd[a]);
                assert!(
                    rel.translation[a].abs() < tol,
                    "{kind}: translation {a} off by {} (std {})",
                    rel.translation[a],
                    sd[a]
                );
            }
            let off = (rel.rotation - tau_kin::Mat3::identity()).amax();
            assert!(off < 5e-5, "{kind}: rotation off by {off}");
            // The calibrated geometry is in the machine frame: the same TCP for the same
            // encoder readings.
            let tcp = |k: &Machine| {
                let q = k.positions_from_readings(&Vec3::new(0.6, 0.7, 0.8));
                k.fk(&q, Config::THESIS_DEFAULT, &k.default_fk_start())
                    .unwrap()
            };
            let (a, b) = (tcp(&r.calibrated), tcp(&identity.calibrated));
            assert!((a - b).norm() < 5e-5, "{kind}: {}", (a - b).norm());
        }
    }
}

#[test]
fn an_identity_frame_costs_what_six_more_parameters_cost_unless_auto_holds_it() {
    // Machine-frame data calibrated with the frame estimated (`--frame estimate`) against
    // the frame known (`--frame machine`): the validated RMS over 24 sessions of 60 poses. A
    // least-squares fit of p parameters from N residuals predicts new shots with a mean
    // squared error of about sigma^2 (1 + p / N); the frame adds the parameters by which the
    // rank grows (6 for link6 and link6-enc, about none for `full`, whose tracks already move
    // with it and whose convention holds those at nominal), so the expected ratio is
    // sqrt((1 + p_frame / N) / (1 + p_known / N)): 1.016 for link6 and link6-enc at N = 180,
    // 1.000 for `full`. That is the price of not knowing where the tracker stands, whatever
    // the estimator; the measured mean must be that price (within 0.6 %, about 1.5 standard
    // errors of a 24-session mean), not more.
    //
    // The default (`--frame auto`) tests the estimated frame against the identity and holds
    // it there when W < 2k (IdentityTest): then the run is the one of `--frame machine`,
    // parameter for parameter, and otherwise the one of `--frame estimate`. For a true
    // identity frame W is chi-square with k degrees of freedom, below 2k in 94 % of sessions
    // (k = 6): the default's mean validated RMS is within 1 % of `--frame machine`'s.
    for kind in KINDS {
        let (mut measured, mut expected, mut auto) = (Vec::new(), Vec::new(), Vec::new());
        let mut held = 0;
        for seed in 0..24 {
            let (ms, vs) = session(seed, &errors_for(kind), 60);
            let known = run(kind, &ms, &vs, false);
            let estimated = run(kind, &ms, &vs, true);
            let n = 3.0 * ms.len() as f64;
            let (p0, pf) = (
                known.calibration.rank as f64,
                estimated.calibration.rank as f64,
            );
            measured.push(rms_after(&estimated) / rms_after(&known));
            expected.push(((1.0 + pf / n) / (1.0 + p0 / n)).sqrt());
            let a = run_auto(kind, &ms, &vs);
            let test = a.frame.as_ref().unwrap().identity_test.clone();
            // No test where the machine's parameters can make every frame change (`full`).
            assert_eq!(test.is_none(), kind == ErrorModelKind::Full, "{kind}");
            let held_here = test.as_ref().is_some_and(|t| t.held);
            let same = if held_here { &known } else { &estimated };
            assert_eq!(
                a.calibration.estimate(),
                same.calibration.estimate(),
                "{kind} seed {seed}: {test:?}"
            );
            assert_eq!(rms_after(&a), rms_after(same), "{kind} seed {seed}");
            // The test's statistic is the estimated run's frame against the identity.
            assert_eq!(estimated.calibration.identity_test, test);
            // Its degrees of freedom are the rank the frame adds (6 for link6, 5 for
            // link6-enc, whose equal encoder offsets are a translation along the tracks).
            if let Some(t) = &test {
                assert_eq!(t.degrees_of_freedom as f64, pf - p0, "{kind}");
            }
            if held_here {
                held += 1;
                assert!(a.model.frame_indices().is_empty());
                assert_eq!(a.frame.as_ref().unwrap().frame(), Frame::identity());
            }
            auto.push(rms_after(&a) / rms_after(&known));
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (m, e, d) = (mean(&measured), mean(&expected), mean(&auto));
        eprintln!(
            "{kind}: estimated / known, mean of 24 sessions {m:.4}, expected {e:.4}; auto / known \
             {d:.4}, held in {held} of 24"
        );
        assert!((m - e).abs() < 0.006, "{kind}: {m} vs {e}: {measured:?}");
        assert!((d - 1.0).abs() < 0.01, "{kind}: auto {d}: {auto:?}");
    }
}

#[test]
fn auto_estimates_every_real_tracker_frame_even_one_close_to_the_identity() {
    // A tracker 1 mm and 0.01 degree from the machine frame, and the five random set-ups:
    // the test rejects the identity by far, and the run is `--frame estimate`'s.
    let kind = ErrorModelKind::Link6;
    let (ms, vs) = session(5, &errors_for(kind), 60);
    let near = Frame::from_rpy(0.0, 0.0, 0.01f64.to_radians(), Vec3::new(1e-3, 0.0, 0.0));
    for f in std::iter::once(near).chain((0..5).map(|s| random_frame(100 + s))) {
        let inv = f.inverse();
        let (ms_t, vs_t) = (inv.map_measurements(&ms), inv.map_measurements(&vs));
        let a = run_auto(kind, &ms_t, &vs_t);
        let test = a.frame.as_ref().unwrap().identity_test.clone().unwrap();
        assert!(!test.held && test.statistic > 1e3, "{test:?}");
        let e = run(kind, &ms_t, &vs_t, true);
        assert_eq!(a.calibration.estimate(), e.calibration.estimate());
    }
}

#[test]
fn full_fixes_the_conventions_parameters_and_estimates_the_frame() {
    let (ms, _) = session(5, &all_errors(), 60);
    let f = random_frame(7);
    let ms_t = f.inverse().map_measurements(&ms);
    let framed = FramedModel::new(
        ErrorModel::new(ErrorModelKind::Full, &Machine::links_nominal()).unwrap(),
        FrameMode::Estimate,
        &ms_t,
    )
    .unwrap();
    let model = framed.model();
    let c = tau_error::identify(model, &ms_t, &IdentifyOptions::default()).unwrap();
    let convention: Vec<&str> = c
        .fixed
        .iter()
        .filter(|p| p.reason.starts_with("defines the machine frame"))
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(
        convention,
        [
            "link1.base.y",
            "track1.origin.y",
            "track1.origin.z",
            "track1.dir.a",
            "track1.dir.b",
            "track1.encoder_offset"
        ]
    );
    for name in FRAME_PARAM_NAMES {
        let p = c.parameters.iter().find(|p| p.name == name).unwrap();
        assert!(!p.fixed && p.std.is_some(), "{name}");
    }
    // The frame takes the machine's six rigid motions: the rank is the machine frame's.
    let plain = ErrorModel::new(ErrorModelKind::Full, &Machine::links_nominal()).unwrap();
    let c0 = tau_error::identify(&plain, &ms, &IdentifyOptions::default()).unwrap();
    assert_eq!(c.rank, c0.rank);
}

#[test]
fn frame_jacobian_columns_match_central_differences() {
    let truth = links(perturbed_machine(3, &all_errors()));
    let poses = box_poses(4, 6);
    let ms = simulate(&truth, &poses, &Noise::isotropic(0.0, 0.0), 0).unwrap();
    for seed in 0..3 {
        let f = random_frame(200 + seed);
        let ms_t = f.inverse().map_measurements(&ms);
        for kind in [ErrorModelKind::Link6, ErrorModelKind::Full] {
            let model = ErrorModel::new(kind, &Machine::links_nominal())
                .unwrap()
                .with_frame(f);
            let mut x = model.nominal().to_vec();
            let mut rng = Rng::new(seed);
            for i in model.frame_indices() {
                x[i] += rng.uniform(-1e-3, 1e-3);
            }
            let kin = model.apply(&x).unwrap();
            for res in [ResidualKind::Joint, ResidualKind::Cartesian] {
                for m in &ms_t {
                    let pj = model.residual_jacobian(&kin, &x, m, res).unwrap();
                    let r0 = model.residual(&kin, &x, m, res).unwrap();
                    assert!((pj.residual - r0).amax() < 1e-15);
                    for i in model.frame_indices() {
                        let h = 1e-6;
                        let (mut xp, mut xm) = (x.clone(), x.clone());
                        xp[i] += h;
                        xm[i] -= h;
                        let fd = (model.residual(&kin, &xp, m, res).unwrap()
                            - model.residual(&kin, &xm, m, res).unwrap())
                            / (2.0 * h);
                        let an = Vec3::new(
                            pj.jacobian[(0, i)],
                            pj.jacobian[(1, i)],
                            pj.jacobian[(2, i)],
                        );
                        assert!(
                            (an - fd).amax() < 1e-6 * (1.0 + fd.amax()),
                            "{kind} {res} {}: {an} vs {fd}",
                            model.param_names()[i]
                        );
                    }
                }
            }
        }
    }
}

/// The robust identification with the frame estimated: a shot 2 mm off in a tracker frame
/// 20 m away is found and removed, the noise estimated is the simulated 10 um, the frame
/// convention still fixes the same machine-side parameters, the frame's six parameters are
/// estimated (no prior holds them: the start is only a registration at nominal), and the
/// calibration validates as the clean session's does.
#[test]
fn a_gross_shot_in_a_tracker_frame_is_removed_with_the_frame_estimated() {
    // `full`: its track parameters can mimic a rigid motion, so the convention fixes some.
    let kind = ErrorModelKind::Full;
    let (ms, vs) = session(7, &errors_for(kind), 60);
    let f = random_frame(200);
    let inv = f.inverse();
    let (mut ms_t, vs_t) = (inv.map_measurements(&ms), inv.map_measurements(&vs));
    let clean = run(kind, &ms_t, &vs_t, true);
    ms_t[10].tcp.x += 2e-3;
    let r = run(kind, &ms_t, &vs_t, true);
    let c = &r.calibration;
    let found: Vec<usize> = c.outliers.iter().map(|o| o.measurement).collect();
    assert_eq!(found, vec![11]);
    assert_eq!(c.measurements_used, 59);
    let t = c.noise_estimate.as_ref().unwrap().tracker_sigma_um;
    assert!((t / 10.0 - 1.0).abs() < 0.3, "{t}");
    let conv = |c: &tau_error::Calibration| -> Vec<String> {
        c.fixed
            .iter()
            .filter(|f| f.reason.starts_with("defines the machine frame"))
            .map(|f| f.name.clone())
            .collect()
    };
    assert!(!conv(c).is_empty());
    assert_eq!(conv(c), conv(&clean.calibration));
    for name in FRAME_PARAM_NAMES {
        let p = c.parameters.iter().find(|p| p.name == name).unwrap();
        assert!(!p.fixed && p.std.is_some(), "{name}");
    }
    // The estimated frame maps the validation shots where the clean fit's does, to within
    // the estimate's uncertainty (one shot of 60 left out).
    let frame = |r: &CalibrationRun| r.model.frame(&r.calibration.estimate());
    let (a, b) = (frame(&r), frame(&clean));
    for v in &vs_t {
        let d = (a.to_machine(&v.tcp) - b.to_machine(&v.tcp)).norm();
        assert!(d < 20e-6, "{d}");
    }
    let (va, vb) = (rms_after(&r), rms_after(&clean));
    assert!(relative(va, vb) < 0.05, "{va} {vb}");
}

#[test]
fn the_nominal_is_validated_in_its_own_registered_frame_for_every_model() {
    // The "before" figure of a session is the nominal machine on the validation shots mapped
    // by the closed-form registration of the calibration shots onto the nominal (the models'
    // frame at nominal), whatever the error model; the calibrated machine is validated in its
    // estimated frame. Independently: validate() of the nominal on the shots mapped by
    // the registration FramedModel starts the frame at.
    let (ms, vs) = session(7, &all_errors(), 60);
    let f = random_frame(7);
    let inv = f.inverse();
    let (ms, vs) = (inv.map_measurements(&ms), inv.map_measurements(&vs));
    let nominal = Machine::links_nominal();
    let start = FramedModel::new(
        ErrorModel::new(ErrorModelKind::Full, &nominal).unwrap(),
        FrameMode::Estimate,
        &ms,
    )
    .unwrap();
    let registered = start.model().frame(start.model().nominal());
    let want = tau_plan::validate(&nominal, &registered.map_measurements(&vs)).unwrap();
    let mut after = Vec::new();
    for kind in KINDS {
        let r = run(kind, &ms, &vs, true);
        let (before, calibrated) = r.validation.as_ref().unwrap();
        assert_eq!(before.rms_um, want.rms_um, "{kind}");
        assert_eq!(before.max_um, want.max_um, "{kind}");
        let est = r.model.frame(&r.calibration.estimate());
        let mapped = est.map_measurements(&vs);
        assert_eq!(
            calibrated.rms_um,
            tau_plan::validate(&r.calibrated, &mapped).unwrap().rms_um,
            "{kind}"
        );
        after.push(calibrated.rms_um);
    }
    // The models differ after calibration, not before.
    assert!(after[0] > 2.0 * after[2], "{after:?}");
}

#[test]
fn without_frame_undoes_with_frame() {
    for kind in KINDS {
        let plain = ErrorModel::new(kind, &Machine::links_nominal()).unwrap();
        let framed = plain.clone().with_frame(random_frame(3));
        assert_eq!(framed.len(), plain.len() + 6);
        let back = framed.without_frame();
        assert!(!back.has_frame() && back.frame_indices().is_empty());
        assert_eq!(back.param_names(), plain.param_names(), "{kind}");
        assert_eq!(back.nominal(), plain.nominal(), "{kind}");
        assert_eq!(back.frame(back.nominal()), Frame::identity());
    }
}

#[test]
fn a_tracker_mpe_weights_by_distance_and_travels_with_the_geometry_to_the_prediction() {
    // A tracker 4-9 m from the poses whose noise grows with distance: sigma = (15 um + 6 um/m
    // d) / 2, as --tracker-mpe 15um+6um/m states it; the shots in the tracker's frame.
    use tau_error::{TrackerMpe, TrackerNoise};
    use tau_pipeline::CalibrateSettings;
    use tau_plan::parse_geometry;
    let f = Frame::from_rpy(0.0, 0.0, 2.2, Vec3::new(-4.0, 5.5, 0.3));
    let truth = links(perturbed_machine(9, &all_errors()));
    let nominal = Machine::links_nominal();
    let region = Region::links_default();
    let c = Config::THESIS_DEFAULT;
    let poses =
        tau_error::workspace::random(&nominal, &region, 60, c, DEFAULT_MAX_CONDITION, 91).unwrap();
    let vposes =
        tau_error::workspace::random(&nominal, &region, 40, c, DEFAULT_MAX_CONDITION, 92).unwrap();
    let at_tracker = Noise {
        tracker: TrackerNoise::Distance {
            a: 7.5e-6,
            b: 3e-6,
            tracker: [f.translation.x, f.translation.y, f.translation.z],
        },
        // No encoder noise: the prediction's noise part below is then the tracker's alone.
        ..Noise::isotropic(0.0, 0.0)
    };
    let inv = f.inverse();
    let ms = inv.map_measurements(&simulate(&truth, &poses, &at_tracker, 93).unwrap());
    let vs = inv.map_measurements(&simulate(&truth, &vposes, &at_tracker, 94).unwrap());
    let settings = CalibrateSettings {
        error_model: Some(ErrorModelKind::Full),
        tracker_mpe: Some("15um+6um/m".parse::<TrackerMpe>().unwrap()),
        encoder_sigma_um: Some(0.0),
        ..CalibrateSettings::default()
    };
    settings.check().unwrap();
    let framed = FramedModel::new(
        settings.error_model(&nominal).unwrap(),
        FrameMode::Estimate,
        &ms,
    )
    .unwrap();
    let opts = settings.identify_options(framed.model()).unwrap();
    let r = calibrate(framed, &ms, Some(&vs), &opts).unwrap();
    // The right noise model: the variance factor is about 1. Measured on seeds 0-7: 1.07-1.33
    // (mean 1.23) with the class prior, which leaves the weakly seen parameters near nominal
    // and so a little more residual, 0.94-1.16 (mean 1.08) without it; an isotropic 20 um
    // gives 2.5-3.0 on the same data.
    let s2 = r.calibration.sigma2;
    assert!((0.7..1.5).contains(&s2), "{s2}");
    // The geometry file records the noise with the tracker where it stood in the machine
    // frame: the estimated frame's translation.
    let g = parse_geometry(&r.geometry_json(), tau_kin::AngleReading::Radians).unwrap();
    let cov = g.covariance.unwrap();
    let est = r.frame.as_ref().unwrap().frame();
    match cov.noise.unwrap().tracker {
        TrackerNoise::Distance { a, b, tracker } => {
            assert!(
                (a - 7.5e-6).abs() < 1e-18 && (b - 3e-6).abs() < 1e-18,
                "{a} {b}"
            );
            assert!((Vec3::from(tracker) - est.translation).norm() < 1e-12);
            // Where the tracker stood, to the machine frame's convention (track 1 and link 1's
            // base at nominal: millimetres from the true set-up here).
            let off = (est.translation - f.translation).norm();
            assert!(off < 0.05, "{off}");
        }
        other => panic!("{other:?}"),
    }
    // The prediction's noise part on the shots mapped into the machine frame, placed at the
    // frame's translation, against sigma(d_i) from the tracker-frame distances |p_i|:
    // sqrt(mean 3 sigma_i^2).
    let mapped = est.map_measurements(&vs);
    let want = (vs
        .iter()
        .map(|m| 3.0 * (0.5 * (15e-6 + 6e-6 * m.tcp.norm())).powi(2))
        .sum::<f64>()
        / vs.len() as f64)
        .sqrt()
        * 1e6;
    let p = tau_plan::predict_calibrated_validation_in(
        &g.machine,
        &cov,
        &mapped,
        None,
        tau_plan::Placement::Frame {
            tracker: est.translation,
        },
    )
    .unwrap();
    let got = p.predicted_noise_rms_um.unwrap();
    assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
    eprintln!(
        "mpe: sigma2 {s2:.3}, validated {:.2} um, predicted {:.2} um (noise {got:.2} um)",
        rms_after(&r),
        p.predicted_rms_um.unwrap()
    );
}
