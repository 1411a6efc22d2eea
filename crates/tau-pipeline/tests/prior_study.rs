//! The prior's scale per class estimated from the data (project issue 33) against the Bayes
//! limit, the MAP with the truth's own prior (`crate::session::true_prior_map`), on sessions
//! of 60 poses whose true machines are drawn from stated distributions: tracks exact
//! (`Perturbation::DEMO`: lengths +-2 mm, joints +-1 mm, encoder offsets +-0.5 mm, uniform)
//! and tracks off (`crate::session::TRACKS_OFF`: also track origins +-0.5 mm, directions
//! +-0.5 mrad). The figure is the true TCP error on the session's noise-free grid of 400
//! poses, in the session's (the machine's) frame.

use crate::session::*;
use tau_error::{Calibration, ErrorModel, IdentifyOptions, Perturbation, PriorKind};
use tau_plan::{ParameterCovariance, predict_workspace};

/// The workspace RMS the calibration's covariance predicts on the session's grid
/// (micrometres), as `tau calibrate`'s accuracy section computes it.
fn predicted_um(s: &Session, cal: &Calibration) -> f64 {
    let model = s.full_model();
    let calibrated = cal.kinematics(&model).unwrap();
    let cov = ParameterCovariance::from_calibration(cal).unwrap();
    let around = ErrorModel::new(cov.error_model, &calibrated).unwrap();
    let x = around.nominal().to_vec();
    let block = cov.block(&around, &x).unwrap();
    predict_workspace(&around, &x, &block, &s.grid)
        .unwrap()
        .rms_um
}

/// The true TCP errors of one session, micrometres: the Bayes limit, and `full` with the
/// documented, estimated and no prior; the estimated scale of the track directions, urad.
#[derive(Clone, Copy, Debug)]
struct Row {
    bayes: f64,
    documented: f64,
    estimated: f64,
    least_squares: f64,
    direction_urad: f64,
    /// The predicted workspace RMS of the documented and the estimated prior, um.
    predicted: [f64; 2],
}

fn with(prior: PriorKind) -> IdentifyOptions {
    IdentifyOptions {
        prior,
        ..IdentifyOptions::default()
    }
}

fn row(seed: u64, errors: &Perturbation) -> Row {
    let s = Session::with_errors(seed, 60, errors);
    let (map, steps) = true_prior_map(&s, &s.measurements, errors);
    assert!(steps < 500, "seed {seed}: the MAP did not converge");
    let (est, e) = s.run(&with(PriorKind::Estimated));
    assert_eq!(est.prior_kind, Some(PriorKind::Estimated));
    let direction_urad = est
        .prior_scales
        .iter()
        .find(|c| c.class == "track direction")
        .map_or(f64::NAN, |c| c.used * 1e6);
    let (doc, d) = s.run(&with(PriorKind::Documented));
    Row {
        bayes: s.accuracy_of(&map).true_um,
        documented: d.true_um,
        predicted: [predicted_um(&s, &doc), predicted_um(&s, &est)],
        estimated: e.true_um,
        least_squares: s.run(&with(PriorKind::Off)).1.true_um,
        direction_urad,
    }
}

fn mean(rows: &[Row], f: impl Fn(&Row) -> f64) -> f64 {
    rows.iter().map(f).sum::<f64>() / rows.len() as f64
}

/// The rows of sessions `seeds`, printed as the table of docs/calibration.md.
fn study(name: &str, errors: &Perturbation, seeds: impl Iterator<Item = u64>) -> Vec<Row> {
    let mut rows = Vec::new();
    for seed in seeds {
        let r = row(seed, errors);
        eprintln!(
            "| {name} | {seed} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} |",
            r.bayes, r.documented, r.estimated, r.least_squares, r.direction_urad
        );
        rows.push(r);
    }
    eprintln!(
        "| {name} | mean | {:.2} | {:.2} | {:.2} | {:.2} | |",
        mean(&rows, |r| r.bayes),
        mean(&rows, |r| r.documented),
        mean(&rows, |r| r.estimated),
        mean(&rows, |r| r.least_squares)
    );
    rows
}

/// The bounds on sessions 1-6 of each kind: with exact tracks the estimated prior's
/// mean true TCP error is at most 1.05 times the Bayes limit's (measured 5.85 against 5.61
/// um, 1.043; the documented prior 6.25, 1.114), and with tracks off at most 1.02 times the
/// documented prior's (measured 6.29 against 6.25, 1.006). The scale of the track
/// directions comes out below 10 urad where they are exact (measured 1.0-3.2) and above 100
/// urad where they are off (115-326; their true spread is 289 urad).
#[test]
fn the_estimated_prior_reaches_the_bayes_limit() {
    let exact = study("tracks exact", &Perturbation::DEMO, 1..=6);
    let off = study("tracks off", &TRACKS_OFF, 1..=6);
    let ratio = mean(&exact, |r| r.estimated) / mean(&exact, |r| r.bayes);
    assert!(
        ratio <= 1.05,
        "tracks exact: {ratio:.3} times the Bayes limit"
    );
    let ratio = mean(&off, |r| r.estimated) / mean(&off, |r| r.documented);
    assert!(
        ratio <= 1.02,
        "tracks off: {ratio:.3} times the documented prior"
    );
    assert!(exact.iter().all(|r| r.direction_urad < 10.0), "{exact:?}");
    assert!(off.iter().all(|r| r.direction_urad > 100.0), "{off:?}");
    // The Bayes limit is a limit: no calibration beats it on average.
    for rows in [&exact, &off] {
        let bayes = mean(rows, |r| r.bayes);
        for (what, v) in [
            ("documented", mean(rows, |r| r.documented)),
            ("estimated", mean(rows, |r| r.estimated)),
            ("least squares", mean(rows, |r| r.least_squares)),
        ] {
            assert!(
                bayes <= v,
                "{what}: {v:.3} below the Bayes limit {bayes:.3}"
            );
        }
    }
}

/// The longer table of docs/calibration.md (`cargo test -p tau-pipeline --test tests --
/// --ignored --exact prior_study::table`): sessions 1-12 of each kind; then 4 gross shots
/// among 60 on sessions 1-6 of each kind, the documented and estimated prior against their
/// clean result and against the clean result without those 4 poses (56 poses: what any
/// calibration that finds and removes them has left).
#[test]
#[ignore]
fn table() {
    eprintln!(
        "| truth | session | Bayes limit | documented | estimated | least squares | direction scale (urad) |"
    );
    let exact = study("tracks exact", &Perturbation::DEMO, 1..=12);
    let off = study("tracks off", &TRACKS_OFF, 1..=12);
    eprintln!(
        "ratios to the Bayes limit, tracks exact: documented {:.3}, estimated {:.3}, least \
         squares {:.3}; tracks off: documented {:.3}, estimated {:.3}, least squares {:.3}",
        mean(&exact, |r| r.documented) / mean(&exact, |r| r.bayes),
        mean(&exact, |r| r.estimated) / mean(&exact, |r| r.bayes),
        mean(&exact, |r| r.least_squares) / mean(&exact, |r| r.bayes),
        mean(&off, |r| r.documented) / mean(&off, |r| r.bayes),
        mean(&off, |r| r.estimated) / mean(&off, |r| r.bayes),
        mean(&off, |r| r.least_squares) / mean(&off, |r| r.bayes),
    );
    // The predicted accuracy against the true: sqrt(sum true^2 / sum predicted^2).
    for (name, rows) in [("tracks exact", &exact), ("tracks off", &off)] {
        let ratio = |k: usize, f: &dyn Fn(&Row) -> f64| {
            (rows.iter().map(|r| f(r).powi(2)).sum::<f64>()
                / rows.iter().map(|r| r.predicted[k].powi(2)).sum::<f64>())
            .sqrt()
        };
        eprintln!(
            "{name}: true / predicted workspace RMS, documented {:.3}, estimated {:.3}",
            ratio(0, &|r| r.documented),
            ratio(1, &|r| r.estimated)
        );
    }
    for (name, errors) in [
        ("tracks exact", Perturbation::DEMO),
        ("tracks off", TRACKS_OFF),
    ] {
        for seed in 1..=6 {
            let clean = Session::with_errors(seed, 60, &errors);
            let mut s = Session::with_errors(seed, 60, &errors);
            let bad = s.corrupt(4, seed + 77);
            let mut fewer = Session::with_errors(seed, 60, &errors);
            let mut i = 0;
            fewer.measurements.retain(|_| {
                i += 1;
                !bad.contains(&(i - 1))
            });
            for prior in [PriorKind::Documented, PriorKind::Estimated] {
                let c = clean.run(&with(prior)).1.true_um;
                let f = fewer.run(&with(prior)).1.true_um;
                let (cal, g) = s.run(&with(prior));
                let mut found: Vec<usize> =
                    cal.outliers.iter().map(|o| o.measurement - 1).collect();
                found.sort_unstable();
                eprintln!(
                    "| {name} | {seed} | {prior} | clean {c:.2} | 56 clean {f:.2} | 4 gross \
                     {:.2} | {:.3} of clean | {:.3} of 56 clean | found {} of {bad:?} |",
                    g.true_um,
                    g.true_um / c,
                    g.true_um / f,
                    if found == bad { "all" } else { "not all" }
                );
            }
        }
    }
}
