//! Screening input rows against the machine before they are used: positions that cannot be
//! metres (a unit error, refused) and encoder readings outside the track ranges (flagged).
//!
//! - **Units**: a TCP position farther than [`PLAUSIBLE_SIZES`](tau_kin::PLAUSIBLE_SIZES) times the machine's size from
//!   its centre, or an encoder reading that puts its cart that far, is refused as a unit error
//!   ([`Machine::check_plausible_tcp`], [`Machine::check_plausible_readings`]); the error names
//!   the file, line, column and value, and the fix for the file's declared unit
//!   ([`Declared`]): "pass --units mm". The same rule, turned round, refuses a file declared
//!   in millimetres whose every row would be plausible read as metres: it is a file in metres.
//! - **Ranges**: a measurement whose true cart position (reading minus encoder offset) lies
//!   outside its track's `range` ([`Machine::check_range`]) was not taken by the machine the
//!   geometry describes; it is listed as a [`RangeFlag`], not refused.

use crate::measurement::{Measurement, Origin, PoseRows};
use crate::table::DataError;
use crate::units::{Declared, LengthUnit};
use serde::{Deserialize, Serialize};
use tau_kin::error::distance;
use tau_kin::{KinError, Machine, Vec3};

/// A measurement whose encoder reading puts a cart outside its track's range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RangeFlag {
    /// The measurement, 1-based.
    pub measurement: usize,
    /// The line of the measurements file it stands on, if read from one.
    pub line: Option<u64>,
    /// The arm (1, 2 or 3).
    pub arm: usize,
    /// The encoder reading, metres.
    pub reading_m: f64,
    /// The true cart position (reading minus encoder offset), metres.
    pub q_m: f64,
    /// The track range `[min, max]`, metres.
    pub range_m: [f64; 2],
    /// The message: where, which arm, by how much.
    pub message: String,
}

fn field_error(
    origin: Option<&Origin>,
    index: usize,
    column: &str,
    value: f64,
    reason: String,
) -> DataError {
    DataError::Field {
        file: origin.map_or_else(|| "(measurements)".to_string(), |o| o.file.clone()),
        line: origin.map_or(index as u64 + 1, |o| o.line),
        column: column.to_string(),
        value: value.to_string(),
        reason,
    }
}

/// What the declared unit makes of a position too far from the machine: "it looks like
/// millimetres, but is read as metres: pass --units mm", or, for a file declared in
/// millimetres, that it is no position of the machine in either unit.
fn verdict(declared: &Declared, millimetres: bool) -> String {
    match declared.unit {
        LengthUnit::Metre if !millimetres => "no position of this machine, read as metres or \
                                              as millimetres; check the values"
            .to_string(),
        LengthUnit::Metre => format!(
            "it looks like millimetres, but is read as metres: {}",
            declared.fix(LengthUnit::Millimetre)
        ),
        unit => format!(
            "no position of this machine, even read as {} (the declared unit); check the \
             values",
            unit.name()
        ),
    }
}

/// The message of a unit error of a value typed on the command line: the [`KinError`]'s own
/// words, with the fix for the declared unit (other errors as they are).
pub fn implausible_message(e: &KinError, declared: &Declared) -> String {
    match e {
        KinError::Implausible {
            what,
            value,
            distance_m,
            size_m,
            factor,
            millimetres,
        } => format!(
            "{what} {value} is {} m from the machine, more than {factor} times its \
             size ({size_m:.3} m): {}",
            distance(*distance_m),
            verdict(declared, *millimetres)
        ),
        other => other.to_string(),
    }
}

/// The reason of a unit error of a file's field, after the value: "is part of TCP position
/// ..., N m from ...", and what the declared unit makes of it.
fn unit_reason(e: &KinError, declared: &Declared) -> String {
    match e {
        KinError::Implausible {
            what,
            value,
            distance_m,
            size_m,
            factor,
            millimetres,
        } => format!(
            "is part of {what} {value}, {} m from the machine, more than {factor} \
             times its size ({size_m:.3} m): {}",
            distance(*distance_m),
            verdict(declared, *millimetres)
        ),
        other => other.to_string(),
    }
}

/// A row of positions to screen: its index (0-based), its values in metres, where it was read.
type Located<'a> = (usize, Vec3, Option<&'a Origin>);

/// The TCP check of rows: the column farthest from the machine's centre names a bad row.
fn tcp_rows<'a>(
    machine: &Machine,
    rows: impl Iterator<Item = Located<'a>>,
    declared: &Declared,
) -> Result<(), DataError> {
    for (i, t, origin) in rows {
        if let Err(e) = machine.check_plausible_tcp(&t) {
            let c = machine.centre();
            let k = (0..3)
                .max_by(|&a, &b| (t[a] - c[a]).abs().total_cmp(&(t[b] - c[b]).abs()))
                .unwrap_or(0);
            let raw = declared.unit.from_metres(t[k]);
            return Err(field_error(
                origin,
                i,
                ["x", "y", "z"][k],
                raw,
                unit_reason(&e, declared),
            ));
        }
    }
    Ok(())
}

/// The encoder check of rows: each arm's reading alone (the others at the workspace's middle).
fn reading_rows<'a>(
    machine: &Machine,
    rows: impl Iterator<Item = Located<'a>>,
    declared: &Declared,
) -> Result<(), DataError> {
    let middle = machine.encoder_readings(&machine.default_fk_start());
    for (i, q, origin) in rows {
        for a in 0..3 {
            let mut one = middle;
            one[a] = q[a];
            if let Err(e) = machine.check_plausible_readings(&one) {
                let raw = declared.unit.from_metres(q[a]);
                return Err(field_error(
                    origin,
                    i,
                    ["q1", "q2", "q3"][a],
                    raw,
                    unit_reason(&e, declared),
                ));
            }
        }
    }
    Ok(())
}

/// What the rows hold, for the rule of a file declared in millimetres.
#[derive(Clone, Copy, PartialEq)]
enum Held {
    Tcp,
    Readings,
}

/// The rule for a file declared in millimetres: where every row, its numbers read as metres,
/// passes the plausibility rule ([`Machine::check_plausible_tcp`] or
/// [`Machine::check_plausible_readings`]), the file is metres declared as millimetres (a
/// Gantry-Tau's positions in millimetres are hundreds to thousands, implausible as metres).
/// The error names the row and column of the file's largest value. An empty file passes.
fn not_metres<'a>(
    machine: &Machine,
    rows: impl Iterator<Item = Located<'a>> + Clone,
    held: Held,
    declared: &Declared,
) -> Result<(), DataError> {
    if declared.unit == LengthUnit::Metre {
        return Ok(());
    }
    let as_metres = |v: &Vec3| v.map(|x| declared.unit.from_metres(x));
    let all_plausible = rows.clone().all(|(_, v, _)| match held {
        Held::Tcp => machine.check_plausible_tcp(&as_metres(&v)).is_ok(),
        Held::Readings => machine.check_plausible_readings(&as_metres(&v)).is_ok(),
    });
    if !all_plausible {
        return Ok(());
    }
    let mut largest: Option<(f64, usize, usize, Option<&Origin>)> = None;
    let mut count = 0;
    for (i, v, origin) in rows {
        count += 1;
        for k in 0..3 {
            let raw = declared.unit.from_metres(v[k]);
            if largest.is_none_or(|(r, ..)| raw.abs() > r.abs()) {
                largest = Some((raw, i, k, origin));
            }
        }
    }
    let Some((raw, i, k, origin)) = largest else {
        return Ok(());
    };
    let columns = match held {
        Held::Tcp => ["x", "y", "z"],
        Held::Readings => ["q1", "q2", "q3"],
    };
    let what = match held {
        Held::Tcp => "position",
        Held::Readings => "encoder reading",
    };
    Err(field_error(
        origin,
        i,
        columns[k],
        raw,
        format!(
            "is the largest value of a file declared in {}, but read as metres every {what} \
             of its {count} rows lies within {} times the machine's size ({:.3} m) of it: the \
             file looks like metres; {}",
            declared.unit.name(),
            tau_kin::PLAUSIBLE_SIZES,
            machine.size_m(),
            declared.fix(LengthUnit::Metre)
        ),
    ))
}

/// A unit error of numbers typed on the command line (they have no file or line).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct TypedUnitError(pub String);

/// Numbers typed in the declared unit, in metres, checked by the rule of files: refused when
/// implausible in that unit, and, declared millimetres, when plausible as metres.
fn typed(
    machine: &Machine,
    raw: &Vec3,
    held: Held,
    declared: &Declared,
) -> Result<Vec3, TypedUnitError> {
    let metres = raw.map(|v| declared.unit.to_metres(v));
    let check = |v: &Vec3| match held {
        Held::Tcp => machine.check_plausible_tcp(v),
        Held::Readings => machine.check_plausible_readings(v),
    };
    check(&metres).map_err(|e| TypedUnitError(implausible_message(&e, declared)))?;
    if declared.unit != LengthUnit::Metre && check(raw).is_ok() {
        let what = match held {
            Held::Tcp => "TCP position",
            Held::Readings => "encoder readings",
        };
        return Err(TypedUnitError(format!(
            "{what} {} {} {}, read as {}, lie within {} times the machine's size ({:.3} m) of \
             it even read as metres: they look like metres; {}",
            raw[0],
            raw[1],
            raw[2],
            declared.unit.name(),
            tau_kin::PLAUSIBLE_SIZES,
            machine.size_m(),
            declared.fix(LengthUnit::Metre)
        )));
    }
    Ok(metres)
}

/// A TCP position typed in the declared unit, in metres, checked as a file's would be.
pub fn typed_tcp(
    machine: &Machine,
    raw: &Vec3,
    declared: &Declared,
) -> Result<Vec3, TypedUnitError> {
    typed(machine, raw, Held::Tcp, declared)
}

/// Encoder readings typed in the declared unit, in metres, checked as a file's would be.
pub fn typed_readings(
    machine: &Machine,
    raw: &Vec3,
    declared: &Declared,
) -> Result<Vec3, TypedUnitError> {
    typed(machine, raw, Held::Readings, declared)
}

/// Refuses a poses file with a position that cannot be in its declared unit (see the module
/// docs).
pub fn check_pose_units(
    machine: &Machine,
    rows: &PoseRows,
    declared: &Declared,
) -> Result<(), DataError> {
    let origins: Vec<Origin> = (0..rows.poses.len()).map(|i| rows.origin(i)).collect();
    let located = || {
        rows.poses
            .iter()
            .zip(&origins)
            .enumerate()
            .map(|(i, (p, o))| (i, p.tcp, Some(o)))
    };
    tcp_rows(machine, located(), declared)?;
    not_metres(machine, located(), Held::Tcp, declared)
}

/// Refuses TCP positions (metres, read in the declared unit) that cannot be in that unit,
/// each with where it was read (see the module docs).
pub fn check_tcp_units(
    machine: &Machine,
    rows: &[(Vec3, Option<Origin>)],
    declared: &Declared,
) -> Result<(), DataError> {
    let located = || {
        rows.iter()
            .enumerate()
            .map(|(i, (t, o))| (i, *t, o.as_ref()))
    };
    tcp_rows(machine, located(), declared)?;
    not_metres(machine, located(), Held::Tcp, declared)
}

/// Refuses encoder readings (metres, read in the declared unit) that cannot be in that unit,
/// each with where it was read (see the module docs).
pub fn check_reading_units(
    machine: &Machine,
    rows: &[(Vec3, Option<Origin>)],
    declared: &Declared,
) -> Result<(), DataError> {
    let located = || {
        rows.iter()
            .enumerate()
            .map(|(i, (q, o))| (i, *q, o.as_ref()))
    };
    reading_rows(machine, located(), declared)?;
    not_metres(machine, located(), Held::Readings, declared)
}

/// Refuses measurements with a TCP position or an encoder reading that cannot be in the
/// declared unit (see the module docs): the encoder readings row by row, the TCP positions,
/// which may be in a tracker's frame anywhere, by their spread ([`check_tcp_spread`]). The
/// error names file, line, column and value.
pub fn check_measurement_units(
    machine: &Machine,
    measurements: &[Measurement],
    declared: &Declared,
) -> Result<(), DataError> {
    reading_rows(
        machine,
        measurements
            .iter()
            .enumerate()
            .map(|(i, m)| (i, m.q, m.origin.as_ref())),
        declared,
    )?;
    spread_rows(
        machine,
        measurements
            .iter()
            .enumerate()
            .map(|(i, m)| (i, m.tcp, m.origin.as_ref())),
        declared,
    )
}

/// Refuses TCP positions in a tracker's frame (metres, read in the declared unit) whose
/// spread the unit cannot explain, each with where it was read.
///
/// A tracker's frame may stand anywhere (30 m or 300 m from the machine, or in plant
/// coordinates), so the distance from the machine says nothing of the unit; the size of the
/// cloud does. With `c` the mean of the points and `r` the largest distance of a point from
/// `c`: `r` above [`PLAUSIBLE_SIZES`](tau_kin::PLAUSIBLE_SIZES) times the machine's size is no
/// cloud of one machine's workspace (millimetres read as metres spread a thousand times too
/// wide), and the error names the point farthest from `c`; for a file declared in
/// millimetres, `r` read as metres (1000 times larger) within that limit is a file in metres
/// (a workspace in millimetres spreads hundreds to thousands). Fewer than two distinct points
/// say nothing of the unit and pass.
pub fn check_tcp_spread(
    machine: &Machine,
    rows: &[(Vec3, Option<Origin>)],
    declared: &Declared,
) -> Result<(), DataError> {
    spread_rows(
        machine,
        rows.iter()
            .enumerate()
            .map(|(i, (t, o))| (i, *t, o.as_ref())),
        declared,
    )
}

fn spread_rows<'a>(
    machine: &Machine,
    rows: impl Iterator<Item = Located<'a>> + Clone,
    declared: &Declared,
) -> Result<(), DataError> {
    let n = rows.clone().count();
    if n < 2 {
        return Ok(());
    }
    let c = rows.clone().map(|(_, t, _)| t).sum::<Vec3>() / n as f64;
    let Some((i, t, origin)) = rows.max_by(|a, b| (a.1 - c).norm().total_cmp(&(b.1 - c).norm()))
    else {
        return Ok(());
    };
    let r = (t - c).norm();
    let size = machine.size_m();
    let limit = tau_kin::PLAUSIBLE_SIZES * size;
    let k = (0..3)
        .max_by(|&a, &b| (t[a] - c[a]).abs().total_cmp(&(t[b] - c[b]).abs()))
        .unwrap_or(0);
    let raw = declared.unit.from_metres(t[k]);
    let position = {
        let p = t.map(|v| declared.unit.from_metres(v));
        format!("({:.3}, {:.3}, {:.3})", p.x, p.y, p.z)
    };
    if r > limit {
        return Err(field_error(
            origin,
            i,
            ["x", "y", "z"][k],
            raw,
            format!(
                "is part of TCP position {position}, {} m from the centre of the file's {n} \
                 points, more than {} times the machine's size ({size:.3} m): no cloud of one \
                 workspace; {}",
                distance(r),
                tau_kin::PLAUSIBLE_SIZES,
                verdict(declared, r / 1000.0 <= limit)
            ),
        ));
    }
    let raw_r = r / declared.unit.metres_per_unit();
    if declared.unit != LengthUnit::Metre && r > 0.0 && raw_r <= limit {
        return Err(field_error(
            origin,
            i,
            ["x", "y", "z"][k],
            raw,
            format!(
                "is part of TCP position {position}, the farthest of the file's {n} points from \
                 their centre; the file is declared in {}, but read as metres its points spread \
                 only {raw_r:.3} m, within {} times the machine's size ({size:.3} m): the file \
                 looks like metres; {}",
                declared.unit.name(),
                tau_kin::PLAUSIBLE_SIZES,
                declared.fix(LengthUnit::Metre)
            ),
        ));
    }
    Ok(())
}

/// The measurements whose encoder readings put a cart outside its track's range on `machine`
/// (one flag per measurement, for its first arm outside), in order; empty when the geometry
/// sets no range.
pub fn readings_out_of_range(machine: &Machine, measurements: &[Measurement]) -> Vec<RangeFlag> {
    let mut flags = Vec::new();
    for (i, m) in measurements.iter().enumerate() {
        let q = machine.positions_from_readings(&m.q);
        if let Err(
            e @ KinError::OutOfRange {
                arm,
                q_m,
                min_m,
                max_m,
                ..
            },
        ) = machine.check_range(&q, &q)
        {
            flags.push(RangeFlag {
                measurement: i + 1,
                line: m.origin.as_ref().map(|o| o.line),
                arm,
                reading_m: m.q[arm - 1],
                q_m,
                range_m: [min_m, max_m],
                message: format!(
                    "{}: encoder reading q{arm} = {} m: {e}",
                    m.label(i),
                    m.q[arm - 1]
                ),
            });
        }
    }
    flags
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measurement::{parse_measurements, parse_pose_rows, parse_pose_rows_in};
    use tau_kin::links::{LinkGeometry, LinkModel};

    /// A seeded cloud of `n` points in a 1 m box about the workspace, turned by `yaw` about z
    /// and moved by `shift`, in metres, each with its line.
    fn cloud(n: usize, seed: u64, yaw: f64, shift: Vec3) -> Vec<(Vec3, Option<Origin>)> {
        let mut rng = crate::test_random::Stream::chacha8(seed);
        let r = nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), yaw);
        (0..n)
            .map(|k| {
                let p = Vec3::new(
                    rng.uniform_in(0.9, 1.9),
                    rng.uniform_in(-0.3, 0.7),
                    rng.uniform_in(0.8, 1.3),
                );
                let o = Origin {
                    file: "T.csv".into(),
                    line: k as u64 + 2,
                };
                (r * p + shift, Some(o))
            })
            .collect()
    }

    #[test]
    fn a_far_cloud_passes_by_its_spread_and_a_unit_slip_does_not() {
        let m = Machine::links_nominal();
        let mm = Declared::new(LengthUnit::Millimetre, "--tracker-units");
        let metres = Declared::new(LengthUnit::Metre, "--tracker-units");
        for seed in 0..40 {
            let yaw = seed as f64 * 0.37;
            let far = [0.0, 30.0, 300.0, 3000.0][seed as usize % 4];
            let shift = Vec3::new(far * yaw.cos(), far * yaw.sin(), -2.0);
            let pts = cloud(20 + seed as usize, seed, yaw, shift);
            // Read in its own unit: the rows are the metres it was read as, whichever unit
            // declared them.
            check_tcp_spread(&m, &pts, &metres).unwrap();
            check_tcp_spread(&m, &pts, &mm).unwrap();
            // Millimetres read as metres: 1000 times the cloud, refused; the point named is
            // the one farthest from the mean, found here by brute force.
            let slipped: Vec<_> = pts.iter().map(|(p, o)| (p * 1e3, o.clone())).collect();
            let e = check_tcp_spread(&m, &slipped, &metres)
                .unwrap_err()
                .to_string();
            let mean = slipped.iter().map(|(p, _)| *p).sum::<Vec3>() / slipped.len() as f64;
            let far_k = (0..slipped.len())
                .max_by(|&a, &b| {
                    (slipped[a].0 - mean)
                        .norm()
                        .total_cmp(&(slipped[b].0 - mean).norm())
                })
                .unwrap();
            let line = slipped[far_k].1.as_ref().unwrap().line;
            assert!(e.starts_with(&format!("T.csv:{line}: column `")), "{e}");
            assert!(e.ends_with("pass --tracker-units mm"), "{e}");
            // Metres declared millimetres: the raw numbers spread like metres.
            let shrunk: Vec<_> = pts.iter().map(|(p, o)| (p / 1e3, o.clone())).collect();
            let e = check_tcp_spread(&m, &shrunk, &mm).unwrap_err().to_string();
            assert!(
                e.ends_with("the file looks like metres; pass --tracker-units m"),
                "{e}"
            );
        }
        // One point, or one place shot twice, says nothing of the unit.
        let one = cloud(1, 3, 0.0, Vec3::new(1e4, 0.0, 0.0));
        check_tcp_spread(&m, &one, &metres).unwrap();
        let twice = vec![one[0].clone(), one[0].clone()];
        check_tcp_spread(&m, &twice, &mm).unwrap();
    }

    #[test]
    fn a_pose_in_millimetres_names_file_line_and_column() {
        let m = Machine::links_nominal();
        let rows = parse_pose_rows("p.csv", b"x,y,z\n1.4,0.2,1.1\n1400,200,1100\n").unwrap();
        let e = check_pose_units(&m, &rows, &Declared::metres())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("p.csv:3: column `x`: \"1400\" is part of TCP position"),
            "{e}"
        );
        assert!(
            e.ends_with("it looks like millimetres, but is read as metres: pass --units mm"),
            "{e}"
        );
        let ok = parse_pose_rows("p.csv", b"x,y,z\n1.4,0.2,1.1\n").unwrap();
        assert!(check_pose_units(&m, &ok, &Declared::metres()).is_ok());
    }

    #[test]
    fn a_reading_in_millimetres_names_its_column() {
        let m = Machine::links_nominal();
        let ms = parse_measurements(
            "m.csv",
            b"x,y,z,q1,q2,q3\n1.4,0.2,1.1,1,1.2,1.1\n1.4,0.2,1.1,1,1200,1.1\n",
        )
        .unwrap();
        let e = check_measurement_units(&m, &ms, &Declared::metres())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.csv:3: column `q2`: \"1200\" is part of encoder reading q2 = 1200 m"),
            "{e}"
        );
        assert!(check_measurement_units(&m, &ms[..1], &Declared::metres()).is_ok());
    }

    const MM: Declared = Declared::new(LengthUnit::Millimetre, "--tracker-units");

    #[test]
    fn a_file_declared_millimetres_in_metres_names_its_largest_value() {
        let m = Machine::links_nominal();
        let text = b"x,y,z\n1.4,0.2,1.1\n\n1.9,-0.1,1.3\n";
        let rows = parse_pose_rows_in("t.csv", text, LengthUnit::Millimetre).unwrap();
        let e = check_pose_units(&m, &rows, &MM).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "t.csv:4: column `x`: \"1.9\" is the largest value of a file declared in \
                 millimetres, but read as metres every position of its 2 rows lies within 10 \
                 times the machine's size"
            ),
            "{e}"
        );
        assert!(
            e.ends_with("the file looks like metres; pass --tracker-units m"),
            "{e}"
        );
        // The same numbers in millimetres pass; one row of them in a metres file is refused.
        let good = parse_pose_rows_in(
            "t.csv",
            b"x,y,z\n1400,200,1100\n1900,-100,1300\n",
            LengthUnit::Millimetre,
        )
        .unwrap();
        assert!(check_pose_units(&m, &good, &MM).is_ok());
        assert_eq!(good.poses[1].tcp, Vec3::new(1.9, -0.1, 1.3));
    }

    #[test]
    fn millimetres_and_metres_are_told_apart_at_the_rule_s_edge() {
        // The rule: a file declared mm is metres when every row read as metres lies within 10
        // sizes of the centre. The nominal machine's centre c and size s by their own
        // functions; a row at c + (d, 0, 0) (numbers as written) passes the rule read as
        // metres exactly when d <= 10 s, so a file of it declared mm is refused for d just
        // inside and accepted for d just outside.
        let m = Machine::links_nominal();
        let (c, s) = (m.centre(), m.size_m());
        for (d, refused) in [(10.0 * s * 0.999, true), (10.0 * s * 1.001, false)] {
            let written = c + Vec3::new(d, 0.0, 0.0);
            let rows = vec![(written.map(|v| v / 1e3), None)];
            let r = check_tcp_units(&m, &rows, &MM);
            assert_eq!(r.is_err(), refused, "{d} {r:?}");
        }
        // Readings: a log of metres declared mm, and the same numbers times 1000.
        let log = vec![(Vec3::new(1.0, 1.2, 1.1).map(|v| v / 1e3), None)];
        let e = check_reading_units(&m, &log, &MM).unwrap_err().to_string();
        assert!(
            e.starts_with("(measurements):1: column `q2`: \"1.2\" is the largest value"),
            "{e}"
        );
        let log = vec![(Vec3::new(1.0, 1.2, 1.1), None)];
        assert!(check_reading_units(&m, &log, &MM).is_ok());
        // A value implausible even in millimetres says so.
        let far = vec![(Vec3::new(1.0, 1.2e6, 1.1), None)];
        let e = check_reading_units(&m, &far, &MM).unwrap_err().to_string();
        assert!(e.contains("even read as millimetres"), "{e}");
        assert!(e.contains("\"1200000000\""), "{e}");
    }

    #[test]
    fn typed_numbers_follow_the_rule_of_files() {
        let m = Machine::links_nominal();
        let mm = Declared::new(LengthUnit::Millimetre, "--units");
        let t = typed_tcp(&m, &Vec3::new(1400.0, 200.0, 1100.0), &mm).unwrap();
        assert_eq!(t, Vec3::new(1.4, 0.2, 1.1));
        let e = typed_tcp(&m, &Vec3::new(1.4, 0.2, 1.1), &mm).unwrap_err().0;
        assert!(
            e.starts_with("TCP position 1.4 0.2 1.1, read as millimetres,"),
            "{e}"
        );
        assert!(e.ends_with("they look like metres; pass --units m"), "{e}");
        let e = typed_tcp(&m, &Vec3::new(1400.0, 200.0, 1100.0), &Declared::metres())
            .unwrap_err()
            .0;
        assert!(
            e.starts_with("TCP position (1400.000, 200.000, 1100.000) is 17"),
            "{e}"
        );
        assert!(e.ends_with("but is read as metres: pass --units mm"), "{e}");
        let q = typed_readings(&m, &Vec3::new(1000.0, 1200.0, 1100.0), &mm).unwrap();
        assert_eq!(q, Vec3::new(1.0, 1.2, 1.1));
        assert!(typed_readings(&m, &Vec3::new(1.0, 1.2, 1.1), &mm).is_err());
    }

    #[test]
    fn readings_outside_a_range_are_flagged_with_their_line() {
        let mut g = LinkGeometry::nominal();
        g.tracks[2].range = Some([0.0, 1.0]);
        g.tracks[2].encoder_offset = 0.5;
        let m = Machine::Links(LinkModel::new(g).unwrap());
        // Readings 1.4 and 1.6 are cart positions 0.9 (inside) and 1.1 (outside) on track 3.
        let ms = parse_measurements(
            "m.csv",
            b"x,y,z,q1,q2,q3\n1.4,0.2,1.1,1,1.2,1.4\n\n1.4,0.2,1.1,1,1.2,1.6\n",
        )
        .unwrap();
        let flags = readings_out_of_range(&m, &ms);
        assert_eq!(flags.len(), 1, "{flags:?}");
        let f = &flags[0];
        assert_eq!((f.measurement, f.line, f.arm), (2, Some(4), 3));
        assert!((f.q_m - 1.1).abs() < 1e-12);
        assert_eq!(f.range_m, [0.0, 1.0]);
        assert!(
            f.message
                .starts_with("m.csv:4: measurement 2: encoder reading q3 = 1.6 m: arm 3"),
            "{}",
            f.message
        );
        assert!(readings_out_of_range(&Machine::links_nominal(), &ms).is_empty());
    }
}
