//! End-to-end: `tau calibrate` finds a gross shot by default, names it in the summary and in
//! result.json (`outliers`, the noise estimate), honours `--outliers flag|off`, and refuses
//! `--outliers remove` with `--solver complex`.

use tau_tests::{random_measurements, tau, temp_dir, write};

/// 40 planned-like random poses and the simulated shots, with shot 7's TCP 3 mm off in x.
fn measurements(d: &std::path::Path) {
    random_measurements(d, ("40", "3", "poses.csv"), ("4", &[]), "m.csv");
    let text = std::fs::read_to_string(d.join("m.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = lines[7].split(',').map(str::to_string).collect();
    let x: f64 = fields[0].parse().unwrap();
    fields[0] = (x + 3e-3).to_string();
    lines[7] = fields.join(",");
    write(d, "m.csv", &(lines.join("\n") + "\n"));
}

fn result(d: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(d.join("r.json")).unwrap()).unwrap()
}

#[test]
fn a_gross_shot_is_removed_and_named_by_default() {
    let d = temp_dir();
    measurements(d.path());
    let r = tau(
        d.path(),
        &["calibrate", "--measurements", "m.csv", "--output", "r.json"],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert!(
        r.stdout.contains("1 gross measurements (removed)"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("measurement 7:"), "{}", r.stdout);
    assert!(
        r.stdout.contains("noise (estimated): tracker"),
        "{}",
        r.stdout
    );
    let v = result(d.path());
    let out = v["outliers"].as_array().unwrap();
    assert_eq!(out.len(), 1, "{v}");
    assert_eq!(out[0]["measurement"], 7);
    assert_eq!(out[0]["action"], "removed");
    assert!(out[0]["residual_um"].as_f64().unwrap() > 1000.0);
    assert!(out[0]["p_value"].as_f64().unwrap() < 1e-4);
    assert_eq!(v["measurements_used"], 39);
    assert_eq!(v["noise_estimate"]["source"], "estimated");
    // The simulation's default tracker noise is 10 um.
    let t = v["noise_estimate"]["tracker_sigma_um"].as_f64().unwrap();
    assert!((t / 10.0 - 1.0).abs() < 0.3, "{t}");
    // Without the shot the link6 fit reaches the noise; with it, far above.
    assert!(v["rms_after"].as_f64().unwrap() < 100e-6, "{v}");
    assert!(v["rms_with_outliers"].as_f64().unwrap() > 2.0 * v["rms_after"].as_f64().unwrap());
}

#[test]
fn flag_keeps_the_shot_and_off_lists_none() {
    let d = temp_dir();
    measurements(d.path());
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--outliers",
            "flag",
            "--output",
            "r.json",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let v = result(d.path());
    assert_eq!(v["outliers"][0]["action"], "flagged");
    assert_eq!(v["measurements_used"], 40);
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--outliers",
            "off",
            "--output",
            "r.json",
            "--tracker-sigma-um",
            "10",
            "--encoder-sigma-um",
            "1",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let v = result(d.path());
    assert_eq!(v["outliers"].as_array().unwrap().len(), 0);
    assert_eq!(v["noise_estimate"]["source"], "given");
}

#[test]
fn remove_with_complex_and_a_bad_action_are_refused() {
    let d = temp_dir();
    measurements(d.path());
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--solver",
            "complex",
            "--outliers",
            "remove",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .contains("error: --outliers remove is not available with --solver complex"),
        "{}",
        r.stderr
    );
    let r = tau(
        d.path(),
        &["calibrate", "--measurements", "m.csv", "--outliers", "drop"],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains("expected off, flag or remove"),
        "{}",
        r.stderr
    );
}

/// A model that does not explain the machine (`link6` on the demo's true machine, whose joints
/// and tracks are off too) makes many poses fail the test: the summary lists the first 20,
/// counts the rest, says the error model is the likely cause, and result.json lists them all.
#[test]
fn many_failing_poses_are_counted_and_blamed_on_the_model() {
    let d = temp_dir();
    let p = d.path();
    let r = tau(p, &["demo", "--out", "demo", "--seed", "7"]);
    assert_eq!(r.code, 0, "{r:?}");
    random_measurements(
        p,
        ("3000", "1", "poses.csv"),
        ("3", &["--geometry", "demo/true-geometry.json"]),
        "m.csv",
    );
    let r = tau(
        p,
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--error-model",
            "link6",
            "--outliers",
            "flag",
            "--output",
            "r.json",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let v = result(p);
    let n = v["outliers"].as_array().unwrap().len();
    assert!(n > 30, "{n} flagged: {}", r.stdout);
    let listed = r
        .stdout
        .lines()
        .filter(|l| l.starts_with("  measurement "))
        .count();
    assert_eq!(listed, 20, "{}", r.stdout);
    assert!(
        r.stdout.contains(&format!("  ... and {} more", n - 20)),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout
            .contains("the error model may not explain the data"),
        "{}",
        r.stdout
    );
}
