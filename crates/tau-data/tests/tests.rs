//! Integration tests of tau-data.
//! One test binary for the crate (a module per area): each extra file in `tests/` would be
//! a binary of its own to link.

mod table;
