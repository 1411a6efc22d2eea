//! Reference points (issue 28): the tracker frame from reference nests, the calibration in the
//! machine frame they define, judged against the independent reference (`tests/reference/`):
//! its true machine, its true tracker frame and its true-accuracy evaluator.

use std::path::Path;
use tau_tests::reference::accuracy::{AccuracyOptions, PlatformPoint, true_accuracy_of_json};
use tau_tests::reference::kinematics::rotation_from_vector;
use tau_tests::reference::session::TrackerFrame;
use tau_tests::reference::{Frame, Session, SessionOptions, V3};
use tau_tests::{Run, tau, temp_dir, write};

/// The tracker of the session: 7 m away, turned -60 degrees and tilted 2 degrees.
fn far_frame(turn_deg: f64) -> Frame {
    let tilt = rotation_from_vector(&(2f64.to_radians() * V3::new(0.6, 0.8, 0.0)));
    Frame {
        rotation: tilt * rotation_from_vector(&(turn_deg.to_radians() * V3::z())),
        translation: V3::new(5.5, -4.2, 1.1),
    }
}

/// A session (seed `seed`, the TCP measured, 6 nests shot to 2 um) in the tracker frame
/// `frame`, its files written into `dir` with `name` the measurements file: `x,y,z` the
/// tracker's shots and `q1..q3` the readings, millimetres.
fn session(dir: &Path, seed: u64, poses: usize, frame: Frame, name: &str) -> Session {
    let mut opts = SessionOptions {
        seed,
        poses,
        frame: TrackerFrame::Given(frame),
        ..SessionOptions::default()
    };
    opts.nominal.targets.clear();
    let s = Session::simulate(&opts).unwrap();
    s.write(dir).unwrap();
    let mut m = String::from("x,y,z,q1,q2,q3,c1,c2,c3,id\n");
    for p in &s.poses {
        let x = p.shots[0].tracker * 1e3;
        let q = p.readings.map(|v| v * 1e3);
        m += &format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            x.x, x.y, x.z, q[0], q[1], q[2], p.bits[0], p.bits[1], p.bits[2], p.id
        );
    }
    write(dir, name, &m);
    s
}

const NESTS: [&str; 4] = [
    "--reference-points",
    "reference-points.csv",
    "--reference-shots",
    "reference-shots.csv",
];

fn calibrate(dir: &Path, extra: &[&str]) -> Run {
    let mut args = vec![
        "calibrate",
        "--measurements",
        "m.csv",
        "--units",
        "mm",
        "--error-model",
        "full",
        "--quiet",
    ];
    args.extend(extra);
    tau(dir, &args)
}

fn json(dir: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// With nests the frame is the true one within 3 standard deviations, and the calibrated
/// machine's true TCP error in the machine frame (no fit) is near the error after a rigid
/// fit; with `--frame auto` on the same shots it is about a millimetre.
#[test]
fn with_reference_nests_the_machine_frame_is_the_true_one() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let s = session(dir, 5, 80, far_frame(-60.0), "m.csv");
    let mut args = NESTS.to_vec();
    args.extend([
        "--reference-sigma-um",
        "2",
        "--output",
        "r.json",
        "--output-geometry",
        "nests.json",
        "--output-frame",
        "nest-frame.json",
    ]);
    let r = calibrate(dir, &args);
    assert_eq!(r.code, 0, "{r:?}");
    assert!(
        r.stdout.contains("tracker frame from 6 reference nests"),
        "{}",
        r.stdout
    );
    let doc = json(dir, "r.json");
    let nests = &doc["reference_points"];
    assert_eq!(nests["used"].as_array().unwrap().len(), 6, "{nests}");
    assert!(nests["left_out"].as_array().unwrap().is_empty());
    let frame = &nests["frame"];
    let rows: Vec<Vec<f64>> = frame["rotation"]
        .as_array()
        .unwrap()
        .iter()
        .map(numbers)
        .collect();
    let est = Frame {
        rotation: nalgebra::Matrix3::from_fn(|i, j| rows[i][j]),
        translation: V3::from_vec(numbers(&frame["translation_m"])),
    };
    let std = numbers(&frame["std"]);
    // The truth in the frame's parameters at the estimate (x, y, z, rx, ry, rz).
    let d = Frame {
        rotation: s.frame.rotation * est.rotation.transpose(),
        translation: V3::zeros(),
    }
    .rpy_deg();
    let t = est.translation - s.frame.translation;
    let e = [
        t.x,
        t.y,
        t.z,
        -d[0].to_radians(),
        -d[1].to_radians(),
        -d[2].to_radians(),
    ];
    for k in 0..6 {
        assert!(
            e[k].abs() <= 3.0 * std[k],
            "parameter {k}: {e:?} against {std:?}"
        );
    }
    let inputs = doc["inputs"].to_string();
    assert!(inputs.contains("reference points sha256"), "{inputs}");
    // The frame file written is the nests'.
    let written = json(dir, "nest-frame.json");
    assert_eq!(written["translation_m"], frame["translation_m"]);
    // No parameter is held by the machine frame's convention: nothing defines the frame but
    // the nests.
    let text = doc.to_string();
    assert!(!text.contains("held at nominal by the frame convention"));

    let opts = AccuracyOptions::default();
    let cal = std::fs::read_to_string(dir.join("nests.json")).unwrap();
    let with = true_accuracy_of_json(&cal, &s.truth, &PlatformPoint::Tcp, None, &opts).unwrap();

    let r = calibrate(dir, &["--frame", "auto", "--output-geometry", "auto.json"]);
    assert_eq!(r.code, 0, "{r:?}");
    let cal = std::fs::read_to_string(dir.join("auto.json")).unwrap();
    let auto = true_accuracy_of_json(&cal, &s.truth, &PlatformPoint::Tcp, None, &opts).unwrap();
    eprintln!(
        "true TCP error, machine frame (no fit) / after a rigid fit: with nests {:.1} / {:.1} \
         um; --frame auto {:.1} / {:.1} um",
        with.rms_um, with.fitted_rms_um, auto.rms_um, auto.fitted_rms_um
    );
    assert!(with.rms_um < 1.5 * with.fitted_rms_um + 10.0, "{with:?}");
    assert!(
        auto.rms_um > 5.0 * with.rms_um,
        "{} {}",
        auto.rms_um,
        with.rms_um
    );

    // Another set-up of the same machine (the tracker moved, new nest shots): validate maps
    // its shots by its nests.
    let other = tmp.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::copy(dir.join("nests.json"), other.join("nests.json")).unwrap();
    session(&other, 5, 30, far_frame(140.0), "v.csv");
    let mut args = vec![
        "validate",
        "--geometry",
        "nests.json",
        "--measurements",
        "v.csv",
        "--units",
        "mm",
    ];
    args.extend(NESTS);
    let v = tau(&other, &args);
    assert_eq!(v.code, 0, "{v:?}");
    let rms: f64 = v
        .stdout
        .split("rms_um ")
        .nth(1)
        .and_then(|t| t.split(',').next())
        .unwrap()
        .parse()
        .unwrap();
    eprintln!("validate of another set-up through its nests: rms {rms:.1} um");
    assert!(
        v.stdout.contains("tracker frame from 6 reference nests"),
        "{}",
        v.stdout
    );
    args.extend(["--format", "json"]);
    let v = tau(&other, &args);
    assert_eq!(v.code, 0, "{v:?}");
    let doc: serde_json::Value = serde_json::from_str(&v.stdout).unwrap();
    assert_eq!(
        doc["reference_points"]["used"].as_array().unwrap().len(),
        6,
        "{doc}"
    );
    assert!(rms < 3.0 * with.rms_um + 30.0, "{}", v.stdout);
}

/// A nest shot 1 mm off is named and left out; the frame is fitted to the others.
#[test]
fn a_gross_nest_is_named_and_left_out() {
    let tmp = temp_dir();
    let dir = tmp.path();
    session(dir, 6, 40, far_frame(-60.0), "m.csv");
    let shots = std::fs::read_to_string(dir.join("reference-shots.csv")).unwrap();
    let mut lines: Vec<String> = shots.lines().map(String::from).collect();
    let mut f: Vec<String> = lines[3].split(',').map(String::from).collect();
    assert_eq!(f[0], "N3");
    f[1] = format!("{}", f[1].parse::<f64>().unwrap() + 1.0);
    lines[3] = f.join(",");
    write(dir, "reference-shots.csv", &(lines.join("\n") + "\n"));
    let mut args = NESTS.to_vec();
    args.extend(["--reference-sigma-um", "2", "--output", "r.json"]);
    let r = calibrate(dir, &args);
    assert_eq!(r.code, 0, "{r:?}");
    assert!(
        r.stderr.contains("warning: reference nest N3 left out"),
        "{}",
        r.stderr
    );
    let doc = json(dir, "r.json");
    let out = &doc["reference_points"]["left_out"];
    assert_eq!(out[0]["id"], "N3", "{out}");
    assert!(out[0]["distance_um"].as_f64().unwrap() > 500.0);
    assert_eq!(doc["reference_points"]["used"].as_array().unwrap().len(), 5);
}

/// Bad reference inputs exit 2 naming the file, the line, the field and the value, or the
/// flags that do not go together.
#[test]
fn bad_reference_inputs_exit_2_and_say_why() {
    let tmp = temp_dir();
    let dir = tmp.path();
    session(dir, 7, 12, far_frame(-60.0), "m.csv");
    write(
        dir,
        "bad.csv",
        "id,x,y,z\nN1,400,-900,0\nN2,2400,abc,0\nN3,2400,800,0\n",
    );
    write(dir, "two.csv", "id,x,y,z\nN1,400,-900,0\nN2,2400,-900,0\n");
    write(
        dir,
        "line.csv",
        "id,x,y,z\nN1,0,0,0\nN2,1000,0,0\nN3,2000,0,0\n",
    );
    let cases: [(&[&str], &str); 7] = [
        (
            &[
                "--reference-points",
                "bad.csv",
                "--reference-shots",
                "reference-shots.csv",
            ],
            "bad.csv:3: column `y`: \"abc\" is not a number",
        ),
        (
            &[
                "--reference-points",
                "two.csv",
                "--reference-shots",
                "reference-shots.csv",
            ],
            "2 reference nest(s) shot and known (N1, N2); at least 3",
        ),
        (
            &[
                "--reference-points",
                "line.csv",
                "--reference-shots",
                "reference-shots.csv",
            ],
            "on one line",
        ),
        (
            &[
                "--reference-points",
                "reference-points.csv",
                "--reference-shots",
                "reference-shots.csv",
                "--frame",
                "estimate",
            ],
            "--frame estimate estimates the tracker frame, but --reference-points",
        ),
        (
            &[
                "--reference-points",
                "reference-points.csv",
                "--reference-shots",
                "reference-shots.csv",
                "--frame",
                "auto",
            ],
            "--frame auto estimates the tracker frame",
        ),
        (
            &["--reference-points", "reference-points.csv"],
            "--reference-shots",
        ),
        (
            &["--reference-shots", "reference-shots.csv"],
            "--reference-points",
        ),
    ];
    for (extra, want) in cases {
        let r = calibrate(dir, extra);
        assert_eq!(r.code, 2, "{extra:?}: {r:?}");
        assert!(r.stderr.contains(want), "{extra:?}: {}", r.stderr);
    }
    // Ids in one file only are named.
    write(
        dir,
        "shots-extra.csv",
        &(std::fs::read_to_string(dir.join("reference-shots.csv"))
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with("N6,"))
            .collect::<Vec<_>>()
            .join("\n")
            + "\nX1,0,0,0\n"),
    );
    let r = calibrate(
        dir,
        &[
            "--reference-points",
            "reference-points.csv",
            "--reference-shots",
            "shots-extra.csv",
            "--reference-sigma-um",
            "2",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert!(
        r.stderr.contains("reference points never shot: N6"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr
            .contains("reference shots of ids that are not reference points (ignored): X1"),
        "{}",
        r.stderr
    );
}

/// `tau validate --frame machine` is refused with what --frame means there.
#[test]
fn validate_frame_machine_says_what_frame_takes() {
    let tmp = temp_dir();
    let dir = tmp.path();
    session(dir, 8, 5, far_frame(-60.0), "m.csv");
    let r = tau(
        dir,
        &[
            "validate",
            "--measurements",
            "m.csv",
            "--units",
            "mm",
            "--frame",
            "machine",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .contains("--frame machine: tau validate's --frame takes a frame file")
            && r.stderr.contains("--reference-points"),
        "{}",
        r.stderr
    );
}
