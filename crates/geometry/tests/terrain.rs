//! Procedural terrain: the paper's default terrain, rasterisation, the random generator.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use approx::assert_relative_eq;
use skyfront_geometry::{
    CellSampling, Error, GaussianPeak, GridSpec, HeightGrid, HeightLookup, LengthUnit, PeakTerrain,
    Point2, RandomTerrainParams,
};

#[test]
fn gaussian_peak_is_hand_checked() {
    let peak = GaussianPeak {
        centre: Point2::new(1.0, 2.0),
        height: 2.0,
        spread_x: 1.0,
        spread_y: 2.0,
    };
    assert_eq!(peak.height_at(Point2::new(1.0, 2.0)), 2.0);
    // u = 1, v = 1: 2 exp(-1) = 0.7357588823428847.
    assert_relative_eq!(
        peak.height_at(Point2::new(2.0, 4.0)),
        0.735_758_882_342_884_7,
        max_relative = 1e-15
    );
}

#[test]
fn paper_terrain_has_the_documented_shape() {
    let grid = HeightGrid::paper_default();
    assert_eq!((grid.columns(), grid.rows()), (500, 500));
    assert_eq!(grid.min_corner(), Point2::new(0.0, 0.0));
    assert_eq!(grid.max_corner(), Point2::new(100.0, 100.0));
    assert_eq!(grid.unit(), LengthUnit::Kilometre);
    assert!(
        grid.max_height() > 2.55 && grid.max_height() < 2.65,
        "{}",
        grid.max_height()
    );
    assert!(grid.min_height() >= 0.10);
    assert!(grid.max_height() < 7.0);
}

#[test]
fn paper_start_and_target_clear_terrain_plus_h_min() {
    let grid = HeightGrid::paper_default();
    for lookup in [HeightLookup::Cell, HeightLookup::Bilinear] {
        for (x, y) in [(0.0, 0.0), (100.0, 100.0)] {
            let h = grid.height_at(x, y, lookup).unwrap();
            assert!(0.5 >= h + 0.05, "({x}, {y}) terrain {h}");
        }
    }
}

#[test]
fn paper_terrain_mean_is_pinned() {
    // Value stability: h_avg of the default terrain (libm exp may differ in the last bits).
    let grid = HeightGrid::paper_default();
    assert_relative_eq!(
        grid.mean_height(),
        0.482_495_836_000_727_7,
        max_relative = 1e-9
    );
}

#[test]
fn paper_terrain_blocks_a_low_straight_flight() {
    let grid = HeightGrid::paper_default();
    let c = grid
        .exact_clearance(
            &skyfront_geometry::Point3::new(0.0, 0.0, 0.5),
            &skyfront_geometry::Point3::new(100.0, 100.0, 0.5),
            HeightLookup::Cell,
        )
        .unwrap();
    assert!(c.minimum < 0.0);
}

#[test]
fn maximum_sampling_is_close_to_the_true_cell_maximum() {
    let terrain = PeakTerrain::paper();
    let spec = GridSpec::default();
    let grid = HeightGrid::paper_default();
    // Cells on peak flanks (steepest) and at summits.
    for (column, row) in [
        (110, 310),
        (118, 300),
        (260, 150),
        (390, 290),
        (275, 275),
        (100, 100),
    ] {
        let (x0, y0) = (column as f64 * 0.2, row as f64 * 0.2);
        let mut fine = f64::NEG_INFINITY;
        for a in 0..=40 {
            for b in 0..=40 {
                let p = Point2::new(x0 + 0.2 * a as f64 / 40.0, y0 + 0.2 * b as f64 / 40.0);
                fine = fine.max(terrain.height_at(p));
            }
        }
        let cell = grid.cell_height(column, row).unwrap();
        assert!(
            cell <= fine + 1e-12 && fine - cell < 1e-4,
            "cell ({column}, {row}): {cell} vs {fine}"
        );
        let _ = spec;
    }
}

#[test]
fn centre_sampling_is_the_centre_value() {
    let terrain = PeakTerrain::paper();
    let spec = GridSpec {
        columns: 20,
        rows: 10,
        cell_size_x: 5.0,
        cell_size_y: 10.0,
        ..GridSpec::default()
    };
    let grid = terrain.rasterize(&spec, CellSampling::Centre).unwrap();
    let centre = spec.cell_centre(7, 3);
    assert_eq!(grid.cell_height(7, 3).unwrap(), terrain.height_at(centre));
    let max = terrain.rasterize(&spec, CellSampling::Maximum).unwrap();
    assert!(
        max.heights()
            .iter()
            .zip(grid.heights())
            .all(|(m, c)| m >= c)
    );
}

#[test]
fn invalid_terrain_parameters_are_errors() {
    let mut terrain = PeakTerrain::paper();
    terrain.peaks[2].spread_x = 0.0;
    assert!(matches!(
        terrain.rasterize(&GridSpec::default(), CellSampling::Centre),
        Err(Error::InvalidParameter {
            name: "peak.spread_x",
            ..
        })
    ));
    let params = RandomTerrainParams {
        spread_min: -1.0,
        ..RandomTerrainParams::default()
    };
    assert!(matches!(
        params.validate(),
        Err(Error::InvalidParameter {
            name: "spread_min",
            ..
        })
    ));
    let params = RandomTerrainParams {
        peak_height_max: 0.5,
        ..RandomTerrainParams::default()
    };
    assert!(matches!(
        params.validate(),
        Err(Error::InvalidParameter {
            name: "peak_height_max",
            ..
        })
    ));
}

#[test]
fn random_terrain_is_reproducible_by_seed() {
    let params = RandomTerrainParams {
        grid: GridSpec {
            columns: 40,
            rows: 30,
            cell_size_x: 2.5,
            cell_size_y: 10.0 / 3.0,
            ..GridSpec::default()
        },
        ..RandomTerrainParams::default()
    };
    let a = params.generate_seeded(7).unwrap();
    let b = params.generate_seeded(7).unwrap();
    let c = params.generate_seeded(8).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.heights(), c.heights());
    // Heights lie between the base's lowest level and the base top plus all peaks.
    let top = params.base_level + params.base_amplitude + 6.0 * params.peak_height_max;
    assert!(a.min_height() >= params.base_level && a.max_height() <= top);
    let terrain = params
        .generate_terrain(
            &mut <rand_xoshiro::Xoshiro256PlusPlus as rand::SeedableRng>::seed_from_u64(7),
        )
        .unwrap();
    assert_eq!(terrain.peaks.len(), 6);
    assert!(
        terrain
            .peaks
            .iter()
            .all(|p| (1.0..=2.4).contains(&p.height))
    );
}

/// A typo in any scenario-facing struct is an error that names the unknown key, never a
/// silently ignored field.
#[cfg(feature = "serde")]
#[test]
fn unknown_keys_are_rejected() {
    let mut grid = serde_json::to_value(GridSpec::default()).unwrap();
    grid["cell_sise_x"] = 0.5.into();
    let error = serde_json::from_value::<GridSpec>(grid).unwrap_err();
    assert!(error.to_string().contains("cell_sise_x"), "{error}");

    let mut surface = serde_json::to_value(PeakTerrain::paper()).unwrap();
    surface["base_levle"] = 0.5.into();
    let error = serde_json::from_value::<PeakTerrain>(surface).unwrap_err();
    assert!(error.to_string().contains("base_levle"), "{error}");

    let mut peak = serde_json::to_value(PeakTerrain::paper().peaks[0]).unwrap();
    peak["spread"] = 1.0.into();
    let error = serde_json::from_value::<GaussianPeak>(peak).unwrap_err();
    assert!(error.to_string().contains("spread"), "{error}");

    let mut params = serde_json::to_value(RandomTerrainParams::default()).unwrap();
    params["peaks"] = 3.into();
    let error = serde_json::from_value::<RandomTerrainParams>(params).unwrap_err();
    assert!(error.to_string().contains("peaks"), "{error}");

    let error =
        serde_json::from_str::<skyfront_geometry::ReadOptions>(r#"{"unti": "metre"}"#).unwrap_err();
    assert!(error.to_string().contains("unti"), "{error}");
}
