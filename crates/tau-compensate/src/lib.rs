#![doc = include_str!("../README.md")]

mod csv_program;
mod error;
mod files;
mod gcode;
mod number;
mod program;
mod table;
mod table_io;

pub use csv_program::{CsvOptions, rewrite_csv};
pub use error::{ProgramError, Refusal};
pub use files::{rewrite_csv_file, rewrite_gcode_file};
pub use gcode::{GcodeOptions, rewrite_gcode};
pub use program::{Compensate, LengthUnit, OnUnreachable, Output, Skipped, Summary, Target};
pub use table::{
    Grid, InterpolationError, Probes, SpacingChoice, SpacingOptions, SpacingTrial, Table,
    TableError, choose_spacing,
};
pub use table_io::TABLE_FORMAT;
