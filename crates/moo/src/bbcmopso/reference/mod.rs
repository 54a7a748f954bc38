//! BB-CMOPSO's own rules written as the paper states them (Section 5.1), one function per rule,
//! with no index structure and no special case for two objectives: what a reader follows from
//! the paper and what a researcher changes first.
//!
//! - [`personal_best`]: the personal-best update of Section 5.1.2 under the constrained
//!   dominance of Section 5.1.1;
//! - [`leader`]: the leader source of Section 5.1.4 (`p_sl`, Remark 2) and the leader of
//!   smallest angle (Definition 16), found by a scan of the reserve set;
//! - [`reserve`]: the feasible and infeasible reserve sets of Section 5.1.3, updated by
//!   building the union, filtering it by the rules and truncating it by crowding distance.
//!
//! The optimiser uses these functions with [`super::Kernels::Reference`]. The default,
//! [`super::Kernels::Fast`], replaces the leader scan and the reserve updates by the kernels of
//! [`super::fast`], which make the same choices and the same random draws bit for bit (tested
//! against this module, step by step and over whole runs); the personal-best rule and the leader
//! source have no fast form and are used by both. `docs/bbcmopso.md` walks from the paper's steps
//! to these functions.

pub mod leader;
pub mod personal_best;
pub mod reserve;
