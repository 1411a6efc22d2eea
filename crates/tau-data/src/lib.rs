#![doc = include_str!("../README.md")]

mod atomic;
mod checksum;
mod dialect;
mod frame;
pub mod ids;
pub mod json_number;
mod measurement;
mod nests;
pub mod sa_ascii;
mod screen;
mod session;
mod table;
mod units;

pub use atomic::{WriteError, WriteOptions, check_output, write_atomic, write_atomic_with};
pub use checksum::sha256_hex;
pub use dialect::{ColumnMap, Dialect, FileUnit, UnitFlag};
pub use frame::{
    FRAME_CONVENTION, Frame, FrameError, FrameFile, IdentityTest, ORTHONORMAL_TOL, machine_points,
    read_frame, register, register_measurements,
};
pub use ids::IdRule;
pub use measurement::{
    ID_ALIASES, MEASUREMENT_COLUMNS, Measurement, Origin, POSE_COLUMNS, PoseRows, PoseSpec,
    Q1_ALIASES, Q2_ALIASES, Q3_ALIASES, Read, parse_measurements, parse_measurements_as,
    parse_measurements_in, parse_pose_rows, parse_pose_rows_in, parse_poses, read_measurements,
    read_measurements_as, read_measurements_in, read_pose_rows, read_pose_rows_in, read_poses,
    write_measurements, write_poses,
};
pub use nests::{
    DEFAULT_NEST_SIGMA_UM, GROSS_SIGMAS, NestFrame, NestResidual, REFERENCE_COLUMNS,
    ReferencePoint, parse_reference_points_in, read_reference_points_in, register_nests,
};
pub use screen::{
    RangeFlag, TypedUnitError, check_measurement_units, check_pose_units, check_reading_units,
    check_tcp_spread, check_tcp_units, implausible_message, readings_out_of_range, typed_readings,
    typed_tcp,
};
pub use session::{
    CONTROLLER_COLUMNS, EncoderRow, IdAt, MergeOptions, Merged, SessionError, SessionFile,
    TRACKER_COLUMNS, TrackerForm, TrackerFormat, TrackerPoint, merge, merge_by, merge_files,
    parse_controller_log, parse_controller_log_as, parse_tracker_export, parse_tracker_export_as,
    read_controller_log, read_tracker_export, write_controller_log, write_tracker_export,
};
pub use table::{
    Column, DataError, Row, STDIN_NAME, Table, UnknownColumns, input_name, is_stdin, read_input,
    read_input_text,
};
pub use units::{Declared, LengthUnit, UnknownUnit};

/// Seeded uniforms for the unit tests: the numbers of `tau_opt::Stream::chacha8`, which this
/// crate does not depend on.
#[cfg(test)]
mod test_random {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    pub struct Stream(ChaCha8Rng);

    impl Stream {
        pub fn chacha8(seed: u64) -> Stream {
            Stream(ChaCha8Rng::seed_from_u64(seed))
        }

        pub fn uniform(&mut self) -> f64 {
            self.0.random::<f64>()
        }

        pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.uniform()
        }
    }
}
