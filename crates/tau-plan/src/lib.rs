#![doc = include_str!("../README.md")]

mod covariance;
mod error;
mod geometry_file;
mod observability;
mod predict;
mod select;
mod target;
mod validate;

pub use covariance::{CovarianceBlock, CovarianceError, ParameterCovariance, machine_parameters};
pub use error::PlanError;
pub use geometry_file::{
    COVARIANCE_FIELD, GeometryFile, GeometryFileError, geometry_json, geometry_text, parse_geometry,
};
pub use observability::{Observability, indices, observability, observability_of};
pub use predict::{
    DEFAULT_GRID_COUNTS, Placement, PredictError, TcpPrediction, TcpSensitivity,
    ValidationPrediction, WorkspacePrediction, calibration_noise, pose_sensitivity,
    predict_calibrated_validation, predict_calibrated_validation_in, predict_validation,
    predict_validation_in, predict_workspace, tcp_sensitivity, workspace_grid,
};
pub use select::{Selection, plan, select_poses};
pub use target::{
    DEFAULT_ENCODER_SIGMA_UM, DEFAULT_TRACKER_SIGMA_UM, TargetPlan, plan_region_to_target,
    plan_to_target,
};
pub use validate::{
    ErrorFigures, Outlier, ValidateError, ValidationReport, outlier_threshold_um, validate,
};
