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

/// Heights whose sum overflows (two cells of 1e308) get their true mean and short numbers,
/// never `mean NaN`, a cancelled mean, or 309 digits (QA of 2026-12-25).
#[test]
fn huge_heights_have_a_finite_mean_in_short_form() {
    let dir = tempfile::tempdir().unwrap();
    let header = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 30\nNODATA_value -9999\n";
    for (rows, line, json) in [
        (
            "1e308 -1e308 3\n4 5 6\n",
            "heights     min -1e308 m, mean 3.000 m, max 1e308 m",
            3.0,
        ),
        (
            "1e308 1e308 3\n4 5 6\n",
            "heights     min 3 m, mean 3.333333333333333e307 m, max 1e308 m",
            1e308 / 3.0,
        ),
    ] {
        let path = dir.path().join("huge.asc");
        std::fs::write(&path, format!("{header}{rows}")).unwrap();
        let path = path.to_str().unwrap();
        let out = skyfront(&["dem", "info", path]);
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert!(out.status.success(), "{stdout}");
        assert!(stdout.contains(line), "{stdout}");
        let out = skyfront(&["dem", "info", path, "--json"]);
        let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let mean = info["mean_height"].as_f64().unwrap();
        assert!((mean - json).abs() <= 1e-12 * json.abs(), "{mean}");
    }
}
