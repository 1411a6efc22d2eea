//! The TCP prediction against independent derivations: sensitivities by finite differences
//! of the forward kinematics, closed forms of the predicted errors, the geometry file's
//! covariance read back exactly, and planning to a target validated on simulated machines.

use nalgebra::DMatrix;
use tau_data::{Measurement, PoseSpec};
use tau_error::Perturbation;
use tau_error::Region;
use tau_error::identify;
use tau_error::simulate;
use tau_error::{ErrorModel, ErrorModelKind, IdentifyOptions, Noise, perturbed_machine};
use tau_kin::links::LinkModel;
use tau_kin::{AngleReading, Config, Machine, Vec3};
use tau_plan::ParameterCovariance;
use tau_plan::validate;
use tau_plan::{CovarianceBlock, machine_parameters};
use tau_plan::{DEFAULT_GRID_COUNTS, pose_sensitivity, workspace_grid};
use tau_plan::{PlanError, plan_to_target, predict_validation, predict_workspace};
use tau_plan::{geometry_json, geometry_text, parse_geometry};

fn poses(kin: &Machine, n: usize, seed: u64) -> Vec<PoseSpec> {
    tau_error::workspace::random(
        kin,
        &Region::links_default(),
        n,
        Config::default(),
        100.0,
        seed,
    )
    .unwrap()
}

/// `FK(readings; model.apply(x))`, the FK solution nearest `near`.
fn fk_at(model: &ErrorModel, x: &[f64], readings: &Vec3, config: Config, near: &Vec3) -> Vec3 {
    let kin = model.apply(x).unwrap();
    kin.fk(&kin.positions_from_readings(readings), config, near)
        .unwrap()
}

fn check_against_finite_differences(model: &ErrorModel, pose: &PoseSpec) {
    let x = model.nominal().to_vec();
    let kin = model.apply(&x).unwrap();
    let s = pose_sensitivity(model, &kin, &x, pose).unwrap();
    let q = kin.ik(&pose.tcp, pose.config).unwrap();
    let readings = kin.encoder_readings(&q);
    assert!(
        (s.tcp - pose.tcp).norm() < 1e-9,
        "{}",
        (s.tcp - pose.tcp).norm()
    );
    let h = 1e-6;
    for i in 0..model.len() {
        let (mut up, mut down) = (x.clone(), x.clone());
        up[i] += h;
        down[i] -= h;
        let fd = (fk_at(model, &up, &readings, pose.config, &pose.tcp)
            - fk_at(model, &down, &readings, pose.config, &pose.tcp))
            / (2.0 * h);
        let col = s.dt_dx.column(i);
        let err = (Vec3::new(col[0], col[1], col[2]) - fd).norm();
        assert!(
            err < 1e-6 * (1.0 + fd.norm()),
            "{} `{}`: analytic {col:?}, finite difference {fd:?}",
            model.name(),
            model.param_names()[i]
        );
    }
    for a in 0..3 {
        let mut up = readings;
        let mut down = readings;
        up[a] += h;
        down[a] -= h;
        let fd = (fk_at(model, &x, &up, pose.config, &pose.tcp)
            - fk_at(model, &x, &down, pose.config, &pose.tcp))
            / (2.0 * h);
        assert!((s.dt_dq.column(a) - fd).norm() < 1e-6 * (1.0 + fd.norm()));
    }
}

#[test]
fn tcp_sensitivities_are_the_finite_differences_of_the_forward_kinematics() {
    let links = Machine::links_nominal();
    // A perturbed machine, so that the platform turns and no column is degenerate.
    let errors = Perturbation {
        length: 2e-3,
        joint: 1e-3,
        encoder_offset: 0.5e-3,
        ..Perturbation::default()
    };
    let perturbed = Machine::Links(LinkModel::new(perturbed_machine(4, &errors)).unwrap());
    for kin in [&links, &perturbed] {
        for kind in [
            ErrorModelKind::Link6Enc,
            ErrorModelKind::Arm3,
            ErrorModelKind::Full,
        ] {
            let model = ErrorModel::new(kind, kin).unwrap();
            for p in poses(kin, 3, 7) {
                check_against_finite_differences(&model, &p);
            }
        }
    }
    let thesis = Machine::thesis(AngleReading::Radians);
    let model = ErrorModel::new(ErrorModelKind::Thesis3, &thesis).unwrap();
    for t in [Vec3::new(1.4, 0.2, 1.1), Vec3::new(1.2, 0.1, 1.0)] {
        check_against_finite_differences(&model, &PoseSpec::new(t, Config::default()));
    }
}

#[test]
fn every_parameter_of_the_error_models_moves_the_machine() {
    let kin = Machine::links_nominal();
    for kind in [
        ErrorModelKind::Arm3,
        ErrorModelKind::Link6,
        ErrorModelKind::Link6Enc,
        ErrorModelKind::Full,
    ] {
        let model = ErrorModel::new(kind, &kin).unwrap();
        let all: Vec<usize> = (0..model.len()).collect();
        assert_eq!(machine_parameters(&model, model.nominal()), all, "{kind}");
    }
}

fn diagonal_block(indices: Vec<usize>, variances: &[f64]) -> CovarianceBlock {
    let k = indices.len();
    CovarianceBlock {
        indices,
        matrix: DMatrix::from_fn(k, k, |r, c| if r == c { variances[r] } else { 0.0 }),
        left_out: Vec::new(),
    }
}

#[test]
fn predicted_tcp_error_is_the_closed_form_of_a_diagonal_covariance() {
    let kin = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6Enc, &kin).unwrap();
    let x = model.nominal().to_vec();
    let ps = poses(&kin, 5, 3);
    // Variances of L1 and track2.encoder_offset: (3 um)^2 and (5 um)^2.
    let (i, j) = (0, model.index_of("track2.encoder_offset").unwrap());
    let block = diagonal_block(vec![i, j], &[9e-12, 25e-12]);
    let w = predict_workspace(&model, &x, &block, &ps).unwrap();
    let mut sum = 0.0;
    for (p, got) in ps.iter().zip(&w.per_pose) {
        let s = pose_sensitivity(&model, &kin, &x, p).unwrap();
        // trace(A C A^T) = sum_k C_kk |A_k|^2 for a diagonal C.
        let want =
            9e-12 * s.dt_dx.column(i).norm_squared() + 25e-12 * s.dt_dx.column(j).norm_squared();
        assert!((got.std_um - want.sqrt() * 1e6).abs() < 1e-9 * got.std_um);
        for a in 0..3 {
            let wa = 9e-12 * s.dt_dx[(a, i)].powi(2) + 25e-12 * s.dt_dx[(a, j)].powi(2);
            assert!((got.per_axis_std_um[a] - wa.sqrt() * 1e6).abs() < 1e-9);
        }
        sum += want;
    }
    assert!((w.rms_um - (sum / 5.0).sqrt() * 1e6).abs() < 1e-9);
    // An encoder offset moves the TCP as a reading does: dt/de = -dt/dq column.
    let s = pose_sensitivity(&model, &kin, &x, &ps[0]).unwrap();
    assert!((s.dt_dx.column(j) + s.dt_dq.column(1)).norm() < 1e-12);
}

#[test]
fn predicted_validation_noise_part_is_the_closed_form_of_the_shots_noise() {
    let kin = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &kin).unwrap();
    let x = model.nominal().to_vec();
    let ms = simulate(&kin, &poses(&kin, 8, 5), &Noise::none(), 0).unwrap();
    let none = diagonal_block(Vec::new(), &[]);
    // Tracker noise alone: 3 sigma_t^2 per shot, so sqrt(3) sigma_t.
    let p =
        predict_validation(&model, &x, &none, &ms, Some(&Noise::isotropic(10e-6, 0.0))).unwrap();
    assert!((p.predicted_noise_rms_um.unwrap() - 3f64.sqrt() * 10.0).abs() < 1e-9);
    assert_eq!(p.predicted_estimation_rms_um, 0.0);
    assert_eq!(p.predicted_rms_um, p.predicted_noise_rms_um);
    // Encoder noise alone: var_q |dt/dq|_F^2 per shot.
    let enc =
        predict_validation(&model, &x, &none, &ms, Some(&Noise::isotropic(0.0, 2e-6))).unwrap();
    let mut want = 0.0;
    for m in &ms {
        let s = tau_plan::tcp_sensitivity(&model, &kin, &x, m).unwrap();
        want += 4e-12 * s.dt_dq.norm_squared();
    }
    let want_um = (want / ms.len() as f64).sqrt() * 1e6;
    assert!((enc.predicted_noise_rms_um.unwrap() - want_um).abs() < 1e-9);
    // Both parts add in squares; no noise given: no noise part and no total.
    let block = diagonal_block(vec![1], &[16e-12]);
    let both =
        predict_validation(&model, &x, &block, &ms, Some(&Noise::isotropic(10e-6, 0.0))).unwrap();
    let total = both
        .predicted_estimation_rms_um
        .hypot(both.predicted_noise_rms_um.unwrap());
    assert!((both.predicted_rms_um.unwrap() - total).abs() < 1e-12);
    let unknown = predict_validation(&model, &x, &block, &ms, None).unwrap();
    assert_eq!(unknown.predicted_rms_um, None);
    assert_eq!(
        unknown.predicted_estimation_rms_um,
        both.predicted_estimation_rms_um
    );
}

/// A seeded link6 machine (length errors of up to 2 mm) and the noise of the tests.
fn truth_and_noise(seed: u64) -> (Machine, Noise) {
    let errors = Perturbation {
        length: 2e-3,
        ..Perturbation::default()
    };
    let truth = Machine::Links(LinkModel::new(perturbed_machine(seed, &errors)).unwrap());
    (truth, Noise::isotropic(10e-6, 1e-6))
}

/// A calibration of a seeded link6 machine from 20 shots with a noise model.
fn calibrated(seed: u64) -> (Machine, ParameterCovariance) {
    let nominal = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
    let (truth, noise) = truth_and_noise(seed);
    let ms = simulate(&truth, &poses(&nominal, 20, seed), &noise, seed).unwrap();
    let opts = IdentifyOptions {
        noise: Some(noise),
        ..IdentifyOptions::default()
    };
    let cal = identify(&model, &ms, &opts).unwrap();
    let cov = ParameterCovariance::from_calibration(&cal).unwrap();
    // The covariance is std_i corr_ij std_j of the calibration's own figures.
    for (a, p) in cov.parameters.iter().enumerate() {
        let i = model.index_of(p).unwrap();
        let sa = cal.parameters[i].std.unwrap();
        assert!((cov.matrix[a][a].sqrt() - sa).abs() <= 1e-15 * sa);
    }
    (cal.kinematics(&model).unwrap(), cov)
}

#[test]
fn the_geometry_file_carries_the_covariance_and_reads_back_exactly() {
    let (machine, cov) = calibrated(3);
    let plain = machine.to_json_string();
    let text = geometry_json(&machine, Some(&cov));
    // The geometry's own text is unchanged before the new last field.
    let head = plain.trim_end().strip_suffix('}').unwrap().trim_end();
    assert!(text.starts_with(head), "{text}");
    assert_eq!(geometry_json(&machine, None), plain);
    let back = parse_geometry(&text, AngleReading::Radians).unwrap();
    assert_eq!(back.covariance.as_ref(), Some(&cov));
    assert_eq!(back.machine.to_json_string(), plain);
    // A file without the field reads as tau-kin reads it.
    let old = parse_geometry(&plain, AngleReading::Radians).unwrap();
    assert!(old.covariance.is_none());
    assert_eq!(old.machine.to_json_string(), plain);
    assert_eq!(geometry_text(&plain), plain);
    let stripped = Machine::from_json_str(&geometry_text(&text), AngleReading::Radians).unwrap();
    assert_eq!(stripped.to_json_string(), plain);
}

#[test]
fn a_geometry_file_written_before_the_renaming_reads_under_the_current_names() {
    let (machine, cov) = calibrated(3);
    assert_eq!(cov.parameters[0], "link1.length");
    let old_names = ["L1", "L2_1", "L2_2", "L3_1", "L3_2", "L3_3"];
    let mut old = cov.clone();
    old.parameters = old_names.iter().map(|s| s.to_string()).collect();
    let text = geometry_json(&machine, Some(&old));
    assert!(text.contains("\"L2_1\""), "{text}");
    let back = parse_geometry(&text, AngleReading::Radians).unwrap();
    assert_eq!(back.covariance.as_ref(), Some(&cov));
    // ... and predicts as the file with the current names.
    let model = ErrorModel::new(ErrorModelKind::Link6, &Machine::links_nominal()).unwrap();
    let x = model.nominal().to_vec();
    let a = back.covariance.unwrap().block(&model, &x).unwrap();
    let b = cov.block(&model, &x).unwrap();
    assert_eq!(a, b);
    assert!(a.left_out.is_empty());
}

#[test]
fn a_bad_covariance_names_its_field() {
    let (machine, cov) = calibrated(3);
    let cases: Vec<(ParameterCovariance, &str)> = vec![
        {
            let mut c = cov.clone();
            c.matrix[0][1] += 1e-9;
            (c, "`covariance.matrix[0][1]` is")
        },
        {
            let mut c = cov.clone();
            c.matrix[2][2] = -1.0;
            (
                c,
                "`covariance.matrix[2][2]` (the variance of `link3.length`) must be finite and not \
                 negative",
            )
        },
        {
            let mut c = cov.clone();
            c.matrix.pop();
            (c, "`covariance.matrix` has 5 rows, for 6 parameters")
        },
        {
            let mut c = cov.clone();
            c.parameters[1] = "link1.length".into();
            (c, "`covariance.parameters[1]` repeats \"link1.length\"")
        },
        {
            // `L1`, link 1's length under its name before the renaming, is that one too.
            let mut c = cov.clone();
            c.parameters[1] = "L1".into();
            (c, "`covariance.parameters[1]` repeats \"link1.length\"")
        },
        {
            let mut c = cov.clone();
            c.units[0] = "mm".into();
            (c, "`covariance.units[0]` must be \"m\" or \"rad\"")
        },
    ];
    for (c, want) in cases {
        let e = parse_geometry(&geometry_json(&machine, Some(&c)), AngleReading::Radians)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{e}\nwanted: {want}");
    }
    let text = geometry_json(&machine, Some(&cov)).replace("\"link6\"", "\"link7\"");
    let e = parse_geometry(&text, AngleReading::Radians)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`covariance` is not a parameter covariance: unknown variant `link7`"),
        "{e}"
    );
    let text = geometry_json(&machine, Some(&cov)).replace("\"link6\"", "\"thesis3\"");
    let e = parse_geometry(&text, AngleReading::Radians)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`covariance.error_model` `thesis3` needs the thesis kinematics"),
        "{e}"
    );
}

#[test]
fn covariance_parameters_the_model_does_not_have_are_left_out_by_name() {
    let (machine, mut cov) = calibrated(5);
    let model = ErrorModel::new(cov.error_model, &machine).unwrap();
    let x = model.nominal().to_vec();
    let full = cov.block(&model, &x).unwrap();
    // A seventh parameter (a measurement frame's, say), correlated with L1.
    let n = cov.parameters.len();
    cov.parameters.push("frame.x".into());
    cov.units.push("m".into());
    for (a, row) in cov.matrix.iter_mut().enumerate() {
        row.push(if a == 0 { 1e-12 } else { 0.0 });
    }
    let mut last = vec![0.0; n + 1];
    last[0] = 1e-12;
    last[n] = 4e-12;
    cov.matrix.push(last);
    cov.check("covariance").unwrap();
    let block = cov.block(&model, &x).unwrap();
    assert_eq!(block.left_out, vec!["frame.x".to_string()]);
    assert_eq!(block.indices, full.indices);
    assert_eq!(block.matrix, full.matrix);
}

#[test]
fn planning_to_a_target_stops_at_the_first_set_below_it_and_refuses_an_unreachable_one() {
    let nominal = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
    let region = Region::links_default();
    let candidates = poses(&nominal, 200, 1);
    let grid = workspace_grid(
        &nominal,
        &region,
        DEFAULT_GRID_COUNTS,
        Config::default(),
        100.0,
    )
    .unwrap();
    let noise = Noise::isotropic(10e-6, 1e-6);
    let kind = tau_error::ResidualKind::Joint;
    let p = plan_to_target(&model, &candidates, &grid, kind, &noise, 5.0).unwrap();
    assert!(p.predicted_rms_um <= 5.0);
    assert_eq!(p.trace_um.len(), p.poses.len());
    // The set before the last pose did not reach the target.
    let before = p.trace_um[p.trace_um.len() - 2];
    assert!(before.is_none_or(|v| v > 5.0), "{before:?}");
    assert_eq!(*p.trace_um.last().unwrap(), Some(p.predicted_rms_um));
    // The same figure as tau validate computes it from a calibration's covariance at the
    // chosen poses, divided by its variance factor: (J^T W J)^-1 by the identification's
    // statistics. Measurements of the nominal machine, so that the estimate is nominal to
    // within the noise (with 2 mm errors the figure moves by about 2 %).
    let ms = simulate(&nominal, &p.pose_specs(), &noise, 9).unwrap();
    // Without a prior: the planner's figure is least squares' (an estimated prior would
    // shrink the lengths of this nominal machine, rightly, and the covariance with them).
    let opts = IdentifyOptions {
        noise: Some(noise),
        prior: tau_error::PriorKind::Off,
        ..IdentifyOptions::default()
    };
    let cal = identify(&model, &ms, &opts).unwrap();
    let machine = cal.kinematics(&model).unwrap();
    let cov = ParameterCovariance::from_calibration(&cal).unwrap();
    let around = ErrorModel::new(cov.error_model, &machine).unwrap();
    let x = around.nominal().to_vec();
    let mut block = cov.block(&around, &x).unwrap();
    block.matrix /= cov.sigma2;
    let w = predict_workspace(&around, &x, &block, &grid).unwrap();
    let ratio = w.rms_um / p.predicted_rms_um;
    assert!((ratio - 1.0).abs() < 1e-3, "{ratio}");
    let e = plan_to_target(&model, &candidates, &grid, kind, &noise, 0.1).unwrap_err();
    match e {
        PlanError::TargetUnreachable {
            reached_um,
            candidates: c,
            ..
        } => {
            assert_eq!(c, 200);
            assert!(reached_um > 0.1 && reached_um < p.predicted_rms_um);
        }
        other => panic!("{other}"),
    }
}

#[test]
fn a_plan_to_a_target_reaches_it_when_validated_on_simulated_machines() {
    let nominal = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
    let region = Region::links_default();
    let candidates = poses(&nominal, 200, 2);
    let grid = workspace_grid(
        &nominal,
        &region,
        DEFAULT_GRID_COUNTS,
        Config::default(),
        100.0,
    )
    .unwrap();
    let noise = Noise::isotropic(10e-6, 1e-6);
    let target = 4.0;
    let p = plan_to_target(
        &model,
        &candidates,
        &grid,
        tau_error::ResidualKind::Joint,
        &noise,
        target,
    )
    .unwrap();
    let chosen = p.pose_specs();
    let opts = IdentifyOptions {
        noise: Some(noise),
        ..IdentifyOptions::default()
    };
    // 200 seeded machines: the RMS over them of the true TCP error over the grid (the
    // validation of noise-free shots of the true machine at the grid poses).
    let reps = 200;
    let squares: Vec<f64> = (0..reps)
        .map(|r| {
            let (truth, _) = truth_and_noise(500 + r);
            let ms: Vec<Measurement> = simulate(&truth, &chosen, &noise, r).unwrap();
            let cal = identify(&model, &ms, &opts).unwrap();
            let exact = simulate(&truth, &grid, &Noise::none(), 0).unwrap();
            validate(&cal.kinematics(&model).unwrap(), &exact)
                .unwrap()
                .rms_um
                .powi(2)
        })
        .collect();
    let n = reps as f64;
    let mean = squares.iter().sum::<f64>() / n;
    let se = (squares.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    let measured = mean.sqrt();
    eprintln!(
        "{} poses, predicted {:.3} um, measured {measured:.3} um (mean square {mean:.3} +- {se:.3} \
         um^2) over {reps} machines",
        chosen.len(),
        p.predicted_rms_um
    );
    // The target is met in expectation: the measured mean square is at most the target's
    // square to within three of its standard errors, and agrees with the prediction.
    assert!(mean <= target * target + 3.0 * se, "{measured} um");
    assert!(
        (0.85..=1.15).contains(&(measured / p.predicted_rms_um)),
        "{measured} um"
    );
}

/// Without a stated noise the calibration estimates it (variance components), and the
/// prediction's noise part takes that estimate through `calibration_noise`: about the
/// simulated 10 um tracker noise (80 shots, some 200 redundant residuals: the estimate's
/// relative scatter is about `1 / sqrt(2 r)`, 5 %), and exactly the closed form of the
/// estimated noise.
#[test]
fn the_predicted_noise_part_uses_the_calibrations_estimated_noise() {
    let nominal = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
    let (truth, noise) = truth_and_noise(11);
    let ms = simulate(&truth, &poses(&nominal, 80, 11), &noise, 11).unwrap();
    let cal = identify(&model, &ms, &IdentifyOptions::default()).unwrap();
    let est = cal.noise_estimate.clone().unwrap();
    assert_eq!(est.source, tau_error::NoiseSource::Estimated);
    let cov = ParameterCovariance::from_calibration(&cal).unwrap();
    let used = tau_plan::calibration_noise(&cov).unwrap();
    let sigma_t = used.tracker_sigma_at(&Vec3::zeros());
    assert!((sigma_t * 1e6 - est.tracker_sigma_um).abs() < 1e-9);
    assert!(
        (sigma_t / 10e-6 - 1.0).abs() < 0.2,
        "estimated tracker sigma {} um",
        sigma_t * 1e6
    );
    let calibrated = cal.kinematics(&model).unwrap();
    let cmodel = ErrorModel::new(ErrorModelKind::Link6, &calibrated).unwrap();
    let x = cmodel.nominal().to_vec();
    let val = simulate(&truth, &poses(&nominal, 12, 12), &noise, 12).unwrap();
    let none = diagonal_block(Vec::new(), &[]);
    let p = predict_validation(&cmodel, &x, &none, &val, Some(&used)).unwrap();
    let mut want = 0.0;
    for m in &val {
        let s = tau_plan::tcp_sensitivity(&cmodel, &calibrated, &x, m).unwrap();
        want += 3.0 * sigma_t * sigma_t + used.encoder_variance() * s.dt_dq.norm_squared();
    }
    let want_um = (want / val.len() as f64).sqrt() * 1e6;
    assert!((p.predicted_noise_rms_um.unwrap() - want_um).abs() < 1e-9 * want_um);
}

#[test]
fn a_registered_prediction_leaves_out_the_rigid_motion_of_the_dense_form() {
    // Independently, with dense matrices: S stacks the 3 x k TCP sensitivities A_i of n
    // shots, B the rigid motion's derivatives [I, -[t_i]x], P = B (B^T B)^-1 B^T; the
    // estimation part is trace((I - P) S C S^T (I - P)) / n. 300 shots: more than one of the
    // prediction's partial sums.
    let kin = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Full, &kin).unwrap();
    let x = model.nominal().to_vec();
    let ms = simulate(&kin, &poses(&kin, 300, 9), &Noise::none(), 0).unwrap();
    let indices: Vec<usize> = machine_parameters(&model, &x)
        .into_iter()
        .take(12)
        .collect();
    let k = indices.len();
    // A covariance with correlations: L L^T, L lower triangular, entries of (10 um)^2 scale.
    let l = DMatrix::from_fn(k, k, |r, c| {
        if c <= r {
            1e-5 * (1.0 + ((3 * r + 7 * c) % 5) as f64) / 5.0
        } else {
            0.0
        }
    });
    let block = CovarianceBlock {
        indices: indices.clone(),
        matrix: &l * l.transpose(),
        left_out: Vec::new(),
    };
    let n = ms.len();
    let mut s = DMatrix::zeros(3 * n, k);
    let mut b = DMatrix::zeros(3 * n, 6);
    for (i, m) in ms.iter().enumerate() {
        let sens = tau_plan::tcp_sensitivity(&model, &kin, &x, m).unwrap();
        let t = sens.tcp;
        for a in 0..3 {
            for (c, &j) in indices.iter().enumerate() {
                s[(3 * i + a, c)] = sens.dt_dx[(a, j)];
            }
            b[(3 * i + a, a)] = 1.0;
        }
        // d + w x t: rows x, y, z of the rotation part.
        b[(3 * i, 4)] = t.z;
        b[(3 * i, 5)] = -t.y;
        b[(3 * i + 1, 3)] = -t.z;
        b[(3 * i + 1, 5)] = t.x;
        b[(3 * i + 2, 3)] = t.y;
        b[(3 * i + 2, 4)] = -t.x;
    }
    let btb = (b.transpose() * &b).try_inverse().unwrap();
    let m = &s - &b * (btb * (b.transpose() * &s));
    let dense = ((&m * &block.matrix * m.transpose()).trace() / n as f64).sqrt() * 1e6;
    let full = ((&s * &block.matrix * s.transpose()).trace() / n as f64).sqrt() * 1e6;
    let noise = Noise::isotropic(10e-6, 1e-6);
    let at = |placement| {
        tau_plan::predict_validation_in(&model, &x, &block, &ms, Some(&noise), placement).unwrap()
    };
    use tau_plan::Placement;
    let (machine, framed, registered) = (
        at(Placement::Machine),
        at(Placement::Frame {
            tracker: Vec3::zeros(),
        }),
        at(Placement::Registered {
            tracker: Vec3::zeros(),
        }),
    );
    assert!((machine.predicted_estimation_rms_um / full - 1.0).abs() < 1e-9);
    for p in [&framed, &registered] {
        assert!(
            (p.predicted_estimation_rms_um / dense - 1.0).abs() < 1e-7,
            "{} vs {dense}",
            p.predicted_estimation_rms_um
        );
    }
    // The rigid part is a real share of this covariance, so the test tells the two apart.
    assert!(dense < 0.9 * full, "{dense} vs {full}");
    // The frame's own shots: the noise as in the machine frame; registered, the fit's 6 of
    // the 3n degrees of freedom take their share.
    assert_eq!(
        framed.predicted_noise_rms_um,
        machine.predicted_noise_rms_um
    );
    let want = machine.predicted_noise_rms_um.unwrap() * ((900.0 - 6.0) / 900.0f64).sqrt();
    assert!((registered.predicted_noise_rms_um.unwrap() - want).abs() < 1e-9);
}
