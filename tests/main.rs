//! End-to-end tests of the `tau` binary on real files: one test binary, a module per area (each
//! extra binary would be linked on its own).

mod bad_input;
mod calibration;
mod cli;
mod compensate;
mod demo;
mod determinism;
mod dialects;
mod flags;
mod frame;
mod hostile;
mod large;
mod layers;
mod nests;
mod outliers;
mod planning;
mod predict;
mod prior;
mod ranges;
mod report;
mod safety;
mod session;
