//! `tau demo`, the README's main job: from nothing to a calibration report.

use tau_tests::{files, tau, temp_dir};

/// The number after `label` in `text` (`nominal 18334.1 um`).
fn number_after(text: &str, label: &str) -> f64 {
    let start = text
        .find(label)
        .unwrap_or_else(|| panic!("{label:?} not in {text}"))
        + label.len();
    text[start..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn demo_writes_a_report_with_real_plots_and_calibration_improves_accuracy() {
    let d = temp_dir();
    let r = tau(d.path(), &["demo", "--out", "run", "--quiet"]);
    assert_eq!(r.code, 0, "{r:?}");
    // Accuracy before -> after, micrometres: full beats link6 beats nominal.
    let nominal = number_after(&r.stdout, "validation TCP error RMS: nominal");
    let link6 = number_after(&r.stdout, "-> link6");
    let full = number_after(&r.stdout, "-> full");
    assert!(full < link6 && link6 < nominal, "{}", r.stdout);
    // With 10 um tracker noise a perfect model validates at about 10 sqrt(3) = 17 um.
    assert!(full < 40.0, "{}", r.stdout);
    // It names what deploys the calibration.
    for name in [
        "calibrated-full.json",
        "sample-compensated.nc",
        "table-full.csv",
    ] {
        assert!(r.stdout.contains(name), "{name}: {}", r.stdout);
    }
    let run = d.path().join("run");
    assert_eq!(
        files(&run),
        [
            "calibrated-full.json",
            "calibrated-link6.json",
            "controller-log.csv",
            "frame-full.json",
            "frame-link6.json",
            "measurements.csv",
            "poses.csv",
            "report",
            "result-full.json",
            "result-link6.json",
            "sample-compensated.nc",
            "sample.nc",
            "table-full.csv",
            "tracker-export.csv",
            "tracker-frame-true.json",
            "true-geometry.json",
            "validation-controller-log.csv",
            "validation-tracker-export.csv",
            "validation.csv"
        ]
    );
    // The session files are millimetres, and the command the demo's merge stands for
    // makes the same measurements file of them.
    let tracker = std::fs::read_to_string(run.join("tracker-export.csv")).unwrap();
    let first: Vec<f64> = tracker
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .skip(1)
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(first.iter().any(|v| v.abs() > 500.0), "{first:?} in mm");
    let r = tau(
        &run,
        &[
            "measurements",
            "merge",
            "--tracker",
            "tracker-export.csv",
            "--encoders",
            "controller-log.csv",
            "--tracker-units",
            "mm",
            "--encoder-units",
            "mm",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(
        r.stdout,
        std::fs::read_to_string(run.join("measurements.csv")).unwrap()
    );
    assert!(r.stdout.starts_with("x,y,z,q1,q2,q3,c1,c2,c3,id\n"));
    let html = std::fs::read_to_string(run.join("report/report.html")).unwrap();
    for section in [
        "Accuracy over the workspace",
        "Can I trust it",
        "What next",
        "Summary of the identification",
        "Parameters (full)",
        "Fixed parameters",
        "Correlation matrix",
        "Singular values of the identification Jacobian",
        "Residuals per pose, before and after",
        "Validation TCP errors, nominal and calibrated",
        "Solver convergence",
        "Inputs",
    ] {
        assert!(html.contains(&format!(">{section}</h")), "{section}");
    }
    // Each figure has data drawn: rectangles (bars, cells) or lines and points.
    for (stem, element, at_least) in [
        ("correlation", "<rect", 27 * 27),
        ("residuals", "<rect", 100),
        ("validation-histogram", "<rect", 2),
        ("singular-values", "<circle", 27),
        ("convergence", "<polyline", 1),
    ] {
        let svg = std::fs::read_to_string(run.join(format!("report/{stem}.svg"))).unwrap();
        let count = svg.matches(element).count();
        assert!(count >= at_least, "{stem}: {count} {element}");
        assert!(
            html.contains(&svg[svg.find("<svg").unwrap()..][..200]),
            "{stem} inline in the page"
        );
    }
    // The demo's files work with the other commands: validate the calibrated geometry.
    let r = tau(
        &run,
        &[
            "validate",
            "--geometry",
            "calibrated-full.json",
            "--measurements",
            "validation.csv",
            "--frame",
            "frame-full.json",
            "--format",
            "json",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(
        (v["rms_um"].as_f64().unwrap() - full).abs() < 0.06,
        "{v} vs {full}"
    );
    // Running again into the same folder needs --force.
    let again = tau(d.path(), &["demo", "--out", "run", "--quiet"]);
    assert_eq!(again.code, 2, "{again:?}");
    assert!(again.stderr.contains("--force"));
}
