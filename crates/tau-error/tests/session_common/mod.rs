//! A simulated calibration session like the one of project issue 14: a machine with seeded
//! errors (lengths +-2 mm, joints +-1 mm, encoder offsets +-0.5 mm), 60 calibration poses
//! chosen for the `full` model's O1 from 400 random candidates, 40 random validation poses,
//! 10 um tracker and 1 um encoder noise, a noise-free grid of 400 workspace poses for the
//! true TCP error; optionally some calibration shots off by 1-5 mm.

#![allow(dead_code)]

use tau_error::plan::{self, Region};
use tau_error::{
    Calibration, ErrorModel, ErrorModelKind, IdentifyOptions, Measurement, Noise, Perturbation,
    PoseSpec, ResidualKind, identify, perturbed_machine, random_workspace_poses, simulate,
    true_tcp_error, validate,
};
use tau_kin::links::LinkModel;
use tau_kin::{Config, Machine, Vec3};
use tau_opt::{Stream, splitmix64};

/// Tracker noise of the session, metres per axis.
pub const TRACKER_SIGMA: f64 = 10e-6;
/// Encoder noise of the session, metres.
pub const ENCODER_SIGMA: f64 = 1e-6;

/// One simulated session.
pub struct Session {
    pub seed: u64,
    pub truth: Machine,
    pub measurements: Vec<Measurement>,
    pub validation: Vec<Measurement>,
    pub grid: Vec<PoseSpec>,
}

/// What a calibration achieves on a session.
#[derive(Clone, Copy, Debug)]
pub struct Accuracy {
    /// Validation RMS on the noisy validation shots, micrometres.
    pub validation_um: f64,
    /// True TCP error on the noise-free grid, micrometres.
    pub true_um: f64,
}

impl Session {
    /// The session of seed `seed` with `calibration` planned poses (as `tau demo` does).
    pub fn new(seed: u64, calibration: usize) -> Session {
        let nominal = Machine::links_nominal();
        let g = perturbed_machine(seed, &Perturbation::DEMO);
        let truth = Machine::Links(LinkModel::new(g).unwrap());
        let region = Region::links_default();
        let full = ErrorModel::new(ErrorModelKind::Full, &nominal).unwrap();
        let poses = plan::plan(
            &full,
            &region,
            400,
            calibration,
            Config::THESIS_DEFAULT,
            50.0,
            splitmix64(seed ^ 1),
            ResidualKind::Joint,
        )
        .unwrap()
        .pose_specs();
        let vposes = plan::random(
            &nominal,
            &region,
            40,
            Config::THESIS_DEFAULT,
            50.0,
            splitmix64(seed ^ 2),
        )
        .unwrap();
        let noise = Noise::isotropic(TRACKER_SIGMA, ENCODER_SIGMA);
        let mut measurements = simulate(&truth, &poses, &noise, splitmix64(seed ^ 3)).unwrap();
        for (i, m) in measurements.iter_mut().enumerate() {
            m.id = Some(format!("P{}", i + 1));
        }
        let validation = simulate(&truth, &vposes, &noise, splitmix64(seed ^ 4)).unwrap();
        let grid = random_workspace_poses(&truth, &region, 400, splitmix64(seed ^ 5)).unwrap();
        Session {
            seed,
            truth,
            measurements,
            validation,
            grid,
        }
    }

    /// `count` calibration shots (seeded choice) moved by 1-5 mm in a random direction of the
    /// TCP, as a beam break or a badly seated reflector does; the corrupted indices, sorted.
    pub fn corrupt(&mut self, count: usize, seed: u64) -> Vec<usize> {
        let mut u = Stream::chacha8(seed);
        let mut chosen: Vec<usize> = Vec::new();
        while chosen.len() < count {
            let i = (u.uniform() * self.measurements.len() as f64) as usize;
            if !chosen.contains(&i) {
                chosen.push(i);
            }
        }
        for &i in &chosen {
            let size = u.uniform_in(1e-3, 5e-3);
            let d = loop {
                let v = Vec3::new(
                    u.uniform_in(-1.0, 1.0),
                    u.uniform_in(-1.0, 1.0),
                    u.uniform_in(-1.0, 1.0),
                );
                let n = v.norm();
                if n > 0.1 && n <= 1.0 {
                    break v / n;
                }
            };
            self.measurements[i].tcp += size * d;
        }
        chosen.sort_unstable();
        chosen
    }

    /// The `full` model on the nominal machine.
    pub fn full_model(&self) -> ErrorModel {
        ErrorModel::new(ErrorModelKind::Full, &Machine::links_nominal()).unwrap()
    }

    /// The accuracy of a calibration of `model`.
    pub fn accuracy(&self, model: &ErrorModel, cal: &Calibration) -> Accuracy {
        let kin = cal.kinematics(model).unwrap();
        Accuracy {
            validation_um: validate(&kin, &self.validation).unwrap().rms_um,
            true_um: true_tcp_error(&kin, &self.truth, &self.grid)
                .unwrap()
                .rms_um,
        }
    }

    /// The accuracy of a machine.
    pub fn accuracy_of(&self, kin: &Machine) -> Accuracy {
        Accuracy {
            validation_um: validate(kin, &self.validation).unwrap().rms_um,
            true_um: true_tcp_error(kin, &self.truth, &self.grid).unwrap().rms_um,
        }
    }

    /// `full` identified with `opts`, and its accuracy.
    pub fn run(&self, opts: &IdentifyOptions) -> (Calibration, Accuracy) {
        let model = self.full_model();
        let cal = identify(&model, &self.measurements, opts).unwrap();
        let acc = self.accuracy(&model, &cal);
        (cal, acc)
    }
}

/// The `full` parameters of the session's true machine (its raw parameters by name; the
/// direction angles are zero: the session's tracks are not turned).
pub fn true_parameters(model: &ErrorModel, truth: &Machine) -> Vec<f64> {
    let Machine::Links(m) = truth else {
        panic!("a 6-link truth")
    };
    let raw = m.geometry().params();
    let names = tau_kin::links::LinkGeometry::param_names();
    model
        .param_names()
        .iter()
        .map(|n| names.iter().position(|r| r == n).map_or(0.0, |k| raw[k]))
        .collect()
}

/// The oracle: plain Gauss-Newton (free parameters from the truth, the others held at
/// nominal) with the true noise's weights on the clean
/// shots `clean`, over the leading parameters of the pivoted QR of the whitened,
/// column-scaled Jacobian at the true machine whose pivots exceed a threshold, the
/// threshold (1e-1 .. 1e-8) that gives the least true TCP error: the best least-squares fit
/// of a subset of the true structure's identifiable parameters, chosen knowing the truth.
/// Below about 1e-5 the parameters are seen through second-order effects only and plain
/// least squares follows the noise (45 parameters pass 1e-8; fitted all, the result is
/// millimetres off). The code is this file's, not the library's solver, rank analysis or
/// weighting.
pub fn oracle(session: &Session, clean: &[Measurement]) -> (Machine, usize) {
    use nalgebra::{DMatrix, DVector};
    let model = session.full_model();
    let noise = Noise::isotropic(TRACKER_SIGMA, ENCODER_SIGMA);
    let x_true = true_parameters(&model, &session.truth);
    let n = model.len();
    let whiten = |x: &[f64]| -> Option<(DVector<f64>, DMatrix<f64>)> {
        let kin = model.apply(x).ok()?;
        let mut r = DVector::zeros(3 * clean.len());
        let mut j = DMatrix::zeros(3 * clean.len(), n);
        for (i, m) in clean.iter().enumerate() {
            let pj = model
                .residual_jacobian(&kin, x, m, ResidualKind::Joint)
                .ok()?;
            let cov = pj.d_tracker * pj.d_tracker.transpose() * TRACKER_SIGMA.powi(2)
                + pj.d_encoder * pj.d_encoder.transpose() * noise.encoder_variance();
            let w = cov.cholesky()?.l().try_inverse()?;
            r.rows_mut(3 * i, 3).copy_from(&(w * pj.residual));
            j.view_mut((3 * i, 0), (3, n))
                .copy_from(&(w * &pj.jacobian));
        }
        Some((r, j))
    };
    let (_, j0) = whiten(&x_true).unwrap();
    let norms: Vec<f64> = (0..n).map(|c| j0.column(c).norm()).collect();
    let big = norms.iter().copied().fold(0.0, f64::max);
    let scaled = faer::Mat::<f64>::from_fn(j0.nrows(), n, |r, c| {
        if norms[c] > 1e-10 * big {
            j0[(r, c)] / norms[c]
        } else {
            0.0
        }
    });
    let qr = scaled.col_piv_qr();
    let (perm, _) = qr.P().arrays();
    let rr = qr.thin_R();
    let mut best: Option<(f64, Machine, usize)> = None;
    for threshold in [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] {
        let rank = (0..n.min(rr.nrows()))
            .take_while(|&i| rr[(i, i)].abs() > threshold)
            .count();
        let free: Vec<usize> = perm[..rank].to_vec();
        // The others at nominal, as a calibration holds them; the free ones start at the
        // truth (the least-squares minimum does not depend on the start).
        let mut x = model.nominal().to_vec();
        for &p in &free {
            x[p] = x_true[p];
        }
        let mut ok = true;
        for _ in 0..6 {
            let Some((r, j)) = whiten(&x) else {
                ok = false;
                break;
            };
            let jf = DMatrix::from_fn(j.nrows(), rank, |row, c| j[(row, free[c])]);
            let dx = jf.svd(true, true).solve(&(-r), 0.0).unwrap();
            for (c, &p) in free.iter().enumerate() {
                x[p] += dx[c];
            }
        }
        let Some(kin) = model.apply(&x).ok().filter(|_| ok) else {
            continue;
        };
        let Ok(report) = true_tcp_error(&kin, &session.truth, &session.grid) else {
            continue;
        };
        if best.as_ref().is_none_or(|b| report.rms_um < b.0) {
            best = Some((report.rms_um, kin, rank));
        }
    }
    let (_, kin, rank) = best.expect("some threshold fits");
    (kin, rank)
}
