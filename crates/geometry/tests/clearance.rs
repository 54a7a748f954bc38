//! Segment clearance: sampled (the paper's) against exact, on planes, bumps, saddles, edges and
//! outside the extent.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use approx::assert_relative_eq;
use proptest::prelude::*;
use skyfront_geometry::{
    ClearanceMethod, Error, GridSpec, HeightGrid, HeightLookup, LengthUnit, MaxPyramid,
    OutsidePolicy, Point2, Point3,
};

const LOOKUPS: [HeightLookup; 2] = [HeightLookup::Cell, HeightLookup::Bilinear];

fn spec(columns: usize, rows: usize, dx: f64, dy: f64) -> GridSpec {
    GridSpec {
        columns,
        rows,
        origin: Point2::new(0.0, 0.0),
        cell_size_x: dx,
        cell_size_y: dy,
        unit: LengthUnit::Kilometre,
    }
}

/// Dense sampling of `altitude - height` with `height_at` (the independent reference).
fn dense_minimum(
    grid: &HeightGrid,
    a: &Point3<f64>,
    b: &Point3<f64>,
    lookup: HeightLookup,
    n: usize,
) -> f64 {
    (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            let p = a + (b - a) * t;
            p.z - grid.height_at(p.x, p.y, lookup).unwrap()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn flat_terrain_both_methods_agree() {
    let grid = HeightGrid::new(spec(5, 4, 1.0, 1.0), vec![0.3; 20]).unwrap();
    let a = Point3::new(0.2, 3.9, 1.0);
    let b = Point3::new(4.8, 0.1, 0.6);
    for lookup in LOOKUPS {
        let exact = grid.exact_clearance(&a, &b, lookup).unwrap();
        let sampled = grid.sampled_clearance(&a, &b, 10, lookup).unwrap();
        assert_relative_eq!(exact.minimum, 0.3, max_relative = 1e-12);
        assert_relative_eq!(sampled.minimum, 0.3, max_relative = 1e-12);
        assert_eq!(exact.parameter, 1.0);
        assert_eq!(exact.point, b);
        assert_eq!(exact.terrain_height, 0.3);
    }
}

#[test]
fn exact_finds_a_bump_the_samples_miss() {
    // Three columns of 1 km; the middle is 2 km high. A segment crossing it at 1 km altitude
    // with 2 parts samples x = 0.25, 1.5 (on it) ... with 1 part only the ends: both low.
    let grid = HeightGrid::new(spec(3, 1, 1.0, 1.0), vec![0.0, 2.0, 0.0]).unwrap();
    let a = Point3::new(0.5, 0.5, 1.0);
    let b = Point3::new(2.5, 0.5, 1.0);
    let sampled = grid
        .sampled_clearance(&a, &b, 1, HeightLookup::Cell)
        .unwrap();
    let exact = grid.exact_clearance(&a, &b, HeightLookup::Cell).unwrap();
    assert!(sampled.clears(0.05));
    assert!(!exact.clears(0.05));
    assert_relative_eq!(exact.minimum, -1.0);
    assert_eq!(exact.terrain_height, 2.0);
    // It enters the high cell at x = 1, t = 0.25.
    assert_relative_eq!(exact.parameter, 0.25, max_relative = 1e-12);
}

#[test]
fn exact_bilinear_finds_an_interior_minimum() {
    // 2 x 2 nodes with a saddle: h = 1 + 2 fx fy - fx - fy (corners 1, 0, 0, 1); along the
    // diagonal fx = fy = s at constant altitude z the clearance is z - (1 - 2 s + 2 s^2),
    // minimal at s = 1/2: z - 1/2... that is a maximum of h? h(1/2) = 1/2, the minimum of h.
    // Use the anti-diagonal instead: fx = s, fy = 1 - s: h = 1 + 2 s (1 - s) - 1 = 2 s - 2 s^2,
    // maximal (0.5) at s = 1/2, so the clearance z - h is minimal inside the patch.
    let grid = HeightGrid::new(spec(2, 2, 1.0, 1.0), vec![1.0, 0.0, 0.0, 1.0]).unwrap();
    // Centres at 0.5 and 1.5: the anti-diagonal from (0.5, 1.5) to (1.5, 0.5).
    let a = Point3::new(0.5, 1.5, 1.0);
    let b = Point3::new(1.5, 0.5, 1.0);
    let exact = grid
        .exact_clearance(&a, &b, HeightLookup::Bilinear)
        .unwrap();
    assert_relative_eq!(exact.minimum, 0.5, max_relative = 1e-12);
    assert_relative_eq!(exact.parameter, 0.5, max_relative = 1e-12);
    // Two parts sample the vertex; one part (ends only) does not.
    let ends = grid
        .sampled_clearance(&a, &b, 1, HeightLookup::Bilinear)
        .unwrap();
    assert_relative_eq!(ends.minimum, 1.0);
    let dense = dense_minimum(&grid, &a, &b, HeightLookup::Bilinear, 100_000);
    assert!((exact.minimum - dense).abs() < 1e-9);
}

#[test]
fn a_point_on_a_cell_edge_counts_for_both_cells() {
    // Column 0 high, column 1 low; a segment along the shared edge x = 1 sees the high cell,
    // although the point lookup's edge rule gives the low (eastern) one.
    let grid = HeightGrid::new(spec(2, 2, 1.0, 1.0), vec![3.0, 0.0, 3.0, 0.0]).unwrap();
    let a = Point3::new(1.0, 0.2, 1.0);
    let b = Point3::new(1.0, 1.8, 1.0);
    let exact = grid.exact_clearance(&a, &b, HeightLookup::Cell).unwrap();
    let sampled = grid
        .sampled_clearance(&a, &b, 10, HeightLookup::Cell)
        .unwrap();
    assert_eq!(exact.minimum, -2.0);
    assert_eq!(sampled.minimum, 1.0);
    // A segment that only touches a high cell's corner sees it as well.
    let grid = HeightGrid::new(spec(2, 2, 1.0, 1.0), vec![0.0, 5.0, 0.0, 0.0]).unwrap();
    let a = Point3::new(0.5, 1.5, 1.0);
    let b = Point3::new(1.0, 1.0, 1.0); // ends on the corner of cell (1, 0)
    assert_eq!(
        grid.exact_clearance(&a, &b, HeightLookup::Cell)
            .unwrap()
            .minimum,
        -4.0
    );
}

#[test]
fn bilinear_plane_sampled_and_exact_agree() {
    let s = spec(6, 5, 0.8, 1.1);
    let grid = HeightGrid::from_fn(s, |p| 0.4 + 0.1 * p.x - 0.05 * p.y).unwrap();
    let a = Point3::new(0.5, 0.7, 1.2);
    let b = Point3::new(4.3, 4.9, 0.9);
    let exact = grid
        .exact_clearance(&a, &b, HeightLookup::Bilinear)
        .unwrap();
    let sampled = grid
        .sampled_clearance(&a, &b, 10, HeightLookup::Bilinear)
        .unwrap();
    let closed_form = [a, b]
        .map(|p| p.z - (0.4 + 0.1 * p.x - 0.05 * p.y))
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert_relative_eq!(exact.minimum, closed_form, max_relative = 1e-12);
    assert_relative_eq!(sampled.minimum, closed_form, max_relative = 1e-12);
}

#[test]
fn outside_error_policy_rejects_an_outside_end_point() {
    let grid = HeightGrid::new(spec(2, 2, 1.0, 1.0), vec![0.0; 4]).unwrap();
    let inside = Point3::new(0.5, 0.5, 1.0);
    let outside = Point3::new(2.5, 0.5, 1.0);
    for lookup in LOOKUPS {
        assert!(matches!(
            grid.exact_clearance(&inside, &outside, lookup),
            Err(Error::OutsideExtent { x, .. }) if x == 2.5
        ));
        assert!(matches!(
            grid.sampled_clearance(&inside, &outside, 4, lookup),
            Err(Error::OutsideExtent { .. })
        ));
    }
}

#[test]
fn outside_value_policy_applies_beyond_the_extent() {
    let grid = HeightGrid::new(spec(2, 2, 1.0, 1.0), vec![0.0; 4])
        .unwrap()
        .with_outside_policy(OutsidePolicy::Value(4.0))
        .unwrap();
    let a = Point3::new(1.0, 1.0, 2.0);
    let b = Point3::new(5.0, 1.0, 2.0);
    let exact = grid.exact_clearance(&a, &b, HeightLookup::Cell).unwrap();
    assert_eq!(exact.minimum, -2.0);
    // It leaves the extent at x = 2, t = 0.25.
    assert_relative_eq!(exact.parameter, 0.25);
    // Entirely outside.
    let far = grid
        .exact_clearance(
            &Point3::new(-5.0, -5.0, 1.0),
            &Point3::new(-1.0, -3.0, 6.0),
            HeightLookup::Bilinear,
        )
        .unwrap();
    assert_eq!(far.minimum, -3.0);
}

#[test]
fn invalid_inputs_are_errors() {
    let grid = HeightGrid::new(spec(2, 2, 1.0, 1.0), vec![0.0; 4]).unwrap();
    let a = Point3::new(0.5, 0.5, 1.0);
    assert!(matches!(
        grid.sampled_clearance(&a, &a, 0, HeightLookup::Cell),
        Err(Error::InvalidParts {
            parts: 0,
            minimum: 1
        })
    ));
    let nan = Point3::new(f64::NAN, 0.5, 1.0);
    assert!(matches!(
        grid.exact_clearance(&a, &nan, HeightLookup::Cell),
        Err(Error::NonFinitePoint { .. })
    ));
    assert!(matches!(
        grid.path_clearance(&[a], ClearanceMethod::Exact, HeightLookup::Cell),
        Err(Error::TooFewNodes { found: 1 })
    ));
}

#[test]
fn degenerate_segment_is_its_point() {
    let grid = HeightGrid::new(spec(2, 2, 1.0, 1.0), vec![0.0, 1.0, 2.0, 3.0]).unwrap();
    let p = Point3::new(1.5, 1.5, 4.0);
    for lookup in LOOKUPS {
        let exact = grid.exact_clearance(&p, &p, lookup).unwrap();
        assert_eq!(
            exact.minimum,
            4.0 - grid.height_at(1.5, 1.5, lookup).unwrap()
        );
    }
}

#[test]
fn path_clearance_names_the_lowest_segment() {
    let grid = HeightGrid::paper_default();
    let nodes = [
        Point3::new(0.0, 0.0, 0.5),
        Point3::new(10.0, 40.0, 3.0),
        Point3::new(22.0, 62.0, 2.0), // over the 2.6 km summit
        Point3::new(100.0, 100.0, 0.5),
    ];
    for method in [ClearanceMethod::Exact, ClearanceMethod::default()] {
        let path = grid
            .path_clearance(&nodes, method, HeightLookup::Cell)
            .unwrap();
        assert!(path.segment == 1 || path.segment == 2);
        assert!(path.clearance.minimum < 0.0);
    }
}

fn arbitrary_grid() -> impl Strategy<Value = HeightGrid> {
    (1usize..9, 1usize..9, 0.2f64..2.0, 0.2f64..2.0).prop_flat_map(|(columns, rows, dx, dy)| {
        proptest::collection::vec(0.0f64..3.0, columns * rows)
            .prop_map(move |heights| HeightGrid::new(spec(columns, rows, dx, dy), heights).unwrap())
    })
}

fn point_in(grid: &HeightGrid, u: f64, v: f64, z: f64) -> Point3<f64> {
    let (min, max) = (grid.min_corner(), grid.max_corner());
    Point3::new(min.x + u * (max.x - min.x), min.y + v * (max.y - min.y), z)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The exact check is at least as strict as the sampled one: whatever exact reports clear,
    /// sampled reports clear; whatever sampled reports blocked, exact reports blocked. (The
    /// converse fails: samples can miss a bump, see `exact_finds_a_bump_the_samples_miss`.)
    /// The tolerance covers rounding where a sample falls within an ulp of a cell edge.
    #[test]
    fn sampled_is_never_stricter_than_exact(
        grid in arbitrary_grid(),
        (ua, va, za) in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
        (ub, vb, zb) in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
        parts in 1usize..20,
    ) {
        let a = point_in(&grid, ua, va, za);
        let b = point_in(&grid, ub, vb, zb);
        for lookup in LOOKUPS {
            let exact = grid.exact_clearance(&a, &b, lookup).unwrap();
            let sampled = grid.sampled_clearance(&a, &b, parts, lookup).unwrap();
            prop_assert!(sampled.minimum >= exact.minimum - 1e-9, "{lookup:?}: sampled {} < exact {}", sampled.minimum, exact.minimum);
            let h_min = 0.05;
            prop_assert!(!exact.clears(h_min) || sampled.clears(h_min - 1e-9));
        }
    }

    /// The exact minimum is attained: it matches the clearance recomputed at its own point,
    /// and dense sampling never goes below it.
    #[test]
    fn exact_minimum_is_consistent_with_dense_sampling(
        grid in arbitrary_grid(),
        (ua, va, za) in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
        (ub, vb, zb) in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
    ) {
        let a = point_in(&grid, ua, va, za);
        let b = point_in(&grid, ub, vb, zb);
        let n = 2000;
        for lookup in LOOKUPS {
            let exact = grid.exact_clearance(&a, &b, lookup).unwrap();
            let dense = dense_minimum(&grid, &a, &b, lookup, n);
            prop_assert!(exact.minimum <= dense + 1e-9);
            prop_assert!((exact.point.z - exact.terrain_height - exact.minimum).abs() < 1e-9);
        }
        // Bilinear is continuous: dense sampling converges to the exact minimum, within the
        // Lipschitz constant times the sampling step.
        let s = grid.spec();
        let relief = grid.max_height() - grid.min_height();
        let gradient = relief * (1.0 / s.cell_size_x + 1.0 / s.cell_size_y);
        let length = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
        let slope = gradient * length + (b.z - a.z).abs();
        let exact = grid.exact_clearance(&a, &b, HeightLookup::Bilinear).unwrap();
        let dense = dense_minimum(&grid, &a, &b, HeightLookup::Bilinear, n);
        prop_assert!(dense - exact.minimum <= slope / n as f64 + 1e-9, "dense {dense} exact {}", exact.minimum);
    }

    /// On planes (bilinear, inside the centres) and on flat ground (cell), both agree.
    #[test]
    fn both_agree_on_planes(
        columns in 2usize..9, rows in 2usize..9,
        (c0, cx, cy) in (-1.0f64..1.0, -0.3f64..0.3, -0.3f64..0.3),
        (ua, va, za) in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
        (ub, vb, zb) in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
        parts in 1usize..12,
    ) {
        let s = spec(columns, rows, 0.9, 0.6);
        let plane = HeightGrid::from_fn(s, |p| c0 + cx * p.x + cy * p.y).unwrap();
        let first = s.cell_centre(0, 0);
        let last = s.cell_centre(columns - 1, rows - 1);
        let at = |u: f64, v: f64, z: f64| Point3::new(first.x + u * (last.x - first.x), first.y + v * (last.y - first.y), z);
        let (a, b) = (at(ua, va, za), at(ub, vb, zb));
        let exact = plane.exact_clearance(&a, &b, HeightLookup::Bilinear).unwrap();
        let sampled = plane.sampled_clearance(&a, &b, parts, HeightLookup::Bilinear).unwrap();
        prop_assert!((exact.minimum - sampled.minimum).abs() < 1e-9);
        let flat = HeightGrid::new(s, vec![c0; columns * rows]).unwrap();
        let (a, b) = (point_in(&flat, ua, va, za), point_in(&flat, ub, vb, zb));
        let exact = flat.exact_clearance(&a, &b, HeightLookup::Cell).unwrap();
        let sampled = flat.sampled_clearance(&a, &b, parts, HeightLookup::Cell).unwrap();
        prop_assert!((exact.minimum - sampled.minimum).abs() < 1e-12);
    }

    /// Segments that leave the extent, under the clamp and value policies.
    #[test]
    fn outside_policies_keep_exact_no_weaker_than_sampled(
        grid in arbitrary_grid(),
        (ua, va, za) in (-1.0f64..=2.0, -1.0f64..=2.0, 0.0f64..4.0),
        (ub, vb, zb) in (-1.0f64..=2.0, -1.0f64..=2.0, 0.0f64..4.0),
        value in 0.0f64..3.0,
    ) {
        let a = point_in(&grid, ua, va, za);
        let b = point_in(&grid, ub, vb, zb);
        for policy in [OutsidePolicy::Clamp, OutsidePolicy::Value(value)] {
            let grid = grid.clone().with_outside_policy(policy).unwrap();
            for lookup in LOOKUPS {
                let exact = grid.exact_clearance(&a, &b, lookup).unwrap();
                let sampled = grid.sampled_clearance(&a, &b, 13, lookup).unwrap();
                let dense = dense_minimum(&grid, &a, &b, lookup, 1000);
                prop_assert!(sampled.minimum >= exact.minimum - 1e-9);
                prop_assert!(dense >= exact.minimum - 1e-9);
            }
        }
    }
}

proptest! {
    /// The heights of one ground projection, reused at other altitudes, give the sampled
    /// clearance bit for bit.
    #[test]
    fn sampled_clearance_from_heights_is_the_sampled_clearance(
        x0 in 0.0..100.0f64, y0 in 0.0..100.0f64, x1 in 0.0..100.0f64, y1 in 0.0..100.0f64,
        z0 in -1.0..5.0f64, z1 in -1.0..5.0f64, parts in 1usize..20,
    ) {
        let grid = HeightGrid::paper_default();
        let (start, end) = (Point3::new(x0, y0, z0), Point3::new(x1, y1, z1));
        let mut heights = Vec::new();
        grid.sampled_heights(
            &Point3::new(x0, y0, 0.0), &Point3::new(x1, y1, 0.0), parts, HeightLookup::Cell, &mut heights,
        ).unwrap();
        prop_assert_eq!(heights.len(), parts + 1);
        let reused = HeightGrid::sampled_clearance_from_heights(&start, &end, &heights).unwrap();
        let direct = grid.sampled_clearance(&start, &end, parts, HeightLookup::Cell).unwrap();
        prop_assert_eq!(reused.minimum.to_bits(), direct.minimum.to_bits());
        prop_assert_eq!(reused.parameter.to_bits(), direct.parameter.to_bits());
        prop_assert_eq!(reused, direct);
    }
}

#[test]
fn sampled_clearance_from_too_few_heights_is_an_error() {
    let p = Point3::new(1.0, 1.0, 1.0);
    assert!(matches!(
        HeightGrid::sampled_clearance_from_heights(&p, &p, &[0.5]),
        Err(skyfront_geometry::Error::InvalidParts {
            parts: 0,
            minimum: 1
        })
    ));
}

/// A grid large enough for several pyramid levels (up to 70 x 70 cells, so 3 levels), with
/// heights on a coarse lattice so that equal heights and segments along lines occur.
fn pyramid_grid() -> impl Strategy<Value = HeightGrid> {
    (
        1usize..70,
        1usize..70,
        0.2f64..2.0,
        0.2f64..2.0,
        any::<bool>(),
    )
        .prop_flat_map(|(columns, rows, dx, dy, lattice)| {
            proptest::collection::vec(0.0f64..3.0, columns * rows).prop_map(move |heights| {
                let heights = if lattice {
                    heights.iter().map(|h| (h * 2.0).round() / 2.0).collect()
                } else {
                    heights
                };
                HeightGrid::new(spec(columns, rows, dx, dy), heights).unwrap()
            })
        })
}

/// The pyramid check against the cell walk: the same minimum wherever it is below the floor
/// (bit for bit for the cell lookup, to 1e-12 relative for bilinear patches), and elsewhere a
/// bound the check proved: at least the floor, at most the walk's minimum.
fn assert_floored_is_exact(
    grid: &HeightGrid,
    pyramids: &[MaxPyramid; 2],
    a: &Point3<f64>,
    b: &Point3<f64>,
    floor: f64,
) -> Result<(), TestCaseError> {
    for (lookup, pyramid) in LOOKUPS.into_iter().zip(pyramids) {
        let exact = grid.exact_clearance(a, b, lookup).unwrap().minimum;
        let fast = grid.exact_clearance_floored(pyramid, a, b, floor).unwrap();
        // The same minimum to rounding: the bilinear walk restarted at a block line can reach
        // a cell's end a few ulps off the uninterrupted walk; the cell check walks the plain
        // walk's own pieces.
        let tolerance = match lookup {
            HeightLookup::Cell => 0.0,
            HeightLookup::Bilinear => 1e-12 * exact.abs().max(1.0),
        };
        if exact < floor && lookup == HeightLookup::Cell {
            prop_assert_eq!(
                (floor - fast).to_bits(),
                (floor - exact).to_bits(),
                "{:?}: {} vs {}",
                lookup,
                fast,
                exact
            );
        } else if exact < floor {
            prop_assert!(
                (fast - exact).abs() <= tolerance,
                "{lookup:?}: {fast} vs {exact}"
            );
        } else {
            prop_assert!(
                fast >= floor && fast <= exact + tolerance,
                "{lookup:?}: {fast} vs {exact}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn the_pyramid_check_is_the_exact_check_below_the_floor(
        grid in pyramid_grid(),
        (ua, va, za) in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
        (ub, vb, zb) in (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..4.0),
        floor in -1.0f64..2.0,
        snap in any::<bool>(),
    ) {
        // Snapped to the cell lattice: segments through corners and along lines.
        let (ua, va, ub, vb) = if snap {
            let s = grid.spec();
            let q = |u: f64, n: usize| (u * n as f64).round() / n as f64;
            (q(ua, s.columns), q(va, s.rows), q(ub, s.columns), q(vb, s.rows))
        } else {
            (ua, va, ub, vb)
        };
        let a = point_in(&grid, ua, va, za);
        let b = point_in(&grid, ub, vb, zb);
        let pyramids = LOOKUPS.map(|lookup| MaxPyramid::new(&grid, lookup));
        assert_floored_is_exact(&grid, &pyramids, &a, &b, floor)?;
        for policy in [OutsidePolicy::Clamp, OutsidePolicy::Value(1.5)] {
            let grid = grid.clone().with_outside_policy(policy).unwrap();
            let pyramids = LOOKUPS.map(|lookup| MaxPyramid::new(&grid, lookup));
            let (c, d) = (point_in(&grid, ua * 1.6 - 0.3, va, za), point_in(&grid, ub, vb * 1.6 - 0.3, zb));
            assert_floored_is_exact(&grid, &pyramids, &c, &d, floor)?;
        }
    }

    #[test]
    fn the_pyramid_check_is_the_exact_check_on_the_paper_grid(
        x0 in 0.0..100.0f64, y0 in 0.0..100.0f64, x1 in 0.0..100.0f64, y1 in 0.0..100.0f64,
        z0 in 0.0..4.0f64, z1 in 0.0..4.0f64,
    ) {
        static PAPER: std::sync::OnceLock<(HeightGrid, [MaxPyramid; 2])> = std::sync::OnceLock::new();
        let (grid, pyramids) = PAPER.get_or_init(|| {
            let grid = HeightGrid::paper_default();
            let pyramids = LOOKUPS.map(|lookup| MaxPyramid::new(&grid, lookup));
            (grid, pyramids)
        });
        let (a, b) = (Point3::new(x0, y0, z0), Point3::new(x1, y1, z1));
        assert_floored_is_exact(grid, pyramids, &a, &b, 0.05)?;
    }
}

#[test]
fn a_pyramid_of_another_grid_is_not_used() {
    let one = HeightGrid::new(spec(20, 20, 1.0, 1.0), vec![0.0; 400]).unwrap();
    let mut heights = vec![0.0; 400];
    heights[210] = 5.0;
    let other = HeightGrid::new(spec(20, 20, 1.0, 1.0), heights).unwrap();
    let pyramid = MaxPyramid::new(&one, HeightLookup::Cell);
    let (a, b) = (Point3::new(0.5, 10.5, 1.0), Point3::new(19.5, 10.5, 1.0));
    let value = other
        .exact_clearance_floored(&pyramid, &a, &b, 0.05)
        .unwrap();
    assert_eq!(value, -4.0);
}
