//! `skyfront dem info` on the real DEM fixture and on bad input.
#![allow(clippy::unwrap_used)]

use std::process::{Command, Output};

fn skyfront(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skyfront"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

const JACKSBORO: &str = "../geometry/tests/fixtures/jacksboro_dem.asc";

#[test]
fn info_prints_the_figures_of_the_real_dem() {
    let out = skyfront(&["dem", "info", JACKSBORO]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for line in [
        "crs         EPSG:4326 (WGS 84)",
        "size        403 columns x 344 rows",
        "wgs84       lon [-84.413750, -84.077917]  lat [36.446250, 36.732917]",
        "(74.573 m x 92.475 m at the centre)",
        "heights     min 236 m, mean 531.031 m, max 1076 m",
        "no data     0 cells",
    ] {
        assert!(text.contains(line), "missing {line:?} in\n{text}");
    }
}

#[test]
fn info_json_has_the_crs_and_the_cell_size() {
    let out = skyfront(&["dem", "info", JACKSBORO, "--json"]);
    assert!(out.status.success());
    let value: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(value["crs"], "EPSG:4326");
    assert_eq!(value["columns"], 403);
    let dx = value["cell_size_metres"][0].as_f64().unwrap();
    assert!((dx - 74.573).abs() < 1e-3, "{dx}");
}

#[test]
fn a_contradicting_or_unknown_crs_is_one_line_error() {
    let out = skyfront(&["dem", "info", JACKSBORO, "--crs", "EPSG:32616"]);
    assert!(!out.status.success());
    let error = String::from_utf8(out.stderr).unwrap();
    assert!(
        error.contains("crs mismatch") && error.contains("jacksboro_dem.prj"),
        "{error}"
    );
    assert_eq!(error.trim_end().lines().count(), 1, "{error}");
    let out = skyfront(&["dem", "info", JACKSBORO, "--crs", "EPSG:4267"]);
    let error = String::from_utf8(out.stderr).unwrap();
    assert!(error.contains("unsupported crs EPSG:4267"), "{error}");
}
