#![doc = include_str!("../README.md")]

pub mod accuracy;
pub mod assess;
pub mod atomic;
pub mod checksum;
pub mod fault;
pub mod frame;
pub mod geometry_file;
pub mod identify;
pub mod measurement;
pub mod model;
pub mod pipeline;
pub mod plan;
pub mod predict;
pub mod screen;
pub mod session;
pub mod simulate;
pub mod table;
pub mod thesis;
pub mod units;
pub mod validate;

pub use accuracy::{AccuracyError, random_workspace_poses, true_tcp_error};
pub use atomic::{WriteError, write_atomic};
pub use table::{
    Column, DataError, Row, STDIN_NAME, Table, UnknownColumns, input_name, is_stdin, read_input,
    read_input_text,
};
pub use units::{Declared, LengthUnit};

pub use frame::{
    Frame, FrameError, FrameFile, FrameFit, IdentityTest, fit_frame, read_frame, register,
    register_measurements,
};
pub use geometry_file::{
    GeometryFile, GeometryFileError, geometry_json, geometry_text, parse_geometry,
};
pub use identify::{
    Calibration, FixedParameter, GrossMeasurement, IdentifyError, IdentifyOptions, NoiseEstimate,
    NoiseSource, OutlierAction, ParameterEstimate, SolverKind, SolverStats, identify,
};
pub use measurement::{
    Measurement, Origin, PoseRows, PoseSpec, parse_measurements, parse_measurements_in,
    parse_pose_rows, parse_pose_rows_in, parse_poses, read_measurements, read_measurements_in,
    read_pose_rows, read_pose_rows_in, read_poses, write_measurements, write_poses,
};
pub use model::{ErrorModel, ErrorModelKind, ModelError, ResidualKind, residual};
pub use pipeline::{
    BoundsError, CalibrateSettings, CalibrationRun, FrameMode, INLINE_POSES, PER_POSE_HEADER,
    Perturbation, PipelineError, ResultFile, SettingsError, Source, Sources, calibrate,
    calibrate_in, default_error_model, per_pose_path, perturbed_machine, read_bounds, start_frame,
};
pub use plan::{
    Observability, PlanError, Region, Selection, TargetPlan, observability, plan, plan_to_target,
    select_poses,
};
pub use predict::{
    ParameterCovariance, PredictError, ValidationPrediction, WorkspacePrediction,
    predict_validation, predict_workspace,
};
pub use screen::{
    RangeFlag, TypedUnitError, check_measurement_units, check_pose_units, check_reading_units,
    check_tcp_units, implausible_message, readings_out_of_range, typed_readings, typed_tcp,
};
pub use session::{
    EncoderRow, SessionError, SessionFile, TrackerPoint, merge, merge_files, read_controller_log,
    read_tracker_export, write_controller_log, write_tracker_export,
};
pub use simulate::{
    EncoderNoise, Noise, SimulateError, TRACKER_MPE_FORM, TrackerMpe, TrackerNoise, simulate,
};
pub use validate::{
    ErrorFigures, Outlier, ValidateError, ValidationReport, outlier_threshold_um, validate,
};
