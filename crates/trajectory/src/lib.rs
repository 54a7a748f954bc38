//! # skyfront-trajectory
//!
//! The uncertain multi-objective UAV trajectory problem. (Crate documentation is completed as
//! the modules land.)
