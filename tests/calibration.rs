//! End-to-end: simulate -> calibrate -> validate -> report, on files, with the real binary.

use tau_tests::{files, tau, temp_dir, write};

/// splitmix64 in [0, 1), for seeded test data without a dependency.
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// The nominal 6-link geometry with every length off by up to 2 mm (seeded).
fn true_geometry(seed: u64) -> (String, Vec<f64>) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/gantry-tau-links.json"
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut s = seed;
    let mut lengths = Vec::new();
    for link in v["links"].as_array_mut().unwrap() {
        let l = link["length"].as_f64().unwrap() + (uniform(&mut s) - 0.5) * 0.004;
        link["length"] = serde_json::json!(l);
        lengths.push(l);
    }
    (serde_json::to_string_pretty(&v).unwrap(), lengths)
}

/// `n` poses in the box x 0.9..1.9, y -0.1..0.4, z 0.9..1.4 (seeded).
fn poses(n: usize, seed: u64) -> String {
    let mut s = seed;
    let mut text = String::from("x,y,z\n");
    for _ in 0..n {
        let x = 0.9 + uniform(&mut s);
        let y = -0.1 + 0.5 * uniform(&mut s);
        let z = 0.9 + 0.5 * uniform(&mut s);
        text += &format!("{x},{y},{z}\n");
    }
    text
}

#[test]
fn noise_free_link6_calibration_recovers_the_true_lengths_and_validates_to_nanometres() {
    let d = temp_dir();
    let (g, lengths) = true_geometry(11);
    write(d.path(), "true.json", &g);
    write(d.path(), "poses.csv", &poses(30, 1));
    write(d.path(), "vposes.csv", &poses(20, 2));
    for (p, m) in [("poses.csv", "m.csv"), ("vposes.csv", "v.csv")] {
        let r = tau(
            d.path(),
            &[
                "simulate",
                "--geometry",
                "true.json",
                "--poses",
                p,
                "--tracker-sigma-um",
                "0",
                "--encoder-sigma-um",
                "0",
                "--output",
                m,
            ],
        );
        assert_eq!(r.code, 0, "{r:?}");
    }
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--validation",
            "v.csv",
            "--output",
            "result.json",
            "--output-geometry",
            "cal.json",
            "--frame",
            "machine",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert!(r.stdout.contains("error model link6"), "{}", r.stdout);
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("result.json")).unwrap())
            .unwrap();
    for key in [
        "error_model",
        "parameters",
        "rms_before",
        "rms_after",
        "rank",
        "fixed",
        "solver",
    ] {
        assert!(result.get(key).is_some(), "result.json lacks {key}");
    }
    assert_eq!(result["error_model"], "link6");
    assert_eq!(result["rank"], 6);
    let params = result["parameters"].as_array().unwrap();
    for (p, truth) in params.iter().zip(&lengths) {
        assert!(
            (p["estimate"].as_f64().unwrap() - truth).abs() < 1e-9,
            "{p}"
        );
        assert!(p["nominal"].is_number() && p["std"].is_number() && p["name"].is_string());
    }
    assert!(result["rms_after"].as_f64().unwrap() < 1e-9);
    assert!(result["rms_before"].as_f64().unwrap() > 1e-4);
    // The calibrated geometry file is accepted by every command: validate gives ~0.
    let r = tau(
        d.path(),
        &[
            "validate",
            "--geometry",
            "cal.json",
            "--measurements",
            "v.csv",
            "--format",
            "json",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(v["rms_um"].as_f64().unwrap() < 1e-3, "{v}");
    assert_eq!(v["per_axis_rms_um"].as_array().unwrap().len(), 3);
    // Nominal geometry on the same set: the length errors show, in micrometres.
    let r = tau(
        d.path(),
        &["validate", "--measurements", "v.csv", "--format", "json"],
    );
    let v0: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(v0["rms_um"].as_f64().unwrap() > 100.0, "{v0}");
    assert!(v0["max_um"].as_f64().unwrap() >= v0["rms_um"].as_f64().unwrap());
}

#[test]
fn noisy_calibration_writes_a_report_and_report_redraws_it() {
    let d = temp_dir();
    let (g, _) = true_geometry(5);
    write(d.path(), "true.json", &g);
    write(d.path(), "poses.csv", &poses(40, 3));
    write(d.path(), "vposes.csv", &poses(20, 4));
    for (p, m, seed) in [("poses.csv", "m.csv", "1"), ("vposes.csv", "v.csv", "2")] {
        let r = tau(
            d.path(),
            &[
                "simulate",
                "--geometry",
                "true.json",
                "--poses",
                p,
                "--seed",
                seed,
                "--output",
                m,
            ],
        );
        assert_eq!(r.code, 0, "{r:?}");
    }
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--validation",
            "v.csv",
            "--output",
            "result.json",
            "--report",
            "rep",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let html = std::fs::read_to_string(d.path().join("rep/report.html")).unwrap();
    // Seven figures: validation, workspace map, residuals, histogram, correlation, singular
    // values, convergence.
    assert_eq!(html.matches("<svg").count(), 7);
    assert!(html.contains("link3.length"));
    let mut svgs = files(&d.path().join("rep"));
    svgs.retain(|f| f.ends_with(".svg"));
    assert_eq!(svgs.len(), 7);
    // A second report into the same folder needs --force.
    let r = tau(d.path(), &["report", "result.json", "--out", "rep"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert!(r.stderr.contains("--force"));
    let r = tau(d.path(), &["report", "result.json", "--out", "rep2"]);
    assert_eq!(r.code, 0, "{r:?}");
    let html2 = std::fs::read_to_string(d.path().join("rep2/report.html")).unwrap();
    assert_eq!(html, html2, "the report is a function of result.json");
}

#[test]
fn calibrate_rejects_too_few_measurements_and_bad_bounds() {
    let d = temp_dir();
    write(d.path(), "poses.csv", &poses(1, 9));
    let r = tau(
        d.path(),
        &["simulate", "--poses", "poses.csv", "--output", "m.csv"],
    );
    assert_eq!(r.code, 0, "{r:?}");
    // 1 measurement = 3 residuals, no more than its identifiable parameters.
    let r = tau(
        d.path(),
        &["calibrate", "--measurements", "m.csv", "--output", "r.json"],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains("1 measurements give 3 residuals")
            && r.stderr.contains("measurements are needed"),
        "{}",
        r.stderr
    );
    assert!(!d.path().join("r.json").exists());
    write(d.path(), "poses.csv", &poses(20, 9));
    tau(
        d.path(),
        &["simulate", "--poses", "poses.csv", "--output", "m.csv"],
    );
    for (text, expect) in [
        (
            "name,lower,upper\nlink1.length,1.26,1.24\n",
            "inverted bounds of `link1.length`",
        ),
        (
            "name,lower,upper\nlink1.length,1.25,1.25\n",
            "empty bounds of `link1.length`",
        ),
        // A name from before the renaming is the parameter's, and named as the file names it.
        ("name,lower,upper\nL1,1.25,1.25\n", "empty bounds of `L1`"),
        (
            "name,lower,upper\nL9,1.2,1.3\n",
            "\"L9\" is not a parameter",
        ),
        ("name,lower,upper\n", "0 data rows"),
    ] {
        write(d.path(), "b.csv", text);
        let r = tau(
            d.path(),
            &[
                "calibrate",
                "--measurements",
                "m.csv",
                "--solver",
                "complex",
                "--bounds",
                "b.csv",
                "--output",
                "r.json",
            ],
        );
        assert_eq!(r.code, 2, "{text}: {r:?}");
        assert!(
            r.stderr.contains("b.csv") && r.stderr.contains(expect),
            "{text}: {}",
            r.stderr
        );
        assert!(!d.path().join("r.json").exists());
    }
}
