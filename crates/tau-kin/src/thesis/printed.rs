//! The thesis's printed path tables (Eq. 5.1-5.5 and the appendix `op.tracker`, `op.enc`,
//! `op.C`), as printed, for comparison with what the model computes.
//!
//! They live in tau-kin, not with the simulations in `tau_error::thesis`, because tau-kin's
//! own tests compare the model with them and tau-kin cannot depend on tau-error.

/// Number of points of the printed line path (appendix `op.tracker`; `setupp` says 30).
pub const LINE_POINTS_PRINTED: usize = 10;
/// Number of line points used for calibration (Eq. 5.1).
pub const LINE_POINTS_CALIBRATION: usize = 8;

/// Appendix `op.tracker` (10 rows; Eq. 5.1 prints the first 8), as printed, metres.
pub const PRINTED_LINE_TRACKER: [[f64; 3]; 10] = [
    [2.1000, 0.0, 1.4500],
    [1.9600, 0.0600, 1.3850],
    [1.8200, 0.1200, 1.3200],
    [1.6800, 0.1800, 1.2550],
    [1.5400, 0.2400, 1.1900],
    [1.4000, 0.3000, 1.1250],
    [1.2600, 0.3600, 1.0600],
    [1.1200, 0.4200, 0.9950],
    [0.9800, 0.4800, 0.9300],
    [0.8400, 0.5400, 0.8650],
];

/// Appendix `op.enc` (10 rows; Eq. 5.2 prints the first 8), as printed, metres.
pub const PRINTED_LINE_ENC: [[f64; 3]; 10] = [
    [1.2316, 1.2611, 1.5972],
    [1.0388, 1.1325, 1.2883],
    [1.0231, 0.9338, 1.2141],
    [0.7710, 0.8978, 0.8240],
    [0.2959, 0.6004, 0.7293],
    [0.4357, 0.2118, 0.8090],
    [0.3537, 0.6327, 0.2256],
    [0.0305, 0.0271, 0.3545],
    [0.1878, 0.5606, 1.7909],
    [1.6422, 1.5605, 0.0081],
];

/// Appendix `op.C` (10 rows; Eq. 5.3 prints the first 8), as printed.
pub const PRINTED_LINE_CONFIG: [[u8; 3]; 10] = [
    [1, 1, 1],
    [1, 1, 1],
    [1, 1, 1],
    [1, 1, 1],
    [1, 1, 1],
    [1, 1, 1],
    [1, 1, 1],
    [1, 1, 1],
    [1, 1, 0],
    [0, 0, 1],
];

/// Eq. 5.4, as printed, metres.
pub const PRINTED_CIRCLE_TRACKER: [[f64; 3]; 4] = [
    [0.7, 0.0, 0.8],
    [1.2, 0.0, 1.3],
    [1.7, 0.0, 0.8],
    [1.2, 0.0, 0.3],
];

/// Eq. 5.5, as printed.
pub const PRINTED_CIRCLE_CONFIG: [[u8; 3]; 4] = [[1, 1, 1]; 4];
