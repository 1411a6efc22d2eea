//! End-to-end: a calibration of more than 10,000 poses keeps its result document small. The
//! per-pose residuals and TCPs go to `<stem>.residuals.csv` beside `--output` (named in the
//! document as `residuals_file`), hold the same numbers as the inline document printed by
//! `--format json`, and `tau report` reads them back. Without that file the report stops with
//! exit 2 and names it.

use tau_tests::{random_measurements, tau, temp_dir};

/// The numbers of a JSON array of `[x, y, z]` triples.
fn triples(v: &serde_json::Value) -> Vec<[f64; 3]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let t = t.as_array().unwrap();
            [0, 1, 2].map(|k| t[k].as_f64().unwrap())
        })
        .collect()
}

#[test]
fn above_ten_thousand_poses_the_residuals_go_to_a_csv_beside_the_result() {
    let d = temp_dir();
    let p = d.path();
    let n = 10_050;
    let count = n.to_string();
    random_measurements(p, (&count, "1", "poses.csv"), ("2", &[]), "m.csv");
    let r = tau(
        p,
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--error-model",
            "link6",
            "--output",
            "r.json",
            "--format",
            "json",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let inline: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let text = std::fs::read_to_string(p.join("r.json")).unwrap();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(file["residuals_file"], "r.residuals.csv");
    assert!(inline.get("residuals_file").is_none());
    assert_eq!(file["residuals_after"].as_array().unwrap().len(), 0);
    assert!(text.len() < 1_000_000, "{} bytes", text.len());
    // The CSV holds what the inline document holds, to the last digit.
    let csv = std::fs::read_to_string(p.join("r.residuals.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), n);
    let before = triples(&inline["residuals_before"]);
    let after = triples(&inline["residuals_after"]);
    let tcp = triples(&inline["accuracy"]["calibration_tcp_m"]);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], (i + 1) as f64);
        assert_eq!(row[1..4], tcp[i], "row {i}");
        assert_eq!(row[4..7], before[i], "row {i}");
        assert_eq!(row[7..10], after[i], "row {i}");
    }
    let r = tau(p, &["report", "r.json", "--out", "rep"]);
    assert_eq!(r.code, 0, "{r:?}");
    assert!(p.join("rep/report.html").exists());
    std::fs::remove_file(p.join("r.residuals.csv")).unwrap();
    let r = tau(p, &["report", "r.json", "--out", "rep2"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert!(r.stderr.contains("r.residuals.csv"), "{}", r.stderr);
    assert!(!p.join("rep2").exists());
}

/// The per-pose file `--output` implies is an output too: an input of that name is refused
/// (exit 2, nothing written) whatever the number of poses.
#[test]
fn an_input_named_as_the_per_pose_file_is_refused() {
    let d = temp_dir();
    let p = d.path();
    random_measurements(p, ("30", "1", "poses.csv"), ("2", &[]), "x.residuals.csv");
    let before = std::fs::read(p.join("x.residuals.csv")).unwrap();
    let r = tau(
        p,
        &[
            "calibrate",
            "--measurements",
            "x.residuals.csv",
            "--error-model",
            "link6",
            "--output",
            "x.json",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(r.stderr.contains("x.residuals.csv"), "{}", r.stderr);
    assert!(!p.join("x.json").exists());
    assert_eq!(std::fs::read(p.join("x.residuals.csv")).unwrap(), before);
}
