//! A simulated calibration session like the one of project issue 14: a machine with seeded
//! errors (lengths +-2 mm, joints +-1 mm, encoder offsets +-0.5 mm), 60 calibration poses
//! chosen for the `full` model's O1 from 400 random candidates, 40 random validation poses,
//! 10 um tracker and 1 um encoder noise, a noise-free grid of 400 workspace poses for the
//! true TCP error; optionally some calibration shots off by 1-5 mm.

#![allow(dead_code)]

use tau_error::plan::{self, Region};
use tau_error::{
    Calibration, ErrorModel, ErrorModelKind, IdentifyOptions, Measurement, Noise, Perturbation,
    PoseSpec, ResidualKind, identify, perturbed_machine, simulate, true_tcp_error, validate,
    workspace_grid,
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
        let grid = workspace_grid(&truth, &region, 400, splitmix64(seed ^ 5)).unwrap();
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
