#![doc = include_str!("../README.md")]

pub mod accuracy;
pub mod atomic;
pub mod identify;
pub mod measurement;
pub mod model;
pub mod pipeline;
pub mod plan;
pub mod simulate;
pub mod table;
pub mod thesis;
pub mod validate;

pub use accuracy::{AccuracyError, true_tcp_error, workspace_grid};
pub use atomic::{WriteError, write_atomic};
pub use table::{
    Column, DataError, Row, STDIN_NAME, Table, input_name, is_stdin, read_input, read_input_text,
};

pub use identify::{
    Calibration, FixedParameter, IdentifyError, IdentifyOptions, NoiseEstimate, NoiseSource,
    Outlier, OutlierAction, ParameterEstimate, SolverKind, SolverStats, identify,
};
pub use measurement::{
    Measurement, PoseSpec, parse_measurements, parse_poses, read_measurements, read_poses,
    write_measurements, write_poses,
};
pub use model::{ErrorModel, ErrorModelKind, ModelError, ResidualKind, residual};
pub use pipeline::{
    BoundsError, CalibrationRun, Perturbation, PipelineError, ResultFile, calibrate,
    default_error_model, perturbed_machine, read_bounds,
};
pub use plan::{Observability, PlanError, Region, Selection, observability, plan, select_poses};
pub use simulate::{EncoderNoise, Noise, SimulateError, TrackerNoise, simulate};
pub use validate::{ValidateError, ValidationReport, validate};
