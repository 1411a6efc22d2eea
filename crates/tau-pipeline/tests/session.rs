//! A simulated calibration session like the one of project issue 14: a machine with seeded
//! errors (lengths +-2 mm, joints +-1 mm, encoder offsets +-0.5 mm), 60 calibration poses
//! chosen for the `full` model's O1 from 400 random candidates, 40 random validation poses,
//! 10 um tracker and 1 um encoder noise, a noise-free grid of 400 workspace poses for the
//! true TCP error; optionally some calibration shots off by 1-5 mm.

#![allow(dead_code)]

use crate::accuracy::{random_workspace_poses, true_tcp_error};
use tau_data::{Measurement, PoseSpec};
use tau_error::Region;
use tau_error::identify;
use tau_error::simulate;
use tau_error::{
    Calibration, ErrorModel, ErrorModelKind, IdentifyOptions, Noise, Perturbation, ResidualKind,
    perturbed_machine,
};
use tau_kin::links::LinkModel;
use tau_kin::{Config, Machine, Vec3};
use tau_opt::{Stream, splitmix64};
use tau_plan as plan;
use tau_plan::validate;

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
        Session::with_errors(seed, calibration, &Perturbation::DEMO)
    }

    /// [`Session::new`] with the true machine's errors `errors` (drawn as `tau demo`'s, see
    /// `tau_error::perturbed_machine`), everything else as there (the same poses: they are
    /// planned on the nominal machine).
    pub fn with_errors(seed: u64, calibration: usize, errors: &Perturbation) -> Session {
        let nominal = Machine::links_nominal();
        let g = perturbed_machine(seed, errors);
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
        let vposes = tau_error::workspace::random(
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

/// A least-squares fit of the oracles below: the machine, the number of free parameters,
/// the Levenberg-Marquardt steps taken and whether it converged (no step lowers the cost
/// by more than 1e-13 of it) within its budget.
pub struct OracleFit {
    pub machine: Machine,
    pub rank: usize,
    pub steps: usize,
    pub converged: bool,
}

/// Issue 14's oracle: weighted least squares with the true noise's weights on the clean
/// shots `clean`, over all the parameters of the true structure the shots identify (pivots
/// of the pivoted QR at the true machine above 1e-8, 43-45 of them), the others at
/// nominal, from the truth, after each number of Levenberg-Marquardt steps in `checkpoints`
/// (ascending; one run serves them all). On these sessions
/// it does not converge: the cost keeps falling along a curved valley of the weakly seen
/// parameters and the true TCP error grows with it (seed 2026, from the truth: cost 127.9,
/// 127.4 and 119.4 and true TCP error 7.7, 8.1 and 11 um after 500, 2,000 and 20,000
/// steps), so what it returns is where it was stopped. (A few steps from the truth, before
/// it has fitted the data, it is better still on some sessions: the start is the answer.)
pub fn oracle(session: &Session, clean: &[Measurement], checkpoints: &[usize]) -> Vec<OracleFit> {
    oracle_at(session, clean, 1e-8, checkpoints)
}

/// The best least-squares subset, chosen knowing the truth: [`oracle_at`] run to
/// convergence (at most 1,200 steps) at each pivot threshold 1e-1 .. 1e-5 (17-36
/// parameters), the converged fit with the least true TCP error, and its threshold. No
/// calibration can choose so (it needs the true machine): a reference beyond the issue's
/// oracle. (At 1e-6 and below, 36-45 parameters, the fits do not converge; see [`oracle`].)
pub fn best_subset(session: &Session, clean: &[Measurement]) -> (OracleFit, f64) {
    let mut best: Option<(f64, OracleFit, f64)> = None;
    for threshold in [1e-1, 1e-2, 1e-3, 1e-4, 1e-5] {
        let fit = oracle_at(session, clean, threshold, &[1200]).remove(0);
        if !fit.converged {
            continue;
        }
        let rms = true_tcp_error(&fit.machine, &session.truth, &session.grid)
            .unwrap()
            .rms_um;
        if best.as_ref().is_none_or(|b| rms < b.0) {
            best = Some((rms, fit, threshold));
        }
    }
    let (_, fit, threshold) = best.expect("a subset converges");
    (fit, threshold)
}

/// Weighted least squares over the leading parameters of the pivoted QR of the whitened,
/// column-scaled Jacobian at the true machine whose pivots exceed `threshold` (the others
/// held at nominal, as a calibration holds them; the free ones start at the truth), by
/// Levenberg-Marquardt on the column-scaled problem, its state after each number of steps in
/// `checkpoints` (ascending; once converged, the converged state for the rest). The code is
/// this file's, not the library's solver, rank analysis or weighting. (Its first form, six
/// undamped Gauss-Newton steps, left the larger sets millimetres off: the full Gauss-Newton
/// step along the weakest directions is far outside where the model is linear.)
pub fn oracle_at(
    session: &Session,
    clean: &[Measurement],
    threshold: f64,
    checkpoints: &[usize],
) -> Vec<OracleFit> {
    assert!(checkpoints.is_sorted(), "{checkpoints:?}");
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
    let rank = (0..n.min(rr.nrows()))
        .take_while(|&i| rr[(i, i)].abs() > threshold)
        .count();
    let free: Vec<usize> = perm[..rank].to_vec();
    let mut x = model.nominal().to_vec();
    for &p in &free {
        x[p] = x_true[p];
    }
    let (mut r, mut j) = whiten(&x).expect("the truth is reachable");
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let fit = |x: &[f64], steps, converged| OracleFit {
        machine: model.apply(x).unwrap(),
        rank,
        steps,
        converged,
    };
    let mut fits = Vec::with_capacity(checkpoints.len());
    let mut taken = 0;
    while let Some(&next) = checkpoints.get(fits.len()) {
        if taken == next {
            fits.push(fit(&x, taken, false));
            continue;
        }
        let js = DMatrix::from_fn(j.nrows(), rank, |row, c| j[(row, free[c])] / norms[free[c]]);
        let jtj = js.transpose() * &js;
        let g = js.transpose() * &r;
        let mut decrease = None;
        while decrease.is_none() && lambda < 1e12 {
            let mut a = jtj.clone();
            for d in 0..rank {
                a[(d, d)] += lambda * (1.0 + jtj[(d, d)]);
            }
            let trial = a.cholesky().and_then(|c| {
                let step = c.solve(&(-&g));
                let mut xt = x.clone();
                for (c, &p) in free.iter().enumerate() {
                    xt[p] += step[c] / norms[p];
                }
                let (rt, jt) = whiten(&xt)?;
                let ct = rt.norm_squared();
                (ct < cost).then_some((xt, rt, jt, ct))
            });
            match trial {
                Some((xt, rt, jt, ct)) => {
                    decrease = Some((cost - ct) / cost);
                    (x, r, j, cost) = (xt, rt, jt, ct);
                    lambda = (lambda / 10.0).max(1e-15);
                }
                None => lambda *= 10.0,
            }
        }
        if decrease.is_none_or(|d| d < 1e-13) {
            while fits.len() < checkpoints.len() {
                fits.push(fit(&x, taken, true));
            }
            break;
        }
        taken += 1;
    }
    fits
}

/// The true machine's errors of the sessions whose tracks are off: `tau demo`'s (lengths
/// +-2 mm, joints +-1 mm, encoder offsets +-0.5 mm) and track origins +-0.5 mm per
/// coordinate, track direction vectors +-0.5e-3 per component (+-0.5 mrad about the two axes
/// normal to a track).
pub const TRACKS_OFF: Perturbation = Perturbation {
    track_origin: 0.5e-3,
    track_direction: 0.5e-3,
    ..Perturbation::DEMO
};

/// The prior variance of `full`'s parameter `name` under the truth's distribution `errors`:
/// `h^2 / 3` of a uniform error in `[-h, h]` (a direction angle: the component of the
/// direction vector's error normal to the track, to first order); 0 for an exact class;
/// `None` (no prior) for the measurement frame's.
pub fn true_prior_variance(name: &str, errors: &Perturbation) -> Option<f64> {
    let h = if name.starts_with("frame.") {
        return None;
    } else if name.ends_with(".length") {
        errors.length
    } else if name.contains(".base.") || name.contains(".platform.") {
        errors.joint
    } else if name.ends_with(".encoder_offset") {
        errors.encoder_offset
    } else if name.contains(".origin.") {
        errors.track_origin
    } else if name.contains(".dir.") {
        errors.track_direction
    } else {
        panic!("no class for {name}")
    };
    Some(h * h / 3.0)
}

/// The Bayes limit's estimate: the MAP of `full` on the clean shots `clean` with the true
/// noise's weights and the truth's own prior ([`true_prior_variance`], centred on nominal;
/// an exact class held at nominal), by Levenberg-Marquardt from nominal on the
/// column-scaled stacked residuals `[W r; (x - x_nom) / s]` until no step lowers the cost
/// by 1e-14 of it (at most 500 steps); the machine and the steps taken. The code is this
/// file's: its own weighting, prior and solver (the residual and its Jacobian are the
/// model's), not the library's identification.
pub fn true_prior_map(
    session: &Session,
    clean: &[Measurement],
    errors: &Perturbation,
) -> (Machine, usize) {
    use nalgebra::{DMatrix, DVector};
    let model = session.full_model();
    let noise = Noise::isotropic(TRACKER_SIGMA, ENCODER_SIGMA);
    let names = model.param_names();
    let var: Vec<Option<f64>> = names
        .iter()
        .map(|n| true_prior_variance(n, errors))
        .collect();
    let free: Vec<usize> = (0..model.len())
        .filter(|&j| var[j].is_none_or(|v| v > 0.0))
        .collect();
    let k = free.len();
    let nominal = model.nominal().to_vec();
    let rows = 3 * clean.len();
    let stacked = |x: &[f64]| -> Option<(DVector<f64>, DMatrix<f64>)> {
        let kin = model.apply(x).ok()?;
        let mut r = DVector::zeros(rows + k);
        let mut j = DMatrix::zeros(rows + k, k);
        for (i, m) in clean.iter().enumerate() {
            let pj = model
                .residual_jacobian(&kin, x, m, ResidualKind::Joint)
                .ok()?;
            let cov = pj.d_tracker * pj.d_tracker.transpose() * TRACKER_SIGMA.powi(2)
                + pj.d_encoder * pj.d_encoder.transpose() * noise.encoder_variance();
            let w = cov.cholesky()?.l().try_inverse()?;
            r.rows_mut(3 * i, 3).copy_from(&(w * pj.residual));
            let wj = w * &pj.jacobian;
            for (c, &p) in free.iter().enumerate() {
                for a in 0..3 {
                    j[(3 * i + a, c)] = wj[(a, p)];
                }
            }
        }
        for (c, &p) in free.iter().enumerate() {
            if let Some(v) = var[p] {
                let s = v.sqrt();
                r[rows + c] = (x[p] - nominal[p]) / s;
                j[(rows + c, c)] = 1.0 / s;
            }
        }
        Some((r, j))
    };
    let mut x = nominal.clone();
    let (mut r, mut j) = stacked(&x).expect("the nominal machine explains the shots");
    let norms: Vec<f64> = (0..k).map(|c| j.column(c).norm().max(1e-300)).collect();
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let mut steps = 0;
    while steps < 500 {
        let js = DMatrix::from_fn(j.nrows(), k, |row, c| j[(row, c)] / norms[c]);
        let jtj = js.transpose() * &js;
        let g = js.transpose() * &r;
        let mut decrease = None;
        while decrease.is_none() && lambda < 1e12 {
            let mut a = jtj.clone();
            for d in 0..k {
                a[(d, d)] += lambda * (1.0 + jtj[(d, d)]);
            }
            let trial = a.cholesky().and_then(|c| {
                let step = c.solve(&(-&g));
                let mut xt = x.clone();
                for (c, &p) in free.iter().enumerate() {
                    xt[p] += step[c] / norms[c];
                }
                let (rt, jt) = stacked(&xt)?;
                let ct = rt.norm_squared();
                (ct < cost).then_some((xt, rt, jt, ct))
            });
            match trial {
                Some((xt, rt, jt, ct)) => {
                    decrease = Some((cost - ct) / cost);
                    (x, r, j, cost) = (xt, rt, jt, ct);
                    lambda = (lambda / 10.0).max(1e-15);
                }
                None => lambda *= 10.0,
            }
        }
        steps += 1;
        if decrease.is_none_or(|d| d < 1e-14) {
            break;
        }
    }
    (model.apply(&x).unwrap(), steps)
}
