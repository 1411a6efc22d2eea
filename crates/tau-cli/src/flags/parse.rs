//! The value parsers of the flags: numbers, triples, counts and the libraries' names.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use std::fmt::Display;
use std::str::FromStr;
use tau_data::LengthUnit;
use tau_error::{ErrorModelKind, OutlierAction, PriorKind, ResidualKind, SolverKind};
use tau_kin::{AngleReading, Config, Family};
use tau_pipeline::FrameMode;

/// A column map, `COLUMN=HEADER,...`.
pub(super) fn column_map(s: &str) -> Result<tau_data::ColumnMap, String> {
    s.parse()
}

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

/// The largest tolerance `--tolerance-um` takes, micrometres (1 m).
pub const MAX_TOLERANCE_UM: f64 = 1e6;

/// A tolerance in micrometres: positive, at most [`MAX_TOLERANCE_UM`].
pub(super) fn tolerance_um(s: &str) -> Result<f64, String> {
    let v = positive(s)?;
    if v > MAX_TOLERANCE_UM {
        return Err(format!(
            "{s} um is above the limit of {MAX_TOLERANCE_UM:e} um (1 m)"
        ));
    }
    Ok(v)
}

/// The largest noise or resolution a `*-sigma-um` / `*-resolution-um` flag takes, micrometres
/// (1 m): a tracker or encoder worse than that measures nothing on a machine of a few metres.
pub const MAX_SIGMA_UM: f64 = 1e6;

/// The smallest non-zero noise or resolution, micrometres (1 pm): below it the weights
/// `1 / sigma^2` leave the range the solvers work in.
pub const MIN_SIGMA_UM: f64 = 1e-6;

/// A noise or resolution, micrometres: 0, or [`MIN_SIGMA_UM`] to [`MAX_SIGMA_UM`].
pub(super) fn sigma_um(s: &str) -> Result<f64, String> {
    let v = non_negative(s)?;
    if v > MAX_SIGMA_UM {
        return Err(format!(
            "{s} um is above the limit of {MAX_SIGMA_UM:e} um (1 m)"
        ));
    }
    if v > 0.0 && v < MIN_SIGMA_UM {
        return Err(format!(
            "{s} um is below the least non-zero value, {MIN_SIGMA_UM:e} um (1 pm); give 0 for none"
        ));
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

/// The most independent runs of a solver (`--restarts`): far above any useful number (each
/// run is a whole calibration), low enough that the runs' bookkeeping always fits in memory.
pub const MAX_RESTARTS: usize = 10_000;

/// The most poses or candidates a command generates (`--poses`, `--count`, `--candidates`):
/// a million poses is hours of measuring on a real machine.
pub const MAX_POSES: usize = 1_000_000;

/// The most nodes of `path grid` (the product of `--counts`).
pub const MAX_GRID_NODES: usize = 10_000_000;

/// A count `s` of at least `min` and at most `max`; clap names the flag and the value in
/// its error (exit code 2).
fn count_in(s: &str, min: usize, max: usize) -> Result<usize, String> {
    let n: u128 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a count (a whole number, 0 or more)"))?;
    if n < min as u128 {
        return Err(format!("{n} is below the least, {min}"));
    }
    if n > max as u128 {
        return Err(format!("{n} is above the limit of {max}"));
    }
    Ok(n as usize)
}

/// `--restarts`: 1 to [`MAX_RESTARTS`].
pub(super) fn restarts(s: &str) -> Result<usize, String> {
    count_in(s, 1, MAX_RESTARTS)
}

/// A number of poses or candidates: 0 to [`MAX_POSES`] (the commands refuse too few with
/// their own reason).
pub(super) fn pose_count(s: &str) -> Result<usize, String> {
    count_in(s, 0, MAX_POSES)
}

/// `demo --poses`: 10 to [`MAX_POSES`].
pub(super) fn demo_poses(s: &str) -> Result<usize, String> {
    count_in(s, 10, MAX_POSES)
}

/// `demo --validation-poses`: 1 to [`MAX_POSES`].
pub(super) fn demo_validation_poses(s: &str) -> Result<usize, String> {
    count_in(s, 1, MAX_POSES)
}

/// Three counts `NX,NY,NZ` whose product is at most [`MAX_GRID_NODES`].
pub(super) fn counts3(s: &str) -> Result<[usize; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("{s:?}: expected three counts NX,NY,NZ"));
    }
    let mut v = [0usize; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = count_in(p, 0, MAX_GRID_NODES)?;
    }
    let nodes = v.iter().map(|&n| n as u128).product::<u128>();
    if nodes > MAX_GRID_NODES as u128 {
        return Err(format!(
            "{s}: {nodes} grid nodes, above the limit of {MAX_GRID_NODES}"
        ));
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

/// A prior's name: documented, estimated or off.
pub(super) fn prior(s: &str) -> Result<PriorKind, String> {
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

/// `--tracker-format`: a [`tau_data::TrackerFormat`] (`csv`, `sa-ascii`).
pub(super) fn tracker_format() -> impl TypedValueParser<Value = tau_data::TrackerFormat> {
    library(tau_data::TrackerFormat::ALL.map(tau_data::TrackerFormat::as_str))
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
    fn counts_above_their_limit_are_refused_with_the_value_and_the_limit() {
        assert_eq!(restarts("10000"), Ok(10_000));
        let e = restarts("18446744073709551615").unwrap_err();
        assert!(
            e.contains("18446744073709551615") && e.contains("10000"),
            "{e}"
        );
        assert!(restarts("0").unwrap_err().contains("below the least, 1"));
        assert!(restarts("99999999999999999999999").is_err());
        assert_eq!(pose_count("1000000"), Ok(1_000_000));
        assert!(
            pose_count("1000001")
                .unwrap_err()
                .contains("limit of 1000000")
        );
        assert!(pose_count("-1").unwrap_err().contains("not a count"));
        assert_eq!(counts3("100,100,1000"), Ok([100, 100, 1000]));
        let e = counts3("4294967296,4294967296,4294967296").unwrap_err();
        assert!(e.contains("limit of 10000000"), "{e}");
        let e = counts3("1000,1000,11").unwrap_err();
        assert!(e.contains("11000000 grid nodes"), "{e}");
    }

    #[test]
    fn a_sigma_beyond_its_limits_is_refused_with_the_value() {
        assert_eq!(sigma_um("0"), Ok(0.0));
        assert_eq!(sigma_um("1e6"), Ok(1e6));
        assert_eq!(sigma_um("1e-6"), Ok(1e-6));
        let e = sigma_um("1e308").unwrap_err();
        assert!(e.contains("1e308 um is above the limit of 1e6 um"), "{e}");
        let e = sigma_um("1e-300").unwrap_err();
        assert!(e.contains("1e-300 um is below"), "{e}");
        assert!(sigma_um("-1").unwrap_err().contains("negative"));
    }

    #[test]
    fn an_unknown_name_is_refused_with_the_names_offered() {
        let e = parse(unit(), "inch").unwrap_err().to_string();
        assert!(e.contains("'inch'") && e.contains("m, mm"), "{e}");
        let e = parse(frame(), "tracker").unwrap_err().to_string();
        assert!(e.contains("auto, estimate, machine"), "{e}");
    }
}
