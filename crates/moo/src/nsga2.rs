//! NSGA-II (Deb, Pratap, Agarwal, Meyarivan 2002), with Deb's constrained dominance
//! (Section VI of the paper).
//!
//! One generation, from a parent population `P_t` of size `N` ranked and crowded:
//! 1. mating: binary tournaments on the crowded-comparison operator `<_n` (smaller constrained
//!    rank wins; equal ranks, the larger crowding distance; a full tie, a fair coin);
//! 2. variation: SBX on each pair of winners, then polynomial mutation of each child
//!    ([`crate::operators`]), giving the offspring `Q_t` of size `N`;
//! 3. (mu + lambda) survival: `R_t = P_t ∪ Q_t` is sorted into fronts by constrained
//!    non-dominated sorting; fronts enter `P_{t+1}` whole while they fit, and the front that
//!    does not fit is cut by decreasing crowding distance (Section III-C).
//!
//! Buffers live in the optimiser and are reused every generation; a generation allocates
//! nothing. One addition to Deb 2002, on by default: a pair whose child copies a parent is
//! drawn again ([`DuplicateOffspring`]), as pymoo removes duplicate offspring. Remaining
//! differences from pymoo's NSGA-II, which otherwise has the same defaults: pymoo compares
//! feasible tournament pairs by dominance instead of rank (Deb 2002 uses rank), checks
//! duplicates against the whole population, and breaks ties in the crowding cut at random
//! (here by position in the front's lexicographic order of objective vectors).
//!
//! The population's rows are in the order of the last sort
//! ([`NonDominatedSorting::lexicographic_order`]: feasible members by their objective
//! vectors, then infeasible members by violation), not front by front; tournaments draw rows
//! uniformly, so the order is no part of the algorithm, and it lets the next sort merge the
//! parents' sorted keys with the offspring's instead of sorting all `2N` (issue 24's eighth
//! round; the runs' bits changed once with it, `docs/moo.md`).

use std::hint::select_unpredictable;

use rand::Rng;

use crate::algorithm::{
    AskTell, Batch, Budget, Optimizer, StepOutcome, seed_initial_population, store_told,
};
use crate::crowding::{CrowdingScratch, crowding_distance_keyed, crowding_distance_two_objectives};
use crate::error::{MooError, Result};
use crate::evaluate::{EvaluationMode, evaluate_population};
use crate::operators::{PolynomialMutation, PolynomialMutationParams, Sbx, SbxParams};
use crate::population::{Population, copy_row};
use crate::problem::{Bounds, Problem, validate_problem};
use crate::sorting::{NonDominatedSorting, total_order_key};

/// Redraws of a pair whose child copies a parent before the copy is accepted (pymoo's
/// `n_max_iterations`).
const MAX_REDRAWS: usize = 100;

/// The rank of a row of `R_t` that does not survive.
const NOT_KEPT: usize = usize::MAX;

/// Parameters of NSGA-II. Defaults are Deb 2002's algorithm with pymoo's operator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Nsga2Params {
    /// Population size `N` (also the number of offspring per generation). Default 100.
    pub population_size: usize,
    /// Simulated binary crossover.
    pub crossover: SbxParams,
    /// Polynomial mutation.
    pub mutation: PolynomialMutationParams,
    /// Serial or parallel evaluation of each generation's offspring.
    pub evaluation: EvaluationMode,
    /// What to do with a child identical to one of its parents. Default
    /// [`DuplicateOffspring::Redraw`].
    pub duplicates: DuplicateOffspring,
}

/// Handling of offspring identical to a parent.
///
/// With pymoo's operator defaults about 8 % of children are exact copies of a parent (no
/// crossover, or no variable recombined, and no mutation). Copies spend an evaluation and
/// take a slot of the front, so Deb 2002's algorithm ([`DuplicateOffspring::Keep`]) ends with
/// fewer distinct solutions than pymoo, which removes duplicates before evaluating.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum DuplicateOffspring {
    /// Keep copies (Deb 2002 as published).
    Keep,
    /// Draw the pair again (new tournaments and variation), up to 100 times, when a child is
    /// bit-identical to one of its parents (pymoo-like; pymoo also compares with the rest of
    /// the population, which continuous operators almost never meet).
    #[default]
    Redraw,
}

impl Default for Nsga2Params {
    fn default() -> Self {
        Self {
            population_size: 100,
            crossover: SbxParams::default(),
            mutation: PolynomialMutationParams::default(),
            evaluation: EvaluationMode::default(),
            duplicates: DuplicateOffspring::default(),
        }
    }
}

impl Nsga2Params {
    /// Checks the parameters: a population of 2 to [`crate::MAX_POPULATION`] and valid
    /// operators.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if self.population_size < 2 {
            return Err(MooError::InvalidParameter {
                name: "population_size",
                reason: format!("must be at least 2, got {}", self.population_size),
            });
        }
        if self.population_size > crate::MAX_POPULATION {
            return Err(MooError::InvalidParameter {
                name: "population_size",
                reason: format!(
                    "{} exceeds the limit of {} (docs/limits.md)",
                    self.population_size,
                    crate::MAX_POPULATION
                ),
            });
        }
        self.crossover.validate()?;
        self.mutation.validate()
    }
}

/// Whether a batch is out between ask and tell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
enum Pending {
    None,
    /// The initial population.
    Initial,
    /// A generation's offspring.
    Offspring,
}

/// The NSGA-II optimiser; drive it with [`crate::run`], a [`crate::Run`], by hand through
/// [`Optimizer`], or by ask/tell ([`AskTell`]).
#[derive(Debug, Clone)]
pub struct Nsga2 {
    /// Decision vectors for the first individuals of the initial population, for problems
    /// with a feasible-biased initialiser of their own (the trajectory problem); the rest are
    /// drawn uniformly in the box. Empty by default. Checked by `init`: at most
    /// `population_size` positions, each of the problem's dimension, finite and in the box.
    pub initial_positions: Vec<Vec<f64>>,
    params: Nsga2Params,
    crossover: Sbx,
    mutation: PolynomialMutation,
    initialized: bool,
    evaluations: usize,
    /// What the batch in `offspring` is, between ask and tell.
    pending: Pending,
    /// Parents `P_t`, with their constrained rank and crowding distance in `R_{t-1}`.
    population: Population,
    ranks: Vec<usize>,
    crowding: Vec<f64>,
    /// Offspring `Q_t` (the initial population while it is asked) and the union `R_t`.
    offspring: Population,
    merged: Population,
    // Scratch buffers reused every generation.
    sorting: NonDominatedSorting,
    survivors: Vec<usize>,
    survivor_ranks: Vec<usize>,
    survivor_crowding: Vec<f64>,
    /// Per row of `merged`: the rank of a survivor, [`NOT_KEPT`] for the others.
    kept_rank: Vec<usize>,
    /// Per row of `merged`: a survivor's crowding distance.
    kept_crowding: Vec<f64>,
    front_crowding: Vec<f64>,
    /// The cut front's kept positions.
    front_order: LeastCrowded,
    crowding_scratch: CrowdingScratch,
    child1: Vec<f64>,
    child2: Vec<f64>,
    feasible_front_len: usize,
    /// Tests only: draw offspring through the loop of a width unknown to the compiler, the
    /// oracle of the constant-width loops.
    #[cfg(test)]
    opaque_width: bool,
}

impl Nsga2 {
    /// Builds the optimiser.
    ///
    /// # Errors
    /// As [`Nsga2Params::validate`].
    pub fn new(params: Nsga2Params) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            initial_positions: Vec::new(),
            params,
            crossover: Sbx::new(params.crossover)?,
            mutation: PolynomialMutation::new(params.mutation)?,
            initialized: false,
            evaluations: 0,
            pending: Pending::None,
            population: Population::new(0, 0, 0),
            ranks: Vec::new(),
            crowding: Vec::new(),
            offspring: Population::new(0, 0, 0),
            merged: Population::new(0, 0, 0),
            sorting: NonDominatedSorting::new(),
            survivors: Vec::new(),
            survivor_ranks: Vec::new(),
            survivor_crowding: Vec::new(),
            kept_rank: Vec::new(),
            kept_crowding: Vec::new(),
            front_crowding: Vec::new(),
            front_order: LeastCrowded::default(),
            crowding_scratch: CrowdingScratch::default(),
            child1: Vec::new(),
            child2: Vec::new(),
            feasible_front_len: 0,
            #[cfg(test)]
            opaque_width: false,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Nsga2Params {
        &self.params
    }

    /// Constrained non-domination rank of each member of the current population.
    pub fn ranks(&self) -> &[usize] {
        &self.ranks
    }

    /// Crowding distance of each member of the current population, within its front.
    pub fn crowding_distances(&self) -> &[f64] {
        &self.crowding
    }

    fn check_problem<P: Problem + ?Sized>(&self, problem: &P) -> Result<()> {
        let shape = (
            problem.num_variables(),
            problem.num_objectives(),
            problem.num_constraints(),
        );
        let mine = (
            self.population.num_variables(),
            self.population.num_objectives(),
            self.population.num_constraints(),
        );
        if shape == mine {
            Ok(())
        } else {
            Err(MooError::ProblemMismatch {
                reason: format!(
                    "initialised for (variables, objectives, constraints) = {mine:?}, got {shape:?}"
                ),
            })
        }
    }

    /// Mating and variation: writes `count` offspring decision vectors into `offspring`.
    ///
    /// The loop is compiled once per width up to 8 variables, with the width a constant: the operators' loops over the variables, the rows' copies and the copy test
    /// then have a known length (no test of it per call). The same operations in the same
    /// order at every width, so the same bits.
    fn draw_offspring<P: Problem + ?Sized, R: Rng + ?Sized>(
        &mut self,
        problem: &P,
        count: usize,
        rng: &mut R,
    ) {
        let bounds = problem.bounds();
        self.offspring.resize(count);
        #[cfg(test)]
        if self.opaque_width {
            let width = std::hint::black_box(self.population.num_variables());
            return self.draw_offspring_rows(bounds, count, rng, width);
        }
        match self.population.num_variables() {
            1 => self.draw_offspring_rows(bounds, count, rng, 1),
            2 => self.draw_offspring_rows(bounds, count, rng, 2),
            3 => self.draw_offspring_rows(bounds, count, rng, 3),
            4 => self.draw_offspring_rows(bounds, count, rng, 4),
            5 => self.draw_offspring_rows(bounds, count, rng, 5),
            6 => self.draw_offspring_rows(bounds, count, rng, 6),
            7 => self.draw_offspring_rows(bounds, count, rng, 7),
            8 => self.draw_offspring_rows(bounds, count, rng, 8),
            width => self.draw_offspring_rows(bounds, count, rng, width),
        }
    }

    /// [`Nsga2::draw_offspring`] for decision vectors of `width` values (the problem's
    /// variables), inlined into each of its calls.
    #[inline(always)]
    fn draw_offspring_rows<R: Rng + ?Sized>(
        &mut self,
        bounds: &Bounds,
        count: usize,
        rng: &mut R,
        width: usize,
    ) {
        let (mut child1, mut child2) = (
            std::mem::take(&mut self.child1),
            std::mem::take(&mut self.child2),
        );
        let (c1, c2) = (&mut child1[..width], &mut child2[..width]);
        let limits = (&bounds.lower()[..width], &bounds.upper()[..width]);
        let parents = self.population.all_variables();
        let mut i = 0;
        while i < count {
            let mut attempts = 0;
            loop {
                let a = self.tournament(rng);
                let b = self.tournament(rng);
                let (pa, pb) = (
                    &parents[a * width..][..width],
                    &parents[b * width..][..width],
                );
                self.crossover
                    .crossover_unchecked(limits, pa, pb, c1, c2, rng);
                self.mutation.mutate_unchecked(limits, c1, rng);
                self.mutation.mutate_unchecked(limits, c2, rng);
                attempts += 1;
                let is_copy = |child: &[f64]| child == pa || child == pb;
                let copies = is_copy(c1) || (i + 1 < count && is_copy(c2));
                if self.params.duplicates == DuplicateOffspring::Keep
                    || !copies
                    || attempts >= MAX_REDRAWS
                {
                    break;
                }
            }
            copy_row(&mut self.offspring.variables_mut(i)[..width], c1);
            i += 1;
            if i < count {
                copy_row(&mut self.offspring.variables_mut(i)[..width], c2);
                i += 1;
            }
        }
        (self.child1, self.child2) = (child1, child2);
    }

    /// Takes the evaluated batch in `offspring`: the initial population, or `Q_t` merged with
    /// `P_t`, then (mu + lambda) survival.
    fn absorb(&mut self) -> Result<()> {
        self.merged.clear();
        match self.pending {
            Pending::None => return Err(MooError::NothingAsked { algorithm: "nsga2" }),
            Pending::Initial => {
                self.merged.extend_from(&self.offspring)?;
                self.evaluations = self.offspring.len();
            }
            Pending::Offspring => {
                self.merged.extend_from(&self.population)?;
                self.merged.extend_from(&self.offspring)?;
                self.evaluations += self.offspring.len();
            }
        }
        self.survive()?;
        self.pending = Pending::None;
        self.initialized = true;
        Ok(())
    }

    /// Binary tournament on the crowded-comparison operator (Deb 2002, Section III-C).
    #[inline(always)]
    fn tournament<R: Rng + ?Sized>(&self, rng: &mut R) -> usize {
        let n = self.population.len();
        let a = uniform_index(rng, n);
        let b = uniform_index(rng, n);
        let (rank_a, rank_b) = (self.ranks[a], self.ranks[b]);
        let (crowding_a, crowding_b) = (self.crowding[a], self.crowding[b]);
        // The crowded comparison without branches on its outcome (random pairs: no predictor
        // guesses it); only a full tie (rare: equal ranks and distances) branches, to its coin.
        let a_wins = (rank_a < rank_b) | ((rank_a == rank_b) & (crowding_a > crowding_b));
        // Neither distance greater (equal, or unordered if one were NaN), as the `else`
        // of the comparisons this replaces; the negations of `>` say exactly that.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let tie = (rank_a == rank_b) & !(crowding_a > crowding_b) & !(crowding_b > crowding_a);
        if tie {
            return if rng.random::<bool>() { a } else { b };
        }
        select_unpredictable(a_wins, a, b)
    }

    /// (mu + lambda) survival of `merged` into `population`, keeping at most `N` rows and
    /// recording their ranks and crowding distances.
    ///
    /// Each front is taken in its lexicographic order (the sweep's), its crowding distances
    /// computed in that order (ties by that position), and the survivors are written in the
    /// sort's [`NonDominatedSorting::lexicographic_order`], not front by front: the row order
    /// does not matter to the algorithm (tournaments draw rows uniformly), and the next
    /// generation's feasible parents then reach the sort as one sorted run, which it merges
    /// with the sorted offspring instead of sorting all `2N` keys.
    fn survive(&mut self) -> Result<()> {
        let capacity = self.params.population_size;
        let m = self.merged.num_objectives();
        let n = self.merged.len();
        self.sorting.sort_constrained_lexicographic(
            self.merged.all_objectives(),
            m,
            self.merged.violations(),
        )?;
        // Rank and crowding distance of each kept row of `merged`; `NOT_KEPT` for the others.
        self.kept_rank.clear();
        self.kept_rank.resize(n, NOT_KEPT);
        self.kept_crowding.resize(n, 0.0);
        let mut taken = 0;
        for rank in 0..self.sorting.num_fronts() {
            let front = self.sorting.front_lexicographic(rank);
            let room = capacity - taken;
            self.front_crowding.resize(front.len(), 0.0);
            if m == 2 {
                crowding_distance_two_objectives(
                    self.merged.all_objectives(),
                    front,
                    front,
                    &mut self.front_crowding,
                    &mut self.crowding_scratch,
                );
            } else {
                crowding_distance_keyed(
                    self.merged.all_objectives(),
                    m,
                    front,
                    &mut self.front_crowding,
                    &mut self.crowding_scratch,
                );
            }
            if front.len() <= room {
                for (&i, &d) in front.iter().zip(&self.front_crowding) {
                    self.kept_rank[i] = rank;
                    self.kept_crowding[i] = d;
                }
                taken += front.len();
            } else {
                // The last front that does not fit: keep its `room` least crowded members
                // (largest crowding distances; ties by position in the front's order).
                self.front_order.select(&self.front_crowding, room);
                for &j in &self.front_order.positions {
                    self.kept_rank[front[j]] = rank;
                    self.kept_crowding[front[j]] = self.front_crowding[j];
                }
                taken += room;
            }
            if taken == capacity {
                break;
            }
        }
        // The kept rows in the sort's order, without a branch on whether a row is kept (about
        // half of them are, in no pattern a predictor follows): each row is written at the
        // cursor, which moves on only for a kept row.
        // Every buffer cut to `n`, so one test of the cursor covers the three writes.
        self.survivors.resize(n, 0);
        self.survivor_ranks.resize(n, 0);
        self.survivor_crowding.resize(n, 0.0);
        let (kept_rank, kept_crowding) = (&self.kept_rank[..n], &self.kept_crowding[..n]);
        let survivors = &mut self.survivors[..n];
        let survivor_ranks = &mut self.survivor_ranks[..n];
        let survivor_crowding = &mut self.survivor_crowding[..n];
        let mut count = 0;
        for &i in self.sorting.lexicographic_order() {
            let rank = kept_rank[i];
            survivors[count] = i;
            survivor_ranks[count] = rank;
            survivor_crowding[count] = kept_crowding[i];
            count += usize::from(rank != NOT_KEPT);
        }
        debug_assert_eq!(count, taken);
        self.survivors.truncate(count);
        self.survivor_ranks.truncate(count);
        self.survivor_crowding.truncate(count);
        self.population.assign_rows(&self.merged, &self.survivors);
        std::mem::swap(&mut self.ranks, &mut self.survivor_ranks);
        std::mem::swap(&mut self.crowding, &mut self.survivor_crowding);
        // `Population::is_feasible` of each row, read along the ranks.
        self.feasible_front_len = self
            .ranks
            .iter()
            .zip(self.population.violations())
            .filter(|&(&rank, &violation)| (rank == 0) & (violation <= 0.0))
            .count();
        Ok(())
    }
}

/// `rng.random_range(0..n)` for `n >= 1`, the same draws and the same value: rand 0.9 samples
/// a `usize` range below `u32::MAX` as a `u32` range, by Canon's biased method (its default,
/// without the `unbiased` feature): the high word of `u * n` for one `u32` draw `u`, plus one
/// when a second draw's high word carries the low word past `2^32` (drawn only when the low
/// word exceeds `2^32 - n`). Written out here because the library's call, with its range
/// checks, cost NSGA-II's tournaments about 50 instructions a draw (tested against
/// `random_range` on many ranges and seeds).
#[inline]
fn uniform_index<R: Rng + ?Sized>(rng: &mut R, n: usize) -> usize {
    let Ok(range) = u32::try_from(n) else {
        return rng.random_range(0..n);
    };
    let product = u64::from(rng.next_u32()) * u64::from(range);
    let (mut high, low) = ((product >> 32) as u32, product as u32);
    if low > range.wrapping_neg() {
        let carry = (u64::from(rng.next_u32()) * u64::from(range)) >> 32;
        high += u32::from(low.checked_add(carry as u32).is_none());
    }
    high as usize
}

/// The `room` members of a front with the largest crowding distances, ties by position: the
/// cut of the last front in survival. Only the set is chosen (survival writes the survivors
/// in the sort's order, not by distance).
#[derive(Debug, Clone, Default)]
struct LeastCrowded {
    /// The chosen positions, in no particular order.
    positions: Vec<usize>,
    packed: Vec<u64>,
    wide: Vec<(u64, usize)>,
}

impl LeastCrowded {
    /// Chooses `room` positions of `crowding` (`0 < room < crowding.len()`): the `room`
    /// smallest keys `(!total_order_key(d), position)` (the complement orders as `total_cmp`
    /// reversed).
    ///
    /// The keys are packed into one `u64` each, the key's low bits replaced by the position,
    /// which orders by the key's high bits, then position: a selection of `u64`s instead of
    /// pairs. It chooses the set of the full keys unless a run of equal high bits straddles
    /// the cut (crowding distances that agree to about 56 bits there); then the pairs are
    /// selected instead.
    fn select(&mut self, crowding: &[f64], room: usize) {
        self.positions.clear();
        let len = crowding.len();
        let bits = usize::BITS - (len - 1).leading_zeros();
        if bits <= 32 && room > 0 && room < len {
            let mask = u64::MAX >> (u64::BITS - bits.max(1));
            self.packed.clear();
            self.packed.extend(
                crowding
                    .iter()
                    .enumerate()
                    .map(|(j, &d)| (!total_order_key(d) & !mask) | j as u64),
            );
            self.packed.select_nth_unstable(room - 1);
            let boundary = self.packed[room - 1] & !mask;
            if self.packed[room..]
                .iter()
                .all(|&key| key & !mask != boundary)
            {
                self.positions
                    .extend(self.packed[..room].iter().map(|&key| (key & mask) as usize));
                return;
            }
        }
        self.select_wide(crowding, room);
    }

    /// [`LeastCrowded::select`] on `(key, position)` pairs.
    fn select_wide(&mut self, crowding: &[f64], room: usize) {
        self.positions.clear();
        self.wide.clear();
        self.wide.extend(
            crowding
                .iter()
                .enumerate()
                .map(|(j, &d)| (!total_order_key(d), j)),
        );
        if room == 0 {
            return;
        }
        if room < self.wide.len() {
            self.wide.select_nth_unstable(room - 1);
        }
        let chosen = &self.wide[..room.min(crowding.len())];
        self.positions.extend(chosen.iter().map(|&(_, j)| j));
    }
}

impl<P: Problem + ?Sized, R: Rng + ?Sized> Optimizer<P, R> for Nsga2 {
    fn name(&self) -> &str {
        "nsga2"
    }

    fn init(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<()> {
        self.ask_initial(problem, rng, budget)?;
        evaluate_population(problem, &mut self.offspring, 0, self.params.evaluation)?;
        self.absorb()
    }

    fn step(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<StepOutcome> {
        if self.pending == Pending::None && self.ask(problem, rng, budget)? == 0 {
            return Ok(StepOutcome::Finished);
        }
        self.check_problem(problem)?;
        evaluate_population(problem, &mut self.offspring, 0, self.params.evaluation)?;
        self.absorb()?;
        Ok(StepOutcome::Continue)
    }

    fn population(&self) -> &Population {
        &self.population
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The feasible members of the first front, duplicates (equal objective vectors) removed.
    fn feasible_front(&self) -> Population {
        let mut members: Vec<usize> = (0..self.population.len())
            .filter(|&i| self.ranks[i] == 0 && self.population.is_feasible(i))
            .collect();
        let objectives = |i: usize| self.population.objectives(i);
        members.sort_by(|&a, &b| {
            objectives(a)
                .iter()
                .zip(objectives(b))
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(a.cmp(&b))
        });
        members.dedup_by(|a, b| objectives(*a) == objectives(*b));
        self.population.select(&members)
    }

    fn front_len(&self) -> usize {
        self.feasible_front_len
    }

    fn pending_batch(&self) -> Option<Batch<'_>> {
        (self.pending != Pending::None).then(|| Batch::of(&self.offspring, 0))
    }
}

impl<P: Problem + ?Sized, R: Rng + ?Sized> AskTell<P, R> for Nsga2 {
    fn ask_initial(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<usize> {
        validate_problem(problem)?;
        let n = self.params.population_size;
        self.population = Population::for_problem(problem, n);
        self.offspring = Population::for_problem(problem, n);
        self.merged = Population::for_problem(problem, 2 * n);
        self.ranks.clear();
        self.crowding.clear();
        self.child1 = vec![0.0; problem.num_variables()];
        self.child2 = vec![0.0; problem.num_variables()];
        self.evaluations = 0;
        self.initialized = false;
        self.feasible_front_len = 0;
        self.pending = Pending::None;
        // The caller's positions first, then uniform sampling in the box; partial when the
        // budget is smaller than N.
        let initial = n.min(budget.max_evaluations);
        self.offspring.resize(initial);
        seed_initial_population(
            problem,
            &self.initial_positions,
            n,
            &mut self.offspring,
            rng,
        )?;
        self.pending = Pending::Initial;
        Ok(initial)
    }

    fn ask(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<usize> {
        if self.pending != Pending::None {
            return Ok(self.offspring.len());
        }
        if !self.initialized {
            return Err(MooError::NotInitialized { algorithm: "nsga2" });
        }
        self.check_problem(problem)?;
        let count = self.params.population_size.min(budget.max_evaluations);
        if count == 0 || self.population.is_empty() {
            return Ok(0);
        }
        self.draw_offspring(problem, count, rng);
        self.pending = Pending::Offspring;
        Ok(count)
    }

    fn tell(&mut self, problem: &P, objectives: &[f64], constraints: &[f64]) -> Result<()> {
        if self.pending == Pending::None {
            return Err(MooError::NothingAsked { algorithm: "nsga2" });
        }
        if self.pending == Pending::Offspring {
            self.check_problem(problem)?;
        }
        store_told(problem, &mut self.offspring, 0, objectives, constraints)?;
        self.absorb()
    }
}

/// Checkpoints: the state between generations (parameters, counters, parents with their
/// ranks and crowding distances, a pending batch); scratch buffers are rebuilt.
#[cfg(feature = "serde")]
mod snapshot {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::{Nsga2, Nsga2Params, Pending};
    use crate::checkpoint::Checkpointable;
    use crate::error::{MooError, Result};
    use crate::population::Population;

    #[derive(Serialize)]
    struct Nsga2Ref<'a> {
        params: &'a Nsga2Params,
        initial_positions: &'a [Vec<f64>],
        initialized: bool,
        evaluations: usize,
        pending: Pending,
        population: &'a Population,
        ranks: &'a [usize],
        #[serde(serialize_with = "crate::floats::serialize")]
        crowding: &'a [f64],
        batch: &'a Population,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Nsga2Owned {
        params: Nsga2Params,
        initial_positions: Vec<Vec<f64>>,
        initialized: bool,
        evaluations: usize,
        pending: Pending,
        population: Population,
        ranks: Vec<usize>,
        #[serde(deserialize_with = "crate::floats::deserialize")]
        crowding: Vec<f64>,
        batch: Population,
    }

    impl Serialize for Nsga2 {
        fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
            Nsga2Ref {
                params: &self.params,
                initial_positions: &self.initial_positions,
                initialized: self.initialized,
                evaluations: self.evaluations,
                pending: self.pending,
                population: &self.population,
                ranks: &self.ranks,
                crowding: &self.crowding,
                batch: &self.offspring,
            }
            .serialize(serializer)
        }
    }

    impl<'de> Deserialize<'de> for Nsga2 {
        fn deserialize<D: Deserializer<'de>>(
            deserializer: D,
        ) -> std::result::Result<Self, D::Error> {
            let owned = Nsga2Owned::deserialize(deserializer)?;
            restore(owned).map_err(serde::de::Error::custom)
        }
    }

    impl Checkpointable for Nsga2 {
        const ALGORITHM: &'static str = "nsga2";
    }

    fn restore(s: Nsga2Owned) -> Result<Nsga2> {
        let inconsistent = |reason: String| MooError::InvalidCheckpoint {
            reason: format!("nsga2 state: {reason}"),
        };
        let shape = |p: &Population| (p.num_variables(), p.num_objectives(), p.num_constraints());
        let n = s.params.population_size;
        if shape(&s.population) != shape(&s.batch) || s.population.num_variables() == 0 {
            return Err(inconsistent(format!(
                "population shape {:?} and batch shape {:?}",
                shape(&s.population),
                shape(&s.batch)
            )));
        }
        if s.ranks.len() != s.population.len() || s.crowding.len() != s.population.len() {
            return Err(inconsistent(format!(
                "{} ranks and {} crowding distances for {} parents",
                s.ranks.len(),
                s.crowding.len(),
                s.population.len()
            )));
        }
        if s.population.len() > n || s.batch.len() > n {
            return Err(inconsistent(format!(
                "{} parents and {} candidates for a population of {n}",
                s.population.len(),
                s.batch.len()
            )));
        }
        if !s.initialized && s.pending != Pending::Initial {
            return Err(inconsistent("neither initialised nor asked".to_owned()));
        }
        let (nv, no, nc) = shape(&s.population);
        let mut optimizer = Nsga2::new(s.params)?;
        optimizer.initial_positions = s.initial_positions;
        optimizer.initialized = s.initialized;
        optimizer.evaluations = s.evaluations;
        optimizer.pending = s.pending;
        optimizer.feasible_front_len = (0..s.population.len())
            .filter(|&i| s.ranks[i] == 0 && s.population.is_feasible(i))
            .count();
        optimizer.population = s.population;
        optimizer.ranks = s.ranks;
        optimizer.crowding = s.crowding;
        optimizer.offspring = s.batch;
        optimizer.merged = Population::with_capacity(nv, no, nc, 2 * n);
        optimizer.child1 = vec![0.0; nv];
        optimizer.child2 = vec![0.0; nv];
        Ok(optimizer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_population_past_the_limit_is_refused_before_any_allocation() {
        for population in [crate::MAX_POPULATION + 1, 1 << 40, usize::MAX] {
            let params = Nsga2Params {
                population_size: population,
                ..Nsga2Params::default()
            };
            let error = Nsga2::new(params).unwrap_err().to_string();
            assert!(error.contains("exceeds the limit of 1000000"), "{error}");
        }
        let params = Nsga2Params {
            population_size: crate::MAX_POPULATION,
            ..Nsga2Params::default()
        };
        assert_eq!(params.validate(), Ok(()));
    }

    /// Crowding distances with ties (infinities, zeros, repeated values) and neighbours a few
    /// ulps apart, which share the packed keys' high bits.
    fn crowding_value() -> impl proptest::strategy::Strategy<Value = f64> {
        use proptest::prelude::*;
        prop_oneof![
            Just(f64::INFINITY),
            Just(0.0),
            (0u64..4).prop_map(|k| f64::from_bits(0.75f64.to_bits() + k)),
            (0i32..3).prop_map(|k| f64::from(k) / 2.0),
            0.0f64..4.0,
        ]
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]

        #[test]
        fn packed_cut_equals_the_pairs(
            crowding in proptest::collection::vec(crowding_value(), 2..250),
            room_fraction in 0.0f64..1.0,
        ) {
            let room = 1 + ((crowding.len() - 1) as f64 * room_fraction) as usize;
            let room = room.min(crowding.len() - 1);
            let mut packed = LeastCrowded::default();
            packed.select(&crowding, room);
            packed.positions.sort_unstable();
            let mut wide = LeastCrowded::default();
            wide.select_wide(&crowding, room);
            wide.positions.sort_unstable();
            proptest::prop_assert_eq!(&packed.positions, &wide.positions);
            // The pairs' order, spelled out: decreasing distance, ties by position; the
            // first `room` of it, as a set.
            let mut plain: Vec<usize> = (0..crowding.len()).collect();
            plain.sort_by(|&a, &b| crowding[b].total_cmp(&crowding[a]).then(a.cmp(&b)));
            plain.truncate(room);
            plain.sort_unstable();
            proptest::prop_assert_eq!(&packed.positions, &plain);
        }
    }
    #[test]
    fn uniform_index_is_random_range() {
        use rand::RngCore;
        let ranges = [
            1usize,
            2,
            3,
            7,
            100,
            101,
            200,
            1000,
            65_537,
            3 << 30,
            u32::MAX as usize,
        ];
        for seed in 0..20u64 {
            for &n in &ranges {
                let mut mine = Xoshiro256PlusPlus::seed_from_u64(seed);
                let mut theirs = mine.clone();
                for _ in 0..2_000 {
                    let value = uniform_index(&mut mine, n);
                    assert!(value < n);
                    assert_eq!(value, theirs.random_range(0..n), "seed {seed}, n {n}");
                }
                // The same number of draws.
                assert_eq!(mine.next_u64(), theirs.next_u64());
            }
        }
        // Beyond `u32`, rand's own call.
        let n = (u32::MAX as usize) + 3;
        let mut mine = Xoshiro256PlusPlus::seed_from_u64(9);
        let mut theirs = mine.clone();
        assert_eq!(uniform_index(&mut mine, n), theirs.random_range(0..n));
    }

    use crate::problem::Bounds;
    use crate::runner::{RunStatus, StopReason, Termination, run, run_with_observer};
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use std::ops::ControlFlow;

    /// BNH on its usual box [0, 5] x [0, 3] (Binh and Korn 1997), written out here so that
    /// the optimiser's tests do not depend on the problem suite.
    struct Bnh(Bounds);
    impl Problem for Bnh {
        fn bounds(&self) -> &Bounds {
            &self.0
        }
        fn num_objectives(&self) -> usize {
            2
        }
        fn num_inequality_constraints(&self) -> usize {
            2
        }
        fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<()> {
            f[0] = 4.0 * x[0] * x[0] + 4.0 * x[1] * x[1];
            f[1] = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2);
            g[0] = (x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0;
            g[1] = 7.7 - (x[0] - 8.0).powi(2) - (x[1] + 3.0).powi(2);
            Ok(())
        }
    }

    /// Two objectives and one constraint over `width` variables, one of them fixed
    /// (`lower == upper`) from three variables on.
    struct Widths(Bounds);
    impl Problem for Widths {
        fn bounds(&self) -> &Bounds {
            &self.0
        }
        fn num_objectives(&self) -> usize {
            2
        }
        fn num_inequality_constraints(&self) -> usize {
            1
        }
        fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<()> {
            let rest: f64 = x[1..].iter().map(|v| v * v).sum();
            f[0] = x[0];
            f[1] = 1.0 + rest - x[0].sqrt();
            g[0] = 0.2 - x[0] - rest;
            Ok(())
        }
    }

    #[test]
    fn constant_width_loops_give_the_bits_of_the_opaque_width_loop() {
        for width in 1..=10 {
            let lower = vec![0.0; width];
            let mut upper: Vec<f64> = (0..width).map(|k| 1.0 + k as f64).collect();
            if width >= 3 {
                upper[2] = 0.0;
            }
            let problem = Widths(Bounds::new(lower, upper).unwrap());
            let finish = |opaque_width: bool| {
                let mut optimizer = Nsga2::new(Nsga2Params {
                    population_size: 20,
                    ..Nsga2Params::default()
                })
                .unwrap();
                optimizer.opaque_width = opaque_width;
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(width as u64);
                run(
                    &mut optimizer,
                    &problem,
                    &mut rng,
                    &Termination::Generations(15),
                )
                .unwrap();
                let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                (
                    bits(optimizer.population.all_variables()),
                    bits(optimizer.population.all_objectives()),
                    optimizer.ranks.clone(),
                )
            };
            assert_eq!(finish(false), finish(true), "{width} variables");
        }
    }

    fn bnh() -> Bnh {
        Bnh(Bounds::new(vec![0.0, 0.0], vec![5.0, 3.0]).unwrap())
    }

    /// The analytic BNH front: x1 = x2 = s for s in [0, 3], then x2 = 3, x1 in [3, 5].
    fn bnh_front(n: usize) -> Vec<[f64; 2]> {
        let p = bnh();
        (0..n)
            .map(|i| {
                let t = 5.0 * i as f64 / (n - 1) as f64;
                let x = if t <= 3.0 { [t, t] } else { [t, 3.0] };
                let (mut f, mut g) = ([0.0; 2], [0.0; 2]);
                p.evaluate(&x, &mut f, &mut g).unwrap();
                f
            })
            .collect()
    }

    /// IGD: mean distance from each reference point to its nearest obtained point.
    fn igd(reference: &[[f64; 2]], front: &Population) -> f64 {
        reference
            .iter()
            .map(|r| {
                front
                    .iter()
                    .map(|s| {
                        ((s.objectives[0] - r[0]).powi(2) + (s.objectives[1] - r[1]).powi(2)).sqrt()
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .sum::<f64>()
            / reference.len() as f64
    }

    fn run_bnh(seed: u64, params: Nsga2Params, termination: Termination) -> crate::RunResult {
        let mut optimizer = Nsga2::new(params).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        run(&mut optimizer, &bnh(), &mut rng, &termination).unwrap()
    }

    #[test]
    fn defaults_and_validation() {
        let p = Nsga2Params::default();
        assert_eq!(p.population_size, 100);
        assert!(p.validate().is_ok());
        let bad = Nsga2Params {
            population_size: 1,
            ..p
        };
        assert!(matches!(
            Nsga2::new(bad),
            Err(MooError::InvalidParameter {
                name: "population_size",
                ..
            })
        ));
    }

    #[test]
    fn step_before_init_is_an_error() {
        let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
        let result =
            Optimizer::<Bnh, _>::step(&mut optimizer, &bnh(), &mut rng, &Budget::evaluations(100));
        assert_eq!(result, Err(MooError::NotInitialized { algorithm: "nsga2" }));
    }

    #[test]
    fn reaches_the_bnh_front() {
        let result = run_bnh(1, Nsga2Params::default(), Termination::Generations(250));
        assert_eq!(result.evaluations, 25_000);
        assert_eq!(result.generations, 250);
        assert_eq!(result.status, RunStatus::Feasible);
        assert_eq!(result.stop_reason, StopReason::Generations);
        assert!(result.front.iter().all(|s| s.is_feasible()));
        let value = igd(&bnh_front(2001), &result.front);
        // Against this 2,001-point front pymoo 0.6.2's NSGA-II gives 0.50-0.55 (seeds 1-3);
        // a perfectly even 100-point front would give about 0.4.
        assert!(value < 0.6, "IGD {value}");
    }

    #[test]
    fn initial_positions_seed_the_first_individuals() {
        let problem = Bnh(Bounds::new(vec![0.0, 0.0], vec![5.0, 3.0]).unwrap());
        let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
        optimizer.initial_positions = vec![vec![1.0, 1.0], vec![2.5, 0.5]];
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let budget = Budget {
            max_evaluations: 100,
            run_evaluations: Some(100),
            run_generations: None,
        };
        Optimizer::<Bnh, _>::init(&mut optimizer, &problem, &mut rng, &budget).unwrap();
        // Survival reorders the population: look the seeded points up by value.
        let population = Optimizer::<Bnh, Xoshiro256PlusPlus>::population(&optimizer);
        for seed in [[1.0, 1.0], [2.5, 0.5]] {
            assert!(
                (0..population.len()).any(|i| population.variables(i) == seed),
                "seeded point {seed:?} missing"
            );
        }
    }

    #[test]
    fn initial_positions_are_checked() {
        let problem = Bnh(Bounds::new(vec![0.0, 0.0], vec![5.0, 3.0]).unwrap());
        let budget = Budget {
            max_evaluations: 100,
            run_evaluations: Some(100),
            run_generations: None,
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
        optimizer.initial_positions = vec![vec![1.0]];
        assert!(matches!(
            Optimizer::<Bnh, _>::init(&mut optimizer, &problem, &mut rng, &budget),
            Err(MooError::DimensionMismatch {
                what: "initial position",
                expected: 2,
                actual: 1
            })
        ));
        optimizer.initial_positions = vec![vec![9.0, 1.0]];
        assert!(matches!(
            Optimizer::<Bnh, _>::init(&mut optimizer, &problem, &mut rng, &budget),
            Err(MooError::InvalidParameter {
                name: "initial_positions",
                ..
            })
        ));
    }

    #[test]
    fn evaluation_budget_is_never_exceeded() {
        let result = run_bnh(2, Nsga2Params::default(), Termination::Evaluations(1050));
        assert_eq!(result.evaluations, 1050);
        // Generation 1 = 100 initial, 2..=10 = 900 more, 11 = a partial generation of 50.
        assert_eq!(result.generations, 11);
        assert_eq!(result.stop_reason, StopReason::Evaluations);
        // A budget below the population size evaluates a partial initial population.
        let small = run_bnh(2, Nsga2Params::default(), Termination::Evaluations(30));
        assert_eq!((small.evaluations, small.generations), (30, 1));
        assert_eq!(small.population.len(), 30);
    }

    #[test]
    fn serial_and_parallel_runs_are_bit_identical() {
        let serial = run_bnh(3, Nsga2Params::default(), Termination::Generations(30));
        let parallel = run_bnh(
            3,
            Nsga2Params {
                evaluation: EvaluationMode::Parallel,
                ..Nsga2Params::default()
            },
            Termination::Generations(30),
        );
        assert_eq!(serial.population, parallel.population);
        assert_eq!(serial.front, parallel.front);
    }

    #[test]
    fn observer_sees_every_generation_and_can_stop() {
        let mut seen = Vec::new();
        let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
        let result = run_with_observer(
            &mut optimizer,
            &bnh(),
            &mut rng,
            &Termination::Generations(100),
            |p| {
                seen.push((p.generation, p.evaluations));
                assert!(p.front_len <= p.feasible_count);
                if p.generation == 3 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
        )
        .unwrap();
        assert_eq!(seen, vec![(1, 100), (2, 200), (3, 300)]);
        assert_eq!(result.stop_reason, StopReason::Observer);
        assert_eq!(result.generations, 3);
    }

    /// Never feasible: g(x) = 1 + (x - 0.3)^2 > 0; objectives x and 1 - x.
    struct Infeasible(Bounds);
    impl Problem for Infeasible {
        fn bounds(&self) -> &Bounds {
            &self.0
        }
        fn num_objectives(&self) -> usize {
            2
        }
        fn num_inequality_constraints(&self) -> usize {
            1
        }
        fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<()> {
            f[0] = x[0];
            f[1] = 1.0 - x[0];
            g[0] = 1.0 + (x[0] - 0.3).powi(2);
            Ok(())
        }
    }

    #[test]
    fn a_never_feasible_run_returns_the_least_violating_solutions() {
        let problem = Infeasible(Bounds::uniform(1, 0.0, 1.0).unwrap());
        let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let result = run(
            &mut optimizer,
            &problem,
            &mut rng,
            &Termination::Generations(50),
        )
        .unwrap();
        assert_eq!(result.status, RunStatus::NoFeasibleSolution);
        assert!(!result.front.is_empty());
        let best = result.front.violation(0);
        assert!((1.0..1.0 + 1e-6).contains(&best), "violation {best}");
        assert_eq!(result.population.min_violation(), Some(best));
    }

    /// NaN objective for x > 0.9.
    struct Nan(Bounds);
    impl Problem for Nan {
        fn bounds(&self) -> &Bounds {
            &self.0
        }
        fn num_objectives(&self) -> usize {
            2
        }
        fn evaluate(&self, x: &[f64], f: &mut [f64], _: &mut [f64]) -> Result<()> {
            f[0] = x[0];
            f[1] = if x[0] > 0.9 { f64::NAN } else { 1.0 - x[0] };
            Ok(())
        }
    }

    #[test]
    fn nan_objectives_stop_the_run_with_a_typed_error() {
        let problem = Nan(Bounds::uniform(1, 0.0, 1.0).unwrap());
        let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(6);
        let error = run(
            &mut optimizer,
            &problem,
            &mut rng,
            &Termination::Generations(10),
        )
        .unwrap_err();
        assert!(matches!(
            error,
            MooError::NonFiniteEvaluation {
                what: "objective",
                index: 1,
                ..
            }
        ));
    }

    #[test]
    fn wall_time_stops_after_the_first_generation_that_ends_late() {
        let result = run_bnh(
            7,
            Nsga2Params::default(),
            Termination::AnyOf(vec![
                Termination::WallTime(std::time::Duration::from_nanos(1)),
                Termination::Generations(1000),
            ]),
        );
        assert_eq!(result.stop_reason, StopReason::WallTime);
        assert_eq!(result.generations, 1);
    }

    #[test]
    fn a_changed_problem_is_rejected() {
        let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
        let budget = Budget::evaluations(100);
        Optimizer::<dyn Problem, _>::init(&mut optimizer, &bnh(), &mut rng, &budget).unwrap();
        let other = Nan(Bounds::uniform(1, 0.0, 1.0).unwrap());
        assert!(matches!(
            Optimizer::<dyn Problem, _>::step(&mut optimizer, &other, &mut rng, &budget),
            Err(MooError::ProblemMismatch { .. })
        ));
    }

    #[test]
    fn pinned_values_for_seed_42() {
        // Value stability: any change to the random stream, the operators or survival changes
        // these bits. Update them only for a deliberate, documented change.
        let result = run_bnh(42, Nsga2Params::default(), Termination::Generations(20));
        let first = result.population.get(0);
        let sum: f64 = result.population.all_objectives().iter().sum();
        // Issue 24's eighth round changed these once (the survivors in the sort's
        // lexicographic order, ties by position in it; `docs/moo.md`): the first row is now
        // the smallest `f_1`.
        assert_eq!(first.variables, &[0.01568787812895822, 0.11797790946287179]);
        assert_eq!(first.objectives, &[0.05665958656567448, 48.67750702072312]);
        assert_eq!(sum, 6532.881617342262);
        assert_eq!(result.front.len(), 100);
    }
}
