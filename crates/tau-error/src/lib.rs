#![doc = include_str!("../README.md")]

pub mod accuracy;
pub mod atomic;
pub mod frame;
pub mod geometry_file;
pub mod identify;
pub mod measurement;
pub mod model;
pub mod pipeline;
pub mod plan;
pub mod predict;
pub mod screen;
pub mod simulate;
pub mod table;
pub mod thesis;
pub mod validate;

pub use accuracy::{AccuracyError, true_tcp_error, workspace_grid};
pub use atomic::{WriteError, write_atomic};
pub use table::{
    Column, DataError, Row, STDIN_NAME, Table, input_name, is_stdin, read_input, read_input_text,
};

pub use frame::{
    Frame, FrameError, FrameFile, FrameFit, fit_frame, read_frame, register, register_measurements,
};
pub use geometry_file::{
    GeometryFile, GeometryFileError, geometry_json, geometry_text, parse_geometry,
};
pub use identify::{
    Calibration, FixedParameter, GrossMeasurement, IdentifyError, IdentifyOptions, NoiseEstimate,
    NoiseSource, OutlierAction, ParameterEstimate, SolverKind, SolverStats, identify,
};
pub use measurement::{
    Measurement, Origin, PoseRows, PoseSpec, parse_measurements, parse_pose_rows, parse_poses,
    read_measurements, read_pose_rows, read_poses, write_measurements, write_poses,
};
pub use model::{ErrorModel, ErrorModelKind, ModelError, ResidualKind, residual};
pub use pipeline::{
    BoundsError, CalibrationRun, Perturbation, PipelineError, ResultFile, calibrate,
    default_error_model, perturbed_machine, read_bounds, start_frame,
};
pub use plan::{
    Observability, PlanError, Region, Selection, TargetPlan, observability, plan, plan_to_target,
    select_poses,
};
pub use predict::{
    ParameterCovariance, PredictError, ValidationPrediction, WorkspacePrediction,
    predict_validation, predict_workspace,
};
pub use screen::{RangeFlag, check_measurement_units, check_pose_units, readings_out_of_range};
pub use simulate::{EncoderNoise, Noise, SimulateError, TrackerNoise, simulate};
pub use validate::{
    ErrorFigures, Outlier, ValidateError, ValidationReport, outlier_threshold_um, validate,
};
