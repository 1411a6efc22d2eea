//! The thesis's Complex method on the thesis's calibration problems (Tables 6.1-6.3).
//!
//! The reproduction seed of Simulation k is k, fixed before any run was looked at. In the
//! thesis-degrees reading (the one that reproduces the printed paths) Simulations 2, 5 and 6
//! end in a local minimum with that seed; the figures below are measured, not wished for.

use tau_kin::AngleReading;
use tau_opt::{SolverResult, complex, run_seed};
use xtask::thesis::{NOMINAL_LENGTHS, SIMULATIONS, Sentinel, Simulation};

fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

fn run(sim: &Simulation, angles: AngleReading, seed: u64) -> SolverResult {
    let f = sim.fitness(angles, Sentinel::Thesis9e9);
    complex(&f, &sim.bounds(), &sim.complex_options(seed)).unwrap()
}

fn reaches_truth(r: &SolverResult) -> bool {
    (0..3).all(|j| round4(r.x[j]) == NOMINAL_LENGTHS[j]) && r.value < 5e-7
}

#[test]
fn simulation_2_in_the_radian_reading_reaches_the_truth_with_its_seed() {
    let r = run(&SIMULATIONS[1], AngleReading::Radians, 2);
    assert_eq!(r.evaluations, 1999);
    assert!(reaches_truth(&r), "{:?} {}", r.x, r.value);
}

#[test]
fn simulation_2_in_the_thesis_reading_ends_in_a_local_minimum_with_its_seed() {
    let sim = &SIMULATIONS[1];
    let r = run(sim, AngleReading::ThesisDegrees, 2);
    assert_eq!(
        [round4(r.x[0]), round4(r.x[1]), round4(r.x[2])],
        [1.2325, 1.0600, 1.2800]
    );
    assert!((r.value - 0.820120).abs() < 5e-7, "{}", r.value);
    // A genuine local minimum of the thesis fitness on the box (L2_1 and L3_1 on their bounds),
    // not an artefact of the search: no neighbour 1e-4 m away inside the box is lower.
    let f = sim.fitness(AngleReading::ThesisDegrees, Sentinel::Thesis9e9);
    let x = [r.x[0], r.x[1], r.x[2]];
    let v = f.value(&x);
    for d in [
        [1, 0, 0],
        [-1, 0, 0],
        [0, 1, 0],
        [0, 0, -1],
        [1, 1, -1],
        [-1, 1, -1],
    ] {
        let mut y = x;
        for j in 0..3 {
            y[j] = (y[j] + 1e-4 * d[j] as f64).clamp(sim.lower[j], sim.upper[j]);
        }
        assert!(f.value(&y) > v, "{y:?}: {} <= {v}", f.value(&y));
    }
}

#[test]
fn simulation_2_in_the_thesis_reading_succeeds_in_most_of_20_seeds() {
    // Measured: 14 of the 20 seeds run_seed(2, 0..20) reach f < 1e-6 (80 of 100 over
    // run_seed(2, 0..100)); the others end in the local minimum above.
    let sim = &SIMULATIONS[1];
    let ok = (0..20)
        .filter(|&i| run(sim, AngleReading::ThesisDegrees, run_seed(2, i)).value < 1e-6)
        .count();
    assert!((11..=17).contains(&ok), "{ok} of 20");
}

#[test]
fn reproduction_seeds_in_the_thesis_reading() {
    // Simulations 3, 4, 7, 8, 9 reproduce the printed [1.2500 1.0900 1.2500] and 0.000000;
    // 5 and 6 end where 2 does, in a local minimum on the box (here L3_1 = 1.32).
    for id in [3u8, 4, 7, 8, 9] {
        let r = run(
            &SIMULATIONS[id as usize - 1],
            AngleReading::ThesisDegrees,
            id as u64,
        );
        assert!(reaches_truth(&r), "simulation {id}: {:?} {}", r.x, r.value);
    }
    for id in [5u8, 6] {
        let r = run(
            &SIMULATIONS[id as usize - 1],
            AngleReading::ThesisDegrees,
            id as u64,
        );
        assert!(!reaches_truth(&r));
        assert_eq!(round4(r.x[2]), 1.32, "simulation {id}: {:?}", r.x);
        assert!(
            (r.value - 0.827702).abs() < 5e-7,
            "simulation {id}: {}",
            r.value
        );
    }
}

#[test]
fn simulation_1_does_not_converge_in_200_generations() {
    // The thesis printed 0.000676 for its single run; ours with seed 1 ends near the truth
    // but not at it, in both readings.
    for angles in [AngleReading::ThesisDegrees, AngleReading::Radians] {
        let r = run(&SIMULATIONS[0], angles, 1);
        assert_eq!(r.evaluations, 199);
        assert!(r.value > 1e-5 && r.value < 1e-2, "{angles}: {}", r.value);
    }
}
