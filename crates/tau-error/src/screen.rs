//! Screening input rows against the machine before they are used: positions that cannot be
//! metres (a unit error, refused) and encoder readings outside the track ranges (flagged).
//!
//! - **Units**: a TCP position farther than [`PLAUSIBLE_SIZES`](tau_kin::PLAUSIBLE_SIZES) times the machine's size from
//!   its centre, or an encoder reading that puts its cart that far, is refused as a unit error
//!   ([`Machine::check_plausible_tcp`], [`Machine::check_plausible_readings`]); the error names
//!   the file, line, column and value.
//! - **Ranges**: a measurement whose true cart position (reading minus encoder offset) lies
//!   outside its track's `range` ([`Machine::check_range`]) was not taken by the machine the
//!   geometry describes; it is listed as a [`RangeFlag`], not refused.

use crate::measurement::{Measurement, Origin, PoseRows};
use crate::table::DataError;
use serde::{Deserialize, Serialize};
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

/// The reason of a unit error, after the value: "is part of TCP position ..., N m from ...".
fn unit_reason(e: &KinError) -> String {
    match e {
        KinError::Implausible {
            what,
            value,
            distance_m,
            size_m,
            factor,
        } => format!(
            "is part of {what} {value}, {distance_m:.1} m from the machine, more than {factor} \
             times its size ({size_m:.3} m): it looks like millimetres; tau reads metres"
        ),
        other => other.to_string(),
    }
}

/// The TCP check of one row: the column farthest from the machine's centre names it.
fn tcp_row(
    machine: &Machine,
    t: &Vec3,
    origin: Option<&Origin>,
    index: usize,
) -> Result<(), DataError> {
    if let Err(e) = machine.check_plausible_tcp(t) {
        let c = machine.centre();
        let k = (0..3)
            .max_by(|&a, &b| (t[a] - c[a]).abs().total_cmp(&(t[b] - c[b]).abs()))
            .unwrap_or(0);
        return Err(field_error(
            origin,
            index,
            ["x", "y", "z"][k],
            t[k],
            unit_reason(&e),
        ));
    }
    Ok(())
}

/// Refuses a poses file with a position that cannot be metres (see the module docs).
pub fn check_pose_units(machine: &Machine, rows: &PoseRows) -> Result<(), DataError> {
    for (i, p) in rows.poses.iter().enumerate() {
        tcp_row(machine, &p.tcp, Some(&rows.origin(i)), i)?;
    }
    Ok(())
}

/// Refuses measurements with a TCP position or an encoder reading that cannot be metres (see
/// the module docs); the error names file, line, column and value.
pub fn check_measurement_units(
    machine: &Machine,
    measurements: &[Measurement],
) -> Result<(), DataError> {
    for (i, m) in measurements.iter().enumerate() {
        tcp_row(machine, &m.tcp, m.origin.as_ref(), i)?;
        for a in 0..3 {
            let mut one = machine.encoder_readings(&machine.default_fk_start());
            one[a] = m.q[a];
            if let Err(e) = machine.check_plausible_readings(&one) {
                let column = ["q1", "q2", "q3"][a];
                return Err(field_error(
                    m.origin.as_ref(),
                    i,
                    column,
                    m.q[a],
                    unit_reason(&e),
                ));
            }
        }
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
    use crate::measurement::{parse_measurements, parse_pose_rows};
    use tau_kin::links::{LinkGeometry, LinkModel};

    #[test]
    fn a_pose_in_millimetres_names_file_line_and_column() {
        let m = Machine::links_nominal();
        let rows = parse_pose_rows("p.csv", b"x,y,z\n1.4,0.2,1.1\n1400,200,1100\n").unwrap();
        let e = check_pose_units(&m, &rows).unwrap_err().to_string();
        assert!(
            e.starts_with("p.csv:3: column `x`: \"1400\" is part of TCP position"),
            "{e}"
        );
        assert!(
            e.ends_with("it looks like millimetres; tau reads metres"),
            "{e}"
        );
        let ok = parse_pose_rows("p.csv", b"x,y,z\n1.4,0.2,1.1\n").unwrap();
        assert!(check_pose_units(&m, &ok).is_ok());
    }

    #[test]
    fn a_reading_in_millimetres_names_its_column() {
        let m = Machine::links_nominal();
        let ms = parse_measurements(
            "m.csv",
            b"x,y,z,q1,q2,q3\n1.4,0.2,1.1,1,1.2,1.1\n1.4,0.2,1.1,1,1200,1.1\n",
        )
        .unwrap();
        let e = check_measurement_units(&m, &ms).unwrap_err().to_string();
        assert!(
            e.starts_with("m.csv:3: column `q2`: \"1200\" is part of encoder reading q2 = 1200 m"),
            "{e}"
        );
        assert!(check_measurement_units(&m, &ms[..1]).is_ok());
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
