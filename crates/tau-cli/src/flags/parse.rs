//! The value parsers of the flags: numbers, triples, counts and the libraries' names.

use tau_error::{ErrorModelKind, OutlierAction, ResidualKind, SolverKind};
use tau_kin::Config;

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

/// An error model's name.
pub(super) fn error_model(s: &str) -> Result<ErrorModelKind, String> {
    ErrorModelKind::ALL
        .into_iter()
        .find(|k| k.as_str() == s)
        .ok_or_else(|| {
            format!("unknown error model {s:?}; expected thesis3, arm3, link6, link6-enc or full")
        })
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
