//! The unit of length a file of positions is written in, converted to metres once, where the
//! file is read.
//!
//! tau works in metres inside. A laser tracker's export is usually in millimetres and a
//! controller may log its encoders in either; each file declares its own unit
//! ([`Declared`]), the readers multiply its lengths by [`LengthUnit::metres_per_unit`] and
//! [`crate::screen`] refuses a file whose values contradict the declared unit.

use std::fmt;
use std::str::FromStr;

/// A unit of length of the positions in a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LengthUnit {
    /// Metres (`m`), tau's own unit and the default.
    #[default]
    Metre,
    /// Millimetres (`mm`), a laser tracker's usual export unit.
    Millimetre,
}

impl LengthUnit {
    /// Every unit of length a file or a flag may declare, in the order they are offered.
    pub const ALL: [LengthUnit; 2] = [LengthUnit::Metre, LengthUnit::Millimetre];

    /// Metres in one unit: 1 for `m`, 0.001 for `mm`.
    pub fn metres_per_unit(self) -> f64 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Millimetre => 1e-3,
        }
    }

    /// A length in this unit, in metres.
    pub fn to_metres(self, value: f64) -> f64 {
        match self {
            LengthUnit::Metre => value,
            // Divided, not multiplied by 1e-3: 1400 mm is exactly the double nearest 1.4 m.
            LengthUnit::Millimetre => value / 1e3,
        }
    }

    /// A length in metres, in this unit: the value with the fewest decimals (up to 12) that
    /// [`LengthUnit::to_metres`] turns into `metres`, so that a number read from a file comes
    /// back as written (1.4 m is 1400 mm, not 1399.9999999999998), else `metres * 1000`.
    pub fn from_metres(self, metres: f64) -> f64 {
        match self {
            LengthUnit::Metre => metres,
            LengthUnit::Millimetre => {
                let y = metres * 1e3;
                (0..=12)
                    .map(|d| {
                        let s = 10f64.powi(d);
                        (y * s).round() / s
                    })
                    .find(|&c| self.to_metres(c) == metres)
                    .unwrap_or(y)
            }
        }
    }

    /// The unit's symbol: `m` or `mm`.
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Metre => "m",
            LengthUnit::Millimetre => "mm",
        }
    }

    /// The unit's name in messages: `metres` or `millimetres`.
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::Metre => "metres",
            LengthUnit::Millimetre => "millimetres",
        }
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// A unit symbol that is neither `m` nor `mm`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown unit of length {0:?}: expected m or mm")]
pub struct UnknownUnit(pub String);

impl FromStr for LengthUnit {
    type Err = UnknownUnit;
    fn from_str(s: &str) -> Result<LengthUnit, UnknownUnit> {
        match s {
            "m" => Ok(LengthUnit::Metre),
            "mm" => Ok(LengthUnit::Millimetre),
            other => Err(UnknownUnit(other.to_string())),
        }
    }
}

/// A file's declared unit and how the user declares it (a flag such as `--units`), so that a
/// unit error can say the fix: "pass --units mm".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Declared {
    /// The unit the file is read in.
    pub unit: LengthUnit,
    /// How the unit is declared, named in the fix (`--units`, `--tracker-units`).
    pub flag: &'static str,
}

impl Declared {
    /// A file read in `unit`, its unit declared by `flag`.
    pub const fn new(unit: LengthUnit, flag: &'static str) -> Declared {
        Declared { unit, flag }
    }

    /// A file in metres, its unit declared by `--units` (tau's default).
    pub const fn metres() -> Declared {
        Declared::new(LengthUnit::Metre, "--units")
    }

    /// The fix for a file that looks like `unit`: `pass --units mm`.
    pub fn fix(&self, unit: LengthUnit) -> String {
        format!("pass {} {}", self.flag, unit.symbol())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn millimetres_convert_to_the_nearest_metres_and_back() {
        // Every whole number of millimetres up to 3 m, and a spread of fractions: the metres
        // are the doubles nearest value / 1000 (division is correctly rounded), and back.
        for k in -3000..=3000 {
            let v = k as f64;
            let m = LengthUnit::Millimetre.to_metres(v);
            assert_eq!(m, v / 1000.0);
            assert_eq!(LengthUnit::Millimetre.from_metres(m), v, "{k} mm");
        }
        for v in [0.1, 1400.25, -2047.125, 1e-3, 123.456789, 1e9 + 0.5] {
            let m = LengthUnit::Millimetre.to_metres(v);
            assert_eq!(LengthUnit::Millimetre.from_metres(m), v, "{v} mm");
        }
        assert_eq!(LengthUnit::Millimetre.to_metres(1400.0), 1.4);
        assert_eq!(LengthUnit::Millimetre.to_metres(-0.25), -0.00025);
        assert_eq!(LengthUnit::Metre.to_metres(1.25), 1.25);
        assert_eq!(LengthUnit::Millimetre.metres_per_unit(), 0.001);
    }

    #[test]
    fn units_parse_from_their_symbols_only() {
        assert_eq!("m".parse::<LengthUnit>(), Ok(LengthUnit::Metre));
        assert_eq!("mm".parse::<LengthUnit>(), Ok(LengthUnit::Millimetre));
        assert_eq!(
            "cm".parse::<LengthUnit>().unwrap_err().to_string(),
            "unknown unit of length \"cm\": expected m or mm"
        );
        assert_eq!(
            Declared::metres().fix(LengthUnit::Millimetre),
            "pass --units mm"
        );
    }
}
