//! Loads a DEM and prints its statistics.
//!
//! `cargo run --example dem_stats -- [path] [--unit m|km|ft]`: an ESRI ASCII grid (`.asc`) or a
//! GeoTIFF (`.tif`, `.tiff`); without a path, the int16 GeoTIFF fixture of skyfront-geometry;
//! `paper` for the paper scenario's built-in terrain. The unit is that of the file (default
//! metres); no-data cells are filled with the lowest height and counted.
#![allow(clippy::print_stdout)]

use std::path::PathBuf;

use anyhow::{Context, bail};
use skyfront_geometry::{HeightGrid, HeightLookup, LengthUnit, NoDataPolicy, ReadOptions};

fn main() -> anyhow::Result<()> {
    let mut path = None;
    let mut unit = LengthUnit::Metre;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--unit" => {
                unit = match args.next().as_deref() {
                    Some("m") => LengthUnit::Metre,
                    Some("km") => LengthUnit::Kilometre,
                    Some("ft") => LengthUnit::Foot,
                    other => bail!("--unit takes m, km or ft, not {other:?}"),
                }
            }
            _ => path = Some(arg),
        }
    }
    let options = ReadOptions::new(unit, NoDataPolicy::FillMinimum);
    let (name, grid) = match path.as_deref() {
        Some("paper") => (
            "paper scenario terrain".to_owned(),
            HeightGrid::paper_default(),
        ),
        Some(path) => (path.to_owned(), load(PathBuf::from(path), &options)?),
        None => {
            let fixture = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("crates/geometry/tests/fixtures/dem_int16_strips.tif");
            (fixture.display().to_string(), load(fixture, &options)?)
        }
    };
    print_stats(&name, &grid)
}

fn load(path: PathBuf, options: &ReadOptions) -> anyhow::Result<HeightGrid> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let grid = match extension.as_deref() {
        Some("asc") => HeightGrid::load_asc(&path, options),
        Some("tif" | "tiff") => HeightGrid::load_geotiff(&path, options),
        _ => bail!("{}: expected a .asc or .tif file", path.display()),
    };
    grid.with_context(|| format!("reading {}", path.display()))
}

fn print_stats(name: &str, grid: &HeightGrid) -> anyhow::Result<()> {
    let spec = grid.spec();
    let (min, max) = (grid.min_corner(), grid.max_corner());
    println!("{name}");
    println!("  size      {} columns x {} rows", spec.columns, spec.rows);
    println!("  unit      {:?}", spec.unit);
    println!("  cell      {} x {}", spec.cell_size_x, spec.cell_size_y);
    println!(
        "  extent    x [{}, {}], y [{}, {}]",
        min.x, max.x, min.y, max.y
    );
    println!(
        "  height    min {:.3}, mean (h_avg) {:.3}, max {:.3}",
        grid.min_height(),
        grid.mean_height(),
        grid.max_height()
    );
    println!("  no data   {} cells", grid.no_data_count());
    let centre = midpoint(min.x, max.x, min.y, max.y);
    println!(
        "  centre    ({}, {}): cell {:.3}, bilinear {:.3}",
        centre.0,
        centre.1,
        grid.height_at(centre.0, centre.1, HeightLookup::Cell)?,
        grid.height_at(centre.0, centre.1, HeightLookup::Bilinear)?
    );
    Ok(())
}

fn midpoint(x0: f64, x1: f64, y0: f64, y1: f64) -> (f64, f64) {
    (0.5 * (x0 + x1), 0.5 * (y0 + y1))
}
