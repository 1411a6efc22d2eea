//! Benchmarks of calibration: simulation, identification (`link6` with noise, `full` noise
//! free), validation, observability and pose selection on the nominal 6-link machine.
//!
//! `CARGO_TARGET_DIR=/work/target-calib cargo bench -p tau-plan --bench calibrate`

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tau_error::workspace::random;
use tau_error::{
    DEFAULT_MAX_CONDITION, ErrorModel, ErrorModelKind, IdentifyOptions, Noise, Perturbation,
    Region, ResidualKind, identify, perturbed_machine, simulate,
};
use tau_kin::Config;
use tau_kin::Machine;
use tau_kin::links::LinkModel;
use tau_plan::{observability, select_poses, validate};

/// The nominal machine with `tau demo`'s seeded errors: lengths up to 2 mm, joints up to
/// 1 mm, encoder offsets up to 0.5 mm.
fn perturbed() -> Machine {
    let g = perturbed_machine(2026, &Perturbation::DEMO);
    Machine::Links(LinkModel::new(g).expect("valid geometry"))
}

fn benches(c: &mut Criterion) {
    let nominal = Machine::links_nominal();
    let truth = perturbed();
    let region = Region::links_default();
    let c111 = Config::THESIS_DEFAULT;
    let poses = random(&nominal, &region, 60, c111, DEFAULT_MAX_CONDITION, 1).unwrap();
    let noise = Noise::isotropic(10e-6, 1e-6);
    let noisy = simulate(&truth, &poses, &noise, 2).unwrap();
    let exact = simulate(&truth, &poses, &Noise::none(), 2).unwrap();
    let link6 = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
    let full = ErrorModel::new(ErrorModelKind::Full, &nominal).unwrap();
    let weighted = IdentifyOptions {
        noise: Some(noise),
        ..IdentifyOptions::default()
    };
    let mut g = c.benchmark_group("calibrate");
    g.sample_size(10);
    g.bench_function("simulate_60", |b| {
        b.iter(|| simulate(black_box(&truth), &poses, &noise, 3).unwrap())
    });
    g.bench_function("identify_link6_60_noisy", |b| {
        b.iter(|| identify(black_box(&link6), &noisy, &weighted).unwrap())
    });
    g.bench_function("identify_full_60_exact", |b| {
        b.iter(|| identify(black_box(&full), &exact, &IdentifyOptions::default()).unwrap())
    });
    g.bench_function("validate_60", |b| {
        b.iter(|| validate(black_box(&truth), &noisy).unwrap())
    });
    g.bench_function("observability_full_60", |b| {
        b.iter(|| observability(black_box(&full), &poses, ResidualKind::Joint).unwrap())
    });
    let candidates = random(&nominal, &region, 400, c111, DEFAULT_MAX_CONDITION, 4).unwrap();
    g.bench_function("select_full_30_of_400", |b| {
        b.iter(|| select_poses(black_box(&full), &candidates, 30, ResidualKind::Joint).unwrap())
    });
    g.finish();
}

criterion_group!(calibrate, benches);
criterion_main!(calibrate);
