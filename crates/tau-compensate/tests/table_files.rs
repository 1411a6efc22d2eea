//! The table's CSV and JSON files: their exact text, round trips, and the messages for bad
//! files.

use tau_compensate::{Grid, LengthUnit, Table};

/// A 2 x 2 x 3 table with corrections that print short.
fn small() -> Table {
    let grid = Grid::new([1.0, -0.5, 0.25], [0.5, 1.0, 0.25], [2, 2, 3]).unwrap();
    let corrections = (0..12)
        .map(|n| {
            let n = n as f64;
            [n * 1e-4, -n * 5e-5, 2.5e-4]
        })
        .collect();
    Table::from_corrections(grid, corrections, "machine", "sha256:0123abcd").unwrap()
}

/// A table with corrections that need every digit.
fn awkward() -> Table {
    let grid = Grid::covering([0.1, 0.2, 0.3], [1.1, 0.9, 1.0], 0.3).unwrap();
    let nodes = grid.nodes();
    let corrections = (0..nodes)
        .map(|n| {
            let t = n as f64 / 7.0;
            [1e-3 * t.sin(), -2e-4 * t.cos() / 3.0, 1e-9 / (1.0 + t)]
        })
        .collect();
    Table::from_corrections(grid, corrections, "tracker frame \"T1\", 2024", "x").unwrap()
}

fn csv_text(t: &Table, unit: LengthUnit) -> String {
    let mut out = Vec::new();
    t.write_csv(&mut out, unit).unwrap();
    String::from_utf8(out).unwrap()
}

fn json_text(t: &Table, unit: LengthUnit) -> String {
    let mut out = Vec::new();
    t.write_json(&mut out, unit).unwrap();
    String::from_utf8(out).unwrap()
}

#[test]
fn the_csv_file_is_as_documented() {
    let text = csv_text(&small(), LengthUnit::Millimetre);
    let head: Vec<&str> = text.lines().take(13).collect();
    assert_eq!(
        head,
        [
            "# format: tau-volumetric/1",
            "# frame: machine",
            "# checksum: sha256:0123abcd",
            "# units: mm",
            "# origin: 1000,-500,250",
            "# spacing: 500,1000,250",
            "# counts: 2,2,3",
            "# order: i fastest, then j, then k; node (i, j, k) = origin + (i sx, j sy, k sz)",
            "# correction: d = command - node; a controller commands p + trilinear(d)(p)",
            "i,j,k,x,y,z,dx,dy,dz",
            "0,0,0,1000,-500,250,0,-0,0.25",
            "1,0,0,1500,-500,250,0.1,-0.05,0.25",
            "0,1,0,1000,500,250,0.2,-0.1,0.25",
        ]
    );
    assert_eq!(text.lines().count(), 10 + 12);
    assert_eq!(
        text.lines().last(),
        Some("1,1,2,1500,500,750,1.1,-0.55,0.25")
    );
}

#[test]
fn the_json_file_is_as_documented() {
    let text = json_text(&small(), LengthUnit::Metre);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["format"], "tau-volumetric/1");
    assert_eq!(v["units"], "m");
    assert_eq!(v["counts"], serde_json::json!([2, 2, 3]));
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    assert_eq!(numbers(&v["origin"]), [1.0, -0.5, 0.25]);
    assert_eq!(numbers(&v["corrections"][1]), [1e-4, -5e-5, 2.5e-4]);
    assert!(
        text.contains("\n    [0.0001, -0.00005, 0.00025],\n"),
        "{text}"
    );
}

#[test]
fn files_in_metres_round_trip_exactly() {
    for table in [small(), awkward()] {
        let back =
            Table::read_csv(csv_text(&table, LengthUnit::Metre).as_bytes(), "t.csv").unwrap();
        assert_eq!(back, table);
        let back =
            Table::read_json(json_text(&table, LengthUnit::Metre).as_bytes(), "t.json").unwrap();
        assert_eq!(back, table);
    }
}

#[test]
fn files_in_millimetres_and_inches_round_trip_to_the_last_bits() {
    let table = awkward();
    for unit in [LengthUnit::Millimetre, LengthUnit::Inch] {
        for back in [
            Table::read_csv(csv_text(&table, unit).as_bytes(), "t.csv").unwrap(),
            Table::read_json(json_text(&table, unit).as_bytes(), "t.json").unwrap(),
        ] {
            assert_eq!(back.frame(), table.frame());
            assert_eq!(back.checksum(), table.checksum());
            assert_eq!(back.grid().counts(), table.grid().counts());
            let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs());
            for a in 0..3 {
                assert!(close(back.grid().origin()[a], table.grid().origin()[a]));
                assert!(close(back.grid().spacing()[a], table.grid().spacing()[a]));
            }
            for (d, e) in back.corrections().iter().zip(table.corrections()) {
                for a in 0..3 {
                    assert!(close(d[a], e[a]), "{d:?} {e:?}");
                }
            }
        }
    }
}

#[test]
fn a_csv_file_with_crlf_and_a_byte_order_mark_reads() {
    let text = format!(
        "\u{feff}{}",
        csv_text(&small(), LengthUnit::Metre).replace('\n', "\r\n")
    );
    assert_eq!(Table::read_csv(text.as_bytes(), "t.csv").unwrap(), small());
}

#[test]
fn bad_csv_files_are_named_with_line_and_value() {
    let good = csv_text(&small(), LengthUnit::Millimetre);
    let with = |from: &str, to: &str| good.replacen(from, to, 1);
    let cases = [
        (
            with("tau-volumetric/1", "tau-volumetric/2"),
            "t.csv:1: `# format:` \"tau-volumetric/2\" is not tau-volumetric/1",
        ),
        (
            with("# frame: machine\n", ""),
            "t.csv:9: no `# frame:` line before the column header",
        ),
        (
            with("# units: mm", "# units: cm"),
            "t.csv:4: `# units:` \"cm\" is not m, mm or in",
        ),
        (
            with("# units: mm", "# unit: mm"),
            "t.csv:4: `# unit:` is not a key of a table file (format, frame, checksum, units, origin, spacing, counts, order, correction)",
        ),
        (
            with("# units: mm", "# units mm"),
            "t.csv:4: the comment `# units mm` is not `# key: value`",
        ),
        (
            with("# counts: 2,2,3", "# counts: 2,2,3\n# counts: 2,2,3"),
            "t.csv:8: `# counts:` appears twice (first on line 7)",
        ),
        (
            with("# origin: 1000,-500,250", "# origin: 1000,-500"),
            "t.csv:5: `# origin:` \"1000,-500\" is not three numbers separated by commas",
        ),
        (
            with("# counts: 2,2,3", "# counts: 2,1,3"),
            "t.csv:7: the grid's counts [2, 1, 3] are not at least 2 on every axis",
        ),
        (
            with("i,j,k,x,y,z,dx,dy,dz", "i,j,k,x,y,z,dx,dy"),
            "t.csv:10: the column header is `i,j,k,x,y,z,dx,dy`, but a table file has `i,j,k,x,y,z,dx,dy,dz`",
        ),
        (
            with("1,0,0,1500", "0,1,0,1500"),
            "t.csv:12: column `i`: \"0\" is not 1: row 2 is node (1, 0, 0), the rows go i fastest, then j, then k",
        ),
        (
            with("1,0,0,1500", "1,0,0,1501"),
            "t.csv:12: column `x`: \"1501\" is not the x of node (1, 0, 0), 1500",
        ),
        (
            with("0.1,-0.05,0.25", "0.1,abc,0.25"),
            "t.csv:12: column `dy`: \"abc\" is not a number",
        ),
        (
            with("0.1,-0.05,0.25", "0.1,-0.05"),
            "t.csv:12: 8 fields, but a row has 9 (i,j,k,x,y,z,dx,dy,dz)",
        ),
        (
            format!("{good}0,0,3,1000,-500,1000,0,0,0\n"),
            "t.csv:23: more rows than the 12 nodes of counts 2 x 2 x 3",
        ),
        (
            good.lines().take(21).map(|l| format!("{l}\n")).collect(),
            "t.csv:21: 11 rows, but counts 2 x 2 x 3 give 12 nodes",
        ),
        (
            "".to_string(),
            "t.csv:1: the file ends before its column header `i,j,k,x,y,z,dx,dy,dz`",
        ),
    ];
    for (text, message) in cases {
        let e = Table::read_csv(text.as_bytes(), "t.csv").unwrap_err();
        assert_eq!(e.to_string(), message);
    }
}

#[test]
fn bad_json_files_are_named_with_the_field() {
    let good = json_text(&small(), LengthUnit::Metre);
    let with = |from: &str, to: &str| good.replacen(from, to, 1);
    let cases = [
        (
            with("\"units\": \"m\"", "\"units\": \"km\""),
            "t.json: field `units`: \"km\" is not m, mm or in",
        ),
        (
            with("\"format\": \"tau-volumetric/1\"", "\"format\": \"other\""),
            "t.json: field `format`: \"other\" is not tau-volumetric/1",
        ),
        (
            with("\"counts\": [2, 2, 3]", "\"counts\": [2, 2, 4]"),
            "t.json: field `corrections`: 12 corrections, but counts [2, 2, 4] give 16 nodes",
        ),
        (
            with("\"frame\"", "\"extra\": 1, \"frame\""),
            "t.json:3: unknown field `extra`, expected one of `format`, `frame`, `checksum`, `units`, `origin`, `spacing`, `counts`, `order`, `correction`, `corrections`",
        ),
        (
            with("\"counts\": [2, 2, 3],", ""),
            "t.json:25: missing field `counts`",
        ),
    ];
    for (text, message) in cases {
        let e = Table::read_json(text.as_bytes(), "t.json").unwrap_err();
        assert_eq!(e.to_string(), message);
    }
}
