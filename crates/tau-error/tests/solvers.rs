//! The solvers other than LM, restarts, determinism for any thread count, errors and
//! warnings, the result file's fields and the calibrated geometry file.

use crate::common::*;
use tau_data::Measurement;
use tau_error::identify;
use tau_error::simulate;
use tau_error::{
    Calibration, ErrorModel, ErrorModelKind, IdentifyError, IdentifyOptions, Noise, Perturbation,
    ResidualKind, SolverKind, perturbed_machine,
};
use tau_kin::Machine;
use tau_kin::{AngleReading, ThesisModel, Vec3};
use tau_opt::ComplexOptions;

fn thesis_setup(seed: u64) -> (ErrorModel, Vec<Measurement>, [f64; 3]) {
    let (truth, want) = thesis_perturbed(seed, 2e-3);
    let poses = thesis_poses(&truth, seed + 1, 15);
    let ms = simulate(&Machine::Thesis(truth), &poses, &Noise::none(), 0).unwrap();
    let model = ErrorModel::new(
        ErrorModelKind::Thesis3,
        &Machine::Thesis(ThesisModel::thesis(AngleReading::Radians)),
    )
    .unwrap();
    (model, ms, want)
}

/// The thesis's fitness written out: sum over actuators of the per-actuator RMS.
fn fitness(cal: &Calibration) -> f64 {
    let n = cal.residuals_after.len() as f64;
    (0..3)
        .map(|a| (cal.residuals_after.iter().map(|r| r[a] * r[a]).sum::<f64>() / n).sqrt())
        .sum()
}

#[test]
fn complex_minimises_the_thesis_fitness_inside_the_bounds() {
    let (model, ms, want) = thesis_setup(3);
    let opts = IdentifyOptions {
        solver: SolverKind::Complex,
        restarts: 4,
        seed: 7,
        complex: ComplexOptions {
            max_evaluations: 3000,
            ..ComplexOptions::default()
        },
        ..IdentifyOptions::default()
    };
    let cal = identify(&model, &ms, &opts).unwrap();
    assert_eq!(cal.stats.runs, 4);
    assert_eq!(cal.stats.run_values.len(), 4);
    assert!((cal.stats.value - fitness(&cal)).abs() < 1e-15);
    assert_eq!(cal.stats.value, cal.stats.run_values[cal.stats.best_run]);
    for (p, w) in cal.parameters.iter().zip(want) {
        assert!((p.estimate - p.nominal).abs() <= 0.02);
        // A direct search gets near, not onto, the minimum.
        assert!(
            (p.estimate - w).abs() < 2e-4,
            "{}: {} vs {w}",
            p.name,
            p.estimate
        );
    }
    assert!(cal.rms_after < 0.05 * cal.rms_before);
}

#[test]
fn hybrid_and_lm_restarts_recover_the_truth() {
    let (model, ms, want) = thesis_setup(4);
    for opts in [
        IdentifyOptions {
            solver: SolverKind::Hybrid,
            restarts: 2,
            ..IdentifyOptions::default()
        },
        IdentifyOptions {
            solver: SolverKind::Lm,
            restarts: 3,
            seed: 5,
            residual: ResidualKind::Cartesian,
            ..IdentifyOptions::default()
        },
    ] {
        let cal = identify(&model, &ms, &opts).unwrap();
        for (p, w) in cal.parameters.iter().zip(want) {
            assert!(
                (p.estimate - w).abs() < 1e-9,
                "{:?}: {} vs {w}",
                opts.solver,
                p.estimate
            );
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let e = Perturbation {
        length: 2e-3,
        encoder_offset: 0.5e-3,
        ..Perturbation::default()
    };
    let truth = links(perturbed_machine(8, &e));
    let ms = simulate(&truth, &box_poses(9, 30), &Noise::isotropic(10e-6, 1e-6), 3).unwrap();
    let model = ErrorModel::new(ErrorModelKind::Link6Enc, &Machine::links_nominal()).unwrap();
    let opts = IdentifyOptions {
        restarts: 4,
        seed: 11,
        ..IdentifyOptions::default()
    };
    let run = |threads: usize| -> Calibration {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| identify(&model, &ms, &opts).unwrap())
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn too_few_measurements_and_unreachable_ones_are_errors() {
    let model = ErrorModel::new(ErrorModelKind::Link6, &Machine::links_nominal()).unwrap();
    let truth = Machine::links_nominal();
    let ms = simulate(&truth, &box_poses(1, 2), &Noise::none(), 0).unwrap();
    match identify(&model, &ms, &IdentifyOptions::default()) {
        Err(IdentifyError::TooFewMeasurements {
            measurements: 2,
            residuals: 6,
            parameters: 6,
            needed: 3,
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
    let mut ms = simulate(&truth, &box_poses(1, 10), &Noise::none(), 0).unwrap();
    ms[4].tcp = Vec3::new(1.0, 0.2, 3.0);
    ms[4].id = Some("P5".to_string());
    let e = identify(&model, &ms, &IdentifyOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("measurement 5 (id P5): the nominal machine cannot"),
        "{e}"
    );
    assert!(matches!(
        identify(&model, &[], &IdentifyOptions::default()),
        Err(IdentifyError::NoMeasurements)
    ));
    let thesis = Machine::Thesis(ThesisModel::thesis(AngleReading::Radians));
    let e = ErrorModel::new(ErrorModelKind::Link6, &thesis).unwrap_err();
    assert_eq!(
        e.to_string(),
        "error model `link6` needs the links kinematics, but the geometry is a thesis geometry"
    );
}

#[test]
fn a_rank_deficient_pose_set_is_a_warning_naming_the_fixed_parameters() {
    // One pose measured ten times: three residual directions for six lengths.
    let truth = links(perturbed_machine(
        2,
        &Perturbation {
            length: 2e-3,
            ..Perturbation::default()
        },
    ));
    let one = box_poses(3, 1);
    let poses: Vec<_> = (0..10).map(|_| one[0]).collect();
    let ms = simulate(&truth, &poses, &Noise::none(), 4).unwrap();
    let model = ErrorModel::new(ErrorModelKind::Link6, &Machine::links_nominal()).unwrap();
    let cal = identify(&model, &ms, &IdentifyOptions::default()).unwrap();
    assert_eq!(cal.rank, 3);
    assert_eq!(cal.fixed.len(), 3);
    for f in &cal.fixed {
        assert!(
            f.reason.starts_with("linear combination of"),
            "{}",
            f.reason
        );
        assert!(
            cal.warnings
                .iter()
                .any(|w| w.contains(&format!("`{}`", f.name))),
            "{:?}",
            cal.warnings
        );
        let p = cal.parameters.iter().find(|p| p.name == f.name).unwrap();
        assert!(p.fixed && p.std.is_none() && p.estimate == p.nominal);
    }
    // With tracker noise the ten TCPs differ by micrometres: numerically rank 6, but the
    // standard deviations are huge, and each such parameter is a warning. (With the
    // documented 2 mm prior on the lengths: the estimated one narrows the scale to what these
    // data show, about 1 mm, and with it the posterior standard deviations to the limit.)
    let ms = simulate(&truth, &poses, &Noise::isotropic(1e-6, 1e-6), 4).unwrap();
    let documented = IdentifyOptions {
        prior: tau_error::PriorKind::Documented,
        ..IdentifyOptions::default()
    };
    let cal = identify(&model, &ms, &documented).unwrap();
    let poor: Vec<&String> = cal
        .parameters
        .iter()
        .filter(|p| p.fixed || p.std.is_none_or(|s| s > 1e-3))
        .map(|p| &p.name)
        .collect();
    assert!(poor.len() >= 3, "{:?}", cal.parameters);
    for name in poor {
        assert!(
            cal.warnings
                .iter()
                .any(|w| w.contains(&format!("`{name}`"))),
            "{name}: {:?}",
            cal.warnings
        );
    }
}

#[test]
fn the_result_file_has_the_issue_fields_and_the_geometry_round_trips() {
    let e = Perturbation {
        length: 2e-3,
        encoder_offset: 0.5e-3,
        ..Perturbation::default()
    };
    // Seeds 5..=11 once failed the exact geometry round trip at the end (a float parser that
    // read the shortest decimal of a double one ulp off); serde_json's `float_roundtrip` reads
    // them exactly.
    for seed in 5..=12 {
        round_trip_case(seed, &e);
    }
}

fn round_trip_case(seed: u64, e: &Perturbation) {
    let truth = links(perturbed_machine(seed, e));
    let ms = simulate(&truth, &box_poses(6, 20), &Noise::isotropic(5e-6, 1e-6), 1).unwrap();
    let model = ErrorModel::new(ErrorModelKind::Link6Enc, &Machine::links_nominal()).unwrap();
    let cal = identify(&model, &ms, &IdentifyOptions::default()).unwrap();
    let v: serde_json::Value = serde_json::to_value(&cal).unwrap();
    assert_eq!(v["error_model"], "link6-enc");
    assert_eq!(v["solver"], "lm");
    assert_eq!(v["residual"], "joint");
    assert_eq!(v["rank"], 9);
    assert!(v["fixed"].as_array().unwrap().is_empty());
    assert!(v["rms_before"].as_f64().unwrap() > v["rms_after"].as_f64().unwrap());
    let p = &v["parameters"][6];
    assert_eq!(p["name"], "track1.encoder_offset");
    for k in ["nominal", "estimate", "std"] {
        assert!(p[k].is_f64(), "{k}: {p}");
    }
    let back: Calibration = serde_json::from_value(v).unwrap();
    assert_eq!(back, cal);
    // The calibrated geometry file carries the encoder offsets and reads back.
    let kin = cal.kinematics(&model).unwrap();
    let text = kin.to_json_string();
    let again = Machine::from_json_str(&text, AngleReading::Radians).unwrap();
    let (a, b) = (kin.as_links().unwrap(), again.as_links().unwrap());
    assert_eq!(a.geometry(), b.geometry());
    for arm in 0..3 {
        assert_eq!(
            b.geometry().tracks[arm].encoder_offset,
            cal.parameters[6 + arm].estimate
        );
    }
}
