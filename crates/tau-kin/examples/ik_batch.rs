//! Times the inverse kinematics of the tool point over 10 000 poses on the nominal 6-link
//! machine, one after the other: the Rust figure `crates/tau-py/bench/ik_bench.py` compares
//! the Python package's `Machine.ik` on a numpy array with (docs/performance.md).
//!
//! The poses are the 25 x 20 x 20 grid over the box x 0.9..1.9, y -0.1..0.4, z 0.9..1.4 m,
//! configuration 1,1,1; the bench script builds the same grid. Prints the best of 20 repeats.

use std::time::Instant;
use tau_kin::{Config, Machine, Vec3};

/// The 10 000 grid points, x slowest.
fn grid() -> Vec<Vec3> {
    let axis = |lo: f64, hi: f64, n: usize, k: usize| lo + (hi - lo) * k as f64 / (n - 1) as f64;
    let mut points = Vec::with_capacity(10_000);
    for i in 0..25 {
        for j in 0..20 {
            for k in 0..20 {
                points.push(Vec3::new(
                    axis(0.9, 1.9, 25, i),
                    axis(-0.1, 0.4, 20, j),
                    axis(0.9, 1.4, 20, k),
                ));
            }
        }
    }
    points
}

fn main() {
    let machine = Machine::links_nominal();
    let points = grid();
    let config = Config::default();
    let mut best = f64::INFINITY;
    let mut solved = 0;
    for _ in 0..20 {
        let start = Instant::now();
        let out: Vec<_> = points
            .iter()
            .map(|t| machine.ik_tool_joints(std::hint::black_box(t), config))
            .collect();
        best = best.min(start.elapsed().as_secs_f64());
        solved = out.iter().filter(|r| r.is_ok()).count();
    }
    println!(
        "rust ik_tool_joints: {} poses ({solved} solved), best of 20: {:.3} ms ({:.0} ns per pose)",
        points.len(),
        best * 1e3,
        best * 1e9 / points.len() as f64
    );
}
