//! The tests of the `tau` binary's package, one binary: the version, and the error models'
//! names against the library's one list.

mod error_models;
mod version;
