//! `tau report`: one result drawn as a report, or two compared.

use crate::output::report::{write_compare, write_report};
use crate::values::{ReportInput, ReportJob};
use std::process::ExitCode;

/// `tau report`.
pub fn run(job: &ReportJob) -> anyhow::Result<ExitCode> {
    match &job.input {
        ReportInput::One(result, document) => {
            let page = write_report(&job.out, result, document, job.tolerance_um, job.force)?;
            println!("{}", page.display());
        }
        ReportInput::Compare(pair) => {
            let [(a, na), (b, nb)] = pair.as_ref();
            let (page, significant) = write_compare(&job.out, a, b, [na, nb], job.force)?;
            if significant.is_empty() {
                println!("no parameter changed by more than 3 standard deviations");
            } else {
                println!(
                    "changed by more than 3 standard deviations: {}",
                    significant.join(", ")
                );
            }
            println!("{}", page.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
