//! The thesis's printed path tables (Eq. 5.1-5.3 and the appendix `op.tracker`, `op.enc`,
//! `op.C`), reproduced by the thesis model in the thesis-degrees reading.

use tau_kin::thesis::{
    PRINTED_LINE_CONFIG as CONFIG, PRINTED_LINE_ENC as ENC, PRINTED_LINE_TRACKER as TRACKER,
    thesis_circle_points, thesis_line_points,
};
use tau_kin::{AngleReading, Config, KinError, ThesisModel, Vec3};

/// Rounds to 4 decimals as MATLAB's short format prints.
fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

#[test]
fn line_path_points_are_the_printed_op_tracker() {
    let pts = thesis_line_points(10);
    for (p, printed) in pts.iter().zip(TRACKER.iter()) {
        for k in 0..3 {
            assert_eq!(round4(p[k]), printed[k], "point {p:?}");
        }
    }
}

#[test]
fn line_path_q_and_configurations_are_the_printed_op_enc_and_op_c() {
    let m = ThesisModel::thesis(AngleReading::ThesisDegrees);
    for (row, p) in thesis_line_points(10).iter().enumerate() {
        let (config, q) = m.thesis_configuration(p).unwrap();
        assert_eq!(config.bits(), CONFIG[row], "row {}", row + 1);
        for k in 0..3 {
            assert_eq!(
                round4(q[k]),
                ENC[row][k],
                "row {} q{}: {}",
                row + 1,
                k + 1,
                q[k]
            );
        }
    }
}

#[test]
fn radian_reading_does_not_reproduce_the_printed_table() {
    // docs/thesis-findings.md, item 1: the printed numbers come from the degree value fed to
    // cos/sin.
    let m = ThesisModel::thesis(AngleReading::Radians);
    let (config, q) = m.thesis_configuration(&Vec3::from(TRACKER[0])).unwrap();
    assert_eq!(config, Config::THESIS_DEFAULT);
    // Independent values: a separate implementation of the module's equations (Python,
    // cos(beta) = c, sin(beta) = sqrt(1 - c^2)) gives q = (0.8550, 1.0519, 1.8142) at the
    // first point, against the printed (1.2316, 1.2611, 1.5972).
    assert_eq!(
        [round4(q[0]), round4(q[1]), round4(q[2])],
        [0.8550, 1.0519, 1.8142]
    );
}

#[test]
fn circle_point_four_is_out_of_reach_for_arm_2_in_both_readings() {
    let pts = thesis_circle_points();
    for angles in [AngleReading::Radians, AngleReading::ThesisDegrees] {
        let m = ThesisModel::thesis(angles);
        for p in &pts[..3] {
            assert!(m.ik(p, Config::THESIS_DEFAULT).is_ok(), "{p:?}");
        }
        let e = m.ik(&pts[3], Config::THESIS_DEFAULT).unwrap_err();
        match e {
            KinError::Unreachable {
                arm,
                needed_m,
                length_m,
                ..
            } => {
                assert_eq!(arm, 2);
                assert_eq!(length_m, 1.09);
                assert!(needed_m > 1.09, "{needed_m}");
            }
            other => panic!("expected arm 2 unreachable, got {other}"),
        }
        let msg = m
            .ik(&pts[3], Config::THESIS_DEFAULT)
            .unwrap_err()
            .to_string();
        assert!(
            msg.starts_with("arm 2 cannot reach (1.200, 0.000, 0.300): needs 1."),
            "{msg}"
        );
        assert!(msg.ends_with("link is 1.0900 m"), "{msg}");
    }
}

#[test]
fn arm_2_needs_the_distance_from_its_pin_to_the_track_line() {
    // Independent derivation for (1.2, 0, 0.3), thesis-degrees reading:
    // c = (0.3 - 0.188)/(sqrt(1.25^2 - L4^2 - 0.125^2) + 0.0325), beta = acos(c) in degrees
    // used as radians, Bp = tcp + RotY(beta) (0, 0, 0.23): Bp.y = 0, Bp.z = 0.3 + 0.23 cos(beta).
    let l4sq = 0.75 * 0.065f64.powi(2);
    let c = (0.3 - 0.188) / ((1.25f64.powi(2) - l4sq - 0.125f64.powi(2)).sqrt() + 0.0325);
    let beta = c.acos().to_degrees();
    let bpz = 0.3 + 0.23 * beta.cos();
    let needed = (0.125f64.powi(2) + (1.612 - bpz).powi(2)).sqrt();
    let m = ThesisModel::thesis(AngleReading::ThesisDegrees);
    match m.ik(&Vec3::new(1.2, 0.0, 0.3), Config::THESIS_DEFAULT) {
        Err(KinError::Unreachable { needed_m, .. }) => assert!((needed_m - needed).abs() < 1e-12),
        other => panic!("{other:?}"),
    }
}
