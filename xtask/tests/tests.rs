//! Integration tests of the thesis reproduction: its fitness, its paths and its Complex runs.
//! One test binary for the crate (a module per area): each extra file in `tests/` would be
//! a binary of its own to link.

mod thesis_complex;
mod thesis_fitness;
mod thesis_paths;
