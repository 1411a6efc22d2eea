//! End-to-end: the calibrated geometry carries its covariance, `tau validate` predicts beside
//! measuring, `tau plan --target-um` plans to a target and the plan holds when validated.

use std::path::Path;
use tau_tests::{tau, temp_dir, write};

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let r = tau(dir, args);
    assert_eq!(r.code, 0, "{args:?}: {r:?}");
    r.stdout
}

/// The nominal geometry with the link lengths changed by `dl_mm` (millimetres, per link).
fn truth(dl_mm: [f64; 6]) -> String {
    let nominal = include_str!("../data/gantry-tau-links.json");
    let mut out = String::new();
    let mut k = 0;
    for line in nominal.lines() {
        if let Some(at) = line.find("\"length\": ") {
            let rest = &line[at + 10..];
            let end = rest.find(' ').unwrap();
            let l: f64 = rest[..end].parse().unwrap();
            out += &format!(
                "{}\"length\": {}{}\n",
                &line[..at],
                l + dl_mm[k] * 1e-3,
                &rest[end..]
            );
            k += 1;
        } else {
            out += line;
            out += "\n";
        }
    }
    out
}

/// Poses, noisy measurements of a perturbed machine, a calibration weighted by the noise.
fn calibrated(dir: &Path) {
    write(dir, "truth.json", &truth([1.2, -0.8, 0.5, 1.9, -1.4, 0.3]));
    ok(
        dir,
        &[
            "path", "random", "--count", "30", "--seed", "3", "--output", "p.csv",
        ],
    );
    ok(
        dir,
        &[
            "path", "random", "--count", "40", "--seed", "4", "--output", "v.csv",
        ],
    );
    for (poses, out, seed) in [("p.csv", "m.csv", "1"), ("v.csv", "vm.csv", "2")] {
        ok(
            dir,
            &[
                "simulate",
                "--geometry",
                "truth.json",
                "--poses",
                poses,
                "--seed",
                seed,
                "--output",
                out,
            ],
        );
    }
    ok(
        dir,
        &[
            "calibrate",
            "--frame",
            "machine",
            "--measurements",
            "m.csv",
            "--tracker-sigma-um",
            "10",
            "--encoder-sigma-um",
            "1",
            "--output-geometry",
            "cal.json",
            "--quiet",
        ],
    );
}

#[test]
fn validate_predicts_beside_measuring_from_the_geometrys_covariance() {
    let d = temp_dir();
    let dir = d.path();
    calibrated(dir);
    let g = json(&std::fs::read_to_string(dir.join("cal.json")).unwrap());
    let cov = &g["covariance"];
    assert_eq!(cov["error_model"], "link6");
    assert_eq!(cov["parameters"].as_array().unwrap().len(), 6);
    assert_eq!(
        cov["noise"]["tracker"]["sigma"].as_f64().unwrap(),
        10.0 * 1e-6
    );
    let v = json(&ok(
        dir,
        &[
            "validate",
            "--geometry",
            "cal.json",
            "--measurements",
            "vm.csv",
            "--format",
            "json",
        ],
    ));
    let (rms, pred) = (
        v["rms_um"].as_f64().unwrap(),
        v["predicted_rms_um"].as_f64().unwrap(),
    );
    let est = v["predicted_estimation_rms_um"].as_f64().unwrap();
    let noise = v["predicted_noise_rms_um"].as_f64().unwrap();
    assert!((pred - est.hypot(noise)).abs() < 1e-9);
    // The noise part: 3 (10 um)^2 of the tracker plus (1 um)^2 |dt/dq|_F^2 of the encoders.
    assert!(
        noise > 3f64.sqrt() * 10.0 && noise < 3f64.sqrt() * 10.0 * 1.05,
        "{noise}"
    );
    // One validation set of 40 shots: its RMS scatters by about 6 % about the prediction.
    assert!(
        (rms / pred - 1.0).abs() < 0.2,
        "measured {rms} predicted {pred}"
    );
    // The validation shots' noise from the flags: tracker alone gives exactly sqrt(3) sigma.
    let v = json(&ok(
        dir,
        &[
            "validate",
            "--geometry",
            "cal.json",
            "--measurements",
            "vm.csv",
            "--format",
            "json",
            "--tracker-sigma-um",
            "4",
        ],
    ));
    assert!((v["predicted_noise_rms_um"].as_f64().unwrap() - 3f64.sqrt() * 4.0).abs() < 1e-9);
    assert_eq!(v["predicted_estimation_rms_um"].as_f64().unwrap(), est);
    let text = ok(
        dir,
        &[
            "validate",
            "--geometry",
            "cal.json",
            "--measurements",
            "vm.csv",
        ],
    );
    assert!(
        text.contains(&format!(
            "predicted rms_um {pred:.3} beside measured {rms:.3}"
        )),
        "{text}"
    );
}

#[test]
fn a_geometry_without_covariance_validates_as_before_and_refuses_the_noise_flags() {
    let d = temp_dir();
    let dir = d.path();
    calibrated(dir);
    let v = json(&ok(
        dir,
        &[
            "validate",
            "--geometry",
            "truth.json",
            "--measurements",
            "vm.csv",
            "--format",
            "json",
        ],
    ));
    assert!(v.get("rms_um").is_some());
    assert!(v.get("predicted_rms_um").is_none(), "{v}");
    let text = ok(
        dir,
        &[
            "validate",
            "--geometry",
            "truth.json",
            "--measurements",
            "vm.csv",
        ],
    );
    assert!(!text.contains("predicted"), "{text}");
    let r = tau(
        dir,
        &[
            "validate",
            "--geometry",
            "truth.json",
            "--measurements",
            "vm.csv",
            "--tracker-sigma-um",
            "5",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains("truth.json carries no covariance"),
        "{}",
        r.stderr
    );
    let r = tau(
        dir,
        &[
            "validate",
            "--geometry",
            "cal.json",
            "--measurements",
            "vm.csv",
            "--encoder-sigma-um",
            "1",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .contains("--encoder-sigma-um needs --tracker-sigma-um"),
        "{}",
        r.stderr
    );
}

#[test]
fn the_calibrated_geometry_with_its_covariance_works_with_every_command_and_a_bad_one_is_named() {
    let d = temp_dir();
    let dir = d.path();
    calibrated(dir);
    ok(dir, &["ik", "1.4", "0.2", "1.1", "--geometry", "cal.json"]);
    ok(
        dir,
        &[
            "simulate",
            "--geometry",
            "cal.json",
            "--poses",
            "v.csv",
            "--output",
            "again.csv",
        ],
    );
    ok(
        dir,
        &[
            "calibrate",
            "--frame",
            "machine",
            "--geometry",
            "cal.json",
            "--measurements",
            "m.csv",
            "--quiet",
        ],
    );
    let text = std::fs::read_to_string(dir.join("cal.json")).unwrap();
    let mut g = json(&text);
    g["covariance"]["matrix"][0][1] = serde_json::json!(1.0);
    write(dir, "bad.json", &serde_json::to_string_pretty(&g).unwrap());
    let r = tau(
        dir,
        &[
            "validate",
            "--geometry",
            "bad.json",
            "--measurements",
            "vm.csv",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains("bad.json: unusable geometry"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr
            .contains("`covariance.matrix[0][1]` is 1 but matrix[1][0] is"),
        "{}",
        r.stderr
    );
}

#[test]
fn plan_target_flags_are_refused_where_they_have_no_effect() {
    let d = temp_dir();
    for args in [
        &["plan", "--tracker-sigma-um", "5"][..],
        &["plan", "--encoder-sigma-um", "5"][..],
        &["plan", "--target-um", "5", "--count", "10"][..],
        &["plan", "--target-um", "0"][..],
    ] {
        let r = tau(d.path(), args);
        assert_eq!(r.code, 2, "{args:?}: {r:?}");
    }
    // A target the candidates cannot reach: exit 1, what they reach, nothing written.
    let r = tau(
        d.path(),
        &[
            "plan",
            "--target-um",
            "0.5",
            "--candidates",
            "100",
            "--output",
            "p.csv",
        ],
    );
    assert_eq!(r.code, 1, "{r:?}");
    assert!(
        r.stderr
            .contains("all 100 candidates together predict a TCP error RMS of"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("above the target 0.5 um"), "{}", r.stderr);
    assert!(!d.path().join("p.csv").exists());
}

#[test]
fn plan_to_a_target_holds_when_the_planned_calibration_is_validated_on_the_workspace_grid() {
    let d = temp_dir();
    let dir = d.path();
    let target = 5.0;
    let stderr = {
        let r = tau(
            dir,
            &[
                "plan",
                "--target-um",
                "5",
                "--output",
                "poses.csv",
                "--quiet",
            ],
        );
        assert_eq!(r.code, 0, "{r:?}");
        r.stderr
    };
    let chosen = std::fs::read_to_string(dir.join("poses.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(
        stderr.starts_with(&format!("{chosen} of 400 candidates chosen")),
        "{stderr}"
    );
    // The workspace grid: 5 x 5 x 5 over the default box, exact shots of the true machine.
    ok(
        dir,
        &[
            "path",
            "grid",
            "--min",
            "0.9,-0.1,0.9",
            "--max",
            "1.9,0.4,1.4",
            "--counts",
            "5,5,5",
            "--output",
            "grid.csv",
        ],
    );
    let (mut measured, mut predicted) = (0.0, 0.0);
    let machines = 8;
    for k in 0..machines {
        let s = k as f64;
        write(
            dir,
            "truth.json",
            &truth([
                1.0 - s * 0.3,
                0.5 + s * 0.2,
                -1.5,
                0.8 * s - 2.0,
                1.1,
                -0.4 + 0.1 * s,
            ]),
        );
        let seed = (k + 1).to_string();
        ok(
            dir,
            &[
                "simulate",
                "--geometry",
                "truth.json",
                "--poses",
                "poses.csv",
                "--seed",
                &seed,
                "--output",
                "m.csv",
            ],
        );
        ok(
            dir,
            &[
                "simulate",
                "--geometry",
                "truth.json",
                "--poses",
                "grid.csv",
                "--tracker-sigma-um",
                "0",
                "--encoder-sigma-um",
                "0",
                "--output",
                "exact.csv",
            ],
        );
        ok(
            dir,
            &[
                "calibrate",
                "--frame",
                "machine",
                "--measurements",
                "m.csv",
                "--tracker-sigma-um",
                "10",
                "--encoder-sigma-um",
                "1",
                "--output-geometry",
                "cal.json",
                "--quiet",
            ],
        );
        let v = json(&ok(
            dir,
            &[
                "validate",
                "--geometry",
                "cal.json",
                "--measurements",
                "exact.csv",
                "--format",
                "json",
            ],
        ));
        // Noise-free shots: the measured RMS is the true TCP error over the grid.
        measured += v["rms_um"].as_f64().unwrap().powi(2);
        predicted += v["predicted_estimation_rms_um"].as_f64().unwrap().powi(2);
    }
    let measured = (measured / machines as f64).sqrt();
    let predicted = (predicted / machines as f64).sqrt();
    eprintln!(
        "{chosen} poses: true TCP error RMS over the grid {measured:.3} um, predicted {predicted:.3} um, target {target} um"
    );
    // Eight machines only (the library's test runs 200): the RMS over them scatters by about
    // 12 %; the calibrations' own predictions scatter with their variance factors.
    assert!(predicted <= 1.2 * target, "{predicted}");
    assert!(measured <= 1.35 * target, "{measured}");
}

#[test]
fn a_covariance_not_positive_semidefinite_or_overflowing_the_prediction_is_refused() {
    let d = temp_dir();
    let dir = d.path();
    calibrated(dir);
    let text = std::fs::read_to_string(dir.join("cal.json")).unwrap();
    let validate = |file: &str| {
        tau(
            dir,
            &[
                "validate",
                "--geometry",
                file,
                "--measurements",
                "vm.csv",
                "--format",
                "json",
                "--output",
                "v.json",
            ],
        )
    };
    // Correlation 2 between the first two parameters: symmetric, a non-negative diagonal,
    // and a negative eigenvalue.
    let mut g = json(&text);
    let m = &g["covariance"]["matrix"];
    let (a, b) = (m[0][0].as_f64().unwrap(), m[1][1].as_f64().unwrap());
    let off = 2.0 * (a * b).sqrt();
    // The 2x2 block's smallest eigenvalue, which bounds the whole matrix's from above.
    let block = (a + b) / 2.0 - (((a - b) / 2.0).powi(2) + off * off).sqrt();
    g["covariance"]["matrix"][0][1] = serde_json::json!(off);
    g["covariance"]["matrix"][1][0] = serde_json::json!(off);
    write(
        dir,
        "indefinite.json",
        &serde_json::to_string_pretty(&g).unwrap(),
    );
    let r = validate("indefinite.json");
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains("indefinite.json: unusable geometry"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.contains(
            "`covariance.matrix` is not positive semidefinite, as a covariance is: its \
             smallest eigenvalue is -"
        ),
        "{}",
        r.stderr
    );
    let said: f64 = r.stderr.split("smallest eigenvalue is ").nth(1).unwrap()[..r
        .stderr
        .split("smallest eigenvalue is ")
        .nth(1)
        .unwrap()
        .find(' ')
        .unwrap()]
        .parse()
        .unwrap();
    // Printed to four digits; interlacing puts the whole matrix's at or below the block's.
    assert!(
        said <= block * (1.0 - 1e-3),
        "{said} vs the block's {block}"
    );
    assert!(!dir.join("v.json").exists());
    // A variance of 1e308 m^2: the prediction's sums overflow; refused, never inf or null.
    let mut g = json(&text);
    g["covariance"]["matrix"][0][0] = serde_json::json!(1e308);
    write(dir, "huge.json", &serde_json::to_string_pretty(&g).unwrap());
    let r = validate("huge.json");
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains(
            "huge.json: unusable covariance: `covariance.matrix` has variances so large that the predicted RMS overflows \
             (the largest is 1e308)"
        ),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("inf") && r.stdout.is_empty(), "{r:?}");
    assert!(!dir.join("v.json").exists());
    // The file as calibrate wrote it is positive semidefinite.
    let r = validate("cal.json");
    assert_eq!(r.code, 0, "{r:?}");
}
