//! `tau report`.

use crate::output::report::write_report;
use crate::values::ReportJob;
use std::process::ExitCode;

/// `tau report`.
pub fn run(job: &ReportJob) -> anyhow::Result<ExitCode> {
    let page = write_report(&job.out, &job.result, job.force)?;
    println!("{}", page.display());
    Ok(ExitCode::SUCCESS)
}
