//! Writes a scenario's terrain grid (as the problem sees it, in the scenario's unit) to an ESRI
//! ASCII file, for outside checks such as `crates/trajectory/compare/e_sigma_check.py`:
//! `cargo run -p skyfront-trajectory --example export_terrain -- OUT.asc [SCENARIO.toml]`
//! (the paper's scenario when no scenario file is given). Prints the grid's mean height h_avg.
#![allow(clippy::print_stdout, missing_docs)]

use skyfront_trajectory::Scenario;
use skyfront_trajectory::terrain::load_terrain;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .ok_or("usage: export_terrain OUT.asc [SCENARIO.toml]")?;
    let scenario = match args.next() {
        Some(path) => Scenario::from_path(path)?,
        None => Scenario::paper(),
    };
    let grid = load_terrain(&scenario)?;
    grid.save_asc(&out)?;
    println!(
        "{out}: {} x {} cells, h_avg = {:?}",
        grid.columns(),
        grid.rows(),
        grid.mean_height()
    );
    Ok(())
}
