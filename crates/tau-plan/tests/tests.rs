//! Integration tests of tau-plan: simulation and validation, pose selection, prediction against Monte Carlo.
//! One test binary for the crate (a module per area): each extra file in `tests/` would be
//! a binary of its own to link.

/// The helpers of tau-error's tests (seeded poses in a box, the machine of a geometry).
#[path = "../../tau-error/tests/common.rs"]
mod common;
mod predict;
mod predict_monte_carlo;
mod selection;
mod simulate_validate;
mod validation;
