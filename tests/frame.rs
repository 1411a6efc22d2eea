//! End-to-end: a session measured in a laser tracker's frame (turned, tilted, metres away)
//! calibrates and validates as the same data in the machine frame; bad frame files and
//! refused flag combinations exit 2 with nothing written.

use tau_tests::{
    controller_log_mm, files, merge_mm, simulated_rows, tau, temp_dir, thesis_geometry_json, write,
};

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
    calibrate_files(d, "m.csv", "v.csv", extra)
}

/// `tau calibrate --format json` of `measurements`, validated on `validation`, with `extra`.
fn calibrate_files(
    d: &std::path::Path,
    measurements: &str,
    validation: &str,
    extra: &[&str],
) -> serde_json::Value {
    let mut args = vec![
        "calibrate",
        "--measurements",
        measurements,
        "--validation",
        validation,
        "--format",
        "json",
        "--quiet",
    ];
    args.extend(extra);
    run_json(d, &args)
}

/// `tau args` in `d`, which must succeed, and its standard output as JSON.
fn run_json(d: &std::path::Path, args: &[&str]) -> serde_json::Value {
    let r = tau(d, args);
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
        let identity = calibrate(
            machine.path(),
            &["--error-model", model, "--frame", "estimate"],
        );
        let rms = |v: &serde_json::Value| v["validation_after"]["rms_um"].as_f64().unwrap();
        // The default (--frame auto) on machine-frame data: the frame held at the identity,
        // and the run --frame machine's, where the test says the data cannot tell it from
        // the identity; else --frame estimate's (and always for `full`, which has no test).
        let auto = calibrate(
            machine.path(),
            &[
                "--error-model",
                model,
                "--output-frame",
                "auto-frame.json",
                "--output-geometry",
                "auto-cal.json",
            ],
        );
        let test = &auto["frame"]["identity_test"];
        assert_eq!(test.is_null(), model == "full", "{model}: {auto}");
        let held = test["held"].as_bool() == Some(true);
        eprintln!("{model}: identity test {test}");
        // The summary says what was decided.
        let text = tau(
            machine.path(),
            &[
                "calibrate",
                "--measurements",
                "m.csv",
                "--error-model",
                model,
                "--quiet",
            ],
        );
        ok(&text);
        let line = text
            .stdout
            .lines()
            .find(|l| l.starts_with("measurement frame:"))
            .unwrap_or_default()
            .to_string();
        let said = match (model, held) {
            ("full", _) => "yaw",
            (_, true) => "held at the identity, as --frame machine",
            (_, false) => "): estimated",
        };
        assert!(line.contains(said), "{model}: {line}");
        let same = if held { &known } else { &identity };
        assert_eq!(auto["parameters"], same["parameters"], "{model}");
        assert_eq!(rms(&auto), rms(same), "{model}");
        let auto_framed = validate_json(
            machine.path(),
            "auto-cal.json",
            "v.csv",
            &["--frame", "auto-frame.json"],
        );
        assert_eq!(
            auto_framed["rms_um"].as_f64().unwrap(),
            rms(&auto),
            "{model}"
        );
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
        // The tracker's data-sheet error weights the shots instead of an estimated noise.
        let mpe = calibrate(
            tracker.path(),
            &["--error-model", model, "--tracker-mpe", "15um+6um/m"],
        );
        let inputs = mpe["inputs"].as_array().unwrap();
        let noise = inputs.iter().find(|p| p[0] == "noise").unwrap()[1]
            .as_str()
            .unwrap();
        assert!(
            noise.starts_with("given: tracker MPE 15um+6um/m"),
            "{noise}"
        );
        assert_eq!(
            mpe["noise_estimate"]["source"], "given",
            "{}",
            mpe["noise_estimate"]
        );
        // sigma at the first pose's distance (about 13.5 m): (15 + 6 d) / 2 um.
        let t = mpe["noise_estimate"]["tracker_sigma_um"].as_f64().unwrap();
        assert!((40.0..60.0).contains(&t), "{t}");
        // A tracker 14 m away is no identity frame.
        if model != "full" {
            assert_eq!(tr["frame"]["identity_test"]["held"], false, "{model}");
        }
        let (k, i, r) = (rms(&known), rms(&identity), rms(&tr));
        eprintln!(
            "{model}: --frame machine {k:.3} um, estimated on machine data {i:.3} um, tracker frame {r:.3} um"
        );
        assert!((r / i - 1.0).abs() < 1e-3, "{model}: {r} vs {i}");
        // One session: the frame's six extra parameters move the figure by a few per cent.
        assert!((r / k - 1.0).abs() < 0.06, "{model}: {r} vs {k}");
        // Validation in the tracker frame: with the session's frame, and registered.
        let framed = validate_json(
            tracker.path(),
            "cal.json",
            "v.csv",
            &["--frame", "frame.json"],
        );
        let wf = framed["rms_um"].as_f64().unwrap();
        assert!((wf / r - 1.0).abs() < 1e-9, "{model}: {wf} vs {r}");
        let reg = validate_json(tracker.path(), "cal.json", "v.csv", &["--register"]);
        // The predicted RMS beside the measured one, in the tracker's frame: the machine's
        // rigid placement is taken up by the frame, so only what no rigid motion explains is
        // predicted (the marginal covariance of `full` alone predicted 70 times too much).
        for (how, v) in [("--frame", &framed), ("--register", &reg)] {
            let (p, m) = (
                v["predicted_rms_um"].as_f64().unwrap(),
                v["rms_um"].as_f64().unwrap(),
            );
            eprintln!("{model} {how}: predicted {p:.3} um, measured {m:.3} um");
            assert!((p / m - 1.0).abs() < 0.2, "{model} {how}: {p} vs {m}");
        }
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

/// `m.csv` of `dir` (metres, in the tracker's frame) written as a tracker session writes it:
/// a tracker export `<stem>T.csv` in millimetres by point id with time and temperature
/// columns, and a controller log `<stem>E.csv` in millimetres in another (seeded, shuffled)
/// order; then joined by `tau measurements merge` into `<stem>.csv`. Returns that name.
fn split_and_merge(dir: &std::path::Path, simulated: &str, stem: &str) -> String {
    let rows = simulated_rows(&std::fs::read_to_string(dir.join(simulated)).unwrap());
    let n = rows.len();
    let mut tracker = String::from("id,time_s,x_mm,y_mm,z_mm,temp_c\n");
    for (k, v) in rows.iter().enumerate() {
        tracker += &format!(
            "{stem}{k},{},{},{},{},20.5\n",
            10 * k,
            v[0] * 1e3,
            v[1] * 1e3,
            v[2] * 1e3
        );
    }
    tracker = tracker.replace("x_mm,y_mm,z_mm", "x,y,z");
    // The controller log in the order k -> 37 k mod n (37 is prime to 40 and 60).
    let log = controller_log_mm(&rows, (0..n).map(|j| (37 * j) % n), stem);
    let (t, e, out) = (
        format!("{stem}T.csv"),
        format!("{stem}E.csv"),
        format!("{stem}.csv"),
    );
    write(dir, &t, &tracker);
    write(dir, &e, &log);
    ok(&merge_mm(dir, &t, &e, &out));
    out
}

/// `tau validate --register` of `geometry` on `measurements`: the registered RMS
/// (`rms_dof_um`) and the degrees of freedom the frame used.
fn registered(dir: &std::path::Path, geometry: &str, measurements: &str) -> (f64, u64) {
    let v = validate_json(dir, geometry, measurements, &["--register"]);
    (
        v["registration"]["rms_dof_um"].as_f64().unwrap(),
        v["registration"]["dof_used"].as_u64().unwrap(),
    )
}

/// `tau validate --format json` of `geometry` on `measurements` with the flags `how`.
fn validate_json(
    dir: &std::path::Path,
    geometry: &str,
    measurements: &str,
    how: &[&str],
) -> serde_json::Value {
    let mut args = vec![
        "validate",
        "--geometry",
        geometry,
        "--measurements",
        measurements,
        "--format",
        "json",
    ];
    args.extend(how);
    run_json(dir, &args)
}

#[test]
fn five_tracker_frames_in_millimetres_and_two_files_calibrate_as_the_machine_frame() {
    // The whole tracker workflow end to end: the same simulated session expressed in five
    // tracker set-ups (any heading, tilts up to 5 degrees, up to 20 m away), exported in
    // millimetres as a tracker file and a shuffled controller log, merged by id, calibrated
    // with the frame estimated, and validated with the session's frame and with --register.
    // Each gives the machine-frame session's validated accuracy (frame estimated there too,
    // --frame estimate: the default would hold it at the identity) to 0.1 %: the frame costs
    // nothing whatever the set-up.
    let machine = temp_dir();
    session(machine.path());
    simulate(machine.path(), "poses.csv", "m.csv", None, "3");
    simulate(machine.path(), "vposes.csv", "v.csv", None, "4");
    let models = ["link6", "link6-enc", "full"];
    let rms = |v: &serde_json::Value| v["validation_after"]["rms_um"].as_f64().unwrap();
    let mut base = Vec::new();
    for model in models {
        let out = format!("cal-{model}.json");
        let frame = format!("frame-{model}.json");
        let c = calibrate(
            machine.path(),
            &[
                "--error-model",
                model,
                "--frame",
                "estimate",
                "--output-geometry",
                &out,
                "--output-frame",
                &frame,
            ],
        );
        base.push((rms(&c), registered(machine.path(), &out, "v.csv").0));
    }
    let frames = [
        (35.0, 4.5, [3.0, -2.0, 0.5]),
        (130.0, -3.0, [12.0, -7.0, 1.5]),
        (215.0, 5.0, [-19.5, 4.0, -1.0]),
        (290.0, 1.0, [0.5, 19.9, 2.0]),
        (355.0, -4.9, [-8.0, -15.0, 0.2]),
    ];
    for (f, &(yaw, tilt, t)) in frames.iter().enumerate() {
        let d = temp_dir();
        let d = d.path();
        session(d);
        write(d, "tracker.json", &frame_json(yaw, tilt, t));
        simulate(d, "poses.csv", "sim-m.csv", Some("tracker.json"), "3");
        simulate(d, "vposes.csv", "sim-v.csv", Some("tracker.json"), "4");
        let m = split_and_merge(d, "sim-m.csv", "M");
        let v = split_and_merge(d, "sim-v.csv", "V");
        // Merged in the controller log's order, with the operator's point ids.
        let merged = std::fs::read_to_string(d.join(&m)).unwrap();
        let first = merged.lines().nth(1).unwrap();
        assert!(first.ends_with(",M0"), "{first}");
        assert!(merged.lines().nth(2).unwrap().ends_with(",M37"), "{merged}");
        for (model, &(base_rms, base_reg)) in models.iter().zip(&base) {
            let c = calibrate_files(
                d,
                &m,
                &v,
                &[
                    "--error-model",
                    model,
                    "--output-frame",
                    "frame.json",
                    "--output-geometry",
                    "cal.json",
                ],
            );
            let got = rms(&c);
            assert!(
                (got / base_rms - 1.0).abs() < 1e-3,
                "frame {f}, {model}: {got} vs {base_rms} um in the machine frame"
            );
            let wf = validate_json(d, "cal.json", &v, &["--frame", "frame.json"])["rms_um"]
                .as_f64()
                .unwrap();
            assert!(
                (wf / got - 1.0).abs() < 1e-9,
                "frame {f}, {model}: {wf} vs {got}"
            );
            let (reg, dof) = registered(d, "cal.json", &v);
            assert_eq!(dof, 6, "frame {f}, {model}");
            assert!(
                (reg / base_reg - 1.0).abs() < 1e-3,
                "frame {f}, {model}: registered {reg} vs {base_reg} um in the machine frame"
            );
            // The frame found is the machine-frame run's after the set-up's, F = F_id o f:
            // R = R_id R_f, t = R_id t_f + t_id, to a fifth of its standard deviation (`full`
            // leaves the frame's translation weakly determined, std up to 17 mm here) or
            // 50 um.
            let (rf, tf, _) = frame_file(&d.join("tracker.json"));
            let (ri, ti, _) = frame_file(&machine.path().join(format!("frame-{model}.json")));
            let (re, te, sd) = frame_file(&d.join("frame.json"));
            let sd = sd.expect("the frame file has its std");
            for a in 0..3 {
                let want_t = ti[a] + (0..3).map(|b| ri[a][b] * tf[b]).sum::<f64>();
                let tol = 5e-5f64.max(0.2 * sd[a]);
                assert!(
                    (te[a] - want_t).abs() < tol,
                    "frame {f}, {model}: translation {a} {} vs {want_t} (std {})",
                    te[a],
                    sd[a]
                );
                for c in 0..3 {
                    let want_r: f64 = (0..3).map(|b| ri[a][b] * rf[b][c]).sum();
                    assert!(
                        (re[a][c] - want_r).abs() < 5e-5,
                        "frame {f}, {model}: rotation {a},{c} {} vs {want_r}",
                        re[a][c]
                    );
                }
            }
        }
    }
}

/// Rotation, translation and (when written) the six standard deviations of a frame file.
fn frame_file(path: &std::path::Path) -> ([[f64; 3]; 3], [f64; 3], Option<[f64; 6]>) {
    let v = json(&std::fs::read_to_string(path).unwrap());
    let num = |x: &serde_json::Value| x.as_f64().unwrap();
    let r = std::array::from_fn(|a| std::array::from_fn(|c| num(&v["rotation"][a][c])));
    let t = std::array::from_fn(|a| num(&v["translation_m"][a]));
    let sd = v["std"]
        .as_array()
        .map(|s| std::array::from_fn(|i| num(&s[i])));
    (r, t, sd)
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
                "calibrate",
                "--measurements",
                "m.csv",
                "--frame",
                "machine",
                "--tracker-mpe",
                "15um+6um/m",
                "--output",
                "o.json",
            ],
            "--tracker-mpe 15um+6um/m grows with the distance from the tracker",
        ),
        (
            vec![
                "calibrate",
                "--measurements",
                "m.csv",
                "--tracker-mpe",
                "15um+6um/m",
                "--tracker-sigma-um",
                "10",
                "--output",
                "o.json",
            ],
            "--tracker-mpe and --tracker-sigma-um both state the tracker's noise",
        ),
        (
            vec![
                "calibrate",
                "--measurements",
                "m.csv",
                "--tracker-mpe",
                "15mm+6um/m",
                "--output",
                "o.json",
            ],
            "tracker MPE \"15mm+6um/m\": \"15mm\" does not end in um; expected A um + B um/m",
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
    write(d.path(), "thesis.json", &thesis_geometry_json());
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
    let mut left = files(d.path());
    left.sort();
    assert!(!left.iter().any(|f| f == "o.json"), "{left:?}");
}

#[test]
fn simulate_with_a_tracker_mpe_grows_the_noise_with_the_distance_from_the_tracker() {
    // Two seeds of the same poses seen from a tracker 6-9 m away: the TCPs differ by noise
    // alone, of variance 2 sigma(d)^2 per axis with sigma(d) = (15 um + 6 um/m d) / 2 and d
    // the distance from the tracker, the origin of its frame (|p| in its export).
    let d = temp_dir();
    let d = d.path();
    session(d);
    write(d, "tracker.json", &frame_json(40.0, 2.0, [-6.0, 4.0, 0.5]));
    let sim = |seed: &str, out: &str| {
        let r = tau(
            d,
            &[
                "simulate",
                "--geometry",
                "true.json",
                "--poses",
                "poses.csv",
                "--seed",
                seed,
                "--tracker-frame",
                "tracker.json",
                "--tracker-mpe",
                "15um+6um/m",
                "--output",
                out,
            ],
        );
        ok(&r);
        assert!(r.stderr.contains("tracker MPE 15um+6um/m"), "{}", r.stderr);
        tau_tests::csv_rows(&std::fs::read_to_string(d.join(out)).unwrap())
    };
    let (a, b) = (sim("3", "a.csv"), sim("4", "b.csv"));
    let xyz = |row: &[String]| -> [f64; 3] { std::array::from_fn(|k| row[k].parse().unwrap()) };
    let mut ratio = 0.0;
    let mut n = 0.0;
    for (ra, rb) in a.iter().skip(1).zip(b.iter().skip(1)) {
        let (pa, pb) = (xyz(ra), xyz(rb));
        let dist = pa.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((6.0..10.0).contains(&dist), "{dist}");
        let sigma = 0.5 * (15e-6 + 6e-6 * dist);
        for k in 0..3 {
            ratio += (pa[k] - pb[k]).powi(2) / (2.0 * sigma * sigma);
            n += 1.0;
        }
    }
    // 180 components: the mean of chi-square(1) / 1 has a standard error of sqrt(2 / 180).
    let mean = ratio / n;
    assert!((mean - 1.0).abs() < 0.32, "{mean}");
    // An MPE needs the tracker's position: refused without --tracker-frame, and with a
    // --tracker-sigma-um.
    for extra in [
        vec!["--tracker-mpe", "15um"],
        vec![
            "--tracker-mpe",
            "15um",
            "--tracker-frame",
            "tracker.json",
            "--tracker-sigma-um",
            "5",
        ],
    ] {
        let mut args = vec!["simulate", "--poses", "poses.csv", "--output", "no.csv"];
        args.extend(extra);
        let r = tau(d, &args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(!d.join("no.csv").exists());
    }
}
