//! Integration tests of tau-opt: the solvers on published test problems, the Complex methods and the restart combinators.
//! One test binary for the crate (a module per area): each extra file in `tests/` would be
//! a binary of its own to link.

mod direct_search;
mod mgh;
mod restarts;
