//! Criterion benchmark of G-code rewriting: a generated 1,000,000-line program through a cheap
//! map (a small rotation and shift), written to a sink.
//!
//! Run: `cargo bench -p tau-compensate --bench gcode`. The throughput is in lines per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use tau_compensate::{GcodeOptions, Target, rewrite_gcode};

const LINES: usize = 1_000_000;

/// A program as a CAM post-processor writes one: numbered lines, mostly G1 moves naming two
/// or three axes in millimetres to 3 decimals, some naming one, comments and feeds.
fn program() -> String {
    let mut s = String::with_capacity(LINES * 40);
    s += "%\n(GENERATED BENCH PROGRAM)\nN1 G90 G94 G17 G21 G54\nN2 T1 M6\nN3 S12000 M3\n";
    s += "N4 G0 X0.000 Y0.000 Z25.000\n";
    let mut n = 5;
    while n <= LINES - 4 {
        let t = n as f64 * 1e-3;
        let (x, y, z) = (
            400.0 + 300.0 * t.sin(),
            200.0 * (0.7 * t).cos(),
            -2.0 - t % 5.0,
        );
        s += &match n % 10 {
            0 => format!("N{n} G1 X{x:.3} Y{y:.3} Z{z:.3} F1200.\n"),
            3 => format!("N{n} Z{z:.3}\n"),
            7 => format!("(PASS {n})\n"),
            _ => format!("N{n} X{x:.3} Y{y:.3}\n"),
        };
        n += 1;
    }
    s += "M30\n%\n";
    s
}

/// A rotation by 0.2 mrad about z and a shift of a few micrometres.
fn map(t: &Target) -> Result<[f64; 3], String> {
    let [x, y, z] = t.position;
    let (s, c) = (2e-4, 1.0 - 2e-8);
    Ok([c * x - s * y + 3e-6, s * x + c * y - 2e-6, z + 1e-5 * x])
}

fn bench(c: &mut Criterion) {
    let program = program();
    let lines = program.lines().count() as u64;
    assert_eq!(lines, LINES as u64);
    let options = GcodeOptions::default();
    let mut group = c.benchmark_group("gcode");
    group.sample_size(10);
    group.throughput(Throughput::Elements(lines));
    group.bench_function("rewrite 1M lines", |b| {
        b.iter(|| {
            let summary = rewrite_gcode(
                black_box(program.as_bytes()),
                std::io::sink(),
                &options,
                map,
            )
            .expect("the program rewrites");
            black_box(summary.targets)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
