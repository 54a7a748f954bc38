//! # skyfront-uncertain
//!
//! Liu's uncertainty theory. (Crate documentation is completed as the modules land.)
