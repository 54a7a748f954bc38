//! Height grid: construction errors, lookups, edge rule, policies, statistics.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use approx::assert_relative_eq;
use proptest::prelude::*;
use skyfront_geometry::{
    Axis, Error, GridSpec, HeightGrid, HeightLookup, LengthUnit, NoDataPolicy, OutsidePolicy,
    Point2,
};

fn spec(columns: usize, rows: usize) -> GridSpec {
    GridSpec {
        columns,
        rows,
        origin: Point2::new(1.0, 2.0),
        cell_size_x: 0.5,
        cell_size_y: 0.25,
        unit: LengthUnit::Kilometre,
    }
}

/// 4 x 3 grid, value 10 row + column (row 0 south).
fn indexed() -> HeightGrid {
    let heights = (0..3)
        .flat_map(|row| (0..4).map(move |column| f64::from(10 * row + column)))
        .collect();
    HeightGrid::new(spec(4, 3), heights).unwrap()
}

#[test]
fn error_is_send_sync_static() {
    fn check<T: Send + Sync + 'static + std::error::Error>() {}
    check::<Error>();
}

#[test]
fn empty_grid_is_an_error() {
    assert!(matches!(
        HeightGrid::new(spec(0, 3), vec![]),
        Err(Error::EmptyGrid {
            columns: 0,
            rows: 3
        })
    ));
    assert!(matches!(
        HeightGrid::new(spec(2, 0), vec![]),
        Err(Error::EmptyGrid {
            columns: 2,
            rows: 0
        })
    ));
}

#[test]
fn nan_height_is_an_error_naming_the_cell() {
    let mut heights = vec![0.0; 12];
    heights[6] = f64::NAN; // row 1, column 2
    let err = HeightGrid::new(spec(4, 3), heights).unwrap_err();
    assert!(matches!(
        err,
        Error::NonFiniteHeight {
            column: 2,
            row: 1,
            ..
        }
    ));
    let mut heights = vec![0.0; 12];
    heights[11] = f64::INFINITY;
    assert!(matches!(
        HeightGrid::new(spec(4, 3), heights),
        Err(Error::NonFiniteHeight {
            column: 3,
            row: 2,
            ..
        })
    ));
}

#[test]
fn non_positive_cell_size_is_an_error() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut s = spec(2, 2);
        s.cell_size_x = bad;
        assert!(matches!(
            HeightGrid::new(s, vec![0.0; 4]),
            Err(Error::InvalidCellSize { axis: Axis::X, .. })
        ));
        let mut s = spec(2, 2);
        s.cell_size_y = bad;
        assert!(matches!(
            HeightGrid::new(s, vec![0.0; 4]),
            Err(Error::InvalidCellSize { axis: Axis::Y, .. })
        ));
    }
}

#[test]
fn non_finite_origin_is_an_error() {
    let mut s = spec(2, 2);
    s.origin.x = f64::NAN;
    assert!(matches!(s.validate(), Err(Error::InvalidExtent { .. })));
    let mut s = spec(2, 2);
    s.cell_size_y = f64::MAX;
    assert!(matches!(s.validate(), Err(Error::InvalidExtent { .. })));
}

#[test]
fn wrong_height_count_is_an_error() {
    assert!(matches!(
        HeightGrid::new(spec(4, 3), vec![0.0; 11]),
        Err(Error::HeightCountMismatch {
            expected: 12,
            found: 11
        })
    ));
}

#[test]
fn huge_grid_is_an_error() {
    assert!(matches!(
        spec(usize::MAX, 2).validate(),
        Err(Error::GridTooLarge { .. })
    ));
}

#[test]
fn extent_and_accessors() {
    let grid = indexed();
    assert_eq!(grid.min_corner(), Point2::new(1.0, 2.0));
    assert_eq!(grid.max_corner(), Point2::new(3.0, 2.75));
    assert_eq!((grid.columns(), grid.rows()), (4, 3));
    assert_eq!(grid.cell_height(3, 2), Some(23.0));
    assert_eq!(grid.cell_height(4, 0), None);
    assert!(grid.contains(3.0, 2.75) && grid.contains(1.0, 2.0));
    assert!(!grid.contains(3.000_000_1, 2.5));
}

#[test]
fn cell_lookup_inside_cells() {
    let grid = indexed();
    assert_eq!(grid.height_at(1.2, 2.1, HeightLookup::Cell).unwrap(), 0.0);
    assert_eq!(grid.height_at(2.7, 2.6, HeightLookup::Cell).unwrap(), 23.0);
    assert_eq!(grid.height_at(1.6, 2.3, HeightLookup::Cell).unwrap(), 11.0);
}

#[test]
fn cell_edge_belongs_to_the_cell_east_and_north() {
    let grid = indexed();
    // x = 1.5 is the edge between columns 0 and 1; y = 2.25 between rows 0 and 1.
    assert_eq!(grid.height_at(1.5, 2.1, HeightLookup::Cell).unwrap(), 1.0);
    assert_eq!(grid.height_at(1.2, 2.25, HeightLookup::Cell).unwrap(), 10.0);
    assert_eq!(grid.height_at(1.5, 2.25, HeightLookup::Cell).unwrap(), 11.0);
    // The west and south edges of the extent belong to the first cells.
    assert_eq!(grid.height_at(1.0, 2.0, HeightLookup::Cell).unwrap(), 0.0);
}

#[test]
fn east_and_north_extent_edges_belong_to_the_last_cells() {
    let grid = indexed();
    assert_eq!(grid.height_at(3.0, 2.1, HeightLookup::Cell).unwrap(), 3.0);
    assert_eq!(grid.height_at(1.2, 2.75, HeightLookup::Cell).unwrap(), 20.0);
    assert_eq!(grid.height_at(3.0, 2.75, HeightLookup::Cell).unwrap(), 23.0);
}

#[test]
fn edge_rule_is_exact_for_non_binary_cell_sizes() {
    // 0.2 and 0.1 are not representable: the rule is stated against origin + k dx as computed.
    let s = GridSpec {
        columns: 500,
        rows: 500,
        origin: Point2::new(0.1, -3.3),
        cell_size_x: 0.2,
        cell_size_y: 0.1,
        unit: LengthUnit::Kilometre,
    };
    let grid = HeightGrid::from_fn(s, |p| p.x).unwrap();
    for k in 1..500 {
        let x_edge = 0.1 + k as f64 * 0.2;
        let y_edge = -3.3 + k as f64 * 0.1;
        assert_eq!(
            grid.cell_of(x_edge, -3.3 + 33.5 * 0.1),
            Some((k, 33)),
            "x edge {k}"
        );
        assert_eq!(grid.cell_of(0.2, y_edge), Some((0, k)), "y edge {k}");
        let below = f64::from_bits(x_edge.to_bits() - 1);
        assert_eq!(grid.cell_of(below, 0.05).map(|c| c.0), Some(k - 1));
        let below = y_edge - y_edge.abs() * f64::EPSILON;
        if below < y_edge {
            assert_eq!(grid.cell_of(0.2, below).map(|c| c.1), Some(k - 1));
        }
    }
}

#[test]
fn outside_error_policy_is_the_default() {
    let grid = indexed();
    assert_eq!(grid.outside_policy(), OutsidePolicy::Error);
    let err = grid.height_at(0.9, 2.1, HeightLookup::Cell).unwrap_err();
    assert!(matches!(err, Error::OutsideExtent { x, .. } if x == 0.9));
    assert!(grid.height_at(1.2, 2.8, HeightLookup::Bilinear).is_err());
}

#[test]
fn a_point_a_rounding_error_outside_the_edge_counts_as_on_it() {
    // x in [1, 3], y in [2, 2.75]: the band is 1e-9 of the largest coordinate, 3e-9 in x and
    // 2.75e-9 in y. A point 1e-12 west of the west edge (a longitude round trip's error) takes
    // the edge cell; 1e-8 west is outside, under the error policy, in the lookup and in the
    // exact clearance check alike.
    let grid = indexed();
    assert_eq!(
        grid.height_at(1.0 - 1e-12, 2.1, HeightLookup::Cell)
            .unwrap(),
        0.0
    );
    assert_eq!(
        grid.height_at(3.0 + 1e-12, 2.75 + 1e-12, HeightLookup::Cell)
            .unwrap(),
        23.0
    );
    assert!(grid.height_at(1.0 - 1e-8, 2.1, HeightLookup::Cell).is_err());
    assert!(
        grid.height_at(2.0, 2.75 + 1e-8, HeightLookup::Cell)
            .is_err()
    );
    let at = |x: f64, y: f64| nalgebra::Point3::new(x, y, 100.0);
    let near = grid.exact_clearance(&at(1.0 - 1e-12, 2.1), &at(2.9, 2.6), HeightLookup::Cell);
    assert!(near.is_ok(), "{near:?}");
    let far = grid.exact_clearance(&at(1.0 - 1e-8, 2.1), &at(2.9, 2.6), HeightLookup::Cell);
    assert!(matches!(far, Err(Error::OutsideExtent { .. })), "{far:?}");
}

#[test]
fn outside_clamp_policy_uses_the_nearest_extent_point() {
    let grid = indexed().with_outside_policy(OutsidePolicy::Clamp).unwrap();
    assert_eq!(grid.height_at(-5.0, 2.1, HeightLookup::Cell).unwrap(), 0.0);
    assert_eq!(grid.height_at(9.0, 9.0, HeightLookup::Cell).unwrap(), 23.0);
    assert_eq!(
        grid.height_at(2.75, 0.0, HeightLookup::Bilinear).unwrap(),
        3.0
    );
}

#[test]
fn outside_value_policy_returns_the_value() {
    let grid = indexed()
        .with_outside_policy(OutsidePolicy::Value(-1.5))
        .unwrap();
    assert_eq!(grid.height_at(-5.0, 2.1, HeightLookup::Cell).unwrap(), -1.5);
    assert_eq!(grid.height_at(2.0, 2.5, HeightLookup::Cell).unwrap(), 22.0);
    assert!(matches!(
        indexed().with_outside_policy(OutsidePolicy::Value(f64::NAN)),
        Err(Error::NonFiniteValue { .. })
    ));
}

#[test]
fn non_finite_coordinate_is_an_error_under_every_policy() {
    for policy in [
        OutsidePolicy::Error,
        OutsidePolicy::Clamp,
        OutsidePolicy::Value(0.0),
    ] {
        let grid = indexed().with_outside_policy(policy).unwrap();
        assert!(matches!(
            grid.height_at(f64::NAN, 2.1, HeightLookup::Cell),
            Err(Error::NonFiniteCoordinate { .. })
        ));
        assert!(matches!(
            grid.height_at(1.2, f64::INFINITY, HeightLookup::Bilinear),
            Err(Error::NonFiniteCoordinate { .. })
        ));
    }
    // The fast path never panics on NaN.
    let _ = indexed().height_clamped(f64::NAN, f64::NAN, HeightLookup::Bilinear);
}

#[test]
fn bilinear_is_exact_at_nodes() {
    let grid = indexed();
    for row in 0..3 {
        for column in 0..4 {
            let centre = grid.spec().cell_centre(column, row);
            let h = grid
                .height_at(centre.x, centre.y, HeightLookup::Bilinear)
                .unwrap();
            assert_eq!(h, f64::from(10 * row as u32 + column as u32));
        }
    }
}

#[test]
fn bilinear_hand_checked_midpoint() {
    // Between centres (1.25, 2.125) [0], (1.75, 2.125) [1], (1.25, 2.375) [10], (1.75, 2.375) [11]:
    // at a quarter along x and half along y: 0.25 * 1 + 0.5 * 10 = 5.25.
    let grid = indexed();
    let h = grid.height_at(1.375, 2.25, HeightLookup::Bilinear).unwrap();
    assert_relative_eq!(h, 5.25, max_relative = 1e-15);
}

#[test]
fn bilinear_extends_constantly_in_the_outer_half_cell() {
    let grid = indexed();
    // West of the first centre (x = 1.25): as at x = 1.25.
    let at_centre = grid.height_at(1.25, 2.3, HeightLookup::Bilinear).unwrap();
    assert_eq!(
        grid.height_at(1.0, 2.3, HeightLookup::Bilinear).unwrap(),
        at_centre
    );
    assert_eq!(
        grid.height_at(3.0, 2.75, HeightLookup::Bilinear).unwrap(),
        23.0
    );
}

#[test]
fn single_cell_grid_is_constant() {
    let grid = HeightGrid::new(spec(1, 1), vec![4.5]).unwrap();
    for (x, y) in [(1.0, 2.0), (1.3, 2.2), (1.5, 2.25)] {
        assert_eq!(grid.height_at(x, y, HeightLookup::Cell).unwrap(), 4.5);
        assert_eq!(grid.height_at(x, y, HeightLookup::Bilinear).unwrap(), 4.5);
    }
}

#[test]
fn statistics_are_hand_checked() {
    let grid = indexed();
    // Values 0..3, 10..13, 20..23: mean 11.5.
    assert_eq!(grid.min_height(), 0.0);
    assert_eq!(grid.max_height(), 23.0);
    assert_relative_eq!(grid.mean_height(), 11.5, max_relative = 1e-15);
}

#[test]
fn mean_of_a_large_grid_is_accurate() {
    // 1e6 cells of 0.1 + 1e-9 i: compensated summation keeps the mean to ~1 ulp.
    let s = GridSpec {
        columns: 1000,
        rows: 1000,
        ..spec(1, 1)
    };
    let heights: Vec<f64> = (0..1_000_000).map(|i| 0.1 + 1e-9 * f64::from(i)).collect();
    let grid = HeightGrid::new(s, heights).unwrap();
    let exact = 0.1 + 1e-9 * 999_999.0 / 2.0;
    assert_relative_eq!(grid.mean_height(), exact, max_relative = 1e-14);
}

#[test]
fn no_data_error_policy_names_the_cell() {
    let mut samples = vec![Some(1.0); 12];
    samples[5] = None;
    let err = HeightGrid::from_samples(spec(4, 3), samples, NoDataPolicy::Error).unwrap_err();
    assert!(matches!(err, Error::NoData { column: 1, row: 1 }));
}

#[test]
fn no_data_fill_policies() {
    let mut samples: Vec<Option<f64>> = (0..12).map(|i| Some(f64::from(i))).collect();
    samples[0] = None;
    samples[7] = None;
    let fill = |policy| HeightGrid::from_samples(spec(4, 3), samples.clone(), policy).unwrap();
    let grid = fill(NoDataPolicy::Fill(-2.0));
    assert_eq!(grid.cell_height(0, 0), Some(-2.0));
    assert_eq!(grid.cell_height(3, 1), Some(-2.0));
    assert!(grid.is_no_data(0, 0) && grid.is_no_data(3, 1) && !grid.is_no_data(1, 0));
    assert_eq!(grid.no_data_count(), 2);
    assert_eq!(fill(NoDataPolicy::FillMinimum).cell_height(0, 0), Some(1.0));
    assert_eq!(
        fill(NoDataPolicy::FillMaximum).cell_height(3, 1),
        Some(11.0)
    );
    assert!(matches!(
        HeightGrid::from_samples(spec(2, 1), vec![None, None], NoDataPolicy::FillMaximum),
        Err(Error::AllNoData)
    ));
    assert!(matches!(
        HeightGrid::from_samples(
            spec(2, 1),
            vec![None, Some(1.0)],
            NoDataPolicy::Fill(f64::NAN)
        ),
        Err(Error::NonFiniteValue { .. })
    ));
    assert!(matches!(
        HeightGrid::from_samples(
            spec(2, 1),
            vec![Some(f64::NAN), Some(1.0)],
            NoDataPolicy::FillMinimum
        ),
        Err(Error::NonFiniteHeight {
            column: 0,
            row: 0,
            ..
        })
    ));
}

#[test]
fn unit_conversion_scales_extent_and_heights() {
    let grid = indexed().to_unit(LengthUnit::Metre);
    assert_eq!(grid.unit(), LengthUnit::Metre);
    assert_eq!(grid.max_corner(), Point2::new(3000.0, 2750.0));
    assert_eq!(grid.max_height(), 23_000.0);
    assert_eq!(
        grid.height_at(1600.0, 2300.0, HeightLookup::Cell).unwrap(),
        11_000.0
    );
    assert_relative_eq!(LengthUnit::Foot.factor_to(LengthUnit::Metre), 0.3048);
}

#[cfg(feature = "serde")]
#[test]
fn enums_and_spec_serialize() {
    let spec = GridSpec::default();
    let text = serde_json::to_string(&spec).unwrap();
    assert_eq!(serde_json::from_str::<GridSpec>(&text).unwrap(), spec);
    let policy: OutsidePolicy = serde_json::from_str(r#"{"value": 0.25}"#).unwrap();
    assert_eq!(policy, OutsidePolicy::Value(0.25));
    let lookup: HeightLookup = serde_json::from_str(r#""bilinear""#).unwrap();
    assert_eq!(lookup, HeightLookup::Bilinear);
    let no_data: NoDataPolicy = serde_json::from_str(r#""fill_maximum""#).unwrap();
    assert_eq!(no_data, NoDataPolicy::FillMaximum);
}

fn arbitrary_grid() -> impl Strategy<Value = HeightGrid> {
    (
        1usize..7,
        1usize..7,
        0.1f64..3.0,
        0.1f64..3.0,
        -5.0f64..5.0,
        -5.0f64..5.0,
    )
        .prop_flat_map(|(columns, rows, dx, dy, x0, y0)| {
            proptest::collection::vec(-2.0f64..4.0, columns * rows).prop_map(move |heights| {
                let s = GridSpec {
                    columns,
                    rows,
                    origin: Point2::new(x0, y0),
                    cell_size_x: dx,
                    cell_size_y: dy,
                    unit: LengthUnit::Kilometre,
                };
                HeightGrid::new(s, heights).unwrap()
            })
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn bilinear_lies_within_its_four_corners(grid in arbitrary_grid(), u in 0.0f64..=1.0, v in 0.0f64..=1.0) {
        let (min, max) = (grid.min_corner(), grid.max_corner());
        let x = min.x + u * (max.x - min.x);
        let y = min.y + v * (max.y - min.y);
        let h = grid.height_at(x, y, HeightLookup::Bilinear).unwrap();
        // The four centres around (x, y), found independently of the library's indexing.
        let s = grid.spec();
        let around = |p: f64, o: f64, d: f64, n: usize| {
            let mut low = 0;
            for i in 0..n {
                if o + (i as f64 + 0.5) * d <= p { low = i; }
            }
            (low, (low + 1).min(n - 1))
        };
        let (i0, i1) = around(x, s.origin.x, s.cell_size_x, s.columns);
        let (j0, j1) = around(y, s.origin.y, s.cell_size_y, s.rows);
        let corners = [(i0, j0), (i1, j0), (i0, j1), (i1, j1)].map(|(i, j)| grid.cell_height(i, j).unwrap());
        let low = corners.iter().copied().fold(f64::INFINITY, f64::min);
        let high = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        prop_assert!(h >= low - 1e-12 && h <= high + 1e-12, "{h} not in [{low}, {high}]");
    }

    #[test]
    fn bilinear_is_exact_on_planes(
        columns in 2usize..9, rows in 2usize..9, a in -3.0f64..3.0, b in -1.0f64..1.0, c in -1.0f64..1.0,
        u in 0.0f64..=1.0, v in 0.0f64..=1.0,
    ) {
        let s = GridSpec { columns, rows, origin: Point2::new(-1.0, 3.0), cell_size_x: 0.7, cell_size_y: 1.3, unit: LengthUnit::Kilometre };
        let plane = |x: f64, y: f64| a + b * x + c * y;
        let grid = HeightGrid::from_fn(s, |p| plane(p.x, p.y)).unwrap();
        // Between the first and last centres, where every point has four nodes around it.
        let first = s.cell_centre(0, 0);
        let last = s.cell_centre(columns - 1, rows - 1);
        let x = first.x + u * (last.x - first.x);
        let y = first.y + v * (last.y - first.y);
        let h = grid.height_at(x, y, HeightLookup::Bilinear).unwrap();
        prop_assert!((h - plane(x, y)).abs() < 1e-12);
    }

    #[test]
    fn clamped_fast_path_matches_height_at_inside(grid in arbitrary_grid(), u in 0.0f64..=1.0, v in 0.0f64..=1.0) {
        let (min, max) = (grid.min_corner(), grid.max_corner());
        let x = min.x + u * (max.x - min.x);
        let y = min.y + v * (max.y - min.y);
        for lookup in [HeightLookup::Cell, HeightLookup::Bilinear] {
            prop_assert_eq!(grid.height_at(x, y, lookup).unwrap(), grid.height_clamped(x, y, lookup));
        }
    }
}
