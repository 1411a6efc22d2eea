//! The integration tests of tau-compensate, one binary with a module per area.

mod common;
mod csv_program;
mod files;
mod gcode;
mod gcode_props;
mod table;
mod table_files;
