//! ESRI ASCII grids: round trip, orientation, every malformed-file error, no panics.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use proptest::prelude::*;
use skyfront_geometry::{
    AscHeaderProblem, Error, GridSpec, HeightGrid, HeightLookup, LengthUnit, NoDataPolicy, Point2,
    ReadOptions,
};

const SMALL: &str = "ncols 3\nnrows 2\nxllcorner 100\nyllcorner 200\ncellsize 10\nNODATA_value -9999\n\
1 2 3\n4 -9999 6\n";

fn km() -> ReadOptions {
    ReadOptions::new(LengthUnit::Kilometre, NoDataPolicy::Error)
}

fn header_problem(text: &str) -> AscHeaderProblem {
    match HeightGrid::from_asc_str(text, &km()) {
        Err(Error::AscHeader { problem, .. }) => problem,
        other => panic!("expected a header error, got {other:?}"),
    }
}

#[test]
fn reads_orientation_extent_and_no_data() {
    let options = ReadOptions::new(LengthUnit::Metre, NoDataPolicy::Fill(0.0));
    let grid = HeightGrid::from_asc_str(SMALL, &options).unwrap();
    assert_eq!((grid.columns(), grid.rows()), (3, 2));
    assert_eq!(grid.min_corner(), Point2::new(100.0, 200.0));
    assert_eq!(grid.max_corner(), Point2::new(130.0, 220.0));
    assert_eq!(grid.unit(), LengthUnit::Metre);
    // The first data row is the northern one.
    assert_eq!(grid.cell_height(0, 1), Some(1.0));
    assert_eq!(grid.cell_height(2, 0), Some(6.0));
    assert_eq!(
        grid.height_at(105.0, 215.0, HeightLookup::Cell).unwrap(),
        1.0
    );
    assert!(grid.is_no_data(1, 0));
    assert_eq!(grid.cell_height(1, 0), Some(0.0));
}

#[test]
fn no_data_with_the_error_policy_is_an_error() {
    assert!(matches!(
        HeightGrid::from_asc_str(SMALL, &km()),
        Err(Error::NoData { column: 1, row: 0 })
    ));
}

#[test]
fn centre_registration_shifts_by_half_a_cell() {
    let text = "NCOLS 2\nNROWS 2\nXLLCENTER 5\nYLLCENTER 15\nCELLSIZE 10\n1 2\n3 4\n";
    let grid = HeightGrid::from_asc_str(text, &km()).unwrap();
    assert_eq!(grid.min_corner(), Point2::new(0.0, 10.0));
}

#[test]
fn dx_dy_header_is_accepted() {
    let text = "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ndx 2\ndy 3\n1 2\n";
    let grid = HeightGrid::from_asc_str(text, &km()).unwrap();
    assert_eq!(grid.max_corner(), Point2::new(4.0, 3.0));
    let back = HeightGrid::from_asc_str(&grid.to_asc_string(), &km()).unwrap();
    assert_eq!(back, grid);
}

#[test]
fn values_may_wrap_across_lines() {
    let text = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4 5\n6\n";
    let grid = HeightGrid::from_asc_str(text, &km()).unwrap();
    assert_eq!(grid.cell_height(0, 0), Some(4.0));
}

#[test]
fn missing_keys_are_named() {
    let cases = [
        (
            "nrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n",
            "ncols",
        ),
        (
            "ncols 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n",
            "nrows",
        ),
        (
            "ncols 1\nnrows 1\nyllcorner 0\ncellsize 1\n1\n",
            "xllcorner",
        ),
        (
            "ncols 1\nnrows 1\nxllcorner 0\ncellsize 1\n1\n",
            "yllcorner",
        ),
        (
            "ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\n1\n",
            "cellsize",
        ),
        (
            "ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ndx 1\n1\n",
            "dy",
        ),
    ];
    for (text, key) in cases {
        assert_eq!(
            header_problem(text),
            AscHeaderProblem::MissingKey { key },
            "{text}"
        );
    }
}

#[test]
fn duplicate_unknown_and_bad_values_are_errors() {
    assert!(matches!(
        header_problem("ncols 1\nncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n"),
        AscHeaderProblem::DuplicateKey { .. }
    ));
    assert!(matches!(
        header_problem("ncols 1\nnrows 1\nxllcorner 0\nxllcenter 0\nyllcorner 0\ncellsize 1\n1\n"),
        AscHeaderProblem::DuplicateKey { .. }
    ));
    assert!(matches!(
        header_problem("ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\ndx 1\n1\n"),
        AscHeaderProblem::DuplicateKey { .. }
    ));
    assert!(matches!(
        header_problem(
            "ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\nbyteorder lsb\n1\n"
        ),
        AscHeaderProblem::UnknownKey { .. }
    ));
    assert!(matches!(
        header_problem("ncols 1.5\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n"),
        AscHeaderProblem::InvalidValue { .. }
    ));
    assert!(matches!(
        header_problem("ncols 1\nnrows 1\nxllcorner nan\nyllcorner 0\ncellsize 1\n1\n"),
        AscHeaderProblem::InvalidValue { .. }
    ));
    assert!(matches!(
        header_problem("ncols\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n"),
        AscHeaderProblem::MissingValue { .. }
    ));
    assert!(matches!(
        header_problem("ncols 1 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n"),
        AscHeaderProblem::MissingValue { .. }
    ));
}

#[test]
fn header_line_numbers_are_reported() {
    let err = HeightGrid::from_asc_str("ncols 1\nnrows 1\nxllcorner x\n", &km()).unwrap_err();
    assert!(matches!(err, Error::AscHeader { line: 3, .. }));
    assert!(err.to_string().contains("line 3"));
}

#[test]
fn geometry_errors_come_from_the_grid() {
    assert!(matches!(
        HeightGrid::from_asc_str(
            "ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 0\n1\n",
            &km()
        ),
        Err(Error::InvalidCellSize { .. })
    ));
    assert!(matches!(
        HeightGrid::from_asc_str(
            "ncols 0\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n",
            &km()
        ),
        Err(Error::EmptyGrid { .. })
    ));
}

#[test]
fn short_and_long_files_are_errors() {
    let base = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n";
    assert!(matches!(
        HeightGrid::from_asc_str(&format!("{base}1 2\n3\n"), &km()),
        Err(Error::AscShortFile {
            expected: 4,
            found: 3
        })
    ));
    assert!(matches!(
        HeightGrid::from_asc_str(base, &km()),
        Err(Error::AscShortFile {
            expected: 4,
            found: 0
        })
    ));
    assert!(matches!(
        HeightGrid::from_asc_str(&format!("{base}1 2\n3 4\n5\n"), &km()),
        Err(Error::AscTooManyValues { expected: 4 })
    ));
}

#[test]
fn bad_data_values_are_errors() {
    let base = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n";
    assert!(matches!(
        HeightGrid::from_asc_str(&format!("{base}1 2\n3 x4\n"), &km()),
        Err(Error::AscInvalidValue {
            line: 7,
            index: 3,
            ..
        })
    ));
    // NaN in the first data row (north): grid row 1.
    assert!(matches!(
        HeightGrid::from_asc_str(&format!("{base}1 nan\n3 4\n"), &km()),
        Err(Error::NonFiniteHeight {
            column: 1,
            row: 1,
            ..
        })
    ));
    // Unless NaN is the no-data marker.
    let text =
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nnodata_value NaN\n1 nan\n3 4\n";
    let grid = HeightGrid::from_asc_str(
        text,
        &ReadOptions::new(LengthUnit::Metre, NoDataPolicy::FillMinimum),
    )
    .unwrap();
    assert_eq!(grid.cell_height(1, 1), Some(1.0));
}

#[test]
fn non_utf8_bytes_are_invalid_values() {
    let mut bytes = b"ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n".to_vec();
    bytes.extend_from_slice(&[0xff, 0xfe, b'\n']);
    assert!(matches!(
        HeightGrid::read_asc(&bytes[..], &km()),
        Err(Error::AscInvalidValue { .. })
    ));
}

#[test]
fn missing_file_is_an_io_error_with_its_path() {
    let err = HeightGrid::load_asc("/nonexistent/dem.asc", &km()).unwrap_err();
    assert!(matches!(&err, Error::Io { path: Some(p), .. } if p.ends_with("dem.asc")));
}

#[test]
fn file_round_trip() {
    let grid = HeightGrid::paper_default();
    let dir = std::env::temp_dir().join(format!("skyfront-geometry-asc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("paper.asc");
    grid.save_asc(&path).unwrap();
    let back = HeightGrid::load_asc(&path, &km()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(back, grid);
}

fn arbitrary_grid() -> impl Strategy<Value = HeightGrid> {
    (
        1usize..6,
        1usize..6,
        0.01f64..100.0,
        0.01f64..100.0,
        -1e6f64..1e6,
        -1e6f64..1e6,
        any::<bool>(),
    )
        .prop_flat_map(|(columns, rows, dx, dy, x0, y0, square)| {
            proptest::collection::vec(
                proptest::option::weighted(0.9, -1e4f64..1e4),
                columns * rows,
            )
            .prop_map(move |samples| {
                let spec = GridSpec {
                    columns,
                    rows,
                    origin: Point2::new(x0, y0),
                    cell_size_x: dx,
                    cell_size_y: if square { dx } else { dy },
                    unit: LengthUnit::Metre,
                };
                HeightGrid::from_samples(spec, samples, NoDataPolicy::Fill(-1.0)).unwrap()
            })
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn round_trip_is_bit_exact(grid in arbitrary_grid()) {
        let text = grid.to_asc_string();
        let mut written = Vec::new();
        grid.write_asc(&mut written).unwrap();
        prop_assert_eq!(&written, text.as_bytes());
        let back = HeightGrid::read_asc(&written[..], &ReadOptions::new(LengthUnit::Metre, NoDataPolicy::Fill(-1.0))).unwrap();
        prop_assert_eq!(back, grid);
    }

    #[test]
    fn truncated_files_never_panic(grid in arbitrary_grid(), cut in 0.0f64..1.0) {
        let text = grid.to_asc_string();
        let at = (cut * text.len() as f64) as usize;
        let truncated = &text[..at];
        let result = HeightGrid::from_asc_str(truncated, &ReadOptions::new(LengthUnit::Metre, NoDataPolicy::Fill(-1.0)));
        // Cut before the last value starts: the file is short.
        let last_value_start = text.trim_end().rfind(char::is_whitespace).unwrap_or(0);
        if at <= last_value_start {
            prop_assert!(result.is_err());
        }
    }

    #[test]
    fn corrupted_files_never_panic(grid in arbitrary_grid(), edits in proptest::collection::vec((0.0f64..1.0, any::<u8>()), 1..6)) {
        let mut bytes = grid.to_asc_string().into_bytes();
        for (position, byte) in edits {
            let at = ((position * bytes.len() as f64) as usize).min(bytes.len() - 1);
            bytes[at] = byte;
        }
        let _ = HeightGrid::read_asc(&bytes[..], &ReadOptions::default());
    }
}

/// A DEM clipped to a country: a no-data border around the data. The error says how many
/// cells, where the data lies (in the DEM's CRS and in WGS84) and the two ways out;
/// `dem_info` gives the data's bounding box.
#[test]
fn a_no_data_border_is_explained() {
    use skyfront_geometry::{Dem, dem_info};
    let dir = std::env::temp_dir().join(format!("skyfront-asc-border-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 6 x 5 cells of 0.01 degrees from (8, 46); data in columns 1..=3, rows 1..=2 (from the
    // south), the rest -9999.
    let mut text =
        "ncols 6\nnrows 5\nxllcorner 8\nyllcorner 46\ncellsize 0.01\nNODATA_value -9999\n"
            .to_owned();
    for file_row in 0..5 {
        let row = 4 - file_row;
        let line: Vec<&str> = (0..6)
            .map(|c| {
                if (1..=3).contains(&c) && (1..=2).contains(&row) {
                    "500"
                } else {
                    "-9999"
                }
            })
            .collect();
        text.push_str(&line.join(" "));
        text.push('\n');
    }
    let path = dir.join("border.asc");
    std::fs::write(&path, text).unwrap();
    std::fs::write(
        dir.join("border.prj"),
        r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]"#,
    )
    .unwrap();
    let error = Dem::load(&path, &ReadOptions::default(), None).unwrap_err();
    let message = error.to_string();
    match &error {
        Error::NoDataCells { count, total, .. } => assert_eq!((*count, *total), (24, 30)),
        other => panic!("{other:?}"),
    }
    for part in [
        "24 of 30 cells",
        "x [8.01, 8.04",
        "in EPSG:4326",
        "longitude [8.010000, 8.040000], latitude [46.010000, 46.030000] in WGS84",
        "no_data = \"fill_maximum\"",
        "a [space] inside the data",
    ] {
        assert!(message.contains(part), "{part}: {message}");
    }
    let info = dem_info(&path, LengthUnit::Metre, None).unwrap();
    assert_eq!(info.no_data_count, 24);
    let d = info.data_extent;
    assert!((d.x_min - 8.01).abs() < 1e-12 && (d.x_max - 8.04).abs() < 1e-12);
    assert!((d.y_min - 46.01).abs() < 1e-12 && (d.y_max - 46.03).abs() < 1e-12);
    assert!(info.data_wgs84_extent.is_some());
    let _ = std::fs::remove_dir_all(&dir);
}
