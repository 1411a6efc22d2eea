//! Integration tests of tau-kin: the two models' kinematics, Jacobians, geometry files and the printed thesis tables.
//! One test binary for the crate (a module per area): each extra file in `tests/` would be
//! a binary of its own to link.

mod common;
mod links_geometry;
mod links_jacobians;
mod links_kinematics;
mod machine;
mod prop_readers;
mod thesis_kinematics;
mod thesis_tables;
