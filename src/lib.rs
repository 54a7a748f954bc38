//! # skyfront
//!
//! Multi-objective UAV trajectory planning under uncertainty, built on Liu's uncertainty theory,
//! with a generic constrained multi-objective optimiser at its core.
//!
//! This facade re-exports the workspace crates; each can also be used on its own:
//!
//! | module | crate | what it holds |
//! |---|---|---|
//! | [`uncertain`] | `skyfront-uncertain` | uncertain variables, inverse distributions, operational law, moments, chance measures, fitting |
//! | [`geometry`] | `skyfront-geometry` | terrain height grids, DEM files, clearance, threat shapes and distances |
//! | [`moo`] | `skyfront-moo` | the constrained multi-objective optimiser: problems, BB-CMOPSO, NSGA-II, test problems, indicators |
//! | [`trajectory`] | `skyfront-trajectory` | the uncertain trajectory problem (UMOTP, E-sigma model), scenarios, decision making |
//! | [`mission`] | `skyfront-mission` | the plan pipeline of `skyfront plan`: plan, choose, write CSV/JSON/GeoJSON/QGroundControl files and pictures |

#[doc(inline)]
pub use skyfront_geometry as geometry;
#[doc(inline)]
pub use skyfront_mission as mission;
#[doc(inline)]
pub use skyfront_moo as moo;
#[doc(inline)]
pub use skyfront_trajectory as trajectory;
#[doc(inline)]
pub use skyfront_uncertain as uncertain;

/// The README's code snippets, compiled and run as doctests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
