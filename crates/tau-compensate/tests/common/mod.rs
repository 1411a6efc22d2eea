//! What the test modules share: a seeded random stream and the rewriters on strings.

use tau_compensate::{
    CsvOptions, GcodeOptions, ProgramError, Summary, Target, rewrite_csv, rewrite_gcode,
};

/// SplitMix64 (Steele, Lea, Flood 2014): a small seeded stream for test points.
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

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
