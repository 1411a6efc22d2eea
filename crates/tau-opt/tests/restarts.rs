//! `restarts` gives bit-identical results on 1 and 2 threads.

use tau_opt::{
    Bounds, ComplexOptions, ComplexRfOptions, GlobalMethod, HybridOptions, Objective,
    RestartsResult, complex, complex_rf, hybrid, restarts, run_seed,
};

/// Generalised Rosenbrock in 4-D, minimum 0 at (1, 1, 1, 1), with a local minimum near
/// (-0.776, 0.613, 0.382, 0.146) that single runs sometimes end in.
struct Rosenbrock4;
impl Objective for Rosenbrock4 {
    fn dim(&self) -> usize {
        4
    }
    fn value(&self, x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
    }
}

fn run_complex() -> RestartsResult {
    let b = Bounds::uniform(4, -2.0, 2.0).unwrap();
    restarts(8, 42, Some(1e-6), |seed| {
        complex(
            &Rosenbrock4,
            &b,
            &ComplexOptions {
                max_evaluations: 800,
                seed,
                ..ComplexOptions::default()
            },
        )
    })
    .unwrap()
}

fn run_complex_rf() -> RestartsResult {
    let b = Bounds::uniform(4, -2.0, 2.0).unwrap();
    restarts(6, 7, Some(1e-6), |seed| {
        complex_rf(
            &Rosenbrock4,
            &b,
            &ComplexRfOptions {
                max_evaluations: 600,
                seed,
                ..ComplexRfOptions::default()
            },
        )
    })
    .unwrap()
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Bit-for-bit comparison, NaN-safe (compares the f64 bit patterns).
fn bits(r: &RestartsResult) -> Vec<u64> {
    let mut v: Vec<u64> = r.best.x.iter().map(|x| x.to_bits()).collect();
    v.push(r.best.value.to_bits());
    v.extend(r.best.trace.evaluated.iter().map(|x| x.to_bits()));
    v.extend(r.best.trace.best.iter().map(|x| x.to_bits()));
    for s in &r.runs {
        v.extend([
            s.seed,
            s.value.to_bits(),
            s.evaluations as u64,
            s.iterations as u64,
        ]);
    }
    v.push(r.best_index as u64);
    v
}

#[test]
fn restarts_are_bit_identical_on_one_and_two_threads() {
    let one = in_pool(1, run_complex);
    let two = in_pool(2, run_complex);
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(one, two);
    // ... and equal to the runs done one by one, in order, without rayon.
    let b = Bounds::uniform(4, -2.0, 2.0).unwrap();
    for (i, stats) in one.runs.iter().enumerate() {
        assert_eq!(stats.seed, run_seed(42, i));
        let alone = complex(
            &Rosenbrock4,
            &b,
            &ComplexOptions {
                max_evaluations: 800,
                seed: stats.seed,
                ..ComplexOptions::default()
            },
        )
        .unwrap();
        assert_eq!(alone.value.to_bits(), stats.value.to_bits());
        assert_eq!(alone.evaluations, 800);
    }
    // The best run is the first run of smallest value.
    let min = one
        .runs
        .iter()
        .map(|s| s.value)
        .fold(f64::INFINITY, f64::min);
    let first = one.runs.iter().position(|s| s.value == min).unwrap();
    assert_eq!(one.best_index, first);
    assert_eq!(one.total_evaluations, 8 * 800);

    let one = in_pool(1, run_complex_rf);
    let two = in_pool(2, run_complex_rf);
    assert_eq!(bits(&one), bits(&two));
}

#[test]
fn hybrid_is_bit_identical_on_one_and_two_threads() {
    // r = (x1 - 2, x2 + 1, 10 (x3 - x1²)) in [-3, 3] x [0, 3] x [-1, 9]; the global runs are
    // short and LM finishes at the closed-form minimum (2, 0, 4) with |r|² = 1.
    struct Three;
    impl tau_opt::LeastSquares for Three {
        fn dim(&self) -> usize {
            3
        }
        fn residual_count(&self) -> usize {
            3
        }
        fn residuals(&self, x: &[f64], r: &mut [f64]) -> Result<(), tau_opt::EvalError> {
            r[0] = x[0] - 2.0;
            r[1] = x[1] + 1.0;
            r[2] = 10.0 * (x[2] - x[0] * x[0]);
            Ok(())
        }
    }
    let b = Bounds::new(vec![-3.0, 0.0, -1.0], vec![3.0, 3.0, 9.0]).unwrap();
    let opts = HybridOptions {
        global: GlobalMethod::Complex(ComplexOptions {
            max_evaluations: 200,
            ..ComplexOptions::default()
        }),
        runs: 4,
        master_seed: 3,
        ..HybridOptions::default()
    };
    let one = in_pool(1, || hybrid(&Three, &b, &opts).unwrap());
    let two = in_pool(2, || hybrid(&Three, &b, &opts).unwrap());
    // Debug prints every f64 in its shortest round-trip form, so equal strings mean equal bits
    // (and NaN, here sigma² for m = n, compares equal to itself).
    assert_eq!(format!("{one:?}"), format!("{two:?}"));
    assert!(
        one.local
            .solution
            .covariance
            .as_ref()
            .unwrap()
            .sigma2
            .is_nan()
    );
    let x = &one.local.solution.x;
    assert!(
        (x[0] - 2.0).abs() < 1e-9 && x[1] == 0.0 && (x[2] - 4.0).abs() < 1e-8,
        "{x:?}"
    );
    assert!((one.local.solution.value - 1.0).abs() < 1e-14);
}
