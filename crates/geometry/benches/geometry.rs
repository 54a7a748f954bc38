//! Criterion benches: height lookups, exact clearance of a 15-node trajectory on a
//! 1000 x 1000 grid, distances from 80 sample points to the paper's 6 threats, the paper's
//! default terrain (500 x 500 cells, each the maximum of 9 samples of 6 peaks), and lookups on
//! the real Jacksboro DEM (longitude/latitude) after its one-time resampling into a local
//! frame, beside the resampling itself.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_geometry::{
    CellSampling, Cube, Cylinder, Dem, Equipartition, Extent, GridSpec, HeightGrid, HeightLookup,
    LengthUnit, LocalFrame, MaxPyramid, Point2, Point3, PointSource, RandomTerrainParams,
    ReadOptions, Resampling, Threat, ThreatShape,
};

const LOOKUPS: usize = 1024;

fn lookups(c: &mut Criterion) {
    let grid = HeightGrid::paper_default();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let points: Vec<(f64, f64)> = (0..LOOKUPS)
        .map(|_| (rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
        .collect();
    let mut group = c.benchmark_group("height_lookup");
    group.throughput(Throughput::Elements(LOOKUPS as u64));
    for lookup in [HeightLookup::Cell, HeightLookup::Bilinear] {
        group.bench_function(format!("height_at_{lookup:?}"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for &(x, y) in &points {
                    sum += grid.height_at(black_box(x), black_box(y), lookup).unwrap();
                }
                sum
            });
        });
        group.bench_function(format!("height_clamped_{lookup:?}"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for &(x, y) in &points {
                    sum += grid.height_clamped(black_box(x), black_box(y), lookup);
                }
                sum
            });
        });
    }
    group.finish();
}

/// Start, 15 intermediate nodes wandering around the diagonal, target.
fn trajectory(rng: &mut Xoshiro256PlusPlus) -> Vec<Point3<f64>> {
    let mut nodes = vec![Point3::new(0.0, 0.0, 0.5)];
    for i in 1..=15 {
        let s = f64::from(i) / 16.0 * 100.0;
        nodes.push(Point3::new(
            (s + rng.random_range(-8.0..8.0)).clamp(0.0, 100.0),
            (s + rng.random_range(-8.0..8.0)).clamp(0.0, 100.0),
            rng.random_range(0.5..4.0),
        ));
    }
    nodes.push(Point3::new(100.0, 100.0, 0.5));
    nodes
}

fn clearance(c: &mut Criterion) {
    let params = RandomTerrainParams {
        grid: GridSpec {
            columns: 1000,
            rows: 1000,
            cell_size_x: 0.1,
            cell_size_y: 0.1,
            ..GridSpec::default()
        },
        sampling: CellSampling::Centre,
        ..RandomTerrainParams::default()
    };
    let grid = params.generate_seeded(11).unwrap();
    let nodes = trajectory(&mut Xoshiro256PlusPlus::seed_from_u64(5));
    let mut group = c.benchmark_group("clearance_15_nodes_1000x1000");
    for lookup in [HeightLookup::Cell, HeightLookup::Bilinear] {
        group.bench_function(format!("exact_{lookup:?}"), |b| {
            b.iter(|| {
                let mut lowest = f64::INFINITY;
                for pair in nodes.windows(2) {
                    let clearance = grid.exact_clearance(&pair[0], &pair[1], lookup).unwrap();
                    lowest = lowest.min(clearance.minimum);
                }
                black_box(lowest)
            });
        });
        group.bench_function(format!("sampled_k10_{lookup:?}"), |b| {
            b.iter(|| {
                let mut lowest = f64::INFINITY;
                for pair in nodes.windows(2) {
                    let clearance = grid
                        .sampled_clearance(&pair[0], &pair[1], 10, lookup)
                        .unwrap();
                    lowest = lowest.min(clearance.minimum);
                }
                black_box(lowest)
            });
        });
    }
    group.finish();
}

fn threat_distances(c: &mut Criterion) {
    // The paper's six threats (Table 3).
    let threats: Vec<Threat> = vec![
        Cylinder::new(Point2::new(65.13, 22.19)).unwrap().into(),
        Cylinder::new(Point2::new(69.85, 76.07)).unwrap().into(),
        Cube::new(Point3::new(46.04, 53.06, 6.36)).unwrap().into(),
        Cube::new(Point3::new(16.70, 89.69, 5.34)).unwrap().into(),
        PointSource::new(Point3::new(28.31, 16.25, 6.63))
            .unwrap()
            .into(),
        PointSource::new(Point3::new(83.06, 45.41, 8.46))
            .unwrap()
            .into(),
    ];
    let nodes = trajectory(&mut Xoshiro256PlusPlus::seed_from_u64(5));
    let parts = Equipartition::default();
    let mut group = c.benchmark_group("threat_distances");
    // 16 segments x 5 inner points = 80 sample points, to 6 threats.
    group.throughput(Throughput::Elements(80 * 6));
    group.bench_function("80_points_6_threats", |b| {
        let mut buffer = [0.0; 5];
        b.iter(|| {
            let mut sum = 0.0;
            for pair in nodes.windows(2) {
                for threat in &threats {
                    threat
                        .segment_distances(&pair[0], &pair[1], parts, &mut buffer)
                        .unwrap();
                    sum += buffer.iter().map(|d| 1.0 / d.max(1e-3)).sum::<f64>();
                }
            }
            black_box(sum)
        });
    });
    group.finish();
}

/// Lookups on the real DEM resampled into the local frame (km), against the same lookups on
/// the source grid in degrees: resampling keeps lookups at the speed of any grid.
fn resampled_lookups(c: &mut Criterion) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/jacksboro_dem.asc");
    let dem = Dem::load(&path, &ReadOptions::default(), None).unwrap();
    let info = dem.info().unwrap();
    let centre = info.extent.centre();
    let frame = LocalFrame::new(centre.x, centre.y, LengthUnit::Kilometre).unwrap();
    let region = Extent {
        x_min: -14.0,
        x_max: 14.0,
        y_min: -15.0,
        y_max: 15.0,
    };
    let cell = info.cell_size_metres[0].min(info.cell_size_metres[1]) / 1000.0;
    let mut group = c.benchmark_group("real_dem");
    group.sample_size(10);
    for method in [Resampling::Maximum, Resampling::Bilinear] {
        group.bench_function(format!("resample_once_{method:?}"), |b| {
            b.iter(|| {
                dem.resample(&frame, black_box(&region), cell, method)
                    .unwrap()
            });
        });
    }
    group.finish();
    let resampled = dem
        .resample(&frame, &region, cell, Resampling::Maximum)
        .unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    let local: Vec<(f64, f64)> = (0..LOOKUPS)
        .map(|_| (rng.random_range(-14.0..14.0), rng.random_range(-15.0..15.0)))
        .collect();
    let degrees: Vec<(f64, f64)> = local
        .iter()
        .map(|&(x, y)| {
            let g = frame.to_wgs84(x, y).unwrap();
            (g.x, g.y)
        })
        .collect();
    let mut group = c.benchmark_group("real_dem_lookup");
    group.throughput(Throughput::Elements(LOOKUPS as u64));
    for lookup in [HeightLookup::Cell, HeightLookup::Bilinear] {
        for (name, grid, points) in [
            ("resampled_local_km", &resampled, &local),
            ("source_degrees", dem.grid(), &degrees),
        ] {
            group.bench_function(format!("{name}_{lookup:?}"), |b| {
                b.iter(|| {
                    let mut sum = 0.0;
                    for &(x, y) in points {
                        sum += grid.height_at(black_box(x), black_box(y), lookup).unwrap();
                    }
                    sum
                });
            });
        }
    }
    group.finish();
}

/// One segment that clears the terrain, on the paper grid (500 x 500 cells of 0.2 km): the
/// exact cell walk, the max-pyramid check with h_min = 0.05 km as its floor, and the paper's
/// 10-part sampled check. 64 segments of 5 to 15 km at 0.3 to 1 km above the terrain's highest
/// point within them (as the optimiser's clearing segments are), run one after another.
fn clearing_segment(c: &mut Criterion) {
    let grid = HeightGrid::paper_default();
    let pyramid = MaxPyramid::new(&grid, HeightLookup::Cell);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(21);
    let segments: Vec<(Point3<f64>, Point3<f64>)> = (0..64)
        .map(|_| {
            let (x, y) = (rng.random_range(10.0..90.0), rng.random_range(10.0..90.0));
            let (length, angle) = (
                rng.random_range(5.0..15.0),
                rng.random_range(0.0..std::f64::consts::TAU),
            );
            let (x1, y1) = (x + length * f64::cos(angle), y + length * f64::sin(angle));
            let ground = grid
                .exact_clearance(
                    &Point3::new(x, y, 0.0),
                    &Point3::new(x1, y1, 0.0),
                    HeightLookup::Cell,
                )
                .unwrap()
                .terrain_height;
            let (za, zb) = (
                ground + rng.random_range(0.3..1.0),
                ground + rng.random_range(0.3..1.0),
            );
            (Point3::new(x, y, za), Point3::new(x1, y1, zb))
        })
        .collect();
    let mut group = c.benchmark_group("clearing_segment_paper_grid");
    group.throughput(Throughput::Elements(segments.len() as u64));
    group.bench_function("exact_cell_walk", |b| {
        b.iter(|| {
            let mut lowest = f64::INFINITY;
            for (a, z) in &segments {
                lowest = lowest.min(
                    grid.exact_clearance(a, z, HeightLookup::Cell)
                        .unwrap()
                        .minimum,
                );
            }
            black_box(lowest)
        })
    });
    group.bench_function("exact_pyramid", |b| {
        b.iter(|| {
            let mut lowest = f64::INFINITY;
            for (a, z) in &segments {
                lowest = lowest.min(grid.exact_clearance_floored(&pyramid, a, z, 0.05).unwrap());
            }
            black_box(lowest)
        })
    });
    group.bench_function("sampled_k10", |b| {
        b.iter(|| {
            let mut lowest = f64::INFINITY;
            for (a, z) in &segments {
                lowest = lowest.min(
                    grid.sampled_clearance(a, z, 10, HeightLookup::Cell)
                        .unwrap()
                        .minimum,
                );
            }
            black_box(lowest)
        })
    });
    group.finish();
}

/// What `HeightGrid::paper_default` does once per process.
fn paper_terrain(c: &mut Criterion) {
    let mut group = c.benchmark_group("terrain");
    group.sample_size(10);
    let terrain = skyfront_geometry::PeakTerrain::paper();
    let spec = GridSpec::default();
    group.bench_function("paper_default_500x500_maximum", |b| {
        b.iter(|| black_box(terrain.rasterize(&spec, CellSampling::Maximum).unwrap()))
    });
    group.finish();
}

criterion_group!(
    benches,
    lookups,
    clearance,
    threat_distances,
    resampled_lookups,
    clearing_segment,
    paper_terrain
);
criterion_main!(benches);
