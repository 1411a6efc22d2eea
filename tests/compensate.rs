//! `tau compensate` (issue 29) against the independent reference of the machine
//! (`tests/reference/`): compensated commands executed through the reference's nominal
//! kinematics on its hidden true machine, G-code kept byte for byte, the volumetric table's
//! interpolation error at random points, and the refusals.

use std::path::Path;
use tau_tests::reference::accuracy::executed_tool_point;
use tau_tests::reference::kinematics::{condition, dq_dpoint, fk, ik};
use tau_tests::reference::{Machine, Session, SessionOptions, V3};
use tau_tests::{Run, tau, temp_dir, write};

const BITS: [u8; 3] = [1, 1, 1];

fn ok(dir: &Path, args: &[&str]) -> Run {
    let r = tau(dir, args);
    assert_eq!(r.code, 0, "{args:?}: {r:?}");
    r
}

/// A simulated workshop session (seed `seed`): the tracker measures the TCP (no reflectors),
/// the platform carries the default tool 0.15 m below the TCP. Writes its files into `dir`
/// and a measurements file `m.csv` in the machine frame (the shots mapped by the true frame).
fn session(dir: &Path, seed: u64, poses: usize) -> Session {
    let mut opts = SessionOptions {
        seed,
        poses,
        ..SessionOptions::default()
    };
    opts.nominal.targets.clear();
    let s = Session::simulate(&opts).unwrap();
    s.write(dir).unwrap();
    write(dir, "m.csv", &s.machine_measurements_csv().unwrap());
    s
}

/// `count` seeded tool points in `lo..hi` that the true machine reaches in configuration
/// 1,1,1 inside its track ranges, with the condition number of its `dq/dt` at most 50.
fn reachable_tool_points(truth: &Machine, lo: V3, hi: V3, count: usize, seed: u64) -> Vec<V3> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(seed);
    let tool = truth.tool.unwrap_or_else(V3::zeros);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let t = V3::from_fn(|a, _| lo[a] + (hi[a] - lo[a]) * rng.random::<f64>());
        let kept = ik(truth, &t, &tool, BITS).is_ok_and(|s| truth.in_range(s.q))
            && dq_dpoint(truth, &t, &tool, BITS).is_ok_and(|j| condition(&j) <= 50.0);
        if kept {
            out.push(t);
        }
    }
    out
}

/// The rows of a CSV file of numbers after its header.
fn numbers(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

fn rms_max(errors: &[V3]) -> (f64, f64) {
    let sum: f64 = errors.iter().map(|e| e.norm_squared()).sum();
    let max = errors.iter().map(|e| e.norm()).fold(0.0, f64::max);
    ((sum / errors.len() as f64).sqrt() * 1e6, max * 1e6)
}

/// The two numbers after `label` in `text` (`label X um, max Y um`).
fn figures_after(text: &str, label: &str) -> (f64, f64) {
    let at = text
        .find(label)
        .unwrap_or_else(|| panic!("{label}: {text}"))
        + label.len();
    let words: Vec<f64> = text[at..]
        .split([' ', ','])
        .filter_map(|w| w.parse().ok())
        .take(2)
        .collect();
    (words[0], words[1])
}

/// A geometry file without its `tool`: the tool point is then the TCP.
fn without_tool(dir: &Path, from: &str, to: &str) {
    let mut g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(from)).unwrap()).unwrap();
    g.as_object_mut().unwrap().remove("tool");
    write(dir, to, &g.to_string());
}

/// The true tool-point errors at `targets` of one compensation, micrometres: uncompensated,
/// compensated by tau, the calibrated model's own; and tau's `--verify` figures.
struct Errors {
    before: (f64, f64),
    after: (f64, f64),
    model: (f64, f64),
    printed_before: (f64, f64),
    printed_after: (f64, f64),
}

/// Compensates `targets` with `tau compensate --geometry calibrated --nominal nominal
/// --verify truth` (files in `dir`), executes the commands through the reference's nominal
/// kinematics on the reference's true machine, and measures the errors.
fn compensate_and_execute(
    dir: &Path,
    [calibrated, nominal, truth]: [&str; 3],
    [nominal_m, truth_m]: [&Machine; 2],
    targets: &[V3],
) -> Errors {
    let mut csv = String::from("x,y,z\n");
    for t in targets {
        csv += &format!("{:.9},{:.9},{:.9}\n", t.x, t.y, t.z);
    }
    write(dir, "targets.csv", &csv);
    let r = ok(
        dir,
        &[
            "compensate",
            "--geometry",
            calibrated,
            "--nominal",
            nominal,
            "--program",
            "targets.csv",
            "--output",
            "commands.csv",
            "--verify",
            truth,
        ],
    );
    let commands = numbers(&std::fs::read_to_string(dir.join("commands.csv")).unwrap());
    // The targets as written (nanometres), which tau read.
    let targets: Vec<V3> = numbers(&csv)
        .iter()
        .map(|r| V3::new(r[0], r[1], r[2]))
        .collect();
    assert_eq!(commands.len(), targets.len());
    let calibrated_m =
        Machine::from_json(&std::fs::read_to_string(dir.join(calibrated)).unwrap()).unwrap();
    let (mut after, mut before, mut model) = (Vec::new(), Vec::new(), Vec::new());
    for (t, c) in targets.iter().zip(&commands) {
        let c = V3::new(c[0], c[1], c[2]);
        after.push(executed_tool_point(nominal_m, truth_m, &c, BITS).unwrap() - t);
        before.push(executed_tool_point(nominal_m, truth_m, t, BITS).unwrap() - t);
        // The calibrated model's own error: its IK's readings executed on the true machine.
        model.push(executed_tool_point(&calibrated_m, truth_m, t, BITS).unwrap() - t);
    }
    Errors {
        before: rms_max(&before),
        after: rms_max(&after),
        model: rms_max(&model),
        printed_before: figures_after(&r.stdout, "before compensation rms"),
        printed_after: figures_after(&r.stdout, "after rms"),
    }
}

/// The acceptance test of issue 29: a hidden true machine is calibrated from a simulated
/// session with tau (120 poses, tracker noise 10 um, encoder noise 1 um, every geometry
/// parameter perturbed: lengths +-2 mm, joints +-1 mm, ...); 1,000 random targets are
/// compensated; the commands are executed through the reference's nominal kinematics on the
/// true machine. At the TCP, the point the tracker measured, the true error is the
/// calibrated model's own (within 1 um RMS) and at least 100 times smaller than without
/// compensation. At a tool 0.15 m below the TCP the compensation still reaches the model's
/// own error, which is larger: one reflector at the TCP does not observe the platform's
/// orientation, so the tool's lever carries an orientation error no compensation removes.
/// `--verify` reports the reference's figures.
#[test]
fn compensated_commands_put_the_true_tool_where_the_calibrated_model_does() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let s = session(dir, 29, 120);
    ok(
        dir,
        &[
            "calibrate",
            "--measurements",
            "m.csv",
            "--geometry",
            "nominal-geometry.json",
            "--error-model",
            "full",
            "--frame",
            "machine",
            "--output-geometry",
            "calibrated.json",
            "--quiet",
        ],
    );
    for (from, to) in [
        ("calibrated.json", "calibrated-tcp.json"),
        ("nominal-geometry.json", "nominal-tcp.json"),
        ("true-geometry.json", "true-tcp.json"),
    ] {
        without_tool(dir, from, to);
    }
    let (mut nominal_tcp, mut truth_tcp) = (s.nominal.clone(), s.truth.clone());
    nominal_tcp.tool = None;
    truth_tcp.tool = None;
    let tool = s.nominal.tool.unwrap();
    let margin = V3::new(0.05, 0.05, 0.05);
    let lo = V3::new(0.9, -0.1, 0.9) + margin;
    let hi = V3::new(1.9, 0.4, 1.4) - margin;
    for (files, machines, shift) in [
        (
            ["calibrated-tcp.json", "nominal-tcp.json", "true-tcp.json"],
            [&nominal_tcp, &truth_tcp],
            V3::zeros(),
        ),
        (
            [
                "calibrated.json",
                "nominal-geometry.json",
                "true-geometry.json",
            ],
            [&s.nominal, &s.truth],
            tool,
        ),
    ] {
        let targets = reachable_tool_points(machines[1], lo + shift, hi + shift, 1000, 2929);
        let e = compensate_and_execute(dir, files, machines, &targets);
        eprintln!(
            "{}: 1000 targets, true tool-point error: uncompensated rms {:.1} um (max {:.1}); \
             compensated rms {:.3} um (max {:.3}); calibrated model rms {:.3} um (max {:.3}); \
             ratio {:.0}; --verify printed before {:?} after {:?}",
            files[0],
            e.before.0,
            e.before.1,
            e.after.0,
            e.after.1,
            e.model.0,
            e.model.1,
            e.before.0 / e.after.0,
            e.printed_before,
            e.printed_after
        );
        assert!((e.after.0 - e.model.0).abs() <= 1.0, "{files:?}");
        // tau's own check against the truth reports the reference's figures; the reference
        // executes the printed commands (nanometres), tau its own.
        for (printed, reference, tolerance) in [
            (e.printed_before.0, e.before.0, 1e-3 * e.before.0),
            (e.printed_before.1, e.before.1, 1e-3 * e.before.1),
            (e.printed_after.0, e.after.0, 0.01),
            (e.printed_after.1, e.after.1, 0.01),
        ] {
            assert!((printed - reference).abs() <= tolerance, "{files:?}");
        }
        if shift == V3::zeros() {
            assert!(100.0 * e.after.0 <= e.before.0, "{files:?}");
        }
    }
}

/// A program's axis words, removed with the blank before each (comments kept): what must be
/// byte for byte the same before and after compensation.
fn without_axis_words(line: &str) -> String {
    let b = line.as_bytes();
    let mut out = String::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i] as char;
        if c == '(' {
            let end = line[i..].find(')').map_or(b.len(), |e| i + e + 1);
            out += &line[i..end];
            i = end;
        } else if c == ';' {
            out += &line[i..];
            break;
        } else if "XYZxyz".contains(c) {
            let mut j = i + 1;
            while j < b.len() && (b[j] == b' ' || b"+-.0123456789".contains(&b[j])) {
                j += 1;
            }
            while out.ends_with(' ') {
                out.pop();
            }
            // The blank after the word stays with what follows.
            while j > i + 1 && b[j - 1] == b' ' {
                j -= 1;
            }
            i = j;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// The axis words of a line (outside comments): letter, upper case, and decimals.
fn axis_words(line: &str) -> Vec<(char, usize)> {
    let code = line.split(';').next().unwrap();
    let mut out = Vec::new();
    let mut depth = 0;
    let chars: Vec<char> = code.chars().collect();
    for (k, &c) in chars.iter().enumerate() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ if depth == 0 && "XYZxyz".contains(c) => {
                let number: String = chars[k + 1..]
                    .iter()
                    .skip_while(|c| **c == ' ')
                    .take_while(|c| "+-.0123456789".contains(**c))
                    .collect();
                let decimals = number.split('.').nth(1).map_or(0, str::len);
                out.push((c.to_ascii_uppercase(), decimals));
            }
            _ => {}
        }
    }
    out
}

const PROGRAM: &str = "%\n\
O1000 (compensation round trip)\n\
N10 G21 G90 G17 G94 (metric, absolute)\n\
N20 G54\n\
N30 G0 X1400.000 Y150.000 Z1000.000 ; safe point\n\
N40 M3 S12000\n\
N50 G1 X1450.000 F1200.\n\
N60 Y200.000\n\
N70 G1 X1500.000 Y180.000 Z950.000 F800 (cut)\n\
N80 Z 960.500\r\n\
n90 g1 x1350.25 y100.75 z1010.125 f600\n\
N100 G0 Z1050.000\n\
N110 M5\n\
N120 M30\n\
%\n";

/// Issue 29: G-code with comments, line numbers, feeds, modal coordinates and G21 keeps every
/// byte that is no coordinate; the coordinates keep their precision (at least three
/// decimals, a micrometre); compensating with the nominal geometry itself changes nothing.
#[test]
fn gcode_keeps_every_byte_but_the_coordinates_and_the_nominal_changes_none() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let s = session(dir, 7, 10);
    write(dir, "part.nc", PROGRAM);
    // The true machine as the calibrated one: millimetres from the nominal.
    let r = ok(
        dir,
        &[
            "compensate",
            "--geometry",
            "true-geometry.json",
            "--nominal",
            "nominal-geometry.json",
            "--program",
            "part.nc",
            "--output",
            "out.nc",
        ],
    );
    assert!(r.stdout.contains("7 targets compensated"), "{}", r.stdout);
    assert!(r.stderr.contains("selects G54"), "{}", r.stderr);
    let out = std::fs::read_to_string(dir.join("out.nc")).unwrap();
    let (lines_in, lines_out): (Vec<&str>, Vec<&str>) = (
        PROGRAM.split_inclusive('\n').collect(),
        out.split_inclusive('\n').collect(),
    );
    assert_eq!(lines_in.len(), lines_out.len(), "{out}");
    let mut changed = 0;
    for (a, b) in lines_in.iter().zip(&lines_out) {
        assert_eq!(
            without_axis_words(a),
            without_axis_words(b),
            "{a:?} -> {b:?}"
        );
        let (wa, wb) = (axis_words(a), axis_words(b));
        // A move names all three axes once compensated (a line leaving one out gets it
        // appended where its command moved), in its written precision, at least 3 decimals.
        for (letter, decimals) in &wb {
            let written = wa.iter().find(|(l, _)| l == letter).map(|w| w.1);
            assert_eq!(*decimals, written.unwrap_or(3).max(3), "{b:?}");
        }
        if a != b {
            changed += 1;
            assert!(wb.len() >= wa.len() && !wa.is_empty(), "{a:?} -> {b:?}");
        }
    }
    assert_eq!(changed, 7, "every move but none other: {out}");
    // The modal position after each line is the compensated target: line N60 names Y only,
    // yet the command for (1450, 200, 1000) moves all three axes.
    let n60 = lines_out.iter().find(|l| l.starts_with("N60")).unwrap();
    assert_eq!(axis_words(n60).len(), 3, "{n60}");

    // The nominal geometry as the calibrated one: every byte kept.
    write(
        dir,
        "nominal-links.json",
        &tau_tests::reference::nominal_links_json(),
    );
    for args in [
        &[
            "--geometry",
            "nominal-geometry.json",
            "--nominal",
            "nominal-geometry.json",
        ][..],
        // The built-in nominal geometry (no tool), the default controller.
        &["--geometry", "nominal-links.json"][..],
    ] {
        let mut all = vec!["compensate"];
        all.extend(args);
        all.extend(["--program", "part.nc", "--output", "same.nc"]);
        ok(dir, &all);
        assert_eq!(
            std::fs::read_to_string(dir.join("same.nc")).unwrap(),
            PROGRAM,
            "{args:?}"
        );
    }
    let _ = s;
}

/// Cart targets are the calibrated machine's encoder readings at the targets, as the
/// reference's inverse kinematics gives them; a CSV program keeps its other columns.
#[test]
fn cart_targets_are_the_calibrated_readings_and_csv_keeps_its_columns() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let s = session(dir, 11, 10);
    let tool = s.truth.tool.unwrap();
    let csv = "id,x,y,z,c1,c2,c3,note\n\
               a,1.400000,0.150000,1.000000,1,1,1,\"safe, slow\"\n\
               b,1.45,0.2,0.95,1,1,1,cut\n";
    write(dir, "t.csv", csv);
    ok(
        dir,
        &[
            "compensate",
            "--geometry",
            "true-geometry.json",
            "--program",
            "t.csv",
            "--cart-targets",
            "--output",
            "q.csv",
        ],
    );
    let out = std::fs::read_to_string(dir.join("q.csv")).unwrap();
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "id,q1,q2,q3,c1,c2,c3,note");
    assert!(lines[1].starts_with("a,") && lines[1].ends_with(",1,1,1,\"safe, slow\""));
    assert!(lines[2].ends_with(",1,1,1,cut"));
    for (line, t) in lines[1..]
        .iter()
        .zip([V3::new(1.4, 0.15, 1.0), V3::new(1.45, 0.2, 0.95)])
    {
        let f: Vec<&str> = line.split(',').collect();
        let want = s.truth.readings(ik(&s.truth, &t, &tool, BITS).unwrap().q);
        for a in 0..3 {
            // Six decimals at least (a micrometre), though `b` is written with two.
            assert!(f[1 + a].split('.').nth(1).unwrap().len() >= 6, "{line}");
            let got: f64 = f[1 + a].parse().unwrap();
            assert!((got - want[a]).abs() <= 0.5e-6 + 1e-12, "{line}: {want:?}");
        }
    }
}

/// A volumetric table read back (CSV, `tau-volumetric/1`) and interpolated trilinearly here.
struct ReadTable {
    origin: [f64; 3],
    spacing: [f64; 3],
    counts: [usize; 3],
    /// Units per metre of the file.
    per_metre: f64,
    corrections: Vec<V3>,
}

impl ReadTable {
    fn parse(text: &str) -> ReadTable {
        let mut keys = std::collections::HashMap::new();
        let mut rows = Vec::new();
        for line in text.lines() {
            if let Some(kv) = line.strip_prefix("# ") {
                let (k, v) = kv.split_once(": ").unwrap();
                keys.insert(k.to_string(), v.to_string());
            } else if !line.starts_with('i') {
                let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
                rows.push(V3::new(v[6], v[7], v[8]));
            }
        }
        let three = |k: &str| -> [f64; 3] {
            let v: Vec<f64> = keys[k].split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        };
        assert_eq!(keys["format"], "tau-volumetric/1");
        assert_eq!(keys["frame"], "machine");
        let per_metre = match keys["units"].as_str() {
            "m" => 1.0,
            "mm" => 1000.0,
            u => panic!("units {u}"),
        };
        let c = three("counts");
        ReadTable {
            origin: three("origin").map(|v| v / per_metre),
            spacing: three("spacing").map(|v| v / per_metre),
            counts: [c[0] as usize, c[1] as usize, c[2] as usize],
            per_metre,
            corrections: rows.into_iter().map(|d| d / per_metre).collect(),
        }
    }

    /// The trilinear correction at `p`, metres.
    fn correction(&self, p: &V3) -> V3 {
        let mut cell = [0usize; 3];
        let mut t = [0.0; 3];
        for a in 0..3 {
            let u = (p[a] - self.origin[a]) / self.spacing[a];
            let i = (u.floor() as usize).min(self.counts[a] - 2);
            cell[a] = i;
            t[a] = u - i as f64;
        }
        let mut d = V3::zeros();
        for corner in 0..8 {
            let (mut w, mut idx) = (1.0, [0usize; 3]);
            for a in 0..3 {
                let up = corner >> a & 1;
                idx[a] = cell[a] + up;
                w *= if up == 1 { t[a] } else { 1.0 - t[a] };
            }
            let n = idx[0] + self.counts[0] * (idx[1] + self.counts[1] * idx[2]);
            d += w * self.corrections[n];
        }
        d
    }
}

/// The command for tool point `p` by the reference: `FK_nominal(IK_calibrated(p))`.
fn reference_command(calibrated: &Machine, nominal: &Machine, p: &V3) -> V3 {
    let (tc, tn) = (calibrated.tool.unwrap(), nominal.tool.unwrap());
    let s = ik(calibrated, p, &tc, BITS).unwrap();
    let q = nominal.carts(calibrated.readings(s.q));
    fk(nominal, q, BITS, &s.pose).unwrap().point(&tn)
}

/// Issue 29: the table's interpolation error is what `--max-interpolation-um` asked for,
/// checked here against the model (the reference's kinematics of the calibrated and the
/// nominal geometry) at 10,000 random points of the box, seed 10000.
#[test]
fn the_table_interpolates_within_the_bound_at_random_points() {
    use rand::{RngExt, SeedableRng};
    let tmp = temp_dir();
    let dir = tmp.path();
    let s = session(dir, 5, 10);
    let bound_um = 2.0;
    let r = ok(
        dir,
        &[
            "compensate",
            "--geometry",
            "true-geometry.json",
            "--nominal",
            "nominal-geometry.json",
            "--table",
            "--min",
            "1200,0,850",
            "--max",
            "1600,250,1100",
            "--units",
            "mm",
            "--max-interpolation-um",
            "2",
            "--output",
            "table.csv",
        ],
    );
    let (printed_rms, printed_max) = figures_after(&r.stdout, "edge midpoints): rms");
    assert!(
        printed_max <= bound_um && printed_rms <= printed_max,
        "{}",
        r.stdout
    );
    let table = ReadTable::parse(&std::fs::read_to_string(dir.join("table.csv")).unwrap());
    assert_eq!(table.per_metre, 1000.0);
    assert_eq!(table.origin, [1.2, 0.0, 0.85]);
    let lo = V3::new(1.2, 0.0, 0.85);
    let hi = V3::new(1.6, 0.25, 1.1);
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(10_000);
    let (mut sum2, mut max) = (0.0, 0.0f64);
    for _ in 0..10_000 {
        let p = V3::from_fn(|a, _| lo[a] + (hi[a] - lo[a]) * rng.random::<f64>());
        let exact = reference_command(&s.truth, &s.nominal, &p) - p;
        let e = (table.correction(&p) - exact).norm() * 1e6;
        sum2 += e * e;
        max = max.max(e);
    }
    let rms = (sum2 / 10_000.0).sqrt();
    eprintln!(
        "table {:?} nodes: printed rms {printed_rms} max {printed_max} um; at 10,000 random \
         points rms {rms:.3} max {max:.3} um",
        table.counts
    );
    assert!(
        max <= bound_um,
        "{max} um at a random point, bound {bound_um}"
    );
    // The corrections are millimetres: the table is no table of zeros.
    let largest = table
        .corrections
        .iter()
        .map(|d| d.norm())
        .fold(0.0, f64::max);
    assert!(largest > 1e-4, "{largest}");
}

/// Unusable input exits 2 and names the file, line and value; an unreachable target exits 1
/// and writes nothing, unless `--skip-unreachable` writes the rest and names it.
#[test]
fn bad_input_and_unreachable_targets_are_refused_and_skipped_when_asked() {
    let tmp = temp_dir();
    let dir = tmp.path();
    let _ = session(dir, 3, 10);
    let base = ["compensate", "--geometry", "true-geometry.json"];
    let run = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend(extra);
        tau(dir, &args)
    };
    let refused = |r: &Run, words: &[&str]| {
        assert_eq!(r.code, 2, "{r:?}");
        for w in words {
            assert!(r.stderr.contains(w), "{w}: {}", r.stderr);
        }
    };
    write(dir, "part.nc", PROGRAM);
    // The output is never the input.
    refused(
        &run(&["--program", "part.nc", "--output", "part.nc"]),
        &["replace the input"],
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("part.nc")).unwrap(),
        PROGRAM
    );
    // A flag is honoured or refused.
    refused(
        &run(&[
            "--program",
            "part.nc",
            "--output",
            "o.nc",
            "--spacing-mm",
            "20",
        ]),
        &["--spacing-mm applies to a volumetric table only"],
    );
    refused(&run(&["--table", "--output", "t.csv"]), &["--spacing-mm S"]);
    refused(
        &run(&["--table", "--spacing-mm", "20", "--output", "t.txt"]),
        &["CSV (.csv) or JSON (.json)"],
    );
    refused(
        &run(&[
            "--program",
            "part.nc",
            "--output",
            "o.nc",
            "--cart-targets",
            "--skip-unreachable",
        ]),
        &["cannot be used with"],
    );
    refused(
        &run(&["--program", "part.nc", "--output", "o.nc", "--units", "m"]),
        &["G-code has no metre unit"],
    );
    write(dir, "part.txt", PROGRAM);
    refused(
        &run(&["--program", "part.txt", "--output", "o.nc"]),
        &["--format gcode"],
    );
    // Refused G-code, a bad CSV field, a CSV in millimetres read as metres: file and line.
    write(
        dir,
        "arc.nc",
        "G21\nG0 X1400 Y150 Z1000\nN30 G2 X1450 Y150 I25 J0\n",
    );
    refused(
        &run(&["--program", "arc.nc", "--output", "o.nc"]),
        &["arc.nc:3:", "G2 is an arc"],
    );
    write(dir, "bad.csv", "x,y,z\n1.4,0.15,1.0\n1.45,abc,1.0\n");
    refused(
        &run(&["--program", "bad.csv", "--output", "o.csv"]),
        &["bad.csv:3:", "column `y`", "\"abc\""],
    );
    write(dir, "mm.csv", "x,y,z\n1400,150,1000\n");
    refused(
        &run(&["--program", "mm.csv", "--output", "o.csv"]),
        &["mm.csv:2:", "--units mm"],
    );
    assert!(!dir.join("o.nc").exists() && !dir.join("o.csv").exists());

    // A target out of reach (3 m up): named with its line, nothing written, exit 1.
    let far = "G21 G90\nG0 X1400.000 Y150.000 Z1000.000\nN3 G1 Z3000.000 F500\nG1 Z1000.000\n";
    write(dir, "far.nc", far);
    let r = run(&["--program", "far.nc", "--output", "o.nc"]);
    assert_eq!(r.code, 1, "{r:?}");
    assert!(r.stderr.contains("far.nc:3:") && r.stderr.contains("cannot reach"));
    assert!(!dir.join("o.nc").exists());
    // With --skip-unreachable: written, the line as it was and named.
    let r = run(&[
        "--program",
        "far.nc",
        "--output",
        "o.nc",
        "--skip-unreachable",
    ]);
    assert_eq!(r.code, 0, "{r:?}");
    assert!(r.stderr.contains("far.nc:3:") && r.stderr.contains("left as it was"));
    assert!(
        r.stdout
            .contains("1 targets the calibrated machine cannot reach")
    );
    let out = std::fs::read_to_string(dir.join("o.nc")).unwrap();
    assert_eq!(out.lines().nth(2), Some("N3 G1 Z3000.000 F500"), "{out}");
    assert_ne!(out.lines().nth(1), far.lines().nth(1));

    // A cart outside its track's range: exit 1, named.
    let mut g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("true-geometry.json")).unwrap())
            .unwrap();
    g["tracks"][0]["range"] = serde_json::json!([-0.2, 0.1]);
    write(dir, "ranged.json", &g.to_string());
    write(dir, "wide.csv", "x,y,z\n1.2,0.15,1.0\n1.8,0.15,1.0\n");
    let r = tau(
        dir,
        &[
            "compensate",
            "--geometry",
            "ranged.json",
            "--program",
            "wide.csv",
            "--output",
            "w.csv",
        ],
    );
    assert_eq!(r.code, 1, "{r:?}");
    assert!(
        r.stderr.contains("wide.csv:") && r.stderr.contains("range"),
        "{r:?}"
    );
    assert!(!dir.join("w.csv").exists());
}
