//! GeoTIFF DEMs: the committed fixtures (see tests/fixtures/README.md), errors, no panics.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Cursor;

use approx::assert_relative_eq;
use proptest::prelude::*;
use skyfront_geometry::{
    Error, HeightGrid, HeightLookup, LengthUnit, NoDataPolicy, Point2, ReadOptions,
};
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

const INT16: &[u8] = include_bytes!("fixtures/dem_int16_strips.tif");
const FLOAT32: &[u8] = include_bytes!("fixtures/dem_float32_tiles.tif");

fn metres(no_data: NoDataPolicy) -> ReadOptions {
    ReadOptions::new(LengthUnit::Metre, no_data)
}

#[test]
fn int16_strip_fixture_loads_with_size_extent_and_spot_height() {
    let (grid, info) =
        HeightGrid::read_geotiff_with_info(Cursor::new(INT16), &metres(NoDataPolicy::Error))
            .unwrap();
    assert_eq!((grid.columns(), grid.rows()), (64, 48));
    assert_eq!(grid.min_corner(), Point2::new(500_000.0, 4_098_560.0));
    assert_eq!(grid.max_corner(), Point2::new(501_920.0, 4_100_000.0));
    assert_eq!(
        (info.sample_type.as_str(), info.tiled, info.pixel_is_point),
        ("i16", false, false)
    );
    // Hand-checked: image pixel (32, 24), the hill's centre, 800 + 195 + 147 + 400 = 1542 m.
    let x = 500_000.0 + 32.5 * 30.0;
    let y = 4_100_000.0 - 24.5 * 30.0;
    assert_eq!(grid.height_at(x, y, HeightLookup::Cell).unwrap(), 1542.0);
    assert_eq!(
        grid.height_at(x, y, HeightLookup::Bilinear).unwrap(),
        1542.0
    );
    // Image row 24 is grid row 47 - 24.
    assert_eq!(grid.cell_height(32, 23), Some(1542.0));
    // Pixel (10, 5): 800 + 63 + 33 + 400 exp(-4.225) = 901.85 -> 902.
    assert_eq!(grid.cell_height(10, 42), Some(902.0));
    // North-west corner pixel (0, 0): 800 + 3 + 3 + 400 exp(-(960^2 + 720^2) / 180000) = 806.0.
    assert_eq!(
        grid.height_at(500_001.0, 4_099_999.0, HeightLookup::Cell)
            .unwrap(),
        806.0
    );
}

#[test]
fn float32_tiled_fixture_loads_with_size_extent_spot_height_and_no_data() {
    let options = metres(NoDataPolicy::FillMinimum);
    let (grid, info) = HeightGrid::read_geotiff_with_info(Cursor::new(FLOAT32), &options).unwrap();
    assert_eq!((grid.columns(), grid.rows()), (40, 36));
    assert_eq!(grid.min_corner(), Point2::new(600_000.0, 4_199_280.0));
    assert_eq!(grid.max_corner(), Point2::new(601_000.0, 4_200_000.0));
    assert_eq!(
        (info.sample_type.as_str(), info.tiled, info.pixel_is_point),
        ("f32", true, true)
    );
    assert_eq!((info.no_data, info.no_data_count), (Some(-9999.0), 2));
    // Hand-checked: pixel (20, 18), 800 + 102.5 + 74 + 400 = 1376.5 m (exact in f32).
    let spot = grid
        .height_at(
            600_000.0 + 20.5 * 25.0,
            4_200_000.0 - 18.5 * 20.0,
            HeightLookup::Cell,
        )
        .unwrap();
    assert_eq!(spot, 1376.5);
    // Pixel (35, 30) sits in a partial tile: 800 + 0.2 * 887.5 + 0.2 * 610 + hill term.
    let (east, south) = (35.5 * 25.0, 30.5 * 20.0);
    let r2: f64 = (east - 512.5f64).powi(2) + (south - 370.0f64).powi(2);
    let expected = 800.0 + 0.2 * east + 0.2 * south + 400.0 * (-r2 / 180_000.0).exp();
    assert_relative_eq!(
        grid.cell_height(35, 35 - 30).unwrap(),
        expected,
        max_relative = 1e-7
    );
    // No-data at image (0, 0) = grid (0, 35) and image (39, 35) = grid (39, 0).
    assert!(grid.is_no_data(0, 35) && grid.is_no_data(39, 0));
    assert_eq!(grid.cell_height(0, 35), Some(grid.min_height()));
}

#[test]
fn no_data_with_the_error_policy_is_an_error() {
    let err =
        HeightGrid::read_geotiff(Cursor::new(FLOAT32), &metres(NoDataPolicy::Error)).unwrap_err();
    assert!(matches!(err, Error::NoData { column: 39, row: 0 }), "{err}");
}

#[test]
fn fixture_converts_to_kilometres() {
    let grid = HeightGrid::read_geotiff(Cursor::new(INT16), &metres(NoDataPolicy::Error))
        .unwrap()
        .to_unit(LengthUnit::Kilometre);
    assert_eq!(grid.cell_height(32, 23), Some(1.542));
    assert_relative_eq!(grid.max_corner().x, 501.92);
}

#[test]
fn fixture_file_loads_by_path() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/dem_int16_strips.tif"
    );
    let grid = HeightGrid::load_geotiff(path, &metres(NoDataPolicy::Error)).unwrap();
    assert_eq!(grid.columns(), 64);
    assert!(matches!(
        HeightGrid::load_geotiff("/nonexistent.tif", &ReadOptions::default()),
        Err(Error::Io { path: Some(_), .. })
    ));
}

#[test]
fn tiff_without_georeference_is_an_error() {
    let mut bytes = Cursor::new(Vec::new());
    TiffEncoder::new(&mut bytes)
        .unwrap()
        .write_image::<colortype::Gray32Float>(2, 2, &[1.0, 2.0, 3.0, 4.0])
        .unwrap();
    let err = HeightGrid::read_geotiff(Cursor::new(bytes.into_inner()), &ReadOptions::default())
        .unwrap_err();
    assert!(matches!(err, Error::GeoTiffGeoreference { .. }), "{err}");
}

#[test]
fn model_transformation_is_accepted() {
    let mut bytes = Cursor::new(Vec::new());
    let mut tiff = TiffEncoder::new(&mut bytes).unwrap();
    let mut image = tiff.new_image::<colortype::GrayI16>(2, 2).unwrap();
    let m = [
        10.0, 0.0, 0.0, 1000.0, 0.0, -5.0, 0.0, 2000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    image
        .encoder()
        .write_tag(Tag::ModelTransformationTag, &m[..])
        .unwrap();
    image.write_data(&[1, 2, 3, 4]).unwrap();
    let grid =
        HeightGrid::read_geotiff(Cursor::new(bytes.into_inner()), &ReadOptions::default()).unwrap();
    assert_eq!(grid.min_corner(), Point2::new(1000.0, 1990.0));
    assert_eq!(grid.max_corner(), Point2::new(1020.0, 2000.0));
    assert_eq!(grid.cell_height(0, 1), Some(1.0));
}

#[test]
fn rgb_tiff_is_unsupported() {
    let mut bytes = Cursor::new(Vec::new());
    TiffEncoder::new(&mut bytes)
        .unwrap()
        .write_image::<colortype::RGB8>(1, 1, &[1, 2, 3])
        .unwrap();
    assert!(matches!(
        HeightGrid::read_geotiff(Cursor::new(bytes.into_inner()), &ReadOptions::default()),
        Err(Error::GeoTiffUnsupported { .. })
    ));
}

#[test]
fn not_a_tiff_is_a_tiff_error() {
    assert!(matches!(
        HeightGrid::read_geotiff(Cursor::new(b"ncols 1\n".to_vec()), &ReadOptions::default()),
        Err(Error::Tiff { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn truncated_tiffs_never_panic(cut in 0usize..FLOAT32.len(), tiled in any::<bool>()) {
        let source = if tiled { FLOAT32 } else { INT16 };
        let cut = cut.min(source.len() - 1);
        let result = HeightGrid::read_geotiff(Cursor::new(&source[..cut]), &metres(NoDataPolicy::FillMinimum));
        prop_assert!(result.is_err());
    }

    #[test]
    fn corrupted_tiffs_never_panic(edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8), tiled in any::<bool>()) {
        let mut bytes = if tiled { FLOAT32.to_vec() } else { INT16.to_vec() };
        for (index, byte) in edits {
            let at = index.index(bytes.len());
            bytes[at] = byte;
        }
        let _ = HeightGrid::read_geotiff(Cursor::new(bytes), &metres(NoDataPolicy::FillMinimum));
    }
}
