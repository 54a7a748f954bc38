//! The integration tests of the skyfront facade, one test binary (one link) for the crate: each
//! module is one of the files beside this one. The crate's `Cargo.toml` sets
//! `autotests = false`, so a file of `tests/` is compiled only if it is declared here;
//! `every_test_file_is_declared` checks that none is forgotten.

mod mission;
mod trajectory_drive;
mod trajectory_optimizers;

/// With `autotests = false` a `tests/*.rs` file not declared above would silently not run:
/// every file (and folder module) of `tests/` must be a module of this binary.
#[test]
fn every_test_file_is_declared() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let main = include_str!("main.rs");
    let entries = std::fs::read_dir(&dir).map(|entries| entries.flatten().collect::<Vec<_>>());
    assert!(entries.is_ok(), "{}: {entries:?}", dir.display());
    let mut missing = Vec::new();
    for entry in entries.unwrap_or_default() {
        let path = entry.path();
        let name = match path.file_name().and_then(|n| n.to_str()) {
            Some(n) if n.ends_with(".rs") && n != "main.rs" => n.trim_end_matches(".rs"),
            Some(n) if path.join("mod.rs").is_file() => n,
            _ => continue,
        };
        if !main.lines().any(|line| line == format!("mod {name};")) {
            missing.push(name.to_owned());
        }
    }
    assert!(
        missing.is_empty(),
        "tests/main.rs does not declare {missing:?}"
    );
}
