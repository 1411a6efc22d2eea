//! Track ranges, units and gross errors: the real binary on a geometry with track ranges, on
//! positions typed in millimetres, and on a validation set with a grossly wrong row.

use std::path::Path;
use tau_tests::{csv_rows, files, random_measurements, tau, temp_dir, write};

/// The nominal 6-link geometry with `range` on every track, written to `dir/name`.
fn ranged_geometry(dir: &Path, name: &str, range: [f64; 2]) -> String {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/gantry-tau-links.json"),
    )
    .expect("data/gantry-tau-links.json");
    let mut g: serde_json::Value = serde_json::from_str(&text).expect("geometry JSON");
    for t in g["tracks"].as_array_mut().expect("tracks") {
        t["range"] = serde_json::json!(range);
    }
    write(dir, name, &serde_json::to_string_pretty(&g).expect("JSON"))
}

/// Exact measurements of `count` random poses by the nominal machine, written to `dir/name`.
fn measurements(dir: &Path, name: &str, count: &str, seed: &str) -> String {
    let poses = format!("{name}.poses.csv");
    random_measurements(
        dir,
        (count, seed, &poses),
        (
            seed,
            &["--tracker-sigma-um", "10", "--encoder-sigma-um", "0"],
        ),
        name,
    );
    name.to_string()
}

#[test]
fn ik_of_a_pose_outside_the_track_range_fails_instead_of_printing_q() {
    // The case: range [-0.1, 1.5], tau ik 0.2 0.2 1.1 needs q1 = -1.096.
    let d = temp_dir();
    let g = ranged_geometry(d.path(), "g.json", [-0.1, 1.5]);
    let r = tau(
        d.path(),
        &[
            "ik",
            "--geometry",
            &g,
            "0.2",
            "0.2",
            "1.1",
            "--output",
            "q.txt",
        ],
    );
    assert_eq!(r.code, 1, "{r:?}");
    assert!(
        r.stderr
            .starts_with("error: arm 1 at (0.200, 0.200, 1.100): cart position -1.0962 m")
            && r.stderr
                .contains("outside the track range [-0.1000, 1.5000] m"),
        "{}",
        r.stderr
    );
    assert_eq!(files(d.path()), ["g.json"]);
    // Inside the range the pose is solved as before.
    let r = tau(d.path(), &["ik", "--geometry", &g, "1.4", "0.2", "1.1"]);
    assert_eq!(r.code, 0, "{r:?}");
}

#[test]
fn ik_rows_outside_the_range_have_their_own_status() {
    let d = temp_dir();
    let g = ranged_geometry(d.path(), "g.json", [-0.1, 1.5]);
    write(
        d.path(),
        "p.csv",
        "x,y,z\n1.4,0.2,1.1\n0.2,0.2,1.1\n1.2,0.0,-2.5\n",
    );
    let r = tau(
        d.path(),
        &[
            "ik",
            "--geometry",
            &g,
            "--input",
            "p.csv",
            "--format",
            "csv",
        ],
    );
    assert_eq!(r.code, 1, "{r:?}");
    let lines: Vec<&str> = r.stdout.lines().collect();
    assert_eq!(lines.len(), 4, "{}", r.stdout);
    assert!(lines[1].ends_with(",ok"), "{}", lines[1]);
    // The status (quoted: it has commas) says which failure it is; the q fields are empty.
    assert!(
        lines[2].starts_with("0.2,0.2,1.1,1,1,1,,,,,,,\"arm 1 at (0.200, 0.200, 1.100): cart")
            && lines[2].contains("outside the track range [-0.1000, 1.5000] m"),
        "{}",
        lines[2]
    );
    assert!(
        lines[3].contains("cannot reach") && !lines[3].contains("track range"),
        "{}",
        lines[3]
    );
}

#[test]
fn fk_of_readings_outside_the_range_fails() {
    let d = temp_dir();
    let g = ranged_geometry(d.path(), "g.json", [-0.1, 1.5]);
    let r = tau(d.path(), &["fk", "--geometry", &g, "1.6", "1.2", "1.1"]);
    assert_eq!(r.code, 1, "{r:?}");
    assert!(
        r.stderr
            .contains("cart position 1.6000 m is outside the track range"),
        "{}",
        r.stderr
    );
    write(d.path(), "q.csv", "q1,q2,q3\n1.0,1.2,1.1\n1.6,1.2,1.1\n");
    let r = tau(
        d.path(),
        &[
            "fk",
            "--geometry",
            &g,
            "--input",
            "q.csv",
            "--format",
            "csv",
        ],
    );
    assert_eq!(r.code, 1, "{r:?}");
    let rows = csv_rows(&r.stdout);
    assert!(rows[1].last().unwrap().ends_with("ok"), "{}", r.stdout);
    assert!(r.stdout.contains("outside the track range"), "{}", r.stdout);
}

#[test]
fn simulate_and_observability_refuse_a_pose_outside_the_range_naming_its_line() {
    let d = temp_dir();
    let g = ranged_geometry(d.path(), "g.json", [-0.1, 1.5]);
    write(d.path(), "p.csv", "x,y,z\n1.4,0.2,1.1\n\n0.2,0.2,1.1\n");
    let r = tau(
        d.path(),
        &[
            "simulate",
            "--geometry",
            &g,
            "--poses",
            "p.csv",
            "--output",
            "m.csv",
        ],
    );
    assert_eq!(r.code, 1, "{r:?}");
    assert!(
        r.stderr
            .starts_with("error: p.csv:4: pose 2 at (0.200, 0.200, 1.100)")
            && r.stderr.contains("outside the track range"),
        "{}",
        r.stderr
    );
    assert_eq!(files(d.path()), ["g.json", "p.csv"]);
    let r = tau(
        d.path(),
        &["observability", "--geometry", &g, "--poses", "p.csv"],
    );
    assert_eq!(r.code, 1, "{r:?}");
    assert!(
        r.stderr.starts_with("error: p.csv:4: pose 2") && r.stderr.contains("track range"),
        "{}",
        r.stderr
    );
}

#[test]
fn planned_poses_lie_inside_the_track_ranges() {
    // Range [-0.2, 0.9]: in the default region x 0.9..1.9, q1 (about x - 1.3) is below it
    // for x < 1.1 and q3 (about x - 0.8) above it for x > 1.7, so candidates are rejected on
    // both sides; every chosen pose must solve inside the range.
    let d = temp_dir();
    let g = ranged_geometry(d.path(), "g.json", [-0.2, 0.9]);
    let r = tau(
        d.path(),
        &[
            "plan",
            "--geometry",
            &g,
            "--candidates",
            "40",
            "--count",
            "8",
            "--seed",
            "1",
            "--output",
            "planned.csv",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let r = tau(
        d.path(),
        &[
            "ik",
            "--geometry",
            &g,
            "--input",
            "planned.csv",
            "--format",
            "csv",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(csv_rows(&r.stdout).len(), 9, "{}", r.stdout);
}

#[test]
fn calibrate_flags_measurements_outside_the_range_by_line() {
    let d = temp_dir();
    let m = measurements(d.path(), "m.csv", "30", "2");
    // The same measurements with a range on the nominal: q1 of some lie below 0.2.
    let g = ranged_geometry(d.path(), "g.json", [0.2, 1.5]);
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            &m,
            "--geometry",
            &g,
            "--output",
            "r.json",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let warnings: Vec<&str> = r
        .stderr
        .lines()
        .filter(|l| l.starts_with("warning: m.csv:"))
        .collect();
    assert!(!warnings.is_empty(), "{}", r.stderr);
    assert!(
        warnings[0].contains(": measurement ") && warnings[0].contains("outside the track range"),
        "{}",
        warnings[0]
    );
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("r.json")).unwrap()).unwrap();
    let flags = result["measurements_out_of_range"]
        .as_array()
        .expect("measurements_out_of_range");
    assert_eq!(flags.len(), warnings.len());
    assert_eq!(flags[0]["range_m"], serde_json::json!([0.2, 1.5]));
    assert!(flags[0]["q_m"].as_f64().unwrap() < 0.2);
    // Without ranges nothing is flagged and the key is absent.
    let r = tau(
        d.path(),
        &[
            "calibrate",
            "--measurements",
            &m,
            "--output",
            "r0.json",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert!(!r.stderr.contains("warning"), "{}", r.stderr);
    let text = std::fs::read_to_string(d.path().join("r0.json")).unwrap();
    assert!(!text.contains("measurements_out_of_range"));
}

#[test]
fn millimetres_are_a_unit_error_with_a_hint() {
    let d = temp_dir();
    let r = tau(d.path(), &["ik", "1400", "200", "1100"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .starts_with("error: TCP position (1400.000, 200.000, 1100.000) is ")
            && r.stderr
                .contains("it looks like millimetres, but is read as metres: pass --units mm"),
        "{}",
        r.stderr
    );
    let r = tau(d.path(), &["fk", "1000", "1200", "1100"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert!(r.stderr.contains("millimetres"), "{}", r.stderr);
    let r = tau(
        d.path(),
        &[
            "plan",
            "--min",
            "900,-100,900",
            "--max",
            "1900,400,1400",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .starts_with("error: --min: TCP position (900.000, -100.000, 900.000)")
            && r.stderr.contains("millimetres"),
        "{}",
        r.stderr
    );

    write(d.path(), "p.csv", "x,y,z\n1.4,0.2,1.1\n900,-100,1400\n");
    let want =
        "p.csv:3: column `z`: \"1400\" is part of TCP position (900.000, -100.000, 1400.000)";
    for args in [
        vec!["ik", "--input", "p.csv", "--output", "out.csv"],
        vec!["simulate", "--poses", "p.csv", "--output", "out.csv"],
        vec!["observability", "--poses", "p.csv"],
    ] {
        let r = tau(d.path(), &args);
        assert_eq!(r.code, 2, "{args:?}: {r:?}");
        assert!(r.stderr.contains(want), "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains("millimetres"), "{args:?}: {}", r.stderr);
        assert_eq!(files(d.path()), ["p.csv"], "{args:?}");
    }

    write(
        d.path(),
        "m.csv",
        "x,y,z,q1,q2,q3\n1.4,0.2,1.1,0.1,0.35,0.6\n1.4,0.2,1.1,100,350,600\n",
    );
    for args in [
        vec!["validate", "--measurements", "m.csv", "--output", "out.txt"],
        vec![
            "calibrate",
            "--measurements",
            "m.csv",
            "--output",
            "out.json",
        ],
    ] {
        let r = tau(d.path(), &args);
        assert_eq!(r.code, 2, "{args:?}: {r:?}");
        assert!(
            r.stderr
                .contains("m.csv:3: column `q1`: \"100\" is part of encoder reading q1 = 100 m"),
            "{args:?}: {}",
            r.stderr
        );
        assert_eq!(files(d.path()), ["m.csv", "p.csv"], "{args:?}");
    }
}

#[test]
fn measurement_errors_name_file_and_line() {
    let d = temp_dir();
    // Readings no assembly of the nominal machine can meet: line 3 (after a blank line 2).
    write(
        d.path(),
        "m.csv",
        "x,y,z,q1,q2,q3\n\n1.4,0.2,1.1,0.0,5.0,0.0\n",
    );
    let r = tau(
        d.path(),
        &["validate", "--measurements", "m.csv", "--output", "v.txt"],
    );
    assert_eq!(r.code, 1, "{r:?}");
    assert!(
        r.stderr
            .starts_with("error: m.csv:3: measurement 1: no forward kinematics solution"),
        "{}",
        r.stderr
    );
    assert_eq!(files(d.path()), ["m.csv"]);
}

#[test]
fn validate_names_a_gross_error_and_gives_figures_without_it() {
    let d = temp_dir();
    let v = measurements(d.path(), "v.csv", "20", "4");
    let text = std::fs::read_to_string(d.path().join(&v)).unwrap();
    // Row 5 of the file (measurement 4) 4.2 m off in z.
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut f: Vec<String> = lines[4].split(',').map(str::to_string).collect();
    f[2] = (f[2].parse::<f64>().unwrap() + 4.2).to_string();
    lines[4] = f.join(",");
    write(d.path(), "bad.csv", &(lines.join("\n") + "\n"));

    let r = tau(d.path(), &["validate", "--measurements", "bad.csv"]);
    assert_eq!(r.code, 0, "{r:?}");
    assert!(
        r.stderr
            .starts_with("warning: bad.csv:5: measurement 4: error 4199")
            && r.stderr.contains("implausible for the noise"),
        "{}",
        r.stderr
    );
    assert!(
        r.stdout
            .contains("without the 1 outlier(s) (measurement 4): 19 poses"),
        "{}",
        r.stdout
    );
    let r = tau(
        d.path(),
        &["validate", "--measurements", "bad.csv", "--format", "json"],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["poses"], 20);
    assert!(j["max_um"].as_f64().unwrap() > 4.1e6);
    let o = j["outliers"].as_array().unwrap();
    assert_eq!(o.len(), 1, "{}", r.stdout);
    assert_eq!(o[0]["measurement"], 4);
    assert_eq!(o[0]["line"], 5);
    assert!((o[0]["error_um"].as_f64().unwrap() - 4.2e6).abs() < 100.0);
    assert_eq!(j["without_outliers"]["poses"], 19);
    assert!(j["without_outliers"]["max_um"].as_f64().unwrap() < 100.0);

    // The clean set: nothing flagged, `outliers` written empty, no warning.
    let r = tau(
        d.path(),
        &["validate", "--measurements", &v, "--format", "json"],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(r.stderr, "");
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["outliers"], serde_json::json!([]));
    assert!(j.get("without_outliers").is_none());
}
