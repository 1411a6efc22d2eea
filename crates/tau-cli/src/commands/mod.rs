//! The commands: each takes the values [`crate::values`] made of its flags, calls the
//! libraries and prints. They share only [`crate::output`].

pub mod calibrate;
pub mod compensate;
pub mod demo;
pub mod kinematics;
pub mod measurements;
pub mod planning;
pub mod report;
pub mod simulate;
pub mod validate;
