//! # skyfront-geometry
//!
//! Terrain height grids and threat shapes. (Crate documentation is completed as the modules land.)
