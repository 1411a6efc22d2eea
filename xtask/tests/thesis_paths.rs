//! The path tables of chapter 5 (Eq. 5.1-5.5 and the appendix `op.tracker`, `op.enc`, `op.C`)
//! computed by `xtask::thesis` in both angle readings; only the thesis-degrees reading is
//! compared with the print (docs/thesis-findings.md, item 1).

use tau_kin::thesis::{
    LINE_POINTS_CALIBRATION, LINE_POINTS_PRINTED, PRINTED_CIRCLE_CONFIG, PRINTED_CIRCLE_TRACKER,
    PRINTED_LINE_CONFIG, PRINTED_LINE_ENC, PRINTED_LINE_TRACKER, SENTINEL_M, optimalpath_row,
};
use tau_kin::{AngleReading, Config, ThesisModel, Vec3};
use xtask::thesis::{PathKind, circle_table, line_table};

/// Rounds to 4 decimals as MATLAB's short format prints.
fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

#[test]
fn line_table_in_the_thesis_reading_is_the_printed_one() {
    let rows = line_table(AngleReading::ThesisDegrees, LINE_POINTS_PRINTED);
    assert_eq!(rows.len(), 10);
    for (i, row) in rows.iter().enumerate() {
        for k in 0..3 {
            assert_eq!(
                round4(row.tcp[k]),
                PRINTED_LINE_TRACKER[i][k],
                "tracker row {i}"
            );
            assert_eq!(
                round4(row.q[k]),
                PRINTED_LINE_ENC[i][k],
                "enc row {i} q{}",
                k + 1
            );
        }
        assert_eq!(row.config, PRINTED_LINE_CONFIG[i], "config row {i}");
        assert_eq!(row.not_real, [false; 3]);
    }
    // Eq. 5.1-5.3 are the first 8 rows, all 1,1,1; the last two change configuration.
    assert!(rows[..8].iter().all(|r| r.config == [1, 1, 1]));
    assert_eq!(rows[8].config, [1, 1, 0]);
    assert_eq!(rows[9].config, [0, 0, 1]);
}

#[test]
fn the_calibration_line_is_the_first_eight_points() {
    let poses = PathKind::Line.poses();
    assert_eq!(poses.len(), LINE_POINTS_CALIBRATION);
    for (p, printed) in poses.iter().zip(&PRINTED_LINE_TRACKER) {
        for k in 0..3 {
            assert_eq!(round4(p.tcp[k]), printed[k]);
        }
        assert_eq!(p.config, Config::THESIS_DEFAULT);
    }
}

#[test]
fn the_radian_reading_gives_other_cart_positions() {
    // Computed in both readings; the radian one is not the print. Its first row is the
    // independent value of tau-kin's test (0.8550, 1.0519, 1.8142), and no row matches.
    let rows = line_table(AngleReading::Radians, LINE_POINTS_PRINTED);
    assert_eq!(
        [
            round4(rows[0].q[0]),
            round4(rows[0].q[1]),
            round4(rows[0].q[2])
        ],
        [0.8550, 1.0519, 1.8142]
    );
    for (i, row) in rows.iter().enumerate() {
        for k in 0..3 {
            assert_eq!(round4(row.tcp[k]), PRINTED_LINE_TRACKER[i][k]);
        }
        let worst = (0..3)
            .map(|k| (row.q[k] - PRINTED_LINE_ENC[i][k]).abs())
            .fold(0.0, f64::max);
        assert!(worst > 0.01, "row {i} agrees with the print to {worst}");
    }
}

#[test]
fn circle_table_is_the_printed_one_with_arm_2_out_of_reach_at_the_fourth_point() {
    for angles in [AngleReading::ThesisDegrees, AngleReading::Radians] {
        let rows = circle_table(angles);
        assert_eq!(rows.len(), 4);
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(row.tcp, PRINTED_CIRCLE_TRACKER[i]);
            assert_eq!(row.config, PRINTED_CIRCLE_CONFIG[i], "{angles} row {i}");
        }
        for row in &rows[..3] {
            assert_eq!(row.not_real, [false; 3]);
        }
        assert_eq!(rows[3].not_real, [false, true, false]);
        assert_eq!(rows[3].q[1], SENTINEL_M);
    }
}

#[test]
fn the_optimalpath_rule_would_not_give_the_printed_circle_configurations() {
    // Eq. 5.5 prints 1,1,1 for all four points, but in the thesis reading q is negative in
    // 1,1,1 at points 1 and 4, where the appendix rule flips bits: the printed circle
    // configurations did not come from the rule. Calibration uses 1,1,1 as printed.
    let model = ThesisModel::thesis(AngleReading::ThesisDegrees);
    let rule: Vec<[u8; 3]> = PRINTED_CIRCLE_TRACKER
        .iter()
        .map(|p| optimalpath_row(&model, &Vec3::from(*p)).config)
        .collect();
    assert_eq!(rule, vec![[0, 0, 0], [1, 1, 1], [1, 1, 1], [1, 1, 0]]);
    let rows = circle_table(AngleReading::ThesisDegrees);
    assert!(rows[0].q.iter().all(|&q| q < 0.0), "{:?}", rows[0].q);
    assert!(rows[3].q[2] < 0.0, "{:?}", rows[3].q);
}
