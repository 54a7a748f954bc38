//! The optimiser's default kernels ([`super::Kernels::Fast`]): the leader choice of
//! Definition 16 and the reserve updates of Section 5.1.3 computed faster than the reference
//! ([`super::reference`]), with the reference's choices, random draws and sets bit for bit.
//!
//! Each file holds one structure:
//!
//! - [`angle_candidates`]: [`AngleCandidates`], a reserve set prepared once per iteration for
//!   the leader choice (mapped vectors, inverse lengths);
//! - `column_scan.rs`: for 2, 3 and 6 objectives the members by columns, scanned eight at a
//!   time;
//! - [`reserve`]: [`ReserveScratch`] and the two reserve updates, with the sparse-area test
//!   prepared from sorted columns ([`SparseAreaTest`]);
//! - `sorted_front_2d.rs`: the two-objective feasible set kept sorted between iterations;
//! - `first_front.rs`: the first front of the general feasible update's union, the rows of a
//!   set it left last not tested against each other;
//! - `dominance_index.rs`: a tree of bounding boxes over the feasible set for rules (a) and (b);
//! - `carried_orders.rs`: copy removal by hash table and truncation from per-objective orders
//!   carried between iterations.
//!
//! `docs/bbcmopso.md` says what each changes against the reference and why the bits stay the
//! same; every file's tests compare it with the reference on the same inputs and seeds, the
//! unit tests `bbcmopso::tests::kernels` run whole optimisations (BNH, OSY, DTLZ2) with both
//! kernels and compare every output, and the workspace test
//! `tests/trajectory_optimizers.rs::bbcmopso_kernels_give_the_same_plan` does the same for the
//! plan's problem.

pub mod angle_candidates;
mod carried_orders;
mod column_scan;
mod dominance_index;
mod first_front;
pub mod reserve;
mod sorted_front_2d;

pub use angle_candidates::AngleCandidates;
pub use reserve::{
    ReserveScratch, SparseAreaTest, insertion_crowding_distance, update_feasible_reserve,
    update_infeasible_reserve,
};
