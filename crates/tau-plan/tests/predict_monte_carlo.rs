//! Monte-Carlo check that the predicted TCP accuracy is calibrated: over many simulated
//! calibrations of seeded machines, the measured validation RMS and the true TCP error over
//! the workspace grid agree with their predictions from the covariance.
//!
//! The prediction is of the expected squared error, so each figure compares
//! `sqrt(sum_r measured_r^2 / sum_r predicted_r^2)` over the calibrations `r` with 1 (within
//! 0.85..1.15, the band). The calibrations use 12 poses, so that the estimation part
//! (about 10 um) is a good share of the validation RMS (about 20 um, the rest the validation
//! shots' 10 um tracker noise), and the two parts are also checked on their own: the
//! estimation part against the error of noise-free validation shots, the workspace figure
//! against the true TCP error over the grid (noise-free shots of the true machine).

use tau_error::Perturbation;
use tau_error::Region;
use tau_error::identify;
use tau_error::simulate;
use tau_error::{ErrorModel, ErrorModelKind, IdentifyOptions, Noise, perturbed_machine};
use tau_kin::links::LinkModel;
use tau_kin::{Config, Machine};
use tau_plan::ParameterCovariance;
use tau_plan::validate;
use tau_plan::{DEFAULT_GRID_COUNTS, workspace_grid};
use tau_plan::{predict_validation, predict_workspace};

struct Sums {
    measured: f64,
    predicted: f64,
}

impl Sums {
    fn ratio(&self) -> f64 {
        (self.measured / self.predicted).sqrt()
    }
}

#[test]
fn predicted_validation_and_workspace_rms_match_the_measured_over_400_calibrations() {
    let nominal = Machine::links_nominal();
    let model = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
    let region = Region::links_default();
    let config = Config::default();
    let cal_poses = tau_error::workspace::random(&nominal, &region, 12, config, 100.0, 11).unwrap();
    let val_poses = tau_error::workspace::random(&nominal, &region, 40, config, 100.0, 12).unwrap();
    let grid = workspace_grid(&nominal, &region, DEFAULT_GRID_COUNTS, config, 100.0).unwrap();
    let noise = Noise::isotropic(10e-6, 1e-6);
    let opts = IdentifyOptions {
        noise: Some(noise),
        ..IdentifyOptions::default()
    };
    let errors = Perturbation {
        length: 2e-3,
        ..Perturbation::default()
    };
    let mut validation = Sums {
        measured: 0.0,
        predicted: 0.0,
    };
    let mut estimation = Sums {
        measured: 0.0,
        predicted: 0.0,
    };
    let mut workspace = Sums {
        measured: 0.0,
        predicted: 0.0,
    };
    // 400 calibrations: the ratios' Monte-Carlo standard error is about 0.025 (a run of
    // 1500 gave 0.998, 1.002, 1.003), so the 0.85..1.15 band is six of them wide each side.
    let reps = 400;
    for r in 0..reps {
        let truth = Machine::Links(LinkModel::new(perturbed_machine(1000 + r, &errors)).unwrap());
        let ms = simulate(&truth, &cal_poses, &noise, 2 * r).unwrap();
        let vs = simulate(&truth, &val_poses, &noise, 2 * r + 1).unwrap();
        let exact_val = simulate(&truth, &val_poses, &Noise::none(), 0).unwrap();
        let exact_grid = simulate(&truth, &grid, &Noise::none(), 0).unwrap();
        let cal = identify(&model, &ms, &opts).unwrap();
        let calibrated = cal.kinematics(&model).unwrap();
        let cov = ParameterCovariance::from_calibration(&cal).unwrap();
        let around = ErrorModel::new(cov.error_model, &calibrated).unwrap();
        let x = around.nominal().to_vec();
        let block = cov.block(&around, &x).unwrap();
        let pv = predict_validation(&around, &x, &block, &vs, Some(&noise)).unwrap();
        let pw = predict_workspace(&around, &x, &block, &grid).unwrap();
        let mv = validate(&calibrated, &vs).unwrap().rms_um;
        let me = validate(&calibrated, &exact_val).unwrap().rms_um;
        let mw = validate(&calibrated, &exact_grid).unwrap().rms_um;
        validation.measured += mv * mv;
        validation.predicted += pv.predicted_rms_um.unwrap().powi(2);
        estimation.measured += me * me;
        estimation.predicted += pv.predicted_estimation_rms_um.powi(2);
        workspace.measured += mw * mw;
        workspace.predicted += pw.rms_um * pw.rms_um;
    }
    eprintln!(
        "ratios measured/predicted: validation {:.4}, estimation part {:.4}, workspace {:.4}; rms pred est {:.3} um, val {:.3} um",
        validation.ratio(),
        estimation.ratio(),
        workspace.ratio(),
        (estimation.predicted / reps as f64).sqrt(),
        (validation.predicted / reps as f64).sqrt()
    );
    for (what, s) in [
        ("validation", &validation),
        ("estimation", &estimation),
        ("workspace", &workspace),
    ] {
        assert!((0.85..=1.15).contains(&s.ratio()), "{what}: {}", s.ratio());
    }
}
