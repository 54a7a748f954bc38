//! The integration tests of the skyfront facade, one test binary (one link) for the crate: each
//! module is one of the files beside this one. The crate's `Cargo.toml` sets
//! `autotests = false`, so a file of `tests/` is compiled only if it is declared here;
//! `every_test_file_is_declared` checks that none is forgotten, here and in every crate.

mod mission;
mod trajectory_drive;
mod trajectory_optimizers;

/// With `autotests = false` a `tests/*.rs` file not declared in its crate's `tests/main.rs`
/// would silently not run: every file (and folder module) of the `tests/` folder of the facade
/// and of each crate under `crates/` must be a module of that folder's `main.rs`. One test for
/// the whole workspace (the crates' test binaries do not repeat it).
#[test]
fn every_test_file_is_declared() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let crates = std::fs::read_dir(root.join("crates")).map(|entries| {
        entries
            .flatten()
            .map(|entry| entry.path().join("tests"))
            .collect::<Vec<_>>()
    });
    assert!(
        crates.is_ok(),
        "{}: {crates:?}",
        root.join("crates").display()
    );
    let mut dirs = crates.unwrap_or_default();
    dirs.push(root.join("tests"));
    dirs.retain(|dir| dir.is_dir());
    assert!(
        dirs.len() >= 7,
        "expected the facade's and six crates' tests folders: {dirs:?}"
    );
    let mut missing = Vec::new();
    for dir in dirs {
        let manifest = dir.with_file_name("Cargo.toml");
        let manifest = std::fs::read_to_string(&manifest).unwrap_or_default();
        if !manifest
            .lines()
            .any(|line| line.trim() == "autotests = false")
        {
            missing.push(format!("{}: autotests = false", dir.display()));
        }
        let main = std::fs::read_to_string(dir.join("main.rs")).unwrap_or_default();
        let entries = std::fs::read_dir(&dir).map(|entries| entries.flatten().collect::<Vec<_>>());
        assert!(entries.is_ok(), "{}: {entries:?}", dir.display());
        for entry in entries.unwrap_or_default() {
            let path = entry.path();
            let name = match path.file_name().and_then(|n| n.to_str()) {
                Some(n) if n.ends_with(".rs") && n != "main.rs" => n.trim_end_matches(".rs"),
                Some(n) if path.join("mod.rs").is_file() => n,
                _ => continue,
            };
            if !main.lines().any(|line| line == format!("mod {name};")) {
                missing.push(path.display().to_string());
            }
        }
    }
    assert!(
        missing.is_empty(),
        "not declared in their folder's tests/main.rs: {missing:?}"
    );
}
