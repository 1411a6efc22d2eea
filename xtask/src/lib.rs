//! The thesis reproduction as a library, for `cargo xtask reproduce-tables`, its tests and its
//! benchmark: the thesis's calibration paths, the listing's fitness and its least-squares form,
//! and the settings of Simulations 1-9 ([`thesis`]).

pub mod thesis;
