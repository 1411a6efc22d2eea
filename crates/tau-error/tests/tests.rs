//! Integration tests of tau-error: residual Jacobians, recovery of seeded errors, the solvers and the statistics of identification, the workspace sampling.
//! One test binary for the crate (a module per area): each extra file in `tests/` would be
//! a binary of its own to link.

mod common;
mod jacobians;
mod recovery;
mod solvers;
mod statistics;
mod workspace;
