//! The integration tests of skyfront-moo, one test binary (one link) for the crate: each
//! module is one of the files beside this one. The crate's `Cargo.toml` sets
//! `autotests = false`, so a file of `tests/` is compiled only if it is declared here;
//! the workspace's `every_test_file_is_declared` (the facade's `tests/main.rs`) checks that
//! none is forgotten.

mod checkpoint_target;
mod clean_up;
mod drive;
mod nsga2_bits;
mod nsga2_fronts;
