#![doc = include_str!("../README.md")]

pub mod atomic;
pub mod frame;
pub mod identify;
pub mod measurement;
pub mod model;
pub mod pipeline;
pub mod plan;
pub mod simulate;
pub mod table;
pub mod thesis;
pub mod validate;

pub use atomic::{WriteError, write_atomic};
pub use table::{
    Column, DataError, Row, STDIN_NAME, Table, input_name, is_stdin, read_input, read_input_text,
};

pub use frame::{
    Frame, FrameError, FrameFile, FrameFit, fit_frame, read_frame, register, register_measurements,
};
pub use identify::{
    Calibration, FixedParameter, IdentifyError, IdentifyOptions, ParameterEstimate, SolverKind,
    SolverStats, identify,
};
pub use measurement::{
    Measurement, PoseSpec, parse_measurements, parse_poses, read_measurements, read_poses,
    write_measurements, write_poses,
};
pub use model::{ErrorModel, ErrorModelKind, ModelError, ResidualKind, residual};
pub use pipeline::{
    BoundsError, CalibrationRun, Perturbation, PipelineError, ResultFile, calibrate,
    default_error_model, perturbed_machine, read_bounds, start_frame,
};
pub use plan::{Observability, PlanError, Region, Selection, observability, plan, select_poses};
pub use simulate::{EncoderNoise, Noise, SimulateError, TrackerNoise, simulate};
pub use validate::{ValidateError, ValidationReport, validate};
