//! What the test modules share: the identity map and the rewriters on strings.

use tau_compensate::{
    CsvOptions, GcodeOptions, ProgramError, Summary, Target, rewrite_csv, rewrite_gcode,
};

/// The identity map.
pub fn identity(t: &Target) -> Result<[f64; 3], String> {
    Ok(t.position)
}

/// `rewrite_gcode` on a string.
pub fn gcode<F>(
    program: &str,
    options: &GcodeOptions,
    f: F,
) -> Result<(String, Summary), ProgramError>
where
    F: FnMut(&Target) -> Result<[f64; 3], String>,
{
    let mut out = Vec::new();
    let summary = rewrite_gcode(program.as_bytes(), &mut out, options, f)?;
    Ok((String::from_utf8(out).unwrap(), summary))
}

/// `rewrite_csv` on a string.
pub fn csv<F>(program: &str, options: &CsvOptions, f: F) -> Result<(String, Summary), ProgramError>
where
    F: FnMut(&Target) -> Result<[f64; 3], String>,
{
    let mut out = Vec::new();
    let summary = rewrite_csv(program.as_bytes(), &mut out, options, f)?;
    Ok((String::from_utf8(out).unwrap(), summary))
}

/// G-code options naming the input `prog.nc`.
pub fn named(name: &str) -> GcodeOptions {
    GcodeOptions {
        name: name.to_string(),
        ..GcodeOptions::default()
    }
}
