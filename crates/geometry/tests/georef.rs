//! Real places: CRSs, WKT, GeoKeys, the local frame against geodesics, the real DEM fixture,
//! resampling.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Cursor;
use std::path::Path;

use approx::assert_relative_eq;
use geographiclib_rs::{Geodesic, InverseGeodesic};
use proptest::prelude::*;
use skyfront_geometry::{
    Crs, CrsTransform, Dem, Error, Extent, GridSpec, HeightGrid, HeightLookup, Hemisphere,
    LengthUnit, LocalFrame, NoDataPolicy, Point2, ReadOptions, Resampling, dem_info,
};
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

#[test]
fn epsg_codes_parse_and_print() {
    assert_eq!("EPSG:4326".parse::<Crs>().unwrap(), Crs::WGS84);
    assert_eq!(
        " epsg:4258 ".parse::<Crs>().unwrap(),
        Crs::Geographic { epsg: 4258 }
    );
    assert_eq!("OGC:CRS84".parse::<Crs>().unwrap(), Crs::WGS84);
    assert_eq!(
        "urn:ogc:def:crs:EPSG::32759".parse::<Crs>().unwrap(),
        Crs::Utm {
            epsg: 32759,
            zone: 59,
            hemisphere: Hemisphere::South
        }
    );
    assert_eq!(
        Crs::from_epsg(25832).unwrap().name(),
        "ETRS89 / UTM zone 32N"
    );
    assert_eq!(Crs::from_epsg(3857).unwrap(), Crs::WebMercator);
    assert_eq!(Crs::from_epsg(32633).unwrap().to_string(), "EPSG:32633");
    for bad in ["EPSG:4267", "EPSG:32661", "EPSG:32600", "4326", "WGS84"] {
        match bad.parse::<Crs>() {
            Err(Error::UnsupportedCrs { crs, .. }) => {
                assert!(
                    bad.contains(crs.trim_start_matches("EPSG:")),
                    "{bad} -> {crs}"
                );
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
}

#[test]
fn crs_serde_is_the_epsg_string() {
    let crs: Crs = serde_json::from_str("\"EPSG:32633\"").unwrap();
    assert_eq!(serde_json::to_string(&crs).unwrap(), "\"EPSG:32633\"");
    assert!(serde_json::from_str::<Crs>("\"EPSG:27700\"").is_err());
}

#[test]
fn common_wkt_cases_are_read() {
    let cases = [
        // ESRI .prj of a geographic grid.
        (
            r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]"#,
            4326,
        ),
        // GDAL's WKT1 with authorities: the top-level one decides.
        (
            r#"PROJCS["WGS 84 / UTM zone 33N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563,AUTHORITY["EPSG","7030"]],AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433],AUTHORITY["EPSG","4326"]],PROJECTION["Transverse_Mercator"],PARAMETER["central_meridian",15],UNIT["metre",1],AUTHORITY["EPSG","32633"]]"#,
            32633,
        ),
        // ESRI's UTM, no authority.
        (
            r#"PROJCS["WGS_1984_UTM_Zone_59S",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",10000000.0],PARAMETER["Central_Meridian",171.0],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]"#,
            32759,
        ),
        (
            r#"PROJCS["ETRS_1989_UTM_Zone_32N",GEOGCS["GCS_ETRS_1989",DATUM["D_ETRS_1989",SPHEROID["GRS_1980",6378137.0,298.257222101]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],UNIT["Meter",1.0]]"#,
            25832,
        ),
        (
            r#"PROJCS["WGS_1984_Web_Mercator_Auxiliary_Sphere",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Mercator_Auxiliary_Sphere"],UNIT["Meter",1.0]]"#,
            3857,
        ),
        // WKT2 with an ID.
        (
            r#"GEOGCRS["WGS 84",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,298.257223563,LENGTHUNIT["metre",1]]],CS[ellipsoidal,2],AXIS["geodetic latitude (Lat)",north,ORDER[1]],AXIS["geodetic longitude (Lon)",east,ORDER[2]],ANGLEUNIT["degree",0.0174532925199433],ID["EPSG",4326]]"#,
            4326,
        ),
    ];
    for (wkt, epsg) in cases {
        assert_eq!(Crs::from_wkt(wkt).unwrap().epsg(), epsg, "{wkt}");
    }
}

#[test]
fn unsupported_or_malformed_wkt_is_an_error_naming_it() {
    let nad27 = r#"GEOGCS["GCS_North_American_1927",DATUM["D_North_American_1927",SPHEROID["Clarke_1866",6378206.4,294.9786982]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]"#;
    match Crs::from_wkt(nad27) {
        Err(Error::UnsupportedCrs { crs, .. }) => assert!(crs.contains("GCS_North_American_1927")),
        other => panic!("{other:?}"),
    }
    let osgb = r#"PROJCS["OSGB 1936 / British National Grid",GEOGCS["OSGB 1936"],AUTHORITY["EPSG","27700"]]"#;
    match Crs::from_wkt(osgb) {
        Err(Error::UnsupportedCrs { crs, .. }) => assert!(crs.contains("27700"), "{crs}"),
        other => panic!("{other:?}"),
    }
    for bad in ["", "GEOGCS[", "GEOGCS[\"x\"", "[1,2]", "GEOGCS[\"a\"] junk"] {
        assert!(
            matches!(Crs::from_wkt(bad), Err(Error::UnsupportedCrs { .. })),
            "{bad}"
        );
    }
    let deep = "A[".repeat(10_000);
    assert!(Crs::from_wkt(&deep).is_err());
}

proptest! {
    #[test]
    fn wkt_never_panics(text in ".{0,200}") {
        let _ = Crs::from_wkt(&text);
    }
}

/// Reference values from pyproj 3.7 (PROJ 9), `Transformer.from_crs(..., always_xy=True)`.
#[test]
fn utm_and_web_mercator_match_pyproj() {
    let utm33 = CrsTransform::new(Crs::from_epsg(32633).unwrap()).unwrap();
    let p = utm33.from_wgs84(15.0, 52.0).unwrap();
    assert_relative_eq!(p.x, 500_000.0, epsilon = 1e-6);
    assert_relative_eq!(p.y, 5_761_038.212_590_415, epsilon = 1e-6);
    let p = utm33.from_wgs84(13.4, 52.52).unwrap();
    assert_relative_eq!(p.x, 391_440.032_070_279_24, epsilon = 1e-6);
    assert_relative_eq!(p.y, 5_820_079.666_872_611, epsilon = 1e-6);
    let back = utm33.to_wgs84(p.x, p.y).unwrap();
    assert_relative_eq!(back.x, 13.4, epsilon = 1e-10);
    assert_relative_eq!(back.y, 52.52, epsilon = 1e-10);
    let utm59s = CrsTransform::new(Crs::from_epsg(32759).unwrap()).unwrap();
    let p = utm59s.from_wgs84(172.6, -43.5).unwrap();
    assert_relative_eq!(p.x, 629_351.833_645_130_5, epsilon = 1e-6);
    assert_relative_eq!(p.y, 5_182_415.220_092_040_5, epsilon = 1e-6);
    let web = CrsTransform::new(Crs::WebMercator).unwrap();
    let p = web.from_wgs84(8.5, 46.5).unwrap();
    assert_relative_eq!(p.x, 946_215.671_742_825_4, epsilon = 1e-6);
    assert_relative_eq!(p.y, 5_860_839.829_947_802, epsilon = 1e-6);
    let back = web.to_wgs84(p.x, p.y).unwrap();
    assert_relative_eq!(back.y, 46.5, epsilon = 1e-12);
    assert!(matches!(
        web.from_wgs84(0.0, 86.0),
        Err(Error::Projection { .. })
    ));
    assert!(matches!(
        utm33.from_wgs84(15.0, 91.0),
        Err(Error::GeographicOutOfRange { .. })
    ));
}

/// The European and French grids and World Mercator against pyproj 3.7 (PROJ 9),
/// `Transformer.from_crs(4326, code, always_xy=True)` (PROJ applies no datum shift between
/// ETRS89 or RGF93 and WGS84 here: its "RGF93 v1 to WGS 84 (1)" is the null transformation).
#[test]
fn european_grids_and_world_mercator_match_pyproj() {
    // (code, name, [(longitude, latitude, x, y); 2])
    type Case = (u32, &'static str, [(f64, f64, f64, f64); 2]);
    let cases: [Case; 4] = [
        (
            3035,
            "ETRS89-extended / LAEA Europe",
            [
                (2.35, 48.85, 3_760_536.822_902_320_4, 2_888_771.020_950_191),
                (24.9, 60.2, 5_142_477.848_940_32, 4_208_976.225_700_719),
            ],
        ),
        (
            3034,
            "ETRS89-extended / LCC Europe",
            [
                (10.0, 52.0, 4_000_000.0, 2_800_000.0),
                (
                    2.35,
                    48.85,
                    3_458_504.693_855_139_4,
                    2_489_652.491_541_790_3,
                ),
            ],
        ),
        (
            2154,
            "RGF93 v1 / Lambert-93",
            [
                (-1.55, 47.2, 355_732.089_656_044_44, 6_687_666.973_004_261),
                (7.26, 43.7, 1_043_310.291_397_457_5, 6_298_259.445_601_230_5),
            ],
        ),
        (
            3395,
            "WGS 84 / World Mercator",
            [
                (2.35, 48.85, 261_600.803_364_192_9, 6_217_256.085_318_084),
                (-84.2, 36.6, -9_373_101.124_793_636, 4_358_020.003_433_231),
            ],
        ),
    ];
    for (code, name, points) in cases {
        let crs: Crs = format!("EPSG:{code}").parse().unwrap();
        assert_eq!(crs, Crs::from_epsg(code).unwrap());
        assert_eq!(crs.to_string(), format!("EPSG:{code}"));
        assert_eq!(crs.name(), name);
        assert!(!crs.is_geographic());
        assert_eq!(crs.horizontal_unit(), "metre");
        let transform = CrsTransform::new(crs).unwrap();
        for (lon, lat, x, y) in points {
            let p = transform.from_wgs84(lon, lat).unwrap();
            assert!(
                (p.x - x).abs() < 1e-6 && (p.y - y).abs() < 1e-6,
                "EPSG:{code} ({lon}, {lat}): {p:?} against ({x}, {y})"
            );
            let back = transform.to_wgs84(x, y).unwrap();
            assert!(
                (back.x - lon).abs() < 1e-10 && (back.y - lat).abs() < 1e-10,
                "EPSG:{code} back: {back:?} against ({lon}, {lat})"
            );
        }
    }
    // World Mercator has no pole.
    let mercator = CrsTransform::new(Crs::from_epsg(3395).unwrap()).unwrap();
    assert!(mercator.from_wgs84(0.0, 90.0).is_err());
    // The .prj of each, as GDAL (with an authority) and ESRI (by name) write them.
    let wkt = [
        (
            r#"PROJCS["ETRS89-extended / LAEA Europe",GEOGCS["ETRS89",DATUM["European_Terrestrial_Reference_System_1989",SPHEROID["GRS 1980",6378137,298.257222101]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Lambert_Azimuthal_Equal_Area"],PARAMETER["latitude_of_center",52],PARAMETER["longitude_of_center",10],PARAMETER["false_easting",4321000],PARAMETER["false_northing",3210000],UNIT["metre",1],AUTHORITY["EPSG","3035"]]"#,
            3035,
        ),
        (
            r#"PROJCS["ETRS_1989_LAEA",GEOGCS["GCS_ETRS_1989",DATUM["D_ETRS_1989",SPHEROID["GRS_1980",6378137.0,298.257222101]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Lambert_Azimuthal_Equal_Area"],PARAMETER["False_Easting",4321000.0],PARAMETER["False_Northing",3210000.0],PARAMETER["Central_Meridian",10.0],PARAMETER["Latitude_Of_Origin",52.0],UNIT["Meter",1.0]]"#,
            3035,
        ),
        (
            r#"PROJCS["RGF_1993_Lambert_93",GEOGCS["GCS_RGF_1993",DATUM["D_RGF_1993",SPHEROID["GRS_1980",6378137.0,298.257222101]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Lambert_Conformal_Conic"],PARAMETER["False_Easting",700000.0],PARAMETER["False_Northing",6600000.0],PARAMETER["Central_Meridian",3.0],PARAMETER["Standard_Parallel_1",49.0],PARAMETER["Standard_Parallel_2",44.0],PARAMETER["Latitude_Of_Origin",46.5],UNIT["Meter",1.0]]"#,
            2154,
        ),
        (
            r#"PROJCS["WGS_1984_World_Mercator",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Mercator"],UNIT["Meter",1.0]]"#,
            3395,
        ),
    ];
    for (text, code) in wkt {
        assert_eq!(Crs::from_wkt(text).unwrap().epsg(), code, "{text}");
    }
}

/// The frame's planar lengths against Karney's geodesics (geographiclib-rs): within 1e-4
/// relative across a 100 km space, and the documented `x^2 / (2 R^2)` growth.
#[test]
fn local_frame_lengths_agree_with_geodesics() {
    let geodesic = Geodesic::wgs84();
    for (lon0, lat0) in [
        (8.5, 46.5),
        (-84.25, 36.59),
        (150.0, -33.9),
        (20.0, 69.0),
        (0.0, 0.0),
    ] {
        let frame = LocalFrame::new(lon0, lat0, LengthUnit::Metre).unwrap();
        let origin = frame.from_wgs84(lon0, lat0).unwrap();
        assert!(origin.coords.norm() < 1e-6, "{origin:?}");
        let mut worst: f64 = 0.0;
        // Segments between points of a 100 km x 100 km box around the centre.
        let corners = [
            (-50e3, -50e3),
            (50e3, -50e3),
            (50e3, 50e3),
            (-50e3, 50e3),
            (0.0, 0.0),
            (0.0, 50e3),
            (25e3, -10e3),
        ];
        for (i, a) in corners.iter().enumerate() {
            for b in &corners[i + 1..] {
                let ga = frame.to_wgs84(a.0, a.1).unwrap();
                let gb = frame.to_wgs84(b.0, b.1).unwrap();
                let s: f64 = geodesic.inverse(ga.y, ga.x, gb.y, gb.x);
                let planar = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
                worst = worst.max((planar / s - 1.0).abs());
            }
        }
        assert!(worst < 1e-4, "({lon0}, {lat0}): {worst}");
        assert!(worst <= frame.scale_error_at(50e3) * 1.05, "{worst}");
    }
}

#[test]
fn local_frame_units_and_round_trip() {
    let km = LocalFrame::new(-84.25, 36.59, LengthUnit::Kilometre).unwrap();
    let m = LocalFrame::new(-84.25, 36.59, LengthUnit::Metre).unwrap();
    let (a, b) = (
        km.from_wgs84(-84.1, 36.7).unwrap(),
        m.from_wgs84(-84.1, 36.7).unwrap(),
    );
    assert_relative_eq!(a.x * 1000.0, b.x, max_relative = 1e-14);
    assert_relative_eq!(a.y * 1000.0, b.y, max_relative = 1e-14);
    let back = km.to_wgs84(a.x, a.y).unwrap();
    assert_relative_eq!(back.x, -84.1, epsilon = 1e-12);
    assert_relative_eq!(back.y, 36.7, epsilon = 1e-12);
    assert!(LocalFrame::new(0.0, 89.5, LengthUnit::Metre).is_err());
    assert!(matches!(
        km.from_wgs84(0.0, f64::NAN),
        Err(Error::GeographicOutOfRange { .. })
    ));
}

/// The real DEM (matplotlib's Jacksboro fault sample, see fixtures/README.md).
#[test]
fn real_dem_fixture_reads_with_its_prj_and_figures() {
    let info = dem_info(fixture("jacksboro_dem.asc"), LengthUnit::Metre, None).unwrap();
    assert_eq!(info.crs, Some(Crs::WGS84));
    assert_eq!((info.columns, info.rows), (403, 344));
    assert_relative_eq!(info.extent.x_min, -84.41375, epsilon = 1e-12);
    assert_relative_eq!(info.extent.y_max, 36.732_916_666_666_67, epsilon = 1e-9);
    let wgs84 = info.wgs84_extent.unwrap();
    assert_eq!(wgs84, info.extent);
    // Printed by the conversion script from the npz.
    assert_eq!((info.min_height, info.max_height), (236.0, 1076.0));
    assert_relative_eq!(info.mean_height, 531.0312, epsilon = 1e-4);
    assert_eq!(info.no_data_count, 0);
    // One cell at the centre latitude, by geodesics (pyproj's Geod gives 74.573 m, 92.475 m).
    let geodesic = Geodesic::wgs84();
    let lat = info.extent.centre().y;
    let s_x: f64 = geodesic.inverse(lat, -84.25, lat, -84.25 + 1.0 / 1200.0);
    let s_y: f64 = geodesic.inverse(lat - 1.0 / 2400.0, -84.25, lat + 1.0 / 2400.0, -84.25);
    assert_relative_eq!(info.cell_size_metres[0], s_x, max_relative = 1e-6);
    assert_relative_eq!(info.cell_size_metres[1], s_y, max_relative = 1e-6);
    assert_relative_eq!(s_x, 74.573, epsilon = 1e-3);
    // A crs that contradicts the sidecar is refused, naming the sidecar.
    match Dem::load(
        fixture("jacksboro_dem.asc"),
        &ReadOptions::default(),
        Some(Crs::from_epsg(32616).unwrap()),
    ) {
        Err(Error::CrsMismatch { file, .. }) => assert!(file.ends_with("jacksboro_dem.prj")),
        other => panic!("{other:?}"),
    }
}

fn geo_grid(columns: usize, rows: usize, height: impl Fn(f64, f64) -> f64) -> HeightGrid {
    let spec = GridSpec {
        columns,
        rows,
        origin: Point2::new(8.0, 46.0),
        cell_size_x: 0.01,
        cell_size_y: 0.01,
        unit: LengthUnit::Metre,
    };
    HeightGrid::from_fn(spec, |p| height(p.x, p.y)).unwrap()
}

#[test]
fn bilinear_resampling_is_exact_on_a_plane_in_longitude_latitude() {
    let plane = |lon: f64, lat: f64| 500.0 + 3000.0 * (lon - 8.0) + 1000.0 * (lat - 46.0);
    let dem = Dem::new(geo_grid(60, 40, plane), Some(Crs::WGS84));
    let frame = LocalFrame::new(8.3, 46.2, LengthUnit::Kilometre).unwrap();
    let region = Extent {
        x_min: -15.0,
        x_max: 15.0,
        y_min: -10.0,
        y_max: 10.0,
    };
    let grid = dem
        .resample(&frame, &region, 0.5, Resampling::Bilinear)
        .unwrap();
    assert_eq!((grid.columns(), grid.rows()), (60, 40));
    assert_eq!(grid.unit(), LengthUnit::Kilometre);
    for (column, row) in [(0, 0), (59, 39), (30, 7), (12, 33)] {
        let c = grid.spec().cell_centre(column, row);
        let g = frame.to_wgs84(c.x, c.y).unwrap();
        // Heights in km now.
        assert_relative_eq!(
            grid.cell_height(column, row).unwrap(),
            plane(g.x, g.y) / 1000.0,
            max_relative = 1e-9
        );
    }
}

#[test]
fn maximum_resampling_never_lies_below_the_terrain() {
    let bumpy = |lon: f64, lat: f64| 800.0 + 300.0 * (40.0 * lon).sin() * (55.0 * lat).cos();
    let source = geo_grid(60, 40, bumpy);
    let dem = Dem::new(source.clone(), Some(Crs::WGS84));
    let frame = LocalFrame::new(8.3, 46.2, LengthUnit::Metre).unwrap();
    let region = Extent {
        x_min: -15e3,
        x_max: 15e3,
        y_min: -10e3,
        y_max: 10e3,
    };
    let grid = dem
        .resample(&frame, &region, 400.0, Resampling::Maximum)
        .unwrap();
    // Every point of a new cell sees terrain (cell lookup) no higher than the cell's value.
    let spec = *grid.spec();
    for row in (0..spec.rows).step_by(3) {
        for column in (0..spec.columns).step_by(3) {
            let value = grid.cell_height(column, row).unwrap();
            for (fx, fy) in [
                (0.0, 0.0),
                (0.999, 0.0),
                (0.5, 0.5),
                (0.0, 0.999),
                (0.999, 0.999),
            ] {
                let x = spec.origin.x + (column as f64 + fx) * spec.cell_size_x;
                let y = spec.origin.y + (row as f64 + fy) * spec.cell_size_y;
                let g = frame.to_wgs84(x, y).unwrap();
                let below = source.height_at(g.x, g.y, HeightLookup::Cell).unwrap();
                assert!(value >= below, "({column}, {row}): {value} < {below}");
            }
        }
    }
    assert!(grid.max_height() <= source.max_height());
}

#[test]
fn resampling_outside_the_dem_or_without_crs_is_an_error() {
    let dem = Dem::new(geo_grid(10, 10, |_, _| 1.0), Some(Crs::WGS84));
    let frame = LocalFrame::new(8.05, 46.05, LengthUnit::Metre).unwrap();
    let too_big = Extent {
        x_min: -10e3,
        x_max: 10e3,
        y_min: -1e3,
        y_max: 1e3,
    };
    for method in [Resampling::Maximum, Resampling::Bilinear] {
        assert!(matches!(
            dem.resample(&frame, &too_big, 100.0, method),
            Err(Error::OutsideExtent { .. })
        ));
    }
    let bare = Dem::new(geo_grid(10, 10, |_, _| 1.0), None);
    assert!(matches!(
        bare.resample(&frame, &too_big, 100.0, Resampling::Maximum),
        Err(Error::MissingCrs { .. })
    ));
}

/// A 4 x 3 float32 GeoTIFF in memory with the given tags.
fn tiff_with(
    scale: Option<[f64; 3]>,
    tiepoint: Option<[f64; 6]>,
    transform: Option<[f64; 16]>,
    keys: &[u16],
) -> Vec<u8> {
    let mut bytes = Cursor::new(Vec::new());
    let mut tiff = TiffEncoder::new(&mut bytes).unwrap();
    let mut image = tiff.new_image::<colortype::Gray32Float>(4, 3).unwrap();
    let tags = image.encoder();
    if let Some(scale) = scale {
        tags.write_tag(Tag::ModelPixelScaleTag, &scale[..]).unwrap();
    }
    if let Some(tiepoint) = tiepoint {
        tags.write_tag(Tag::ModelTiepointTag, &tiepoint[..])
            .unwrap();
    }
    if let Some(transform) = transform {
        tags.write_tag(Tag::ModelTransformationTag, &transform[..])
            .unwrap();
    }
    if !keys.is_empty() {
        let mut directory = vec![1u16, 1, 0, (keys.len() / 2) as u16];
        for pair in keys.chunks(2) {
            directory.extend_from_slice(&[pair[0], 0, 1, pair[1]]);
        }
        tags.write_tag(Tag::GeoKeyDirectoryTag, &directory[..])
            .unwrap();
    }
    // Image row r, column c holds 10 r + c.
    let data: Vec<f32> = (0..3)
        .flat_map(|r| (0..4).map(move |c| (10 * r + c) as f32))
        .collect();
    image.write_data(&data).unwrap();
    bytes.into_inner()
}

fn read(bytes: Vec<u8>) -> skyfront_geometry::Result<(HeightGrid, skyfront_geometry::GeoTiffInfo)> {
    HeightGrid::read_geotiff_with_info(
        Cursor::new(bytes),
        &ReadOptions::new(LengthUnit::Metre, NoDataPolicy::Error),
    )
}

#[test]
fn geokeys_give_the_crs() {
    let scale = Some([0.001, 0.001, 0.0]);
    let tie = Some([0.0, 0.0, 0.0, -84.4, 36.7, 0.0]);
    // Geographic 4326, PixelIsArea.
    let (_, info) = read(tiff_with(scale, tie, None, &[1024, 2, 1025, 1, 2048, 4326])).unwrap();
    assert_eq!(info.crs, Some(Crs::WGS84));
    // A user-defined geographic CRS on the WGS84 datum.
    let (_, info) = read(tiff_with(
        scale,
        tie,
        None,
        &[1024, 2, 2048, 32767, 2050, 6326],
    ))
    .unwrap();
    assert_eq!(info.crs, Some(Crs::WGS84));
    // UTM 33N with metres.
    let (_, info) = read(tiff_with(
        scale,
        tie,
        None,
        &[1024, 1, 3072, 32633, 3076, 9001],
    ))
    .unwrap();
    assert_eq!(info.crs, Some(Crs::from_epsg(32633).unwrap()));
    // No GeoKeys: no crs.
    let (_, info) = read(tiff_with(scale, tie, None, &[])).unwrap();
    assert_eq!(info.crs, None);
    // Unsupported: named.
    for (keys, needle) in [
        (&[1024u16, 1, 3072, 27700][..], "27700"),
        (&[1024, 1, 3072, 32767][..], "ProjectedCSTypeGeoKey"),
        (&[1024, 2, 2048, 4267][..], "4267"),
        (&[1024, 1, 3072, 32633, 3076, 9002][..], "9002"),
        (&[1024, 3][..], "GTModelTypeGeoKey"),
    ] {
        match read(tiff_with(scale, tie, None, keys)) {
            Err(Error::UnsupportedCrs { crs, .. }) => assert!(crs.contains(needle), "{crs}"),
            other => panic!("{keys:?}: {other:?}"),
        }
    }
}

#[test]
fn south_up_and_north_up_images_give_the_same_grid() {
    // North-up: first image row at the top (y = 300), 100 m pixels.
    let north = tiff_with(
        None,
        None,
        Some([
            100.0, 0.0, 0.0, 1000.0, 0.0, -100.0, 0.0, 300.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            1.0,
        ]),
        &[],
    );
    let (north_grid, info) = read(north).unwrap();
    assert!(!info.south_up);
    // South-up: first image row at the bottom (y = 0), so image row r is grid row r.
    let south = tiff_with(
        None,
        None,
        Some([
            100.0, 0.0, 0.0, 1000.0, 0.0, 100.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]),
        &[],
    );
    let (south_grid, info) = read(south).unwrap();
    assert!(info.south_up);
    assert_eq!(north_grid.min_corner(), south_grid.min_corner());
    assert_eq!(north_grid.max_corner(), Point2::new(1400.0, 300.0));
    // The southern grid row: image row 2 north-up, image row 0 south-up.
    assert_eq!(north_grid.cell_height(1, 0), Some(21.0));
    assert_eq!(south_grid.cell_height(1, 0), Some(1.0));
    // A negative ModelPixelScale y is south-up too.
    let (grid, info) = read(tiff_with(
        Some([100.0, -100.0, 0.0]),
        Some([0.0, 0.0, 0.0, 1000.0, 0.0, 0.0]),
        None,
        &[],
    ))
    .unwrap();
    assert!(info.south_up);
    assert_eq!(grid.min_corner(), Point2::new(1000.0, 0.0));
    assert_eq!(grid.cell_height(3, 2), Some(23.0));
}

proptest! {
    /// Frame -> WGS84 -> frame returns the point (to a micrometre) anywhere within 150 km of
    /// centres up to 80 degrees of latitude.
    #[test]
    fn local_frame_round_trips(
        lon0 in -180.0..180.0f64,
        lat0 in -80.0..80.0f64,
        x in -150e3..150e3f64,
        y in -150e3..150e3f64,
    ) {
        let frame = LocalFrame::new(lon0, lat0, LengthUnit::Metre).unwrap();
        let g = frame.to_wgs84(x, y).unwrap();
        let back = frame.from_wgs84(g.x, g.y).unwrap();
        prop_assert!((back.x - x).abs() < 1e-6 && (back.y - y).abs() < 1e-6, "{back:?}");
    }

    /// UTM -> WGS84 -> UTM returns the point within its zone.
    #[test]
    fn utm_round_trips(zone in 1u32..=60, south in any::<bool>(), dlon in -3.0..3.0f64, lat in 0.0..80.0f64) {
        let code = if south { 32700 } else { 32600 } + zone;
        let transform = CrsTransform::new(Crs::from_epsg(code).unwrap()).unwrap();
        let lon = -180.0 + 6.0 * f64::from(zone - 1) + 3.0 + dlon;
        let lat = if south { -lat } else { lat };
        let p = transform.from_wgs84(lon, lat).unwrap();
        let g = transform.to_wgs84(p.x, p.y).unwrap();
        let lon_back = if g.x - lon > 180.0 { g.x - 360.0 } else if lon - g.x > 180.0 { g.x + 360.0 } else { g.x };
        prop_assert!((lon_back - lon).abs() < 1e-9 && (g.y - lat).abs() < 1e-9, "{g:?}");
    }
}

// ---- issue 26: no silent misreading of a CRS ----------------------------------------------

/// The reason of an unsupported-CRS error.
fn unsupported_reason(result: skyfront_geometry::Result<Crs>) -> String {
    match result {
        Err(Error::UnsupportedCrs { reason, .. }) => reason,
        other => panic!("expected an unsupported crs, got {other:?}"),
    }
}

#[test]
fn wkt_of_another_prime_meridian_or_unit_is_refused_not_read_as_greenwich_degrees() {
    // The NTF (Paris) geographic CRS in grads, as IGN writes it.
    let paris = r#"GEOGCS["NTF (Paris)",DATUM["Nouvelle_Triangulation_Francaise_Paris",SPHEROID["Clarke 1880 (IGN)",6378249.2,293.4660212936269]],PRIMEM["Paris",2.5969213],UNIT["grad",0.01570796326794897]]"#;
    let reason = unsupported_reason(Crs::from_wkt(paris));
    assert!(
        reason.contains("prime meridian \"Paris\" at 2.5969213 is not greenwich"),
        "{reason}"
    );
    // A WGS 84 name (and even an EPSG code) with Paris or grads is refused as well.
    let wgs84_paris = r#"GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Paris",2.33722917],UNIT["degree",0.0174532925199433],AUTHORITY["EPSG","4326"]]"#;
    assert!(unsupported_reason(Crs::from_wkt(wgs84_paris)).contains("not greenwich"));
    let wgs84_grad = r#"GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Grad",0.01570796326794897]]"#;
    let reason = unsupported_reason(Crs::from_wkt(wgs84_grad));
    assert!(reason.contains("angular unit \"Grad\""), "{reason}");
    assert!(reason.contains("is not the degree"), "{reason}");
    // WKT2: the angular unit on the axes.
    let wkt2 = r#"GEOGCRS["WGS 84",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,298.257223563,LENGTHUNIT["metre",1]]],CS[ellipsoidal,2],AXIS["latitude",north,ANGLEUNIT["grad",0.0157079632679]],AXIS["longitude",east,ANGLEUNIT["grad",0.0157079632679]]]"#;
    assert!(unsupported_reason(Crs::from_wkt(wkt2)).contains("not the degree"));
    // A projected CRS in US feet, and one whose base CRS is on Paris.
    let feet = r#"PROJCS["WGS_1984_UTM_Zone_17N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],UNIT["Foot_US",0.3048006096012192]]"#;
    let reason = unsupported_reason(Crs::from_wkt(feet));
    assert!(reason.contains("linear unit \"Foot_US\""), "{reason}");
    let utm_paris = r#"PROJCS["WGS_1984_UTM_Zone_31N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Paris",2.33722917],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],UNIT["Meter",1.0]]"#;
    assert!(unsupported_reason(Crs::from_wkt(utm_paris)).contains("not greenwich"));
}

#[test]
fn a_geokey_given_twice_is_read_only_when_both_agree() {
    let scale = Some([0.001, 0.001, 0.0]);
    let tie = Some([0.0, 0.0, 0.0, -84.4, 36.7, 0.0]);
    match read(tiff_with(
        scale,
        tie,
        None,
        &[1024, 2, 2048, 4326, 2048, 4258],
    )) {
        Err(Error::UnsupportedCrs { crs, reason }) => {
            assert_eq!(crs, "geotiff GeoKey 2048");
            assert!(
                reason.contains("given twice, as 4326 and as 4258"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    let (_, info) = read(tiff_with(
        scale,
        tie,
        None,
        &[1024, 2, 2048, 4326, 2048, 4326],
    ))
    .unwrap();
    assert_eq!(info.crs, Some(Crs::WGS84));
    // A prime meridian other than Greenwich (8903, Paris) is refused; Greenwich is read.
    match read(tiff_with(
        scale,
        tie,
        None,
        &[1024, 2, 2048, 4326, 2051, 8903],
    )) {
        Err(Error::UnsupportedCrs { crs, .. }) => assert!(crs.contains("GeogPrimeMeridianGeoKey")),
        other => panic!("{other:?}"),
    }
    let (_, info) = read(tiff_with(
        scale,
        tie,
        None,
        &[1024, 2, 2048, 4326, 2051, 8901],
    ))
    .unwrap();
    assert_eq!(info.crs, Some(Crs::WGS84));
}

#[test]
fn an_error_quoting_a_huge_wkt_quotes_a_short_excerpt() {
    for text in [
        "X".repeat(1 << 20),
        format!("GEOGCS[\"a\",{}", "B".repeat(1 << 20)),
    ] {
        let message = Crs::from_wkt(&text).unwrap_err().to_string();
        assert!(
            message.len() < 200,
            "{} bytes: {}",
            message.len(),
            &message[..200]
        );
    }
}

#[test]
fn the_pole_message_names_the_frames_real_limit() {
    let error = LocalFrame::new(10.0, 89.5, LengthUnit::Metre).unwrap_err();
    assert!(matches!(error, Error::NearPole { .. }), "{error:?}");
    assert_eq!(
        error.to_string(),
        "latitude 89.5 of the planning space's centre (longitude 10) is too close to a pole: \
         the local frame needs a centre within [-89, 89] degrees of latitude"
    );
    assert_eq!(skyfront_geometry::MAX_FRAME_LATITUDE, 89.0);
    assert!(LocalFrame::new(10.0, -89.0, LengthUnit::Metre).is_ok());
}

#[test]
fn extents_across_the_antimeridian_are_refused_in_those_words() {
    use skyfront_geometry::check_no_antimeridian;
    check_no_antimeridian("the dem's extent", 179.0, 180.0).unwrap();
    check_no_antimeridian("the dem's extent", -180.0, 180.0).unwrap();
    for (west, east) in [(179.0, 181.0), (-181.0, -179.0), (179.9, -179.9)] {
        let message = check_no_antimeridian("the dem's extent", west, east)
            .unwrap_err()
            .to_string();
        assert!(message.contains("across the antimeridian"), "{message}");
        assert!(
            message.starts_with(&format!(
                "the dem's extent runs from longitude {west} to {east}"
            )),
            "{message}"
        );
    }
}

/// The `huge_tiff` of tests/limits.rs as a georeferenced float32 image whose one strip is
/// 4 bytes long: the declared raster passes the cell limit, its data is missing.
fn declared_float_tiff(width: u32, height: u32) -> Vec<u8> {
    // Entries: tag, type, count, value or offset (doubles after the IFD).
    let doubles_at: u32 = 16 + 2 + 12 * 12 + 4;
    let entries: [(u16, u16, u32, u32); 12] = [
        (256, 4, 1, width),
        (257, 4, 1, height),
        (258, 3, 1, 32),
        (259, 3, 1, 1),
        (262, 3, 1, 1),
        (273, 4, 1, doubles_at + 9 * 8),
        (277, 3, 1, 1),
        (278, 4, 1, height),
        (279, 4, 1, 4),
        (339, 3, 1, 3),
        (33550, 12, 3, doubles_at),
        (33922, 12, 6, doubles_at + 3 * 8),
    ];
    let mut bytes = b"II*\0".to_vec();
    bytes.extend(16u32.to_le_bytes());
    bytes.resize(16, 0);
    bytes.extend((entries.len() as u16).to_le_bytes());
    for (tag, kind, count, value) in entries {
        bytes.extend(tag.to_le_bytes());
        bytes.extend(kind.to_le_bytes());
        bytes.extend(count.to_le_bytes());
        if kind == 3 {
            bytes.extend((value as u16).to_le_bytes());
            bytes.extend([0, 0]);
        } else {
            bytes.extend(value.to_le_bytes());
        }
    }
    bytes.extend(0u32.to_le_bytes());
    assert_eq!(bytes.len() as u32, doubles_at);
    for v in [
        30.0f64,
        30.0,
        0.0,
        0.0,
        0.0,
        0.0,
        500_000.0,
        4_000_000.0,
        0.0,
    ] {
        bytes.extend(v.to_le_bytes());
    }
    bytes.extend(1.0f32.to_le_bytes());
    bytes
}

#[test]
fn the_decoder_takes_rasters_up_to_the_documented_cell_limit() {
    // 8193 x 8193 float32 cells (6.7e7 < 1e8, 268 MB decoded) passed the cell limit and were
    // refused by the tiff crate's default 256 MiB ("decoder limits exceeded"): now they reach
    // the decoding of the strip, which is missing here.
    let bytes = declared_float_tiff(8193, 8193);
    let error = HeightGrid::read_geotiff(Cursor::new(bytes), &ReadOptions::default()).unwrap_err();
    let message = error.to_string();
    assert!(!message.contains("limits"), "{message}");
    // A small image of the same layout decodes: the file is a valid float32 GeoTIFF.
    let grid = HeightGrid::read_geotiff(
        Cursor::new(declared_float_tiff(1, 1)),
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(grid.cell_height(0, 0), Some(1.0));
}

/// `Dem::digest` against FNV-1a 64 computed independently (Python, byte by byte, in
/// crates/geometry/tests/fixtures): the `.asc` followed by its `.prj`, a GeoTIFF alone; a
/// missing file is an error naming it.
#[test]
fn dem_digests_are_fnv1a64_of_the_file_and_its_sidecar() {
    assert_eq!(
        Dem::digest(fixture("jacksboro_dem.asc")).unwrap(),
        "fnv1a64:9a3062db33cf3ac8"
    );
    assert_eq!(
        Dem::digest(fixture("dem_int16_strips.tif")).unwrap(),
        "fnv1a64:703d441f13771a60"
    );
    let missing = fixture("no_such_dem.tif");
    let message = Dem::digest(&missing).unwrap_err().to_string();
    assert!(message.contains("no_such_dem.tif"), "{message}");
}
