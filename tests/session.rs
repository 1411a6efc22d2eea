//! End-to-end tests of a tracker session: files in millimetres (`--units`), a tracker export
//! and a controller log joined by `tau measurements merge`, and every bad input of the two
//! (exit 2, file, line and value named, nothing written).

use tau_tests::{controller_log_mm, files, merge_mm, simulated_rows, tau, temp_dir, write};

/// A simulated session of the nominal machine in millimetres, as the shop floor writes it: a
/// tracker export with time and temperature columns, and a controller log in another order.
/// Returns the names of the two files and of the measurements file in metres it came from.
fn session(dir: &std::path::Path) -> (String, String, String) {
    let poses = "x,y,z\n1.4,0.2,1.1\n1.2,0.0,1.0\n1.6,0.3,1.2\n1.5,-0.05,1.3\n1.1,0.1,0.95\n";
    write(dir, "poses.csv", poses);
    let r = tau(
        dir,
        &[
            "simulate",
            "--poses",
            "poses.csv",
            "--tracker-sigma-um",
            "0",
            "--encoder-sigma-um",
            "0",
            "--output",
            "truth.csv",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let truth = std::fs::read_to_string(dir.join("truth.csv")).unwrap();
    let mut tracker = String::from("id,time,x,y,z,temp_c\n");
    let rows = simulated_rows(&truth);
    for (k, v) in rows.iter().enumerate() {
        tracker += &format!(
            "P{k},10:00:{k:02},{},{},{},20.5\n",
            v[0] * 1e3,
            v[1] * 1e3,
            v[2] * 1e3
        );
    }
    let log = controller_log_mm(&rows, (0..rows.len()).rev(), "P");
    (
        write(dir, "T.csv", &tracker),
        write(dir, "E.csv", &log),
        "truth.csv".to_string(),
    )
}

#[test]
fn a_session_in_millimetres_merges_into_the_measurements_it_came_from() {
    let d = temp_dir();
    let (t, e, truth) = session(d.path());
    let r = merge_mm(d.path(), &t, &e, "M.csv");
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(
        r.stderr,
        "note: T.csv: columns `time`, `temp_c` not read (tau reads id,x,y,z; --strict refuses \
         such columns)\n5 measurements: T.csv joined with E.csv by id\n"
    );
    let merged = std::fs::read_to_string(d.path().join("M.csv")).unwrap();
    let mut lines = merged.lines();
    assert_eq!(lines.next(), Some("x,y,z,q1,q2,q3,c1,c2,c3,id"));
    // In the controller log's order (P4 first); each row is the simulated row, to the
    // rounding of a trip through millimetres (|v*1e3/1e3 - v| <= 1 ulp of metres).
    let truth_rows: Vec<Vec<f64>> = std::fs::read_to_string(d.path().join(&truth))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let mut n = 0;
    for (line, k) in lines.zip((0..5).rev()) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[9], format!("P{k}"));
        for c in 0..9 {
            let got: f64 = f[c].parse().unwrap();
            let want = truth_rows[k][c];
            assert!((got - want).abs() <= 4e-16 * want.abs().max(1.0), "{line}");
        }
        n += 1;
    }
    assert_eq!(n, 5);
    // The merged file calibrates and validates as the simulated one does.
    let r = tau(d.path(), &["validate", "--measurements", "M.csv"]);
    assert_eq!(r.code, 0, "{r:?}");
    assert!(
        r.stdout.starts_with("5 poses: rms_um 0.000"),
        "{}",
        r.stdout
    );
}

#[test]
fn mismatched_repeated_and_bad_rows_are_named_and_nothing_is_written() {
    let d = temp_dir();
    let (t, e, _) = session(d.path());
    let tracker = std::fs::read_to_string(d.path().join(&t)).unwrap();
    let log = std::fs::read_to_string(d.path().join(&e)).unwrap();
    // The files are written as T2.csv and E2.csv; each case's message, or its start.
    let cases: Vec<(String, String, &str)> = vec![
        (
            tracker.clone() + "P9,10:01:00,1400,200,1100,20.5\n",
            log.clone(),
            "error: 1 point id in one file only, nothing merged: T2.csv:7: id `P9` has no row \
             in E2.csv\n",
        ),
        (
            tracker.replace("P2,", "P1,"),
            log.clone(),
            "error: T2.csv:4: id `P1` appears twice in the file (first on line 3); every point \
             needs an id of its own\n",
        ),
        (
            tracker.replacen(",20.5\n", ",20.5\nP7,10:00:07,1400,,1100,20.5\n", 1),
            log.clone(),
            "error: T2.csv:3: column `y`: \"\" is empty\n",
        ),
        (
            tracker.clone() + "P8,10:00:08,1400,200\n",
            log.clone(),
            "error: T2.csv:7: 4 fields, but the header has 6 columns (id,time,x,y,z,temp_c)\n",
        ),
        (
            tracker.clone(),
            log.replacen("P4,", "P4,x", 1),
            "error: E2.csv:2: column `q1`: \"x",
        ),
        (
            tracker.clone(),
            log.replacen("P4,", "P3,", 1),
            "error: E2.csv:3: id `P3` appears twice in the file (first on line 2)",
        ),
    ];
    for (tracker, log, want) in cases {
        write(d.path(), "T2.csv", &tracker);
        write(d.path(), "E2.csv", &log);
        let r = tau(
            d.path(),
            &[
                "measurements",
                "merge",
                "--tracker",
                "T2.csv",
                "--encoders",
                "E2.csv",
                "--tracker-units",
                "mm",
                "--encoder-units",
                "mm",
                "--output",
                "M.csv",
            ],
        );
        assert_eq!(r.code, 2, "{r:?}");
        assert!(r.stderr.starts_with(want), "{want}\n{}", r.stderr);
        assert!(r.stdout.is_empty(), "{r:?}");
        assert!(!files(d.path()).contains(&"M.csv".to_string()));
    }
}

#[test]
fn wrong_units_are_named_with_the_fix_and_nothing_is_written() {
    let d = temp_dir();
    let (t, e, truth) = session(d.path());
    let merge = |tracker_units: &str, encoder_units: &str| {
        tau(
            d.path(),
            &[
                "measurements",
                "merge",
                "--tracker",
                &t,
                "--encoders",
                &e,
                "--tracker-units",
                tracker_units,
                "--encoder-units",
                encoder_units,
                "--output",
                "M.csv",
            ],
        )
    };
    // A tracker export in mm read as metres: its points spread a thousand times too wide;
    // the point farthest from their centre (P2, line 4), its farthest column, the fix.
    let r = merge("m", "mm");
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.starts_with("error: T.csv:4: column `x`: \"1600")
            && r.stderr.contains("is part of TCP position (1600")
            && r.stderr
                .contains("m from the centre of the file's 5 points")
            && r.stderr.ends_with(
                "it looks like millimetres, but is read as metres: pass --tracker-units mm\n"
            ),
        "{}",
        r.stderr
    );
    // The log in mm read as metres names the encoder flag.
    let r = merge("mm", "m");
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.starts_with("error: E.csv:2: column `q"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.ends_with("pass --encoder-units mm\n"),
        "{}",
        r.stderr
    );
    assert!(!files(d.path()).contains(&"M.csv".to_string()));

    // A measurements file in metres declared mm: its largest value, "looks like metres".
    let r = tau(
        d.path(),
        &["validate", "--measurements", &truth, "--units", "mm"],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(r.stderr.starts_with("error: truth.csv:"), "{}", r.stderr);
    assert!(
        r.stderr
            .contains("the file is declared in millimetres, but read as metres its points spread")
            && r.stderr
                .ends_with("the file looks like metres; pass --units m\n"),
        "{}",
        r.stderr
    );
    // A poses file in mm is read with --units mm by simulate, ik and observability alike.
    write(d.path(), "pmm.csv", "x,y,z\n1400,200,1100\n1200,0,1000\n");
    write(d.path(), "pm.csv", "x,y,z\n1.4,0.2,1.1\n1.2,0,1\n");
    for cmd in [
        vec!["ik", "--input"],
        vec![
            "simulate",
            "--encoder-sigma-um",
            "0",
            "--tracker-sigma-um",
            "0",
            "--poses",
        ],
    ] {
        let run = |file: &str, units: &str| {
            let mut a = cmd.clone();
            a.extend([file, "--units", units]);
            tau(d.path(), &a)
        };
        let (mm, m) = (run("pmm.csv", "mm"), run("pm.csv", "m"));
        assert_eq!((mm.code, m.code), (0, 0), "{mm:?} {m:?}");
        assert_eq!(mm.stdout, m.stdout, "{cmd:?}: outputs are metres");
        let wrong = run("pm.csv", "mm");
        assert_eq!(wrong.code, 2, "{wrong:?}");
        assert!(
            wrong
                .stderr
                .starts_with("error: pm.csv:2: column `x`: \"1.4\" is the largest"),
            "{}",
            wrong.stderr
        );
    }
    // Typed numbers follow --units too.
    let mm = tau(d.path(), &["ik", "1400", "200", "1100", "--units", "mm"]);
    let m = tau(d.path(), &["ik", "1.4", "0.2", "1.1"]);
    assert_eq!((mm.code, &mm.stdout), (0, &m.stdout), "{mm:?}");
    let r = tau(d.path(), &["ik", "1.4", "0.2", "1.1", "--units", "mm"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .ends_with("they look like metres; pass --units m\n"),
        "{}",
        r.stderr
    );
}

#[test]
fn merge_refuses_to_write_over_an_input() {
    let d = temp_dir();
    let (t, e, _) = session(d.path());
    let before = std::fs::read_to_string(d.path().join(&e)).unwrap();
    let r = tau(
        d.path(),
        &[
            "measurements",
            "merge",
            "--tracker",
            &t,
            "--encoders",
            &e,
            "--output",
            &e,
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .starts_with("error: --output E.csv is the input --encoders E.csv"),
        "{}",
        r.stderr
    );
    assert_eq!(std::fs::read_to_string(d.path().join(&e)).unwrap(), before);
}

#[test]
fn a_tool_offset_moves_ik_and_fk_to_the_tool_point() {
    let d = temp_dir();
    let r = tau(d.path(), &["ik", "1.4", "0.2", "1.1", "--format", "json"]);
    assert_eq!(r.code, 0, "{r:?}");
    // The built-in geometry with a tool 0.25 m below the reflector.
    let nominal = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../crates/tau-kin/geometries/links.json"),
    )
    .unwrap();
    let tooled = nominal.replacen(
        "\"units\": \"m\",",
        "\"units\": \"m\",\n  \"tool\": [0, 0, -0.25],",
        1,
    );
    write(d.path(), "tool.json", &tooled);
    let q_of = |args: &[&str]| -> Vec<f64> {
        let r = tau(d.path(), args);
        assert_eq!(r.code, 0, "{r:?}");
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        let key = if args[0] == "ik" { "q" } else { "tcp" };
        v[0][key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    // Nominal platforms keep R = I: the tool point (1.4, 0.2, 0.85) needs the readings of
    // the reflector at (1.4, 0.2, 1.1), to the IK's own tolerance.
    let tool_q = q_of(&[
        "ik",
        "1.4",
        "0.2",
        "0.85",
        "--geometry",
        "tool.json",
        "--format",
        "json",
    ]);
    let tcp_q = q_of(&["ik", "1.4", "0.2", "1.1", "--format", "json"]);
    for (a, b) in tool_q.iter().zip(&tcp_q) {
        assert!((a - b).abs() < 1e-10, "{tool_q:?} {tcp_q:?}");
    }
    // fk of those readings is the tool point with the tool, the reflector without.
    let q: Vec<String> = tool_q.iter().map(|v| v.to_string()).collect();
    let fk = |geometry: Option<&str>| {
        let mut a = vec!["fk", &q[0], &q[1], &q[2], "--format", "json"];
        if let Some(g) = geometry {
            a.extend(["--geometry", g]);
        }
        q_of(&a)
    };
    let at_tool = fk(Some("tool.json"));
    let at_tcp = fk(None);
    for (got, want) in at_tool.iter().zip([1.4, 0.2, 0.85]) {
        assert!((got - want).abs() < 1e-10, "{at_tool:?}");
    }
    for (got, want) in at_tcp.iter().zip([1.4, 0.2, 1.1]) {
        assert!((got - want).abs() < 1e-10, "{at_tcp:?}");
    }
    // Measurements are of the reflector: validation ignores the tool.
    let (t, e, _) = session(d.path());
    let r = tau(
        d.path(),
        &[
            "measurements",
            "merge",
            "--tracker",
            &t,
            "--encoders",
            &e,
            "--tracker-units",
            "mm",
            "--encoder-units",
            "mm",
            "--output",
            "M.csv",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let r = tau(
        d.path(),
        &[
            "validate",
            "--measurements",
            "M.csv",
            "--geometry",
            "tool.json",
        ],
    );
    assert!(r.stdout.starts_with("5 poses: rms_um 0.000"), "{r:?}");
}
