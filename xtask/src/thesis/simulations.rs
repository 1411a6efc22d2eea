//! The settings and printed results of the thesis's Simulations 1-9 (Tables 6.1-6.3).

use super::{PathKind, Sentinel, ThesisFitness, ThesisLeastSquares};
use serde::Serialize;
use tau_kin::{AngleReading, ThesisModel};
use tau_opt::{Bounds, ComplexOptions};

/// The nominal lengths `[L1, L2_1, L3_1]` of the appendix `setup`, metres: the "truth" of every
/// simulation.
pub const NOMINAL_LENGTHS: [f64; 3] = [1.25, 1.09, 1.25];

/// The inputs and printed results of one of the thesis's Simulations 1-9.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Simulation {
    /// 1 to 9.
    pub id: u8,
    /// The table that prints it: "6.1", "6.2" or "6.3".
    pub table: &'static str,
    /// The path the "measurements" are taken on.
    pub path: PathKind,
    /// Lower bounds of `[L1, L2_1, L3_1]`, metres.
    pub lower: [f64; 3],
    /// Upper bounds of `[L1, L2_1, L3_1]`, metres.
    pub upper: [f64; 3],
    /// The listing's `gen_max` ("number of generation"); the run makes `gen_max - 1` objective
    /// evaluations (docs/thesis-findings.md, item 5).
    pub generations: usize,
    /// What the thesis printed.
    pub printed: Printed,
}

/// The results the thesis printed for one simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Printed {
    /// "Best result", `[L1, L2_1, L3_1]` to 4 decimals, metres.
    pub best: [f64; 3],
    /// "Final RMSE" (sum of the per-actuator RMSE), metres.
    pub final_rmse: f64,
    /// "Total time (sec)" of the MATLAB run.
    pub seconds: f64,
}

const B22: [f64; 3] = [1.22, 1.06, 1.22];
const B28: [f64; 3] = [1.28, 1.12, 1.28];
const B20: [f64; 3] = [1.20, 1.04, 1.20];
const B30: [f64; 3] = [1.30, 1.14, 1.30];
const B18: [f64; 3] = [1.18, 1.02, 1.18];
const B32: [f64; 3] = [1.32, 1.16, 1.32];
const B16: [f64; 3] = [1.16, 1.00, 1.16];
const B34: [f64; 3] = [1.34, 1.18, 1.34];

// One argument per printed column of Tables 6.1-6.3.
#[allow(clippy::too_many_arguments)]
const fn sim(
    id: u8,
    table: &'static str,
    path: PathKind,
    lower: [f64; 3],
    upper: [f64; 3],
    generations: usize,
    best: [f64; 3],
    final_rmse: f64,
    seconds: f64,
) -> Simulation {
    Simulation {
        id,
        table,
        path,
        lower,
        upper,
        generations,
        printed: Printed {
            best,
            final_rmse,
            seconds,
        },
    }
}

/// Simulations 1-9 as Tables 6.1-6.3 print them.
pub const SIMULATIONS: [Simulation; 9] = [
    sim(
        1,
        "6.1",
        PathKind::Line,
        B22,
        B28,
        200,
        [1.2503, 1.0898, 1.2500],
        0.000676,
        1.4677,
    ),
    sim(
        2,
        "6.1",
        PathKind::Line,
        B22,
        B28,
        2000,
        NOMINAL_LENGTHS,
        0.0,
        13.9037,
    ),
    sim(
        3,
        "6.1",
        PathKind::Line,
        B22,
        B28,
        10000,
        NOMINAL_LENGTHS,
        0.0,
        70.0079,
    ),
    sim(
        4,
        "6.2",
        PathKind::Line,
        B20,
        B30,
        10000,
        NOMINAL_LENGTHS,
        0.0,
        70.2287,
    ),
    sim(
        5,
        "6.2",
        PathKind::Line,
        B18,
        B32,
        10000,
        NOMINAL_LENGTHS,
        0.0,
        72.1280,
    ),
    sim(
        6,
        "6.2",
        PathKind::Line,
        B18,
        B32,
        50000,
        NOMINAL_LENGTHS,
        0.0,
        339.5003,
    ),
    sim(
        7,
        "6.3",
        PathKind::Circle,
        B16,
        B34,
        1000,
        NOMINAL_LENGTHS,
        0.0,
        7.2360,
    ),
    sim(
        8,
        "6.3",
        PathKind::Circle,
        B16,
        B34,
        10000,
        NOMINAL_LENGTHS,
        0.0,
        74.6405,
    ),
    sim(
        9,
        "6.3",
        PathKind::Circle,
        B16,
        B34,
        50000,
        NOMINAL_LENGTHS,
        0.0,
        348.3416,
    ),
];

impl Simulation {
    /// The bounds box.
    pub fn bounds(&self) -> Bounds {
        Bounds::new(self.lower.to_vec(), self.upper.to_vec()).expect("printed bounds are valid")
    }

    /// The thesis's Complex settings for this simulation with the given seed
    /// (`gen_max = generations`, alpha 1.3, n_r 4, `round(1.5 (n + 1)) = 6` points).
    pub fn complex_options(&self, seed: u64) -> ComplexOptions {
        ComplexOptions {
            seed,
            ..ComplexOptions::from_generations(self.generations)
        }
    }

    /// The thesis's fitness of this simulation: "measured" `q` from IK with the nominal
    /// lengths in reading `angles`, on the simulation's path.
    pub fn fitness(&self, angles: AngleReading, sentinel: Sentinel) -> ThesisFitness {
        ThesisFitness::simulated(&ThesisModel::thesis(angles), &self.path.poses(), sentinel)
            .expect("the thesis paths have reachable poses")
    }

    /// The least-squares form of this simulation's problem (honest exclusion).
    pub fn least_squares(&self, angles: AngleReading) -> ThesisLeastSquares {
        ThesisLeastSquares::simulated(&ThesisModel::thesis(angles), &self.path.poses())
            .expect("the thesis paths have reachable poses")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simulations_follow_the_printed_tables() {
        let ids: Vec<u8> = SIMULATIONS.iter().map(|s| s.id).collect();
        assert_eq!(ids, (1..=9).collect::<Vec<u8>>());
        let gens: Vec<usize> = SIMULATIONS.iter().map(|s| s.generations).collect();
        assert_eq!(
            gens,
            vec![200, 2000, 10000, 10000, 10000, 50000, 1000, 10000, 50000]
        );
        for s in &SIMULATIONS {
            for j in 0..3 {
                assert!(s.lower[j] < NOMINAL_LENGTHS[j] && NOMINAL_LENGTHS[j] < s.upper[j]);
            }
        }
    }
}
