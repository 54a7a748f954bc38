//! The whole `skyfront plan` through the library: the paper's scenario (Section 6), BB-CMOPSO
//! from a feasible swarm at the paper's settings, the six choices of Figures 7 and 8, then
//! `front.csv` and `map.svg`, the same bytes as `skyfront plan` writes for the same seed.
//!
//! `cargo run --release --example paper_scenario [OUT_DIR]` (default `out-example`).
#![allow(clippy::print_stdout)]

use std::fs::File;
use std::io::BufWriter;
use std::ops::ControlFlow;
use std::path::Path;

use skyfront::mission::{PlanConfig, PlanResult, plan, plot::write_map_svg, write_front_csv};
use skyfront::trajectory::Scenario;

/// Plans the paper's scenario with `config` and writes `front.csv` and `map.svg` into `out`.
pub fn run(config: &PlanConfig, out: &Path) -> anyhow::Result<PlanResult> {
    let result = plan(&Scenario::paper(), config, |progress| {
        if progress.generation % 100 == 1 {
            println!(
                "generation {:>4}: front {}",
                progress.generation, progress.front_len
            );
        }
        ControlFlow::Continue(())
    })?;
    println!("{} Pareto trajectories", result.front.len());
    // Figure 8a: least threat degree with fuel <= 1000 and concealment <= 500.
    match result
        .choices
        .iter()
        .find(|c| c.label == "8a")
        .and_then(|c| c.index)
    {
        Some(index) => println!(
            "8a: trajectory {index}, {:?}",
            result.front[index].objectives
        ),
        None => println!("8a: no trajectory within the bounds"),
    }
    std::fs::create_dir_all(out)?;
    write_front_csv(
        &result,
        BufWriter::new(File::create(out.join("front.csv"))?),
    )?;
    write_map_svg(&result, BufWriter::new(File::create(out.join("map.svg"))?))?;
    Ok(result)
}

#[cfg_attr(test, allow(dead_code))]
fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out-example".to_owned());
    run(&PlanConfig::default(), Path::new(&out))?;
    Ok(())
}
