//! Criterion benchmarks of the thesis model's IK per point and of the thesis fitness per
//! evaluation (8-point line, 4-point circle), in both angle readings.
//!
//! Run: `cargo bench -p xtask --bench thesis -- --warm-up-time 1 --measurement-time 3`.
//! Figures and their limit are in `docs/performance.md`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tau_kin::thesis::thesis_invkin;
use tau_kin::{AngleReading, Config, ThesisModel, Vec3};
use xtask::thesis::{PathKind, Sentinel, ThesisFitness};

/// Trial lengths near the truth, as a converging search evaluates them, metres.
const TRIAL: [f64; 3] = [1.2503, 1.0898, 1.2501];

fn bench(c: &mut Criterion) {
    for angles in [AngleReading::Radians, AngleReading::ThesisDegrees] {
        let nominal = ThesisModel::thesis(angles);
        let trial = nominal.with_lengths(TRIAL);
        // The 5th line point (1.54, 0.24, 1.19), in the middle of the path.
        let tcp = Vec3::new(1.54, 0.24, 1.19);
        let line = ThesisFitness::simulated(&nominal, &PathKind::Line.poses(), Sentinel::Thesis9e9)
            .expect("reachable");
        let circle =
            ThesisFitness::simulated(&nominal, &PathKind::Circle.poses(), Sentinel::Thesis9e9)
                .expect("reachable");
        let mut g = c.benchmark_group(format!("thesis/{angles}"));
        g.bench_function("model_ik_point", |b| {
            b.iter(|| trial.ik(black_box(&tcp), Config::THESIS_DEFAULT))
        });
        g.bench_function("invkin_sentinel_point", |b| {
            b.iter(|| thesis_invkin(&trial, black_box(&tcp), Config::THESIS_DEFAULT))
        });
        g.bench_function("fitness_line_8", |b| {
            b.iter(|| line.value(black_box(&TRIAL)))
        });
        g.bench_function("fitness_circle_4", |b| {
            b.iter(|| circle.value(black_box(&TRIAL)))
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
