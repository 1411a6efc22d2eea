//! Integration tests of tau-pipeline: calibration with an estimated tracker frame, sessions with gross shots against an oracle.
//! One test binary for the crate (a module per area): each extra file in `tests/` would be
//! a binary of its own to link.

mod accuracy;
/// The helpers of tau-error's tests (seeded poses in a box, the machine of a geometry).
#[path = "../../tau-error/tests/common.rs"]
mod common;
mod frame_calibration;
mod prior_study;
mod robust_session;
mod session;
