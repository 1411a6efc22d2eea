#![doc = include_str!("../README.md")]

mod commands;
mod flags;
mod output;
mod values;

use clap::Parser;
use commands::{
    calibrate, compensate, demo, kinematics, measurements, planning, report, simulate, validate,
};
use flags::{Cli, Command, MeasurementsCommand};
use std::process::ExitCode;
use values::{
    CalibrateJob, CompensateJob, DemoJob, FkJob, IkJob, MergeJob, ObservabilityJob, PathJob,
    PlanJob, ReportJob, SimulateJob, ValidateJob,
};

fn main() -> ExitCode {
    let args = Cli::parse();
    match run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(output::exit_code(&e))
        }
    }
}

/// Runs the parsed command: the one check of the files it reads and writes (no output replaces
/// an input), then its flags become values and the command runs on them. The exit code is for
/// success or a partly failed batch.
fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    values::files(&cli.command).check()?;
    match cli.command {
        Command::Ik(a) => kinematics::ik(&IkJob::new(&a)?),
        Command::Fk(a) => kinematics::fk(&FkJob::new(&a)?),
        Command::Simulate(a) => simulate::run(&SimulateJob::new(&a)?),
        Command::Calibrate(a) => calibrate::run(CalibrateJob::new(&a)?),
        Command::Validate(a) => validate::run(&ValidateJob::new(&a)?),
        Command::Report(a) => report::run(&ReportJob::new(&a)?),
        Command::Demo(a) => demo::run(&DemoJob::new(&a)),
        Command::Path(a) => planning::path_cmd(&PathJob::new(&a)?),
        Command::Plan(a) => planning::plan_cmd(&PlanJob::new(&a)?),
        Command::Observability(a) => planning::observability_cmd(&ObservabilityJob::new(&a)?),
        Command::Measurements(m) => match m.command {
            MeasurementsCommand::Merge(a) => measurements::merge(&MergeJob::new(&a)?),
        },
        Command::Compensate(a) => compensate::run(CompensateJob::new(&a)?),
    }
}
