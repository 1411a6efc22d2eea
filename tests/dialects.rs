//! End-to-end tests of files as other software writes them: four dialects of a tracker
//! session (a metrology-software ASCII point export; a CSV with `Point Name,X,Y,Z` and a
//! units comment; a tab-separated export with upper-case headers; a controller log with a
//! time column and padded ids), each written here from one simulated session, merge and
//! calibrate to the same result as tau's own files of that session; far trackers merge and
//! calibrate; and the refusals name file, line, field and value, exit 2, and write nothing.

use tau_tests::{files, random_measurements, simulated_rows, tau, temp_dir, write};

/// The numbers of a simulated session as a millimetre file writes them: per shot the TCP,
/// the readings (text, millimetres) and the configuration bits.
struct Shot {
    tcp_mm: [String; 3],
    q_mm: [String; 3],
    bits: [String; 3],
}

/// A seeded session of `n` random poses of the nominal machine (tracker noise 10 um, encoder
/// 1 um), its numbers in millimetres.
fn session(dir: &std::path::Path, n: usize) -> Vec<Shot> {
    random_measurements(
        dir,
        (&n.to_string(), "11", "poses.csv"),
        (
            "12",
            &["--tracker-sigma-um", "10", "--encoder-sigma-um", "1"],
        ),
        "truth.csv",
    );
    let text = std::fs::read_to_string(dir.join("truth.csv")).unwrap();
    simulated_rows(&text)
        .iter()
        .map(|v| Shot {
            tcp_mm: [0, 1, 2].map(|a| (v[a] * 1e3).to_string()),
            q_mm: [3, 4, 5].map(|a| (v[a] * 1e3).to_string()),
            bits: [6, 7, 8].map(|a| v[a].to_string()),
        })
        .collect()
}

/// tau's own files of the session: `id,x,y,z` and `id,q1,q2,q3,c1,c2,c3`, millimetres, ids
/// `P1..Pn`, the log in reverse order.
fn clean_files(dir: &std::path::Path, shots: &[Shot]) {
    let mut t = String::from("id,x,y,z\n");
    let mut e = String::from("id,q1,q2,q3,c1,c2,c3\n");
    for (k, s) in shots.iter().enumerate() {
        t += &format!("P{},{}\n", k + 1, s.tcp_mm.join(","));
    }
    for (k, s) in shots.iter().enumerate().rev() {
        e += &format!("P{},{},{}\n", k + 1, s.q_mm.join(","), s.bits.join(","));
    }
    write(dir, "T.csv", &t);
    write(dir, "E.csv", &e);
}

fn merge(
    dir: &std::path::Path,
    tracker: &str,
    encoders: &str,
    extra: &[&str],
    out: &str,
) -> tau_tests::Run {
    let mut args = vec![
        "measurements",
        "merge",
        "--tracker",
        tracker,
        "--encoders",
        encoders,
        "--output",
        out,
    ];
    args.extend(extra);
    tau(dir, &args)
}

/// The rows of a merged measurements file: the nine numbers as text, the id, the weight.
fn merged_rows(dir: &std::path::Path, file: &str) -> Vec<(Vec<String>, String, String)> {
    let text = std::fs::read_to_string(dir.join(file)).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let id = header.iter().position(|h| *h == "id").unwrap();
    let weight = header.iter().position(|h| *h == "weight");
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[..9].iter().map(|s| s.to_string()).collect(),
                f[id].to_string(),
                weight.map_or("1".to_string(), |w| f[w].to_string()),
            )
        })
        .collect()
}

/// The digits of an id without zero padding: `P007` -> `P7`.
fn unpadded(id: &str) -> String {
    let (head, digits) = id.split_at(id.find(|c: char| c.is_ascii_digit()).unwrap_or(id.len()));
    match digits.parse::<u64>() {
        Ok(n) => format!("{head}{n}"),
        Err(_) => id.to_string(),
    }
}

fn calibrate(dir: &std::path::Path, measurements: &str, geometry: &str, frame: &str) -> String {
    let r = tau(
        dir,
        &[
            "calibrate",
            "--measurements",
            measurements,
            "--frame",
            frame,
            "--output-geometry",
            geometry,
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    std::fs::read_to_string(dir.join(geometry)).unwrap()
}

#[test]
fn four_dialects_merge_and_calibrate_as_the_clean_files_do() {
    let d = temp_dir();
    let dir = d.path();
    let shots = session(dir, 40);
    clean_files(dir, &shots);
    let r = merge(
        dir,
        "T.csv",
        "E.csv",
        &["--tracker-units", "mm", "--encoder-units", "mm"],
        "M.csv",
    );
    assert_eq!(r.code, 0, "{r:?}");
    let clean = merged_rows(dir, "M.csv");
    let clean_geometry = calibrate(dir, "M.csv", "clean.json", "machine");

    // 1. The metrology software's ASCII point export: `::` names with three-digit targets,
    //    a `//` header with version, frame and units, blanks, tabs or commas between fields,
    //    an uncertainty (all equal: weights 1), a time stamp and a comment. No flag: the
    //    form and the unit are the file's; the targets' padding joins `P1` of the log.
    let mut sa = String::from(
        "// SA Version: 2023.1.0925.17\n// Frame: CAL::Tracker 1\n// Units: Millimeters\n\
         // Collection::Group::Target  X  Y  Z  Uncertainty  Time  Comment\n",
    );
    for (k, s) in shots.iter().enumerate() {
        let [x, y, z] = &s.tcp_mm;
        sa += &match k % 3 {
            0 => format!(
                "CAL::Session 1::P{:03} {x} {y} {z} 0.0125 10:00:{k:02} ok\n",
                k + 1
            ),
            1 => format!("CAL::Session 1::P{:03}\t{x}\t{y}\t{z}\t0.0125\n", k + 1),
            _ => format!(
                "CAL::Session 1::P{:03}, {x}, {y}, {z}, 0.0125, 10:01:{k:02}\n",
                k + 1
            ),
        };
    }
    write(dir, "points.txt", &sa);
    // 2. CSV with `Point Name,X,Y,Z` under a units comment, a comment among the rows.
    let mut pn = String::from("// exported 2026-12-25, units: mm\nPoint Name,X,Y,Z\n");
    for (k, s) in shots.iter().enumerate() {
        pn += &format!("P{},{}\n", k + 1, s.tcp_mm.join(","));
        if k == 20 {
            pn += "# tracker re-levelled\n";
        }
    }
    write(dir, "pointname.csv", &pn);
    // 3. Tabs with upper-case headers and a column tau does not read; millimetres by flag,
    //    as the clean file.
    let mut tabs = String::from("ID\tX\tY\tZ\tTEMP\n");
    for (k, s) in shots.iter().enumerate() {
        tabs += &format!("P{}\t{}\t20.5\n", k + 1, s.tcp_mm.join("\t"));
    }
    write(dir, "tabs.txt", &tabs);
    // 4. A controller log with a time column, padded ids and axis names, its unit in a
    //    comment.
    let mut log =
        String::from("# RobotWare log, units: mm\nTime,Point ID,Axis1,Axis2,Axis3,C1,C2,C3\n");
    for (k, s) in shots.iter().enumerate().rev() {
        log += &format!(
            "2026-12-25T10:{:02}:00,P{:04},{},{}\n",
            k % 60,
            k + 1,
            s.q_mm.join(","),
            s.bits.join(",")
        );
    }
    write(dir, "log.csv", &log);

    let cases: [(&str, &str, &[&str], &[&str]); 4] = [
        (
            "points.txt",
            "E.csv",
            &["--encoder-units", "mm"],
            &[
                "read as a metrology-software ASCII point export (40 points, version 2023.1.0925.17, frame `CAL::Tracker 1`)",
                "after dropping zero padding",
            ],
        ),
        (
            "pointname.csv",
            "E.csv",
            &["--encoder-units", "mm"],
            &[
                "pointname.csv: read in millimetres, as its line 1 says",
                "pointname.csv: 1 comment line among the rows skipped (line 24)",
            ],
        ),
        (
            "tabs.txt",
            "E.csv",
            &["--tracker-units", "mm", "--encoder-units", "mm"],
            &["tabs.txt: column `TEMP` not read"],
        ),
        (
            "T.csv",
            "log.csv",
            &["--tracker-units", "mm"],
            &[
                "log.csv: column `Time` not read",
                "after dropping zero padding",
            ],
        ),
    ];
    for (k, (tracker, encoders, flags, notes)) in cases.iter().enumerate() {
        let out = format!("M{k}.csv");
        let r = merge(dir, tracker, encoders, flags, &out);
        assert_eq!(r.code, 0, "{tracker} {encoders}: {r:?}");
        for n in *notes {
            assert!(r.stderr.contains(n), "{tracker}: {n:?} not in {}", r.stderr);
        }
        let rows = merged_rows(dir, &out);
        assert_eq!(rows.len(), clean.len());
        for (got, want) in rows.iter().zip(&clean) {
            // The same numbers to the last digit, the log's id, weight 1.
            assert_eq!(got.0, want.0, "{tracker}");
            assert_eq!(unpadded(&got.1), want.1, "{tracker}");
            assert_eq!(got.2, "1", "{tracker}");
        }
        let geometry = calibrate(dir, &out, &format!("cal{k}.json"), "machine");
        assert_eq!(geometry, clean_geometry, "{tracker} {encoders}");
    }
}

#[test]
fn a_measurements_file_in_another_form_calibrates_as_tau_s_own() {
    let d = temp_dir();
    let dir = d.path();
    let shots = session(dir, 30);
    let clean = calibrate(dir, "truth.csv", "clean.json", "machine");
    let truth = std::fs::read_to_string(dir.join("truth.csv")).unwrap();
    // The same numbers under upper-case aliases, tab-separated, a comment above and among
    // the rows, a time column; then under names no alias knows, with a column map.
    let mut tabs = String::from(
        "// logged by the cell PC\nX\tY\tZ\tAXIS 1\tAxis_2\tCart3\tC1\tC2\tC3\tTIME\n",
    );
    let mut plant = String::from("E,N,U,A,B,C,c1,c2,c3\n");
    for (k, line) in truth.lines().skip(1).enumerate() {
        tabs += &format!("{}\t10:{k:02}\n", line.replace(',', "\t"));
        plant += &format!("{line}\n");
        if k == 9 {
            tabs += "# tool changed back\n";
        }
    }
    assert_eq!(shots.len(), 30);
    write(dir, "tabs.tsv", &tabs);
    write(dir, "plant.csv", &plant);
    assert_eq!(calibrate(dir, "tabs.tsv", "tabs.json", "machine"), clean);
    let r = tau(
        dir,
        &[
            "calibrate",
            "--measurements",
            "plant.csv",
            "--columns",
            "x=E,y=N,z=U,q1=A,q2=B,q3=C",
            "--frame",
            "machine",
            "--output-geometry",
            "plant.json",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(
        std::fs::read_to_string(dir.join("plant.json")).unwrap(),
        clean
    );
    // --strict refuses the time column as tau's own reader does.
    let r = tau(dir, &["validate", "--measurements", "tabs.tsv", "--strict"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr
            .starts_with("error: tabs.tsv:2: unknown column `TIME`"),
        "{}",
        r.stderr
    );
}

#[test]
fn a_column_map_reads_any_header_and_uncertainties_weigh_the_points() {
    let d = temp_dir();
    let dir = d.path();
    let shots = session(dir, 12);
    clean_files(dir, &shots);
    let r = merge(
        dir,
        "T.csv",
        "E.csv",
        &["--tracker-units", "mm", "--encoder-units", "mm"],
        "M.csv",
    );
    assert_eq!(r.code, 0, "{r:?}");
    let clean = merged_rows(dir, "M.csv");
    // Plant names: no alias, one flag.
    let mut t = String::from("Target,East,North,Up\n");
    for (k, s) in shots.iter().enumerate() {
        t += &format!("P{},{}\n", k + 1, s.tcp_mm.join(","));
    }
    write(dir, "plant.csv", &t);
    let r = merge(
        dir,
        "plant.csv",
        "E.csv",
        &[
            "--tracker-units",
            "mm",
            "--encoder-units",
            "mm",
            "--tracker-columns",
            "id=Target,x=East,y=North,z=Up",
        ],
        "P.csv",
    );
    assert_eq!(r.code, 0, "{r:?}");
    let rows = merged_rows(dir, "P.csv");
    assert_eq!(rows, clean);
    // Uncertainties that differ: each weight is (1/s^2) / mean(1/s^2), derived here apart.
    let sigma: Vec<f64> = (0..shots.len())
        .map(|k| 0.01 + 0.002 * (k % 5) as f64)
        .collect();
    let mut sa = String::from("// Units: mm\n");
    for (k, s) in shots.iter().enumerate() {
        sa += &format!("A::B::P{} {} {}\n", k + 1, s.tcp_mm.join(" "), sigma[k]);
    }
    write(dir, "w.txt", &sa);
    let r = merge(dir, "w.txt", "E.csv", &["--encoder-units", "mm"], "W.csv");
    assert_eq!(r.code, 0, "{r:?}");
    let mean: f64 = sigma.iter().map(|s| 1.0 / (s * s)).sum::<f64>() / sigma.len() as f64;
    let rows = merged_rows(dir, "W.csv");
    for (got, want) in rows.iter().zip(&clean) {
        assert_eq!(got.0, want.0);
        let k: usize = got.1[1..].parse::<usize>().unwrap() - 1;
        let w: f64 = got.2.parse().unwrap();
        let expect = 1.0 / (sigma[k] * sigma[k]) / mean;
        assert!((w - expect).abs() <= 1e-15 * expect, "{w} {expect}");
    }
    // --ignore-uncertainty: the clean file's measurements, weights 1.
    let r = merge(
        dir,
        "w.txt",
        "E.csv",
        &["--encoder-units", "mm", "--ignore-uncertainty"],
        "U.csv",
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert!(
        r.stderr
            .contains("the uncertainties not used (--ignore-uncertainty): weights 1"),
        "{}",
        r.stderr
    );
    assert_eq!(merged_rows(dir, "U.csv"), clean);
}

/// The session's TCPs turned by `yaw` about z and moved by `shift_m`, as a tracker 30 m or
/// 300 m away writes them (millimetres, unit in a comment).
fn far_export(shots: &[Shot], yaw: f64, shift_m: [f64; 3]) -> String {
    let (c, s) = (yaw.cos(), yaw.sin());
    let mut t = String::from("// units: mm\nid,x,y,z\n");
    for (k, p) in shots.iter().enumerate() {
        let v: Vec<f64> = p.tcp_mm.iter().map(|x| x.parse::<f64>().unwrap()).collect();
        let x = c * v[0] - s * v[1] + shift_m[0] * 1e3;
        let y = s * v[0] + c * v[1] + shift_m[1] * 1e3;
        let z = v[2] + shift_m[2] * 1e3;
        t += &format!("P{},{x},{y},{z}\n", k + 1);
    }
    t
}

fn link_lengths(geometry: &str) -> Vec<f64> {
    let g: serde_json::Value = serde_json::from_str(geometry).unwrap();
    g["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["length"].as_f64().unwrap())
        .collect()
}

#[test]
fn far_trackers_merge_and_calibrate_and_millimetres_as_metres_are_still_caught() {
    let d = temp_dir();
    let dir = d.path();
    let shots = session(dir, 40);
    clean_files(dir, &shots);
    let r = merge(
        dir,
        "T.csv",
        "E.csv",
        &["--tracker-units", "mm", "--encoder-units", "mm"],
        "M.csv",
    );
    assert_eq!(r.code, 0, "{r:?}");
    let clean = link_lengths(&calibrate(dir, "M.csv", "clean.json", "estimate"));
    for (name, shift) in [
        ("far30.csv", [30.0, -4.0, 2.0]),
        ("far300.csv", [-210.0, 214.0, -8.0]),
    ] {
        write(dir, name, &far_export(&shots, 0.7, shift));
        let out = format!("M-{name}");
        let r = merge(dir, name, "E.csv", &["--encoder-units", "mm"], &out);
        assert_eq!(r.code, 0, "{name}: {r:?}");
        let far = link_lengths(&calibrate(dir, &out, &format!("g-{name}.json"), "estimate"));
        // The same geometry whatever the tracker's place: the frame's six parameters absorb
        // the place; what is left is the rounding of up to 0.3 km written in millimetres
        // (17 digits: about 1e-14 m) and the solver's. Measured: 1.1e-15 m at 30 m, 2.4e-14 m
        // at 300 m; the bound, 1 pm, is 1e7 times below the tracker's 10 um noise.
        for (a, b) in far.iter().zip(&clean) {
            assert!((a - b).abs() < 1e-12, "{name}: {a} {b}");
        }
        // Read as metres, the points spread a thousand times too wide: refused, the fix said.
        let r = merge(
            dir,
            name,
            "E.csv",
            &["--tracker-units", "m", "--encoder-units", "mm"],
            "X.csv",
        );
        assert_eq!(r.code, 2, "{r:?}");
        assert!(
            r.stderr.contains("`// units: mm` says the file is in millimetres, but --tracker-units m reads it as metres"),
            "{}",
            r.stderr
        );
        let stripped = far_export(&shots, 0.7, shift).replace("// units: mm\n", "");
        write(dir, "bare.csv", &stripped);
        let r = merge(
            dir,
            "bare.csv",
            "E.csv",
            &["--encoder-units", "mm"],
            "X.csv",
        );
        assert_eq!(r.code, 2, "{r:?}");
        assert!(
            r.stderr.starts_with("error: bare.csv:")
                && r.stderr.contains("from the centre of the file's 40 points")
                && r.stderr.ends_with(
                    "it looks like millimetres, but is read as metres: pass --tracker-units mm\n"
                ),
            "{}",
            r.stderr
        );
        assert!(!files(dir).contains(&"X.csv".to_string()));
    }
}

#[test]
fn unusable_dialects_are_refused_with_file_line_field_and_value() {
    let d = temp_dir();
    let dir = d.path();
    write(
        dir,
        "E.csv",
        "id,q1,q2,q3\nP1,1000,1100,1200\nP2,1010,1110,1210\n",
    );
    let good = "id,x,y,z\nP1,1400,200,1100\nP2,1500,100,1200\n";
    let mm: &[&str] = &["--tracker-units", "mm"];
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        (
            "Point,Name,X,Y,Z\nP1,a,1400,200,1100\n",
            mm.to_vec(),
            "error: T.csv:1: columns `Point` and `Name` would all be read as `id`: say which one \
             with --tracker-columns id=\"Point\"\n",
        ),
        (
            good,
            [mm, &["--tracker-columns", "x=East"]].concat(),
            "error: T.csv:1: --tracker-columns x=East: the header has no column `East` (its \
             columns are id, x, y, z)\n",
        ),
        (
            good,
            [mm, &["--tracker-columns", "w=x"]].concat(),
            "error: T.csv:1: --tracker-columns w=x: `w` is not a column of this file (its \
             columns are id,x,y,z)\n",
        ),
        (
            good,
            [mm, &["--id-pattern", "(P"]].concat(),
            "error: --id-pattern \"(P\" is not a regular expression: ",
        ),
        (
            good,
            [mm, &["--id-pattern", "Q(\\d)"]].concat(),
            "error: T.csv:2: id `P1` does not match --id-pattern 'Q(\\d)'\n",
        ),
        (
            "id,time,x,y,z\nP1,1,1400,200,1100\n",
            [mm, &["--strict"]].concat(),
            "error: T.csv:1: unknown column `time` (the columns are id,x,y,z)\n",
        ),
        (
            "# units: mm\nid,x,y,z\nP1,1400,200,1100\n",
            vec!["--tracker-units", "m"],
            "error: T.csv:1: `# units: mm` says the file is in millimetres, but --tracker-units \
             m reads it as metres; drop the flag or make the two agree\n",
        ),
        (
            "// units: inch\nid,x,y,z\nP1,1400,200,1100\n",
            vec![],
            "error: T.csv:1: `// units: inch`: unit of length \"inch\" is not one tau reads (m \
             or mm)",
        ),
        (
            "// Units: mm\nCAL::P1 1400 200 1100\nCAL::P2 1500 one 1200\n",
            vec![],
            "error: T.csv:3: column `y`: \"one\" is not a finite number\n",
        ),
        (
            "// Units: mm\nCAL::P1 1400 200 1100 0.01\nCAL::P2 1500 100 1200\n",
            vec![],
            "error: T.csv:3: no uncertainty after x y z, but line 2 has one: give every \
             point's or none\n",
        ),
        (
            "ID,X,Y,Z\nCAL-002,1400,200,1100\nCAL-003,1500,100,1200\n",
            mm.to_vec(),
            "error: 4 point ids in one file only, nothing merged: ",
        ),
    ];
    for (tracker, flags, want) in cases {
        write(dir, "T.csv", tracker);
        let args = [&["--encoder-units", "mm"][..], &flags].concat();
        let r = merge(dir, "T.csv", "E.csv", &args, "M.csv");
        assert_eq!(r.code, 2, "{tracker:?} {flags:?}: {r:?}");
        assert!(
            r.stderr.starts_with(want),
            "{tracker:?} {flags:?}:\n{}\nwanted\n{want}",
            r.stderr
        );
        assert!(!files(dir).contains(&"M.csv".to_string()));
    }
    // A measurements file: a column one letter off `weight` is refused, not passed over.
    write(
        dir,
        "m.csv",
        "x,y,z,q1,q2,q3,wieght\n1.4,0.2,1.1,0.1,0.3,0.5,2\n",
    );
    let r = tau(dir, &["validate", "--measurements", "m.csv"]);
    assert_eq!(r.code, 2, "{r:?}");
    assert_eq!(
        r.stderr,
        "error: m.csv:1: column `wieght` is not one tau reads, but is one letter off `weight`: \
         rename it, or map it with --columns weight=\"wieght\"\n"
    );
    // Ids written apart: side by side, with the pattern that joins them.
    write(
        dir,
        "T.csv",
        "ID,X,Y,Z\nCAL-002,1400,200,1100\nCAL-003,1500,100,1200\n",
    );
    write(
        dir,
        "E.csv",
        "id,q1,q2,q3\nrun 2,1000,1100,1200\nrun 3,1010,1110,1210\n",
    );
    let r = merge(
        dir,
        "T.csv",
        "E.csv",
        &["--tracker-units", "mm", "--encoder-units", "mm"],
        "M.csv",
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.ends_with(
            "\nthe first ids of each file:\n  T.csv    E.csv\n  CAL-002  run 2\n  CAL-003  run 3\n\
             --id-pattern '(\\d+)' joins all 2 one to one (capture group 1 is the id)\n"
        ),
        "{}",
        r.stderr
    );
    let r = merge(
        dir,
        "T.csv",
        "E.csv",
        &[
            "--tracker-units",
            "mm",
            "--encoder-units",
            "mm",
            "--id-pattern",
            "(\\d+)",
        ],
        "M.csv",
    );
    assert_eq!(r.code, 0, "{r:?}");
    let rows = merged_rows(dir, "M.csv");
    let ids: Vec<&str> = rows.iter().map(|r| r.1.as_str()).collect();
    assert_eq!(ids, ["run 2", "run 3"]);
    assert_eq!(rows[0].0[0], "1.4");
}
