#![doc = include_str!("../README.md")]

mod csv_program;
mod error;
mod gcode;
mod number;
mod program;

pub use csv_program::{CsvOptions, rewrite_csv};
pub use error::{ProgramError, Refusal};
pub use gcode::{GcodeOptions, rewrite_gcode};
pub use program::{Compensate, LengthUnit, OnUnreachable, Output, Skipped, Summary, Target};
