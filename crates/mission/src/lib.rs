//! # skyfront-mission
//!
//! The main job of skyfront as library calls: everything `skyfront plan` does. Plan a
//! [`Scenario`](skyfront_trajectory::Scenario) with the paper's BB-CMOPSO (or NSGA-II) from a
//! feasible start, sort the feasible Pareto front, make the decision makers' choices (the
//! paper's Figures 7 and 8, or the scenario's `[plan]` choices, or your own
//! [`ChoiceRule`]s), and write every file a mission planner needs.
//!
//! - [`Planner`]: the plan configured step by step and run once: `Planner::new(scenario)`
//!   with `.algorithm(..)` (an [`Algorithm`] with every parameter of BB-CMOPSO or NSGA-II),
//!   `.population(..)`, `.reserve(..)`, `.stop(..)` (skyfront-moo's `Termination`:
//!   generations, iterations, evaluations, wall time, any of several), `.observer(..)` (a
//!   [`PlanObserver`], which may stop the run), `.checkpoint(path, every)`, `.threads(..)`,
//!   `.seed(..)`, `.kernels(..)`, `.choices(..)`, then `.run()`; `Planner::resume(path)` takes
//!   every setting from a checkpoint and continues it, with bit-identical results.
//! - [`plan`]: the one-call form, `plan(&scenario, &config, observer) -> PlanResult` with the
//!   short settings [`PlanConfig`] (`Default` = `skyfront plan` with no options): the sorted
//!   Pareto trajectories with their six E-sigma objectives, the choices and their outcomes,
//!   the altitude profiles of the chosen trajectories, the map data and the convergence
//!   history.
//! - Writers, each usable on its own, into any [`std::io::Write`]: [`write_front_csv`],
//!   [`write_front_json`] (read back with [`read_front_scenario`]), [`write_trajectories_geojson`] (WGS84, for a scenario with a `crs`
//!   or a `plan.geographic_origin`; [`write_trajectories_planar_json`] otherwise),
//!   [`write_qgroundcontrol_plan`] ([`qgc`]: a chosen trajectory's flight, take-off and
//!   landing included, with its [`Geofence`]) and [`write_qgc_wpl`] (QGC WPL 110); with the
//!   default `plot`
//!   feature the pictures [`plot::write_map_svg`], [`plot::write_front_svg`],
//!   [`plot::write_profile_svg`], [`plot::write_convergence_svg`].
//! - [`write_output_dir`]: the whole output folder, atomically (staged beside it, then
//!   renamed; nothing half-written is left behind on error); [`output_files`] the same files
//!   in memory.
//! - [`build`]: the pipeline's steps as functions (footprints, profiles, hypervolume history).
//! - [`verify`]: every trajectory of a plan checked again, densely, against the terrain as the
//!   user gave it (the DEM file in its own CRS) before any file is written; a trajectory below
//!   the scenario's `min_altitude` there gets no mission file.
//!
//! Objectives are keyed `E_f1`, `sigma_f1`, `E_f2`, `sigma_f2`, `E_f3`, `sigma_f3` in every
//! file ([`Objective::key`](skyfront_trajectory::Objective::key)). The formats are described in
//! `docs/plan.md`.
//!
//! ```
//! use std::ops::ControlFlow;
//! use skyfront_mission::{PlanConfig, plan, write_front_csv};
//! use skyfront_trajectory::Scenario;
//!
//! // A small run of the paper's scenario with 5 nodes.
//! let mut scenario = Scenario::paper();
//! scenario.nodes = 5;
//! let config = PlanConfig { population: 30, generations: 11, seed: 7, ..PlanConfig::default() };
//! let result = plan(&scenario, &config, |_| ControlFlow::Continue(()))?;
//! assert!(!result.front.is_empty());
//! assert_eq!(result.choices[3].label, "8a"); // the paper's six choices
//!
//! let mut csv = Vec::new();
//! write_front_csv(&result, &mut csv)?;
//! let header = String::from_utf8(csv)?.lines().next().unwrap_or_default().to_owned();
//! assert!(header.starts_with("index,E_f1,sigma_f1,E_f2,sigma_f2,E_f3,sigma_f3,chosen_7a"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod airspace;
pub mod build;
pub mod checkpoint;
pub mod config;
pub mod error;
pub mod files;
pub mod flight;
pub mod geo;
mod inputs;
pub mod output;
pub mod planner;
#[cfg(feature = "plot")]
pub mod plot;
pub mod qgc;
pub mod result;
#[cfg(test)]
mod sample;
pub mod verify;
pub mod wpl;

pub use checkpoint::{
    Checkpointing, PLAN_CHECKPOINT_MAGIC, PLAN_CHECKPOINT_VERSION, describe_stop, same_file,
};
pub use config::{
    Algorithm, DEFAULT_CHECKPOINT_EVERY, DEFAULT_GENERATIONS, DEFAULT_POPULATION, MAX_GENERATIONS,
    MAX_POPULATION, PlanConfig, THREADS_PER_CORE, max_threads, parse_time,
};
pub use error::{MissionError, Result};
pub use files::{
    FRONT_JSON_FORMAT_VERSION, OLDEST_FRONT_JSON_FORMAT_VERSION, PLANAR_JSON_FORMAT_VERSION,
    read_front_scenario, scenario_waypoints, write_front_csv, write_front_json,
    write_trajectories_geojson, write_trajectories_planar_json,
};
pub use flight::{ChosenFlight, FlightOutcome, FlightReport};
pub use geo::Placement;
pub use output::{OutputFile, StagedDir, output_files, write_output_dir};
pub use planner::{HYPERVOLUME_CHECKPOINTS, PlanObserver, PlanSettings, PlanView, Planner, plan};
pub use qgc::{Geofence, write_qgroundcontrol_plan, write_qgroundcontrol_plan_with_fence};
pub use result::{
    AltitudeProfile, ConvergenceRecord, MapData, OBJECTIVE_NAMES, ParetoTrajectory, PlanResult,
    ProfileSample, ReserveCapacity, RunSettings, ThreatFootprint, ThreatKind, objective_keys,
};
pub use skyfront_moo::AlgorithmKind;
pub use skyfront_trajectory::GeographicOrigin;
pub use skyfront_trajectory::decision::{ChoiceOutcome, ChoiceRule, paper_choices};
pub use verify::{ReferenceTerrain, TerrainMargin, verify_front};
pub use wpl::write_qgc_wpl;

/// The README's examples, compiled and run as doctests (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
