//! Bounds files: per-parameter search bounds of an error model for the bounded solvers.
//!
//! A CSV file with header `name,lower,upper` (metres; radians for direction angles), one row
//! per parameter it bounds; every parameter it does not name gets nominal +- a half-width.
//! Each row's bounds must be ordered (`lower < upper`) and contain the nominal value. A name
//! from before a parameter was renamed (`L2_1` of `link6`, [`tau_error::renamed`])
//! bounds the parameter under its new name.

use tau_data::{Column, DataError, Table};
use tau_error::ErrorModel;
use tau_opt::{Bounds, OptError};

/// Why a bounds file cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BoundsError {
    /// The file cannot be read, or a row is unusable (the error names file, line and field).
    #[error(transparent)]
    Data(#[from] DataError),
    /// The bounds are not a usable box.
    #[error(transparent)]
    Bounds(#[from] OptError),
}

/// Reads a bounds file (see the module docs) over the parameters of `model`; parameters it
/// does not name get nominal +- `half_width` (parameter units).
pub fn read_bounds(
    path: &std::path::Path,
    model: &ErrorModel,
    half_width: f64,
) -> Result<Bounds, BoundsError> {
    const COLUMNS: [Column; 3] = [
        Column::required("name"),
        Column::required("lower"),
        Column::required("upper"),
    ];
    let table = Table::read(path, &COLUMNS)?;
    table.require_rows(1, "a bounds file names at least one parameter")?;
    let mut lower: Vec<f64> = model.nominal().iter().map(|v| v - half_width).collect();
    let mut upper: Vec<f64> = model.nominal().iter().map(|v| v + half_width).collect();
    for row in table.rows() {
        let name = table.text(row, "name").unwrap_or("");
        // A name from before a rename reads as its new one.
        let Some(i) = model.index_of(&model.current_name(name)) else {
            return Err(table
                .invalid(
                    row,
                    "name",
                    &format!("is not a parameter of error model `{}`", model.name()),
                )
                .into());
        };
        let lo = table.number(row, "lower", None)?;
        let hi = table.number(row, "upper", None)?;
        if lo >= hi {
            let reason = if lo > hi {
                format!("is above the upper bound {hi} (inverted bounds of `{name}`)")
            } else {
                format!("equals the upper bound (empty bounds of `{name}`)")
            };
            return Err(table.invalid(row, "lower", &reason).into());
        }
        let nominal = model.nominal()[i];
        if nominal < lo || nominal > hi {
            return Err(table
                .invalid(
                    row,
                    "lower",
                    &format!(
                        "and upper {hi} do not contain the nominal value {nominal} of `{name}`"
                    ),
                )
                .into());
        }
        lower[i] = lo;
        upper[i] = hi;
    }
    Ok(Bounds::new(lower, upper)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tau_error::ErrorModelKind;
    use tau_kin::Machine;

    fn link6() -> ErrorModel {
        ErrorModel::new(ErrorModelKind::Link6, &Machine::links_nominal()).unwrap()
    }

    fn bounds_file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("bounds.csv");
        std::fs::write(&p, text).unwrap();
        (d, p)
    }

    #[test]
    fn named_parameters_take_the_files_bounds_the_others_nominal_plus_minus_half_width() {
        let model = link6();
        // `L2_1` is link 2's length as files before the renaming name it.
        for name in ["link2.length", "L2_1"] {
            let (_d, p) = bounds_file(&format!("name,lower,upper\n{name},1.08,1.1\n"));
            let b = read_bounds(&p, &model, 0.02).unwrap();
            let i = model.index_of("link2.length").unwrap();
            for k in 0..model.len() {
                let (lo, hi) = (b.lower()[k], b.upper()[k]);
                if k == i {
                    assert_eq!((lo, hi), (1.08, 1.1));
                } else {
                    assert_eq!(
                        (lo, hi),
                        (model.nominal()[k] - 0.02, model.nominal()[k] + 0.02)
                    );
                }
            }
        }
    }

    #[test]
    fn bounds_without_the_nominal_value_name_the_row() {
        let (_d, p) = bounds_file("name,lower,upper\nlink1.length,1.3,1.4\n");
        let e = read_bounds(&p, &link6(), 0.02).unwrap_err().to_string();
        assert!(e.contains(":2:"), "{e}");
        assert!(
            e.contains("do not contain the nominal value 1.25 of `link1.length`"),
            "{e}"
        );
    }
}
