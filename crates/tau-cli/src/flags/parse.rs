//! The value parsers of the flags: numbers, triples, counts and the libraries' names.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use std::fmt::Display;
use std::str::FromStr;
use tau_data::LengthUnit;
use tau_error::{ErrorModelKind, OutlierAction, ResidualKind, SolverKind};
use tau_kin::{AngleReading, Config, Family};
use tau_pipeline::FrameMode;

/// A finite number.
pub(super) fn finite(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("{v} is not a finite number")),
        Err(_) => Err(format!("{s:?} is not a number")),
    }
}

/// A finite number, zero or more.
pub(super) fn non_negative(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v < 0.0 {
        return Err(format!("{v} is negative"));
    }
    Ok(v)
}

/// A finite number above zero.
pub(super) fn positive(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v <= 0.0 {
        return Err(format!("{v} is not positive"));
    }
    Ok(v)
}

/// Three finite numbers `X,Y,Z`.
pub(super) fn triple(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("{s:?}: expected three numbers X,Y,Z"));
    }
    let mut v = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = finite(p)?;
    }
    Ok(v)
}

/// Three counts `NX,NY,NZ`.
pub(super) fn counts3(s: &str) -> Result<[usize; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("{s:?}: expected three counts NX,NY,NZ"));
    }
    let mut v = [0usize; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p.parse().map_err(|_| format!("{p:?} is not a count"))?;
    }
    Ok(v)
}

/// Configuration bits `C1,C2,C3`.
pub(super) fn config(s: &str) -> Result<Config, String> {
    s.parse::<Config>().map_err(|e| e.to_string())
}

/// An error model's name, parsed by the library (`ErrorModelKind`'s `FromStr`, with its
/// message); `--help` lists the library's names ([`ErrorModelKind::ALL`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct ErrorModelName;

impl TypedValueParser for ErrorModelName {
    type Value = ErrorModelKind;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<ErrorModelKind, clap::Error> {
        let parse = |s: &str| s.parse::<ErrorModelKind>().map_err(|e| e.to_string());
        parse.parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            ErrorModelKind::names().iter().map(PossibleValue::new),
        ))
    }
}

/// A solver's name.
pub(super) fn solver(s: &str) -> Result<SolverKind, String> {
    s.parse()
}

/// An outlier action's name: off, flag or remove.
pub(super) fn outliers(s: &str) -> Result<OutlierAction, String> {
    s.parse()
}

/// A residual kind's name.
pub(super) fn residual(s: &str) -> Result<ResidualKind, String> {
    s.parse()
}

/// A library enum parsed by its own `FromStr`, the names it offers (`names`, from the
/// library's `ALL`) listed in the help and in clap's error for an unknown name.
fn library<T>(names: impl IntoIterator<Item = &'static str>) -> impl TypedValueParser<Value = T>
where
    T: FromStr + Clone + Send + Sync + 'static,
    T::Err: Display,
{
    PossibleValuesParser::new(names).try_map(|s| s.parse::<T>().map_err(|e| e.to_string()))
}

/// `--units`, `--tracker-units`, `--encoder-units`: a [`LengthUnit`] (`m`, `mm`).
pub(super) fn unit() -> impl TypedValueParser<Value = LengthUnit> {
    library(LengthUnit::ALL.map(LengthUnit::symbol))
}

/// `--frame`: a [`FrameMode`] (`auto`, `estimate`, `machine`).
pub(super) fn frame() -> impl TypedValueParser<Value = FrameMode> {
    library(FrameMode::ALL.map(FrameMode::as_str))
}

/// `--angles`: an [`AngleReading`] (`radians`, `thesis-degrees`).
pub(super) fn angles() -> impl TypedValueParser<Value = AngleReading> {
    library(AngleReading::ALL.map(AngleReading::as_str))
}

/// `--model`: a model [`Family`] (`thesis`, `links`).
pub(super) fn family() -> impl TypedValueParser<Value = Family> {
    library(Family::ALL.map(Family::as_str))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{Arg, Command};

    /// Parses `value` with `parser` as clap does for a flag.
    fn parse<T: Clone + Send + Sync + 'static>(
        parser: impl TypedValueParser<Value = T>,
        value: &str,
    ) -> Result<T, clap::Error> {
        let cmd = Command::new("t").arg(Arg::new("v").long("v").value_parser(parser));
        let m = cmd.try_get_matches_from(["t", "--v", value])?;
        Ok(m.get_one::<T>("v").expect("parsed").clone())
    }

    #[test]
    fn every_library_name_is_offered_and_parses_to_its_value() {
        for u in LengthUnit::ALL {
            assert_eq!(parse(unit(), u.symbol()).unwrap(), u);
        }
        for f in FrameMode::ALL {
            assert_eq!(parse(frame(), f.as_str()).unwrap(), f);
        }
        for a in AngleReading::ALL {
            assert_eq!(parse(angles(), a.as_str()).unwrap(), a);
        }
        for f in Family::ALL {
            assert_eq!(parse(family(), f.as_str()).unwrap(), f);
        }
    }

    #[test]
    fn an_unknown_name_is_refused_with_the_names_offered() {
        let e = parse(unit(), "inch").unwrap_err().to_string();
        assert!(e.contains("'inch'") && e.contains("m, mm"), "{e}");
        let e = parse(frame(), "tracker").unwrap_err().to_string();
        assert!(e.contains("auto, estimate, machine"), "{e}");
    }
}
