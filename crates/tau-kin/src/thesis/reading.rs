//! The two readings of the angle the appendix `betafunction` returns
//! (docs/thesis-findings.md, item 1).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How the angle beta returned by the appendix `betafunction` reaches `cos`/`sin`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AngleReading {
    /// beta is used as an angle in radians: `cos(beta) = c`, `sin(beta) = sqrt(1 - c^2)`. The
    /// geometrically consistent reading.
    #[default]
    Radians,
    /// The degree value of `acosd(c)` is passed to `cos`/`sin` as if it were radians, as the
    /// appendix code does. Reproduces the printed path tables (docs/thesis-findings.md, item 1).
    ThesisDegrees,
}

impl AngleReading {
    /// Both readings, in the order they are offered.
    pub const ALL: [AngleReading; 2] = [AngleReading::Radians, AngleReading::ThesisDegrees];

    /// The name used on the command line and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            AngleReading::Radians => "radians",
            AngleReading::ThesisDegrees => "thesis-degrees",
        }
    }
}

impl fmt::Display for AngleReading {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for AngleReading {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "radians" => Ok(AngleReading::Radians),
            "thesis-degrees" => Ok(AngleReading::ThesisDegrees),
            other => Err(format!(
                "unknown angle reading {other:?}; expected radians or thesis-degrees"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readings_parse_and_print() {
        for a in [AngleReading::Radians, AngleReading::ThesisDegrees] {
            assert_eq!(a.as_str().parse::<AngleReading>().unwrap(), a);
        }
        assert!("degrees".parse::<AngleReading>().is_err());
    }
}
