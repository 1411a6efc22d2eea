//! End-to-end: a session measured in a laser tracker's frame (turned, tilted, metres away)
//! calibrates and validates as the same data in the machine frame; bad frame files and
//! refused flag combinations exit 2 with nothing written.

use tau_tests::{files, tau, temp_dir, write};

/// A frame file: heading `yaw_deg` about z after a tilt `tilt_deg` about x, translation `t`.
fn frame_json(yaw_deg: f64, tilt_deg: f64, t: [f64; 3]) -> String {
    let (sy, cy) = yaw_deg.to_radians().sin_cos();
    let (st, ct) = tilt_deg.to_radians().sin_cos();
    // R = Rz(yaw) Rx(tilt)
    let r = [
        [cy, -sy * ct, sy * st],
        [sy, cy * ct, -cy * st],
        [0.0, st, ct],
    ];
    serde_json::json!({ "rotation": r, "translation_m": t }).to_string()
}

fn ok(r: &tau_tests::Run) {
    assert_eq!(r.code, 0, "stderr: {}", r.stderr);
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

/// Seeded poses in the planning box: `tau path random`.
fn session(d: &std::path::Path) {
    write(d, "true.json", &true_geometry());
    for (n, seed, name) in [("60", "1", "poses.csv"), ("40", "2", "vposes.csv")] {
        ok(&tau(
            d,
            &[
                "path", "random", "--count", n, "--seed", seed, "--output", name,
            ],
        ));
    }
}

/// The nominal 6-link geometry with lengths off by a few tenths of a millimetre.
fn true_geometry() -> String {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/gantry-tau-links.json"
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let dl = [1.1e-3, -0.7e-3, 0.4e-3, -1.5e-3, 0.9e-3, 0.2e-3];
    for (link, d) in v["links"].as_array_mut().unwrap().iter_mut().zip(dl) {
        let l = link["length"].as_f64().unwrap() + d;
        link["length"] = serde_json::json!(l);
    }
    v.to_string()
}

fn simulate(d: &std::path::Path, poses: &str, out: &str, frame: Option<&str>, seed: &str) {
    let mut args = vec![
        "simulate",
        "--geometry",
        "true.json",
        "--poses",
        poses,
        "--seed",
        seed,
        "--output",
        out,
    ];
    if let Some(f) = frame {
        args.extend(["--tracker-frame", f]);
    }
    ok(&tau(d, &args));
}

fn calibrate(d: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "calibrate",
        "--measurements",
        "m.csv",
        "--validation",
        "v.csv",
        "--format",
        "json",
        "--quiet",
    ];
    args.extend(extra);
    let r = tau(d, &args);
    ok(&r);
    json(&r.stdout)
}

#[test]
fn a_tracker_frame_session_validates_as_the_machine_frame_session() {
    let machine = temp_dir();
    let tracker = temp_dir();
    for d in [machine.path(), tracker.path()] {
        session(d);
    }
    write(
        tracker.path(),
        "tracker.json",
        &frame_json(130.0, 3.0, [12.0, -7.0, 1.5]),
    );
    simulate(machine.path(), "poses.csv", "m.csv", None, "3");
    simulate(machine.path(), "vposes.csv", "v.csv", None, "4");
    simulate(
        tracker.path(),
        "poses.csv",
        "m.csv",
        Some("tracker.json"),
        "3",
    );
    simulate(
        tracker.path(),
        "vposes.csv",
        "v.csv",
        Some("tracker.json"),
        "4",
    );
    // The tracker's file really is far away from the machine's.
    let m0 = std::fs::read_to_string(machine.path().join("m.csv")).unwrap();
    let t0 = std::fs::read_to_string(tracker.path().join("m.csv")).unwrap();
    assert_ne!(m0.lines().nth(1), t0.lines().nth(1));

    for model in ["link6", "link6-enc", "full"] {
        let known = calibrate(
            machine.path(),
            &["--error-model", model, "--frame", "machine"],
        );
        let identity = calibrate(machine.path(), &["--error-model", model]);
        let rms = |v: &serde_json::Value| v["validation_after"]["rms_um"].as_f64().unwrap();
        let tr = calibrate(
            tracker.path(),
            &[
                "--error-model",
                model,
                "--output-frame",
                "frame.json",
                "--output-geometry",
                "cal.json",
            ],
        );
        assert!(known["frame"].is_null() && !identity["frame"].is_null());
        let (k, i, r) = (rms(&known), rms(&identity), rms(&tr));
        eprintln!(
            "{model}: --frame machine {k:.3} um, estimated on machine data {i:.3} um, tracker frame {r:.3} um"
        );
        assert!((r / i - 1.0).abs() < 1e-3, "{model}: {r} vs {i}");
        // One session: the frame's six extra parameters move the figure by a few per cent.
        assert!((r / k - 1.0).abs() < 0.06, "{model}: {r} vs {k}");
        // Validation in the tracker frame: with the session's frame, and registered.
        let with_frame = tau(
            tracker.path(),
            &[
                "validate",
                "--geometry",
                "cal.json",
                "--measurements",
                "v.csv",
                "--frame",
                "frame.json",
                "--format",
                "json",
            ],
        );
        ok(&with_frame);
        let wf = json(&with_frame.stdout)["rms_um"].as_f64().unwrap();
        assert!((wf / r - 1.0).abs() < 1e-9, "{model}: {wf} vs {r}");
        let registered = tau(
            tracker.path(),
            &[
                "validate",
                "--geometry",
                "cal.json",
                "--measurements",
                "v.csv",
                "--register",
                "--format",
                "json",
            ],
        );
        ok(&registered);
        let reg = json(&registered.stdout);
        assert_eq!(reg["registration"]["dof_used"], 6);
        assert_eq!(reg["registration"]["dof_left"], 114);
        let dof = reg["registration"]["rms_dof_um"].as_f64().unwrap();
        assert!(
            (dof / r - 1.0).abs() < 0.06,
            "{model}: registered {dof} vs {r}"
        );
        // The frame file is the tracker's set-up, with its uncertainty.
        let f = json(&std::fs::read_to_string(tracker.path().join("frame.json")).unwrap());
        let t = f["translation_m"].as_array().unwrap();
        assert!((t[0].as_f64().unwrap() - 12.0).abs() < 2e-3, "{f}");
        assert!(f["covariance"].is_array() && f["std"].is_array(), "{f}");
    }
}

const FRAME_OK: &str = r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"translation_m":[0,0,0]}"#;

#[test]
fn bad_frame_files_exit_2_naming_file_and_field_and_write_nothing() {
    let d = temp_dir();
    write(d.path(), "poses.csv", "x,y,z\n1.4,0.15,1.15\n1.3,0.1,1.1\n");
    write(
        d.path(),
        "m.csv",
        "x,y,z,q1,q2,q3\n1.4,0.15,1.15,0.6,0.7,0.8\n",
    );
    let cases = [
        (
            r#"{"translation_m":[0,0,0]}"#,
            "field `rotation`: is missing",
        ),
        (
            r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]]}"#,
            "field `translation_m`: is missing",
        ),
        (
            r#"{"rotation":[1,0,0],"translation_m":[0,0,0]}"#,
            "field `rotation[0]`: must be an array of 3 numbers",
        ),
        (
            r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"translation_m":[0,0,0,1]}"#,
            "field `translation_m`: must have 3 numbers, got 4",
        ),
        (
            r#"{"rotation":[[1,0.01,0],[0,1,0],[0,0,1]],"translation_m":[0,0,0]}"#,
            "field `rotation`: is not orthonormal",
        ),
        (
            r#"{"rotation":[[1,0,0],[0,1,0],[0,0,-1]],"translation_m":[0,0,0]}"#,
            "field `rotation`: is a reflection",
        ),
        (
            r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"translation_m":[0,null,0]}"#,
            "field `translation_m[1]`: must be a finite number, got null",
        ),
        (
            "{\"rotation\":[[1,0,0],[0,1,0],[0,0,1]],\n\"translation_m\":[NaN,0,0]}",
            "bad.json:2: not JSON",
        ),
        (
            r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"translation_m":[0,0,0],"covariance":[[1]]}"#,
            "field `covariance`: must have 6 rows",
        ),
    ];
    for (text, want) in cases {
        write(d.path(), "bad.json", text);
        for args in [
            vec![
                "validate",
                "--measurements",
                "m.csv",
                "--frame",
                "bad.json",
                "--output",
                "out.txt",
            ],
            vec![
                "simulate",
                "--poses",
                "poses.csv",
                "--tracker-frame",
                "bad.json",
                "--output",
                "out.csv",
            ],
        ] {
            let r = tau(d.path(), &args);
            assert_eq!(r.code, 2, "{args:?} {text}: {}", r.stderr);
            assert!(
                r.stderr.starts_with("error: ")
                    && r.stderr.contains(want)
                    && r.stderr.contains("bad.json"),
                "{text}: {}",
                r.stderr
            );
            assert!(!r.stderr.contains("panicked"));
        }
        let mut left = files(d.path());
        left.sort();
        assert_eq!(left, ["bad.json", "m.csv", "poses.csv"], "{text}");
    }
    write(d.path(), "ok.json", FRAME_OK);
    let r = tau(
        d.path(),
        &["validate", "--measurements", "m.csv", "--frame", "ok.json"],
    );
    ok(&r);
}

#[test]
fn refused_frame_flags_exit_2_with_nothing_written() {
    let d = temp_dir();
    write(
        d.path(),
        "m.csv",
        "x,y,z,q1,q2,q3\n1.4,0.15,1.15,0.6,0.7,0.8\n",
    );
    write(d.path(), "f.json", FRAME_OK);
    let thesis = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/thesis-geometry.json"
    ));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "calibrate",
                "--measurements",
                "m.csv",
                "--frame",
                "machine",
                "--output-frame",
                "o.json",
            ],
            "--output-frame needs the frame estimated",
        ),
        (
            vec![
                "validate",
                "--measurements",
                "m.csv",
                "--frame",
                "f.json",
                "--register",
            ],
            "cannot be used with",
        ),
    ];
    for (args, want) in cases {
        let r = tau(d.path(), &args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(want), "{}", r.stderr);
    }
    if let Ok(t) = thesis {
        write(d.path(), "thesis.json", &t);
        let r = tau(
            d.path(),
            &[
                "calibrate",
                "--measurements",
                "m.csv",
                "--geometry",
                "thesis.json",
                "--frame",
                "estimate",
            ],
        );
        assert_eq!(r.code, 2, "{}", r.stderr);
        assert!(
            r.stderr
                .contains("--frame estimate applies to the 6-link error models"),
            "{}",
            r.stderr
        );
    }
    let mut left = files(d.path());
    left.sort();
    assert!(!left.iter().any(|f| f == "o.json"), "{left:?}");
}
