//! End-to-end tests of `tau ik` and `tau fk`: the real binary on real files.

use tau_tests::{csv_rows, files, tau, temp_dir, thesis_geometry_json, write};

/// Appendix `op.enc`, rows 6 and 9, and `op.C` row 9 (printed to 4 decimals).
const ROW6_Q: [f64; 3] = [0.4357, 0.2118, 0.8090];
const ROW9_Q: [f64; 3] = [0.1878, 0.5606, 1.7909];

fn numbers(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect()
}

#[test]
fn ik_of_a_printed_point_gives_the_printed_q() {
    let d = temp_dir();
    let r = tau(
        d.path(),
        &[
            "ik",
            "1.4",
            "0.3",
            "1.125",
            "--model",
            "thesis",
            "--angles",
            "thesis-degrees",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let q = numbers(&r.stdout);
    for k in 0..3 {
        assert!((q[k] - ROW6_Q[k]).abs() < 5e-5, "{q:?}");
    }
    // At least 12 significant digits are printed.
    assert!(
        r.stdout
            .split_whitespace()
            .all(|s| s.trim_start_matches(['-', '0', '.']).len() >= 12),
        "{}",
        r.stdout
    );
}

#[test]
fn ik_accepts_negative_positionals_and_a_configuration() {
    let d = temp_dir();
    let r = tau(
        d.path(),
        &[
            "ik",
            "0.98",
            "0.48",
            "0.93",
            "--config",
            "1,1,0",
            "--angles",
            "thesis-degrees",
            "--model",
            "thesis",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let q = numbers(&r.stdout);
    for k in 0..3 {
        assert!((q[k] - ROW9_Q[k]).abs() < 5e-5, "{q:?}");
    }
    let r = tau(
        d.path(),
        &[
            "ik", "1.2", "-0.1", "0.9", "--model", "thesis", "--format", "csv",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let rows = csv_rows(&r.stdout);
    assert_eq!(rows[0].join(","), "x,y,z,c1,c2,c3,q1,q2,q3,status");
    assert_eq!(rows[1][1], "-0.1");
    assert_eq!(rows[1][9], "ok");
}

#[test]
fn ik_of_the_unreachable_circle_point_exits_1_naming_arm_2() {
    let d = temp_dir();
    let r = tau(d.path(), &["ik", "1.2", "0", "0.3", "--model", "thesis"]);
    assert_eq!(r.code, 1, "{r:?}");
    assert!(
        r.stderr
            .starts_with("error: arm 2 cannot reach (1.200, 0.000, 0.300): needs 1."),
        "{}",
        r.stderr
    );
    assert!(r.stdout.is_empty());
}

#[test]
fn ik_batch_writes_every_row_with_its_status_and_exits_1_if_any_failed() {
    let d = temp_dir();
    let input = write(
        d.path(),
        "poses.csv",
        "x,y,z,c3\n1.4,0.3,1.125,1\n1.2,0,0.3,1\n0.98,0.48,0.93,0\n",
    );
    let r = tau(
        d.path(),
        &[
            "ik",
            "--input",
            &input,
            "--output",
            "q.csv",
            "--angles",
            "thesis-degrees",
            "--model",
            "thesis",
        ],
    );
    assert_eq!(r.code, 1, "{r:?}");
    let text = std::fs::read_to_string(d.path().join("q.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[1].ends_with(",ok"));
    assert!(lines[2].contains("arm 2 cannot reach"), "{}", lines[2]);
    let row3: Vec<&str> = lines[3].split(',').collect();
    assert_eq!(&row3[3..6], ["1", "1", "0"]);
    let q3: f64 = row3[8].parse().unwrap();
    assert!((q3 - ROW9_Q[2]).abs() < 5e-5);
}

#[test]
fn ik_batch_with_a_bad_field_exits_2_naming_file_line_column_and_value() {
    let d = temp_dir();
    let input = write(d.path(), "poses.csv", "x,y,z\n1.4,0.3,1.125\n1.2,abc,0.3\n");
    let r = tau(d.path(), &["ik", "--input", &input, "--output", "q.csv"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert_eq!(
        r.stderr.trim(),
        "error: poses.csv:3: column `y`: \"abc\" is not a number"
    );
    assert_eq!(
        files(d.path()),
        ["poses.csv"],
        "no output file is left behind"
    );
}

#[test]
fn fk_from_a_guess_returns_the_printed_pose_and_json_works() {
    let d = temp_dir();
    // Radian reading: q of (1.4, 0.3, 1.125) printed by `tau ik` to 17 digits.
    let r = tau(
        d.path(),
        &[
            "fk",
            "0.18517606095081884",
            "0.5270474211893716",
            "0.5061554235368156",
            "--model",
            "thesis",
            "--near",
            "1.41,0.29,1.12",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let t = numbers(&r.stdout);
    assert!(
        (t[0] - 1.4).abs() < 1e-12 && (t[1] - 0.3).abs() < 1e-12 && (t[2] - 1.125).abs() < 1e-12,
        "{t:?}"
    );
    // Thesis reading: the printed q (4 decimals) of row 6 has several assembly modes; --all
    // lists them, nearest the guess first, each giving back q.
    let r = tau(
        d.path(),
        &[
            "fk",
            "0.4357",
            "0.2118",
            "0.8090",
            "--angles",
            "thesis-degrees",
            "--model",
            "thesis",
            "--all",
            "--format",
            "json",
            "--near",
            "1.4,0.3,1.1",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let sols = v.as_array().unwrap();
    assert!(sols.len() > 1, "several assembly modes: {}", r.stdout);
    let distances: Vec<f64> = sols
        .iter()
        .map(|s| s["distance"].as_f64().unwrap())
        .collect();
    assert!(distances.windows(2).all(|w| w[0] <= w[1]), "{distances:?}");
    for s in sols {
        let t: Vec<String> = s["tcp"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.to_string())
            .collect();
        let back = tau(
            d.path(),
            &[
                "ik",
                &t[0],
                &t[1],
                &t[2],
                "--model",
                "thesis",
                "--angles",
                "thesis-degrees",
            ],
        );
        let q = numbers(&back.stdout);
        for k in 0..3 {
            assert!((q[k] - ROW6_Q[k]).abs() < 1e-10, "{q:?}");
        }
    }
}

#[test]
fn fk_batch_round_trips_ik_batch() {
    let d = temp_dir();
    let input = write(
        d.path(),
        "poses.csv",
        "x,y,z\n1.4,0.3,1.125\n1.5,0.25,1.15\n1.6,0.2,1.2\n",
    );
    let r = tau(
        d.path(),
        &[
            "ik", "--input", &input, "--output", "q.csv", "--model", "thesis",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let q = std::fs::read_to_string(d.path().join("q.csv")).unwrap();
    let mut fk_in = String::from("q1,q2,q3,near_x,near_y,near_z\n");
    for row in csv_rows(&q).iter().skip(1) {
        fk_in += &format!(
            "{},{},{},{},{},{}\n",
            row[6], row[7], row[8], row[0], row[1], row[2]
        );
    }
    write(d.path(), "q_in.csv", &fk_in);
    let r = tau(
        d.path(),
        &["fk", "--input", "q_in.csv", "--model", "thesis"],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let back = csv_rows(&r.stdout);
    assert_eq!(back[0].join(","), "q1,q2,q3,c1,c2,c3,x,y,z,status");
    let poses = csv_rows(&q);
    for (b, p) in back.iter().skip(1).zip(poses.iter().skip(1)) {
        for k in 0..3 {
            let got: f64 = b[6 + k].parse().unwrap();
            let want: f64 = p[k].parse().unwrap();
            assert!((got - want).abs() < 1e-10, "{b:?} vs {p:?}");
        }
    }
}

#[test]
fn bad_flags_and_files_exit_2() {
    let d = temp_dir();
    for args in [
        vec!["ik", "1", "2"],
        vec!["ik", "1", "nan", "2"],
        vec!["ik", "1", "0", "1", "--config", "1,2,1"],
        vec!["ik", "--input", "missing.csv"],
        vec!["ik", "1", "0", "1", "--output", "no/such/folder/q.csv"],
        vec!["fk", "0.4", "0.2", "0.8", "--near", "1,2"],
        vec!["ik", "1", "0", "1", "--geometry", "missing.json"],
    ] {
        let r = tau(d.path(), &args);
        assert_eq!(r.code, 2, "{args:?}: {r:?}");
        assert!(r.stderr.contains("error"), "{args:?}: {}", r.stderr);
        assert!(!r.stderr.contains("panicked"), "{args:?}: {}", r.stderr);
    }
    let bad = write(
        d.path(),
        "g.json",
        &thesis_geometry_json().replace("\"L1\": 1.25", "\"L1\": -1"),
    );
    let r = tau(
        d.path(),
        &[
            "ik",
            "1.4",
            "0.3",
            "1.1",
            "--model",
            "thesis",
            "--geometry",
            &bad,
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains("g.json") && r.stderr.contains("L1") && r.stderr.contains("-1"),
        "{}",
        r.stderr
    );
    assert_eq!(files(d.path()), ["g.json"]);
}

/// A perturbed 6-link geometry: every link 1 mm longer and link 3 another 1.5 mm, track 2
/// with an encoder offset of 0.3 mm.
fn perturbed_links_json() -> String {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/gantry-tau-links.json"
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for (j, link) in v["links"].as_array_mut().unwrap().iter_mut().enumerate() {
        let l = link["length"].as_f64().unwrap() + 0.001 + if j == 2 { 0.0015 } else { 0.0 };
        link["length"] = serde_json::json!(l);
    }
    v["tracks"][1]["encoder_offset"] = serde_json::json!(0.0003);
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn links_model_is_the_default_and_reports_the_platform_orientation() {
    let d = temp_dir();
    let g = write(d.path(), "g.json", &perturbed_links_json());
    let input = write(
        d.path(),
        "poses.csv",
        "x,y,z\n1.4,0.2,1.1\n1.2,0.1,1.2\n1.7,0.3,1.0\n",
    );
    let r = tau(
        d.path(),
        &[
            "ik",
            "--input",
            &input,
            "--geometry",
            &g,
            "--output",
            "q.csv",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let q = std::fs::read_to_string(d.path().join("q.csv")).unwrap();
    let rows = csv_rows(&q);
    assert_eq!(rows[0].join(","), "x,y,z,c1,c2,c3,q1,q2,q3,rx,ry,rz,status");
    // Unequal lengths in cluster 2 tilt the platform.
    let tilt: f64 = rows[1][9..12]
        .iter()
        .map(|s| s.parse::<f64>().unwrap().powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(tilt > 1e-4, "{q}");
    // FK of the encoder readings gives the poses back.
    let mut fk_in = String::from("q1,q2,q3,near_x,near_y,near_z\n");
    for row in rows.iter().skip(1) {
        fk_in += &format!(
            "{},{},{},{},{},{}\n",
            row[6], row[7], row[8], row[0], row[1], row[2]
        );
    }
    write(d.path(), "q_in.csv", &fk_in);
    let r = tau(d.path(), &["fk", "--input", "q_in.csv", "--geometry", &g]);
    assert_eq!(r.code, 0, "{r:?}");
    let back = csv_rows(&r.stdout);
    for (b, p) in back.iter().skip(1).zip(rows.iter().skip(1)) {
        for k in 0..3 {
            let got: f64 = b[6 + k].parse().unwrap();
            let want: f64 = p[k].parse().unwrap();
            assert!((got - want).abs() < 1e-10, "{b:?} vs {p:?}");
            let rot: f64 = b[9 + k].parse().unwrap();
            let rot_ik: f64 = p[9 + k].parse().unwrap();
            assert!((rot - rot_ik).abs() < 1e-10);
        }
    }
    // The encoder offset of track 2 is in the readings: nominal q2 + 0.3 mm + length effects,
    // so the readings differ from the nominal geometry's.
    let r0 = tau(d.path(), &["ik", "1.4", "0.2", "1.1", "--format", "csv"]);
    let nominal = csv_rows(&r0.stdout);
    let dq2: f64 = rows[1][7].parse::<f64>().unwrap() - nominal[1][7].parse::<f64>().unwrap();
    assert!(dq2.abs() > 1e-4, "{dq2}");
}

#[test]
fn malformed_links_geometry_exits_2_naming_the_field() {
    let d = temp_dir();
    let good: serde_json::Value = serde_json::from_str(&perturbed_links_json()).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        f(&mut v);
        serde_json::to_string_pretty(&v).unwrap()
    };
    let cases = [
        (
            edit(&|v| v["links"][3]["length"] = serde_json::json!(-1.25)),
            "links[3].length",
        ),
        (
            edit(&|v| v["tracks"][0]["dirección"] = serde_json::json!([1, 0, 0])),
            "dirección",
        ),
        (
            edit(&|v| v["tracks"][2]["direction"] = serde_json::json!([0, 0, 0])),
            "tracks[2].direction",
        ),
        (
            edit(&|v| v["links"].as_array_mut().unwrap().truncate(5)),
            "links",
        ),
    ];
    for (text, field) in cases {
        let g = write(d.path(), "bad.json", &text);
        let r = tau(d.path(), &["ik", "1.4", "0.2", "1.1", "--geometry", &g]);
        assert_eq!(r.code, 2, "{field}: {r:?}");
        assert!(
            r.stderr.contains("bad.json") && r.stderr.contains(field),
            "{field}: {}",
            r.stderr
        );
    }
}
