#![doc = include_str!("../README.md")]

pub mod assess;
pub mod atomic;
pub mod checksum;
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

pub use atomic::{WriteError, write_atomic};
pub use table::{
    Column, DataError, Row, STDIN_NAME, Table, input_name, is_stdin, read_input, read_input_text,
};

pub use geometry_file::{
    GeometryFile, GeometryFileError, geometry_json, geometry_text, parse_geometry,
};
pub use identify::{
    Calibration, FixedParameter, IdentifyError, IdentifyOptions, ParameterEstimate, SolverKind,
    SolverStats, identify,
};
pub use measurement::{
    Measurement, Origin, PoseRows, PoseSpec, parse_measurements, parse_pose_rows, parse_poses,
    read_measurements, read_pose_rows, read_poses, write_measurements, write_poses,
};
pub use model::{ErrorModel, ErrorModelKind, ModelError, ResidualKind, residual};
pub use pipeline::{
    BoundsError, CalibrationRun, Perturbation, PipelineError, ResultFile, calibrate,
    default_error_model, perturbed_machine, read_bounds,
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
