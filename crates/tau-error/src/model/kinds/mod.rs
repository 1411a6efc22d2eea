//! The error models, one file each, registered in the one list at the foot of this file.
//! (The table of the models and their parameters is in the docs of [`crate::model`].)
//!
//! # Adding an error model
//!
//! Write `kinds/NAME.rs` with a `pub(super) const SPEC: Spec` (its name, its kinematics and
//! the function that lists its parameters through `model::Params`) and add one line to the list at
//! the foot of this file. The command line (`--error-model`), the Python package
//! (`tau.ERROR_MODELS`) and the messages take the names from [`ErrorModelKind::ALL`];
//! the tests of the `tau-cli` crate fail until the Python stub's `ErrorModelName` and the
//! tables of docs/calibration.md and docs/formats.md list it too.

use super::{ModelError, Params};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;
use tau_kin::links::LinkGeometry;
use tau_kin::{Family, ThesisModel};

/// What an error model's file declares.
pub(super) struct Spec {
    /// The name on the command line and in files.
    pub name: &'static str,
    /// Its parameters around a nominal machine of its kinematics.
    pub build: Build,
}

/// The kinematics an error model needs, and how it lists its parameters on it.
#[derive(Clone, Copy)]
pub(super) enum Build {
    /// On the thesis model.
    Thesis(fn(&ThesisModel, &mut Params)),
    /// On the 6-link model.
    Links(fn(&LinkGeometry, &mut Params)),
}

impl ErrorModelKind {
    /// The name on the command line and in files.
    pub fn as_str(self) -> &'static str {
        self.spec().name
    }

    /// The names of [`ErrorModelKind::ALL`], in order.
    pub fn names() -> &'static [&'static str] {
        &Self::NAMES
    }

    /// The kinematics family the model needs.
    pub fn family(self) -> Family {
        match self.spec().build {
            Build::Thesis(_) => Family::Thesis,
            Build::Links(_) => Family::Links,
        }
    }
}

/// The list of [`ErrorModelKind::ALL`] for messages: `thesis3, arm3, link6, link6-enc, full`.
pub(super) fn names_text() -> String {
    ErrorModelKind::names().join(", ")
}

impl fmt::Display for ErrorModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for ErrorModelKind {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ErrorModelKind::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| ModelError::UnknownModel {
                name: s.to_string(),
            })
    }
}

impl Serialize for ErrorModelKind {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for ErrorModelKind {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let s = String::deserialize(deserializer)?;
        // On an unknown name, the message serde's derived enums give.
        s.parse()
            .map_err(|_| serde::de::Error::unknown_variant(&s, ErrorModelKind::names()))
    }
}

/// Declares the error models: `Variant => module,` per model, its doc comment above. Makes
/// the modules, [`ErrorModelKind`], its [`ALL`](ErrorModelKind::ALL) and the lookup of each
/// model's [`Spec`].
macro_rules! error_models {
    ($($(#[$doc:meta])* $variant:ident => $module:ident,)+) => {
        $(pub(super) mod $module;)+

        /// The error models (the table in docs/calibration.md and in `model/mod.rs`), one file each in `model/kinds/`.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[non_exhaustive]
        pub enum ErrorModelKind {
            $($(#[$doc])* $variant,)+
        }

        impl ErrorModelKind {
            /// How many error models there are.
            const COUNT: usize = [$(stringify!($variant)),+].len();

            /// All error models, simplest first.
            pub const ALL: [ErrorModelKind; ErrorModelKind::COUNT] =
                [$(ErrorModelKind::$variant),+];

            /// Their names, in the order of [`ALL`](ErrorModelKind::ALL).
            const NAMES: [&'static str; ErrorModelKind::COUNT] = [$($module::SPEC.name),+];

            /// What the model's file declares.
            pub(super) fn spec(self) -> &'static Spec {
                match self {
                    $(ErrorModelKind::$variant => &$module::SPEC,)+
                }
            }
        }
    };
}

error_models! {
    /// The thesis's three lengths on the thesis model.
    Thesis3 => thesis3,
    /// One length per arm on the 6-link model.
    Arm3 => arm3,
    /// The six link lengths.
    Link6 => link6,
    /// The six link lengths and the three encoder offsets.
    Link6Enc => link6_enc,
    /// Every geometry parameter of the 6-link model.
    Full => full,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_print_and_serialise_as_before() {
        assert_eq!(
            ErrorModelKind::names(),
            ["thesis3", "arm3", "link6", "link6-enc", "full"]
        );
        for kind in ErrorModelKind::ALL {
            assert_eq!(kind.as_str().parse::<ErrorModelKind>(), Ok(kind));
            assert_eq!(kind.to_string(), kind.as_str());
            let json = serde_json::to_string(&kind).unwrap();
            assert_eq!(json, format!("\"{}\"", kind.as_str()));
            assert_eq!(serde_json::from_str::<ErrorModelKind>(&json).unwrap(), kind);
        }
        assert_eq!(ErrorModelKind::Link6Enc.family(), Family::Links);
        assert_eq!(ErrorModelKind::Thesis3.family(), Family::Thesis);
        let e = "link7".parse::<ErrorModelKind>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown error model \"link7\"; expected one of thesis3, arm3, link6, link6-enc, full"
        );
        let e = serde_json::from_str::<ErrorModelKind>("\"link7\"").unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown variant `link7`, expected one of `thesis3`, `arm3`, `link6`, `link6-enc`, \
             `full`"
        );
    }
}
