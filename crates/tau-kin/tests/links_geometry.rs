//! The 6-link geometry file: the nominal values, round trips, the flat parameter vector, and a
//! typed error naming the field for every kind of malformed file.

use tau_kin::KinError;
use tau_kin::Vec3;
use tau_kin::links::{LinkGeometry, N_PARAMS, NOMINAL_LINKS_JSON};

const DATA_COPY: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/gantry-tau-links.json"
));

/// The issue's table: (arm, base, platform, length).
const TABLE: [(usize, [f64; 3], [f64; 3], f64); 6] = [
    (1, [0.0, -0.572, 0.775], [-0.1819, -0.25, -0.105], 1.25),
    (2, [0.0, 0.025, 1.612], [0.0, -0.1, 0.23], 1.09),
    (2, [0.0, 0.225, 1.612], [0.0, 0.1, 0.23], 1.09),
    (3, [0.0, 0.19, 0.188], [0.1126, 0.065, -0.065], 1.25),
    (
        3,
        [-0.056292, 0.0925, 0.188],
        [0.056308, -0.0325, -0.065],
        1.25,
    ),
    (
        3,
        [0.056292, 0.0925, 0.188],
        [0.168892, -0.0325, -0.065],
        1.25,
    ),
];

#[test]
fn data_copy_is_byte_identical_to_the_compiled_in_file() {
    assert_eq!(DATA_COPY.as_bytes(), NOMINAL_LINKS_JSON.as_bytes());
}

#[test]
fn nominal_geometry_is_the_table_of_the_issue() {
    let g = LinkGeometry::nominal();
    for (a, tr) in g.tracks.iter().enumerate() {
        assert_eq!(tr.origin, Vec3::zeros(), "track {a}");
        assert_eq!(tr.direction, Vec3::x(), "track {a}");
        assert_eq!(tr.range, None);
        assert_eq!(tr.encoder_offset, 0.0);
    }
    for (j, (arm, base, platform, length)) in TABLE.iter().enumerate() {
        let l = &g.links[j];
        assert_eq!(l.arm, *arm, "link {}", j + 1);
        assert_eq!(l.base, Vec3::from(*base), "link {}", j + 1);
        assert_eq!(l.platform, Vec3::from(*platform), "link {}", j + 1);
        assert_eq!(l.length, *length, "link {}", j + 1);
    }
    // The construction of the issue: in each cluster the links are parallel (same b - p) and
    // equal; arm 2 is a pair 0.2 m apart in y, arm 3 a triangle of circumradius 0.065 m.
    for cluster in [[1usize, 2], [3, 4]] {
        let e = |j: usize| g.links[j].base - g.links[j].platform;
        assert!((e(cluster[0]) - e(cluster[1])).norm() < 1e-15);
    }
    assert!(
        ((g.links[2].platform - g.links[1].platform) - Vec3::new(0.0, 0.2, 0.0)).norm() < 1e-15
    );
    let centre = Vec3::new(0.1126, 0.0, -0.065);
    for j in 3..6 {
        let r = g.links[j].platform - centre;
        assert!(
            (r.norm() - 0.065).abs() < 1e-5,
            "link {}: {}",
            j + 1,
            r.norm()
        );
        assert_eq!(r.z, 0.0);
    }
    let e3 = g.links[3].base - g.links[3].platform;
    for j in 4..6 {
        assert!((g.links[j].base - g.links[j].platform - e3).norm() < 1e-15);
    }
}

#[test]
fn nominal_file_is_what_to_json_string_writes() {
    // So a geometry written by the tool and the shipped file look alike, byte for byte.
    assert_eq!(LinkGeometry::nominal().to_json_string(), NOMINAL_LINKS_JSON);
}

fn calibrated() -> LinkGeometry {
    let mut g = LinkGeometry::nominal();
    g.name = "calibrated \"unit\" 7 — ünïcode".to_string();
    g.tracks[0].range = Some([-0.8, 1.3]);
    g.tracks[1].encoder_offset = 1.234_567_890_123e-3;
    g.tracks[2].direction = Vec3::new(2.0, 1e-3, -3.3e-4);
    g.tracks[2].origin = Vec3::new(0.01, -0.002, 1.0 / 3.0);
    g.links[4].length = 1.25 + 1e-17;
    g.links[5].platform.x = 0.1 + 0.2;
    g
}

#[test]
fn to_json_string_round_trips_exactly() {
    for g in [LinkGeometry::nominal(), calibrated()] {
        let text = g.to_json_string();
        let back = LinkGeometry::from_json_str(&text).unwrap();
        assert_eq!(back, g);
        assert_eq!(back.params(), g.params());
        assert_eq!(back.to_json_string(), text);
    }
    let text = calibrated().to_json_string();
    assert!(text.contains("\"range\": [-0.8, 1.3]"), "{text}");
    assert!(
        text.contains("\"encoder_offset\": 0.001234567890123"),
        "{text}"
    );
    // Unset range and zero offset are not written.
    assert_eq!(
        LinkGeometry::nominal()
            .to_json_string()
            .matches("range")
            .count(),
        0
    );
    assert_eq!(text.matches("encoder_offset").count(), 1);
}

/// Every number of a written geometry reads back to the same bits: 500 seeded geometries with
/// every length, joint, track and offset perturbed (without correctly rounded float parsing,
/// about 4 % of such numbers came back one ulp off).
#[test]
fn perturbed_geometries_round_trip_to_the_bit() {
    let mut rng = crate::common::Rng(20261217);
    for _ in 0..500 {
        let mut g = LinkGeometry::nominal();
        for l in g.links.iter_mut() {
            l.length += rng.uniform(-2e-3, 2e-3);
            l.base += rng.vec(1e-3);
            l.platform += rng.vec(1e-3);
        }
        for t in g.tracks.iter_mut() {
            t.origin += rng.vec(1e-3);
            t.direction += rng.vec(1e-3);
            t.encoder_offset = rng.uniform(-5e-4, 5e-4);
        }
        let back = LinkGeometry::from_json_str(&g.to_json_string()).unwrap();
        let bits = |g: &LinkGeometry| g.params().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back), bits(&g));
    }
}

#[test]
fn params_names_and_with_params_agree() {
    let names = LinkGeometry::param_names();
    assert_eq!(names.len(), N_PARAMS);
    assert_eq!(N_PARAMS, 63);
    assert_eq!(names[0], "link1.length");
    assert_eq!(names[1], "link1.base.x");
    assert_eq!(names[6], "link1.platform.z");
    assert_eq!(names[7 * 3 + 4], "link4.platform.x");
    assert_eq!(names[42], "track1.origin.x");
    assert_eq!(names[42 + 7 + 4], "track2.dir.y");
    assert_eq!(names[62], "track3.encoder_offset");
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), 63);

    let g = calibrated();
    let p = g.params();
    assert_eq!(p.len(), 63);
    assert_eq!(p[7 * 4], g.links[4].length);
    assert_eq!(p[7 * 5 + 4], g.links[5].platform.x);
    assert_eq!(p[42 + 14 + 4], g.tracks[2].direction.y);
    assert_eq!(p[42 + 7 + 6], g.tracks[1].encoder_offset);
    assert_eq!(g.with_params(&p).unwrap(), g);
    // Changing one entry changes exactly that field.
    let mut p2 = p.clone();
    p2[7 * 2 + 2] += 1e-3;
    let g2 = g.with_params(&p2).unwrap();
    assert_eq!(g2.links[2].base.y, g.links[2].base.y + 1e-3);
    assert_eq!(g2.params(), p2);
}

#[test]
fn with_params_rejects_a_wrong_length_and_invalid_values() {
    let g = LinkGeometry::nominal();
    let e = g.with_params(&[0.0; 62]).unwrap_err();
    assert_eq!(
        e,
        KinError::InvalidGeometry {
            field: "params".into(),
            reason: "expected 63 values, got 62".into()
        }
    );
    let mut p = g.params();
    p[7 * 3] = -1.0;
    let msg = g.with_params(&p).unwrap_err().to_string();
    assert!(
        msg.contains("links[3].length") && msg.contains("-1"),
        "{msg}"
    );
    let mut p = g.params();
    p[42 + 3..42 + 6].copy_from_slice(&[0.0, 0.0, 0.0]);
    let msg = g.with_params(&p).unwrap_err().to_string();
    assert!(msg.contains("tracks[0].direction"), "{msg}");
}

/// The nominal file with `from` replaced by `to` (which must occur exactly once).
fn edit(from: &str, to: &str) -> String {
    assert_eq!(NOMINAL_LINKS_JSON.matches(from).count(), 1, "{from}");
    NOMINAL_LINKS_JSON.replace(from, to)
}

fn field_of(text: &str) -> (String, String) {
    match LinkGeometry::from_json_str(text) {
        Err(KinError::InvalidGeometry { field, reason }) => (field, reason),
        other => panic!("expected InvalidGeometry, got {other:?}"),
    }
}

const LINK4: &str = "{ \"arm\": 3, \"base\": [0.0, 0.19, 0.188], \"platform\": [0.1126, 0.065, -0.065], \"length\": 1.25 }";

#[test]
fn malformed_files_give_errors_naming_the_field() {
    let cases: Vec<(String, &str, &str)> = vec![
        (
            edit(
                "-0.105], \"length\": 1.25 }",
                "-0.105], \"length\": 1.25, \"colour\": \"red\" }",
            ),
            "links[0].colour",
            "unknown field",
        ),
        (
            edit("\"units\": \"m\",", "\"units\": \"m\", \"comment\": 1,"),
            "comment",
            "unknown field",
        ),
        (
            edit(
                LINK4,
                "{ \"arm\": 3, \"base\": [0.0, 0.19, 0.188], \"platform\": [0.1126, 0.065, -0.065] }",
            ),
            "links[3].length",
            "missing field",
        ),
        (
            edit(LINK4, &LINK4.replace("1.25", "-1.25")),
            "links[3].length",
            "-1.25",
        ),
        (
            edit(LINK4, &LINK4.replace("1.25", "0")),
            "links[3].length",
            "positive",
        ),
        (
            edit(LINK4, &LINK4.replace("1.25", "NaN")),
            "links[3].length",
            "not valid JSON",
        ),
        (
            edit(LINK4, &LINK4.replace("1.25", "1e999")),
            "links[3].length",
            "not valid JSON",
        ),
        (
            edit(LINK4, &LINK4.replace("1.25", "\"1.25\"")),
            "links[3].length",
            "expected a number",
        ),
        (
            edit(&format!("    {LINK4},\n"), ""),
            "links",
            "expected 6 links, got 5",
        ),
        (
            edit(LINK4, &LINK4.replace("\"arm\": 3", "\"arm\": 4")),
            "links[3].arm",
            "1, 2 or 3",
        ),
        (
            NOMINAL_LINKS_JSON.replace("\"arm\": 2", "\"arm\": 3"),
            "links",
            "arm 2 has no link",
        ),
        (
            edit(
                "\"tracks\": [\n    { \"origin\": [0.0, 0.0, 0.0], \"direction\": [1.0, 0.0, 0.0] }",
                "\"tracks\": [\n    { \"origin\": [0.0, 0.0, 0.0], \"direction\": [0.0, 0.0, 0.0] }",
            ),
            "tracks[0].direction",
            "non-zero",
        ),
        (
            edit(
                "\"tracks\": [\n    { \"origin\": [0.0, 0.0, 0.0], \"direction\": [1.0, 0.0, 0.0] }",
                "\"tracks\": [\n    { \"origin\": [0.0, 0.0], \"direction\": [1.0, 0.0, 0.0] }",
            ),
            "tracks[0].origin",
            "expected 3 numbers, got 2",
        ),
        (
            edit(
                "\"tracks\": [\n    { \"origin\": [0.0, 0.0, 0.0], \"direction\": [1.0, 0.0, 0.0] }",
                "\"tracks\": [\n    { \"origin\": [0.0, 0.0, 0.0], \"direction\": [1.0, 0.0, 0.0], \"range\": [1.0, -1.0] }",
            ),
            "tracks[0].range",
            "min < max",
        ),
        (
            edit("\"units\": \"m\"", "\"units\": \"mm\""),
            "units",
            "\"mm\"",
        ),
        (edit("\"units\": \"m\",\n", ""), "units", "missing field"),
        (
            edit(
                "    { \"origin\": [0.0, 0.0, 0.0], \"direction\": [1.0, 0.0, 0.0] }\n",
                "",
            )
            .replace("[1.0, 0.0, 0.0] },\n  ]", "[1.0, 0.0, 0.0] }\n  ]"),
            "tracks",
            "expected 3 tracks, got 2",
        ),
        ("[1, 2]".to_string(), "(top level)", "expected an object"),
    ];
    for (text, field, reason_part) in cases {
        let (f, r) = field_of(&text);
        assert_eq!(f, field, "reason: {r}");
        assert!(
            r.contains(reason_part),
            "field {f}: {r:?} lacks {reason_part:?}"
        );
        let shown = LinkGeometry::from_json_str(&text).unwrap_err().to_string();
        assert!(shown.contains(field), "{shown}");
    }
}

#[test]
fn validate_names_non_finite_fields() {
    let mut g = LinkGeometry::nominal();
    g.links[2].platform.y = f64::NAN;
    let (f, r) = match g.validate() {
        Err(KinError::InvalidGeometry { field, reason }) => (field, reason),
        other => panic!("{other:?}"),
    };
    assert_eq!(f, "links[2].platform");
    assert!(r.contains("NaN") && r.contains("link 3"), "{r}");
    let mut g = LinkGeometry::nominal();
    g.tracks[1].encoder_offset = f64::INFINITY;
    assert!(
        g.validate()
            .unwrap_err()
            .to_string()
            .contains("tracks[1].encoder_offset")
    );
    let mut g = LinkGeometry::nominal();
    g.links[0].arm = 0;
    assert!(
        g.validate()
            .unwrap_err()
            .to_string()
            .contains("links[0].arm")
    );
}

#[test]
fn encoder_readings_add_the_offsets() {
    let mut g = LinkGeometry::nominal();
    g.tracks[0].encoder_offset = 0.01;
    g.tracks[2].encoder_offset = -0.002;
    let q = Vec3::new(0.5, -0.25, 1.0);
    let r = g.encoder_readings(&q);
    assert_eq!(r, Vec3::new(0.5 + 0.01, -0.25, 1.0 - 0.002));
    assert!((g.positions_from_readings(&r) - q).norm() < 1e-15);
}
