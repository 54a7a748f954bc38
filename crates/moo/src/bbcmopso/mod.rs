//! BB-CMOPSO: the bare-bones constrained multi-objective particle swarm optimiser of the paper
//! (Section 5), as an [`Optimizer`] for the crate's runner.
//!
//! One iteration (Section 5.2, Steps 3-7), for a swarm whose positions have been evaluated and
//! whose reserve sets hold the solutions found so far:
//!
//! 1. the violation degrees `cv` are normalised over the swarm and the personal bests
//!    ([`violation`], Section 5.1.1);
//! 2. for each particle in turn: its global leader is drawn from the infeasible reserve set
//!    with probability `p_sl(t)`, else from the feasible one (Remark 2 for empty sets), as the
//!    member of smallest objective-space angle (Definition 16, [`reference::leader`]); its
//!    personal best is updated (Section 5.1.2, [`reference::personal_best`]); its new position
//!    comes from Eq. (67) and the time-varying
//!    mutation of Algorithm 1, clamped to the box (Remark 3, [`motion`]);
//! 3. the swarm is evaluated (serially or in parallel, with the same results);
//! 4. the feasible reserve set takes the new feasible positions, then the infeasible reserve
//!    set is updated against it with rules (a) and (b) (Section 5.1.3,
//!    [`reference::reserve`]).
//!
//! The rules of Section 5.1 are in [`mod@reference`], written as the paper states them; the
//! leader choice and the reserve updates run by default through the faster kernels of
//! [`fast`], which give the same choices, draws and sets bit for bit ([`Kernels`] selects).
//!
//! The initial swarm is uniform in the box by default; Step 2's "in the feasible region" is
//! offered as rejection sampling ([`InitialSwarm::Feasible`], every sample an evaluation).
//! Each particle's personal best starts as itself and both reserve sets start empty; the
//! initial swarm then fills them (Step 4).
//!
//! The run's result ([`Optimizer::feasible_front`]) is the feasible reserve set.
//!
//! Every random draw happens on the calling thread in a fixed order (particle by particle:
//! leader source, angle ties, personal-best coin, Eq. (67) per dimension, mutation), so a run
//! is a pure function of the seed whatever [`crate::EvaluationMode`] mode is chosen.
//!
//! ```
//! use rand::SeedableRng;
//! use rand_xoshiro::Xoshiro256PlusPlus;
//! use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
//! use skyfront_moo::{Bounds, Problem, Result, RunStatus, Termination, run};
//!
//! /// Minimise (x^2, (x - 2)^2) subject to x >= 0.5.
//! struct Schaffer { bounds: Bounds }
//! impl Problem for Schaffer {
//!     fn bounds(&self) -> &Bounds { &self.bounds }
//!     fn num_objectives(&self) -> usize { 2 }
//!     fn num_inequality_constraints(&self) -> usize { 1 }
//!     fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<()> {
//!         f[0] = x[0] * x[0];
//!         f[1] = (x[0] - 2.0).powi(2);
//!         g[0] = 0.5 - x[0];
//!         Ok(())
//!     }
//! }
//!
//! let problem = Schaffer { bounds: Bounds::uniform(1, -10.0, 10.0)? };
//! let params = BbCmopsoParams { swarm_size: 20, ..BbCmopsoParams::default() };
//! let mut optimizer = BbCmopso::new(params)?;
//! let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
//! let result = run(&mut optimizer, &problem, &mut rng, &Termination::Evaluations(2_000))?;
//! assert_eq!(result.status, RunStatus::Feasible);
//! assert_eq!(result.evaluations, 2_000);
//! // Every solution is feasible (x >= 0.5) and close to the Pareto set x in [0.5, 2].
//! assert!(result.front.iter().all(|s| s.variables[0] >= 0.5 && s.variables[0] < 2.05));
//! # Ok::<(), skyfront_moo::MooError>(())
//! ```

pub mod fast;
pub mod motion;
pub mod params;
pub mod reference;
pub mod violation;

pub use params::{
    AngleSpace, BbCmopsoParams, DuplicateObjectives, InitialSwarm, InitialSwarmKind,
    IterationHorizon, Kernels,
};

use rand::Rng;

use crate::algorithm::{
    AskTell, Batch, Budget, Optimizer, StepOutcome, seed_initial_population, store_told,
};
use crate::error::{MooError, Result};
use crate::evaluate::{EvaluationMode, evaluate_population, fill_and_evaluate};
use crate::feasible_start::rejection_sample;
use crate::population::Population;
use crate::problem::{Problem, validate_problem};

use crate::problem::Bounds;
use fast::{AngleCandidates, ReserveScratch};
use motion::{Leaders, backbone_position, mutation_probability, time_varying_mutation};
use reference::leader::{
    AngleFrame, LeaderSource, choose_leader_source, closest_by_angle, infeasible_leader_probability,
};
use reference::personal_best::{PersonalBestChoice, update_personal_best};
use reference::reserve::{ConstraintLayout, FeasibleRules, InfeasibleRules, NewPositions};
use violation::ViolationScale;

const NAME: &str = "bb-cmopso";

/// The BB-CMOPSO optimiser. Create it with [`BbCmopso::new`], then drive it with the runner
/// ([`crate::run`], [`crate::Run`]), by hand ([`Optimizer::init`], [`Optimizer::step`]) or by
/// ask/tell ([`AskTell`]).
#[derive(Debug, Clone)]
pub struct BbCmopso {
    params: BbCmopsoParams,
    /// Positions for the first particles of the initial swarm (Step 2), for problems with a
    /// feasible-biased initialiser of their own (the trajectory problem); the remaining
    /// particles are drawn uniformly in the box. Empty by default. Checked by `init`: at most
    /// `swarm_size` positions, each of the problem's dimension, finite and inside the box.
    pub initial_positions: Vec<Vec<f64>>,
    state: Option<State>,
    /// The initial swarm between its ask and its tell.
    initial: Option<InitialBatch>,
}

/// The initial swarm (Step 2) asked and not yet told, with the run's `T_max`.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct InitialBatch {
    swarm: Population,
    horizon: usize,
}

/// Everything a run carries between iterations.
#[derive(Debug, Clone)]
struct State {
    /// Current positions `x_i(t)`, evaluated.
    swarm: Population,
    /// Personal bests `xp_i`, evaluated.
    personal_bests: Population,
    /// The feasible reserve set.
    feasible: Population,
    /// The infeasible reserve set.
    infeasible: Population,
    /// Iterations done (the `t` of the schedules).
    iteration: usize,
    /// `T_max`.
    horizon: usize,
    evaluations: usize,
    scale: ViolationScale,
    scratch: ReserveScratch,
    /// Row indices of the feasible / infeasible particles just evaluated.
    feasible_rows: Vec<usize>,
    infeasible_rows: Vec<usize>,
    /// The reserve sets prepared for the angle of Definition 16, and the swarm's objective
    /// vectors in each set's frame (feasible frame, then infeasible frame).
    feasible_angles: LeaderSet,
    infeasible_angles: LeaderSet,
    /// The frame `feasible_angles` was prepared in when the reserve update prepared it beside
    /// the infeasible set's update (`None`: `map_for_angles` prepares it).
    feasible_frame: Option<AngleFrame>,
    mapped_swarm: Vec<f64>,
    /// The chosen global leader's decision vector.
    leader: Vec<f64>,
    /// The moved particles' new positions `x_i(t + 1)` (rows `pending_from..` of the swarm),
    /// between ask and tell.
    candidates: Population,
    /// The first moved particle while a batch is pending.
    pending_from: Option<usize>,
    /// The problem's number of inequality constraints and equality tolerance (for the
    /// violation scale of Section 5.1.1, rebuilt from a checkpoint, and the copy test).
    num_inequality: usize,
    equality_tolerance: f64,
}

impl BbCmopso {
    /// An optimiser with the given parameters.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] from [`BbCmopsoParams::validate`].
    pub fn new(params: BbCmopsoParams) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            initial_positions: Vec::new(),
            state: None,
            initial: None,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &BbCmopsoParams {
        &self.params
    }

    /// The feasible reserve set (empty before `init`).
    pub fn feasible_reserve(&self) -> Option<&Population> {
        self.state.as_ref().map(|s| &s.feasible)
    }

    /// The infeasible reserve set (empty before `init`).
    pub fn infeasible_reserve(&self) -> Option<&Population> {
        self.state.as_ref().map(|s| &s.infeasible)
    }

    /// The personal bests `xp_i`.
    pub fn personal_bests(&self) -> Option<&Population> {
        self.state.as_ref().map(|s| &s.personal_bests)
    }

    /// The iteration counter `t` and the horizon `T_max` of the current run.
    pub fn schedule(&self) -> Option<(usize, usize)> {
        self.state.as_ref().map(|s| (s.iteration, s.horizon))
    }
}

/// One reserve set prepared for the leader choice of Definition 16 by the run's kernels.
#[derive(Debug, Clone, Default)]
struct LeaderSet {
    /// [`Kernels::Reference`]: the members' objective vectors in the angle frame.
    mapped: Vec<f64>,
    num_objectives: usize,
    /// [`Kernels::Fast`]: the same, with the indexes.
    fast: AngleCandidates,
}

impl LeaderSet {
    /// Prepares the members `objectives` (flat, `m` per member) mapped by `frame`.
    fn prepare(&mut self, kernels: Kernels, frame: &AngleFrame, objectives: &[f64], m: usize) {
        self.num_objectives = m;
        self.mapped.clear();
        match kernels {
            Kernels::Fast => self.fast.prepare(frame, objectives, m),
            Kernels::Reference if m > 0 => {
                self.mapped.resize(objectives.len(), 0.0);
                for (point, mapped) in objectives
                    .chunks_exact(m)
                    .zip(self.mapped.chunks_exact_mut(m))
                {
                    frame.map_into(point, mapped);
                }
            }
            Kernels::Reference => {}
        }
    }

    /// The member of smallest angle to `particle` (mapped to the same frame), ties at random.
    fn closest<R: Rng + ?Sized>(
        &self,
        kernels: Kernels,
        particle: &[f64],
        rng: &mut R,
    ) -> Option<usize> {
        match kernels {
            Kernels::Fast => self.fast.closest(particle, rng),
            Kernels::Reference => {
                closest_by_angle(particle, &self.mapped, self.num_objectives, rng)
            }
        }
    }
}

/// What every particle's move of one iteration shares (Step 6).
struct MoveContext<'a> {
    params: &'a BbCmopsoParams,
    bounds: &'a Bounds,
    /// `p_sl(t)` and `p_m(t)`.
    leader_probability: f64,
    mutation: f64,
}

/// The frame of Definition 16's angle for the leaders of `set`: the identity for raw angles,
/// else normalised over the swarm and the set.
fn angle_frame(space: AngleSpace, set: &Population, swarm: &Population) -> AngleFrame {
    let m = swarm.num_objectives();
    match space {
        AngleSpace::Raw => AngleFrame::identity(m),
        AngleSpace::Normalised => {
            let mut points = swarm.all_objectives().to_vec();
            points.extend_from_slice(set.all_objectives());
            AngleFrame::normalising(&points, m)
        }
    }
}

/// Whether the fast reserve update prepares the next feasible leader set beside the
/// infeasible set's update: a run on the pool (more than one thread) with more than two
/// objectives (with two, both are too short to share).
fn prepares_beside(params: &BbCmopsoParams, m: usize) -> bool {
    #[cfg(feature = "parallel")]
    {
        params.evaluation == EvaluationMode::Parallel && m > 2 && rayon::current_num_threads() > 1
    }
    #[cfg(not(feature = "parallel"))]
    {
        let _ = (params, m);
        false
    }
}

/// `rayon::join` with the `parallel` feature, else both calls in order (the same results).
fn join<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
where
    A: FnOnce() -> RA + Send,
    B: FnOnce() -> RB + Send,
    RA: Send,
    RB: Send,
{
    #[cfg(feature = "parallel")]
    {
        rayon::join(a, b)
    }
    #[cfg(not(feature = "parallel"))]
    {
        (a(), b())
    }
}

/// Copies row `j` of `source` over row `i` of `target` (same shape).
#[inline]
fn copy_row(target: &mut Population, i: usize, source: &Population, j: usize) {
    target.copy_row_from(i, source, j);
}

impl State {
    fn check_problem<P: Problem + ?Sized>(&self, problem: &P) -> Result<()> {
        if problem.num_variables() != self.swarm.num_variables()
            || problem.num_objectives() != self.swarm.num_objectives()
            || problem.num_constraints() != self.swarm.num_constraints()
        {
            return Err(MooError::ProblemMismatch {
                reason: format!(
                    "the swarm has {} variables, {} objectives and {} constraints",
                    self.swarm.num_variables(),
                    self.swarm.num_objectives(),
                    self.swarm.num_constraints()
                ),
            });
        }
        Ok(())
    }

    /// Steps 7 and 3-4 after the moved particles' evaluation: their positions and values
    /// enter the swarm and the reserve sets are updated.
    fn absorb_moved(&mut self, params: &BbCmopsoParams) -> Result<()> {
        let first_moving = self
            .pending_from
            .ok_or(MooError::NothingAsked { algorithm: NAME })?;
        let moving = self.candidates.len();
        self.swarm.copy_rows_from(first_moving, &self.candidates);
        self.evaluations += moving;
        self.iteration += 1;
        self.pending_from = None;
        self.update_reserves(params, first_moving)
    }

    /// Step 4: sorts the rows `start..` of the swarm into feasible and infeasible and updates
    /// both reserve sets.
    fn update_reserves(&mut self, params: &BbCmopsoParams, start: usize) -> Result<()> {
        // A leader set prepared for the sets before this update is stale.
        self.feasible_frame = None;
        self.feasible_rows.clear();
        self.infeasible_rows.clear();
        for i in start..self.swarm.len() {
            if self.swarm.is_feasible(i) {
                self.feasible_rows.push(i);
            } else {
                self.infeasible_rows.push(i);
            }
        }
        let feasible_rules = FeasibleRules {
            capacity: params.feasible_capacity,
            duplicates: params.duplicates,
        };
        let infeasible_rules = InfeasibleRules {
            capacity: params.infeasible_capacity,
            sparse_factor: params.sparse_factor,
            duplicates: params.duplicates,
            constraints: ConstraintLayout {
                num_inequality: self.num_inequality,
                equality_tolerance: self.equality_tolerance,
            },
        };
        let rules = (&feasible_rules, &infeasible_rules);
        match params.kernels {
            Kernels::Fast => self.update_reserves_fast(params, rules),
            Kernels::Reference => {
                reference::reserve::update_feasible_reserve(
                    &mut self.feasible,
                    NewPositions {
                        population: &self.swarm,
                        rows: &self.feasible_rows,
                    },
                    &feasible_rules,
                )?;
                reference::reserve::update_infeasible_reserve(
                    &mut self.infeasible,
                    NewPositions {
                        population: &self.swarm,
                        rows: &self.infeasible_rows,
                    },
                    &self.feasible,
                    &infeasible_rules,
                )
            }
        }
    }

    /// Step 4 by the fast kernels; on the pool, the next feasible leader set is prepared
    /// beside the infeasible set's update.
    fn update_reserves_fast(
        &mut self,
        params: &BbCmopsoParams,
        (feasible_rules, infeasible_rules): (&FeasibleRules, &InfeasibleRules),
    ) -> Result<()> {
        // A run on the pool may judge the infeasible candidates there.
        self.scratch.parallel = params.evaluation == EvaluationMode::Parallel;
        let feasible_new = NewPositions {
            population: &self.swarm,
            rows: &self.feasible_rows,
        };
        let infeasible_new = NewPositions {
            population: &self.swarm,
            rows: &self.infeasible_rows,
        };
        fast::update_feasible_reserve(
            &mut self.feasible,
            feasible_new,
            feasible_rules,
            &mut self.scratch,
        )?;
        let mut update_infeasible = |scratch: &mut ReserveScratch| {
            fast::update_infeasible_reserve(
                &mut self.infeasible,
                infeasible_new,
                &self.feasible,
                infeasible_rules,
                scratch,
            )
        };
        if !prepares_beside(params, self.swarm.num_objectives()) {
            return update_infeasible(&mut self.scratch);
        }
        // The next iteration's feasible leader set depends only on the feasible set and the
        // swarm, both final here: prepared on the pool while the infeasible set is updated
        // (the same preparation `map_for_angles` would make).
        let (scratch, angles) = (&mut self.scratch, &mut self.feasible_angles);
        let (feasible, swarm) = (&self.feasible, &self.swarm);
        let (updated, frame) = join(
            || update_infeasible(scratch),
            || {
                let m = swarm.num_objectives();
                let frame = angle_frame(params.angle_space, feasible, swarm);
                angles.prepare(Kernels::Fast, &frame, feasible.all_objectives(), m);
                frame
            },
        );
        self.feasible_frame = Some(frame);
        updated
    }

    /// Step 6 for particle `i`: its global leader, its personal best, and its new position
    /// (written to `position`).
    fn move_particle<R: Rng + ?Sized>(
        &mut self,
        i: usize,
        context: &MoveContext<'_>,
        position: &mut [f64],
        rng: &mut R,
    ) {
        let m = self.swarm.num_objectives();
        let kernels = context.params.kernels;
        // (1) The global leader (Section 5.1.4).
        let source = choose_leader_source(
            context.leader_probability,
            self.feasible.len(),
            self.infeasible.len(),
            rng,
        );
        let in_infeasible_frame = self.swarm.len() * m;
        let chosen = match source {
            LeaderSource::Feasible => self
                .feasible_angles
                .closest(kernels, &self.mapped_swarm[i * m..(i + 1) * m], rng)
                .map(|j| self.feasible.variables(j)),
            LeaderSource::Infeasible => {
                let particle = &self.mapped_swarm
                    [in_infeasible_frame + i * m..in_infeasible_frame + (i + 1) * m];
                self.infeasible_angles
                    .closest(kernels, particle, rng)
                    .map(|j| self.infeasible.variables(j))
            }
            LeaderSource::None => None,
        };
        // The population's small-row copy (no `memcpy` call for a few variables).
        match chosen {
            Some(x) => crate::population::copy_row(&mut self.leader, x),
            None => crate::population::copy_row(&mut self.leader, self.personal_bests.variables(i)),
        }
        // (2) The personal best (Section 5.1.2), by the normalised violation degree.
        let position_degree = self.scale.degree(self.swarm.constraints(i));
        let best_degree = self.scale.degree(self.personal_bests.constraints(i));
        if update_personal_best(
            self.swarm.objectives(i),
            position_degree,
            self.personal_bests.objectives(i),
            best_degree,
            rng,
        ) == PersonalBestChoice::Replace
        {
            copy_row(&mut self.personal_bests, i, &self.swarm, i);
        }
        // (3) Eq. (67) and (4) Algorithm 1, clamped to the box (Remark 3).
        let leaders = Leaders {
            personal_best: self.personal_bests.variables(i),
            global: &self.leader,
        };
        backbone_position(
            leaders,
            context.params.gaussian_probability,
            context.bounds,
            position,
            rng,
        );
        time_varying_mutation(position, context.bounds, context.mutation, rng);
    }

    /// Maps the swarm's and the reserve sets' objective vectors into the angle frame; with
    /// `parallel` (a run whose evaluations go to rayon's pool), the two reserve sets are
    /// prepared side by side on the pool (each preparation is pure: the same sets).
    fn map_for_angles(&mut self, space: AngleSpace, kernels: Kernels, parallel: bool) {
        let m = self.swarm.num_objectives();
        let infeasible_frame = angle_frame(space, &self.infeasible, &self.swarm);
        let (feasible, infeasible) = (&self.feasible, &self.infeasible);
        let (feasible_angles, infeasible_angles) =
            (&mut self.feasible_angles, &mut self.infeasible_angles);
        let mut prepare_infeasible = || {
            infeasible_angles.prepare(kernels, &infeasible_frame, infeasible.all_objectives(), m);
        };
        // Prepared by the reserve update for the same sets, or here.
        let feasible_frame = if let Some(frame) = self.feasible_frame.take() {
            prepare_infeasible();
            frame
        } else {
            let frame = angle_frame(space, feasible, &self.swarm);
            let mut prepare_feasible =
                || feasible_angles.prepare(kernels, &frame, feasible.all_objectives(), m);
            if parallel {
                join(prepare_feasible, prepare_infeasible);
            } else {
                prepare_feasible();
                prepare_infeasible();
            }
            frame
        };
        // The swarm is mapped twice (once per frame) only in the normalised space; with raw
        // angles both frames are the identity.
        let swarm_objectives = self.swarm.all_objectives();
        if matches!(space, AngleSpace::Raw) {
            // Both frames are the identity, whose map `(v - 0) * 1` is `v` itself (signed zeros
            // included): two copies.
            self.mapped_swarm.clear();
            self.mapped_swarm.extend_from_slice(swarm_objectives);
            self.mapped_swarm.extend_from_slice(swarm_objectives);
            return;
        }
        // Every element is written below: resized, not cleared.
        self.mapped_swarm.resize(2 * swarm_objectives.len(), 0.0);
        let (in_feasible, in_infeasible) = self.mapped_swarm.split_at_mut(swarm_objectives.len());
        for ((point, a), b) in swarm_objectives
            .chunks_exact(m)
            .zip(in_feasible.chunks_exact_mut(m))
            .zip(in_infeasible.chunks_exact_mut(m))
        {
            feasible_frame.map_into(point, a);
            infeasible_frame.map_into(point, b);
        }
    }
}

impl BbCmopso {
    /// Validates the parameters and the problem and sizes the initial swarm (Step 2): the
    /// swarm size within the budget, and `T_max`.
    fn initial_size<P: Problem + ?Sized>(
        &self,
        problem: &P,
        budget: &Budget,
    ) -> Result<(usize, usize)> {
        self.params.validate()?;
        validate_problem(problem)?;
        let horizon = self
            .params
            .iteration_horizon(budget.run_evaluations, budget.run_generations)?;
        let size = self.params.swarm_size.min(budget.max_evaluations);
        if size == 0 {
            return Err(MooError::InvalidParameter {
                name: "budget",
                reason: "no evaluation left for the initial swarm".to_owned(),
            });
        }
        Ok((size, horizon))
    }

    /// Step 2 read as rejection sampling ([`InitialSwarm::Feasible`]): the caller's positions,
    /// then feasible uniform samples, every sample an evaluation counted in the budget, and
    /// `T_max` from what the sampling left of it. The sampling evaluates the problem itself,
    /// so this start is for [`Optimizer::init`]; [`AskTell::ask_initial`] refuses it.
    fn init_feasible<P: Problem + ?Sized, R: Rng + ?Sized>(
        &mut self,
        problem: &P,
        rng: &mut R,
        budget: &Budget,
        max_samples: usize,
    ) -> Result<()> {
        // Checked before any evaluation (a wall-time-only run needs a fixed horizon).
        let (size, _) = self.initial_size(problem, budget)?;
        self.state = None;
        self.initial = None;
        let mut swarm = Population::for_problem(problem, size);
        swarm.resize(size);
        let bound = max_samples.min(budget.max_evaluations);
        let used = rejection_sample(
            problem,
            &self.initial_positions,
            bound,
            self.params.evaluation,
            &mut swarm,
            rng,
        )?
        .samples;
        let extra = used.saturating_sub(size);
        let horizon = self.params.iteration_horizon(
            budget.run_evaluations.map(|e| e.saturating_sub(extra)),
            budget.run_generations,
        )?;
        self.initial = Some(InitialBatch { swarm, horizon });
        self.absorb_initial(problem)?;
        if let Some(state) = self.state.as_mut() {
            state.evaluations = used;
        }
        Ok(())
    }

    /// Takes the evaluated initial swarm: personal bests are the particles themselves, and
    /// the swarm fills both (empty) reserve sets (Step 4).
    fn absorb_initial<P: Problem + ?Sized>(&mut self, problem: &P) -> Result<()> {
        let Some(InitialBatch { swarm, horizon }) = self.initial.take() else {
            return Err(MooError::NothingAsked { algorithm: NAME });
        };
        let size = swarm.len();
        let empty = Population::for_problem(problem, 0);
        let mut state = State {
            personal_bests: swarm.clone(),
            feasible: empty.clone(),
            infeasible: empty,
            iteration: 0,
            horizon,
            evaluations: size,
            scale: ViolationScale::new(
                problem.num_constraints(),
                problem.num_inequality_constraints(),
                problem.equality_tolerance(),
            ),
            scratch: ReserveScratch::default(),
            feasible_rows: Vec::with_capacity(size),
            infeasible_rows: Vec::with_capacity(size),
            feasible_angles: LeaderSet::default(),
            infeasible_angles: LeaderSet::default(),
            feasible_frame: None,
            mapped_swarm: Vec::new(),
            leader: vec![0.0; problem.num_variables()],
            candidates: Population::for_problem(problem, size),
            pending_from: None,
            num_inequality: problem.num_inequality_constraints(),
            equality_tolerance: problem.equality_tolerance(),
            swarm,
        };
        state.update_reserves(&self.params, 0)?;
        self.state = Some(state);
        Ok(())
    }
}

impl BbCmopso {
    /// Step 6 for every moving particle (the body of [`AskTell::ask`]); with `evaluate`, the
    /// new positions are also evaluated (by [`fill_and_evaluate`], overlapping the moves).
    fn move_swarm<P: Problem + ?Sized, R: Rng + ?Sized>(
        &mut self,
        problem: &P,
        rng: &mut R,
        budget: &Budget,
        evaluate: bool,
    ) -> Result<usize> {
        if let Some(initial) = &self.initial {
            return Ok(initial.swarm.len());
        }
        let params = self.params;
        let state = self
            .state
            .as_mut()
            .ok_or(MooError::NotInitialized { algorithm: NAME })?;
        if state.pending_from.is_some() {
            return Ok(state.candidates.len());
        }
        state.check_problem(problem)?;
        let size = state.swarm.len();
        let moving = size.min(budget.max_evaluations);
        if moving == 0 {
            return Ok(0);
        }
        // A partial iteration (a budget smaller than the swarm) moves the last `moving`
        // particles, so that the rows to evaluate are contiguous.
        let first_moving = size - moving;
        let bounds = problem.bounds();

        // Section 5.1.1: normalise the violations over the swarm and the personal bests.
        state.scale.clear();
        for i in 0..size {
            state.scale.include(state.swarm.constraints(i));
            state.scale.include(state.personal_bests.constraints(i));
        }
        let t = state.iteration;
        let leader_probability = infeasible_leader_probability(
            params.infeasible_leader_start,
            params.infeasible_leader_decrease,
            t,
            state.horizon,
        );
        let mutation = mutation_probability(params.mutation_chi, t, state.horizon);
        state.map_for_angles(
            params.angle_space,
            params.kernels,
            params.evaluation == EvaluationMode::Parallel,
        );
        state.candidates.resize(moving);
        let context = MoveContext {
            params: &params,
            bounds,
            leader_probability,
            mutation,
        };
        // Step 6, particle by particle; the new positions go to `candidates` until told (no
        // later particle reads an earlier one's new position). With `evaluate`, each chunk of
        // new positions is evaluated on the pool while the next particles move (evaluation is
        // pure and every draw stays on this thread, in order: the same bits).
        let mut candidates = std::mem::replace(&mut state.candidates, Population::new(0, 0, 0));
        let mut move_into = |k: usize, position: &mut [f64]| {
            state.move_particle(first_moving + k, &context, position, rng);
        };
        let evaluated = if evaluate {
            fill_and_evaluate(problem, &mut candidates, params.evaluation, move_into)
        } else {
            for k in 0..moving {
                move_into(k, candidates.variables_mut(k));
            }
            Ok(())
        };
        state.candidates = candidates;
        state.pending_from = Some(first_moving);
        evaluated.map(|()| moving)
    }
}

impl<P: Problem + ?Sized, R: Rng + ?Sized> Optimizer<P, R> for BbCmopso {
    fn name(&self) -> &str {
        NAME
    }

    fn init(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<()> {
        if let InitialSwarm::Feasible { max_samples } = self.params.initial_swarm {
            return self.init_feasible(problem, rng, budget, max_samples);
        }
        self.ask_initial(problem, rng, budget)?;
        if let Some(initial) = self.initial.as_mut() {
            evaluate_population(problem, &mut initial.swarm, 0, self.params.evaluation)?;
        }
        self.absorb_initial(problem)
    }

    fn step(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<StepOutcome> {
        if let Some(initial) = self.initial.as_mut() {
            // The initial swarm was asked (and checkpointed) but not told.
            evaluate_population(problem, &mut initial.swarm, 0, self.params.evaluation)?;
            self.absorb_initial(problem)?;
            return Ok(StepOutcome::Continue);
        }
        let pending = self
            .state
            .as_ref()
            .is_some_and(|s| s.pending_from.is_some());
        // The moves and their evaluation overlap (`move_swarm`); a batch asked and not told
        // (a checkpoint) is evaluated here.
        if !pending && self.move_swarm(problem, rng, budget, true)? == 0 {
            return Ok(StepOutcome::Finished);
        }
        let params = self.params;
        let state = self
            .state
            .as_mut()
            .ok_or(MooError::NotInitialized { algorithm: NAME })?;
        state.check_problem(problem)?;
        if pending {
            evaluate_population(problem, &mut state.candidates, 0, params.evaluation)?;
        }
        state.absorb_moved(&params)?;
        Ok(StepOutcome::Continue)
    }

    fn population(&self) -> &Population {
        static EMPTY: std::sync::OnceLock<Population> = std::sync::OnceLock::new();
        match &self.state {
            Some(state) => &state.swarm,
            None => EMPTY.get_or_init(|| Population::new(0, 0, 0)),
        }
    }

    fn evaluations(&self) -> usize {
        self.state.as_ref().map_or(0, |s| s.evaluations)
    }

    fn feasible_front(&self) -> Population {
        match &self.state {
            Some(state) => state.feasible.clone(),
            None => Population::new(0, 0, 0),
        }
    }

    fn front_len(&self) -> usize {
        self.state.as_ref().map_or(0, |s| s.feasible.len())
    }

    fn pending_batch(&self) -> Option<Batch<'_>> {
        if let Some(initial) = &self.initial {
            return Some(Batch::of(&initial.swarm, 0));
        }
        let state = self.state.as_ref()?;
        state.pending_from.map(|_| Batch::of(&state.candidates, 0))
    }
}

impl<P: Problem + ?Sized, R: Rng + ?Sized> AskTell<P, R> for BbCmopso {
    fn ask_initial(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<usize> {
        let (size, horizon) = self.initial_size(problem, budget)?;
        let params = self.params;
        if let InitialSwarm::Feasible { .. } = params.initial_swarm {
            return Err(MooError::InvalidParameter {
                name: "initial_swarm",
                reason: "the rejection-sampled feasible start evaluates the problem itself; \
                         drive it with run or init, or use the uniform start (with \
                         initial_positions for a feasible-biased one) under ask/tell"
                    .to_owned(),
            });
        }
        self.state = None;
        self.initial = None;
        let mut swarm = Population::for_problem(problem, size);
        swarm.resize(size);
        // Step 2: the caller's positions first, then uniform in the box, particle by particle,
        // dimension by dimension.
        seed_initial_population(
            problem,
            &self.initial_positions,
            params.swarm_size,
            &mut swarm,
            rng,
        )?;
        self.initial = Some(InitialBatch { swarm, horizon });
        Ok(size)
    }

    fn ask(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<usize> {
        self.move_swarm(problem, rng, budget, false)
    }

    fn tell(&mut self, problem: &P, objectives: &[f64], constraints: &[f64]) -> Result<()> {
        if let Some(initial) = self.initial.as_mut() {
            store_told(problem, &mut initial.swarm, 0, objectives, constraints)?;
            return self.absorb_initial(problem);
        }
        let params = self.params;
        let state = self
            .state
            .as_mut()
            .filter(|s| s.pending_from.is_some())
            .ok_or(MooError::NothingAsked { algorithm: NAME })?;
        state.check_problem(problem)?;
        store_told(problem, &mut state.candidates, 0, objectives, constraints)?;
        state.absorb_moved(&params)
    }
}

/// Checkpoints: the swarm, personal bests, both reserve sets, the schedule's `t` and
/// `T_max`, the counters and a pending batch; scratch buffers are rebuilt.
#[cfg(feature = "serde")]
mod snapshot {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::LeaderSet;
    use super::{BbCmopso, BbCmopsoParams, InitialBatch, State};
    use crate::bbcmopso::fast::ReserveScratch;
    use crate::bbcmopso::violation::ViolationScale;
    use crate::checkpoint::Checkpointable;
    use crate::error::{MooError, Result};
    use crate::population::Population;

    #[derive(Serialize)]
    struct BbCmopsoRef<'a> {
        params: &'a BbCmopsoParams,
        initial_positions: &'a [Vec<f64>],
        initial: Option<&'a InitialBatch>,
        state: Option<StateRef<'a>>,
    }

    #[derive(Serialize)]
    struct StateRef<'a> {
        swarm: &'a Population,
        personal_bests: &'a Population,
        feasible: &'a Population,
        infeasible: &'a Population,
        iteration: usize,
        horizon: usize,
        evaluations: usize,
        pending_from: Option<usize>,
        candidates: &'a Population,
        num_inequality: usize,
        #[serde(with = "crate::floats::scalar")]
        equality_tolerance: f64,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct BbCmopsoOwned {
        params: BbCmopsoParams,
        initial_positions: Vec<Vec<f64>>,
        initial: Option<InitialBatch>,
        state: Option<StateOwned>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct StateOwned {
        swarm: Population,
        personal_bests: Population,
        feasible: Population,
        infeasible: Population,
        iteration: usize,
        horizon: usize,
        evaluations: usize,
        pending_from: Option<usize>,
        candidates: Population,
        num_inequality: usize,
        #[serde(with = "crate::floats::scalar")]
        equality_tolerance: f64,
    }

    impl Serialize for BbCmopso {
        fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
            BbCmopsoRef {
                params: &self.params,
                initial_positions: &self.initial_positions,
                initial: self.initial.as_ref(),
                state: self.state.as_ref().map(|s| StateRef {
                    swarm: &s.swarm,
                    personal_bests: &s.personal_bests,
                    feasible: &s.feasible,
                    infeasible: &s.infeasible,
                    iteration: s.iteration,
                    horizon: s.horizon,
                    evaluations: s.evaluations,
                    pending_from: s.pending_from,
                    candidates: &s.candidates,
                    num_inequality: s.num_inequality,
                    equality_tolerance: s.equality_tolerance,
                }),
            }
            .serialize(serializer)
        }
    }

    impl<'de> Deserialize<'de> for BbCmopso {
        fn deserialize<D: Deserializer<'de>>(
            deserializer: D,
        ) -> std::result::Result<Self, D::Error> {
            let owned = BbCmopsoOwned::deserialize(deserializer)?;
            restore(owned).map_err(serde::de::Error::custom)
        }
    }

    impl Checkpointable for BbCmopso {
        const ALGORITHM: &'static str = super::NAME;
    }

    fn restore(owned: BbCmopsoOwned) -> Result<BbCmopso> {
        let inconsistent = |reason: String| MooError::InvalidCheckpoint {
            reason: format!("bb-cmopso state: {reason}"),
        };
        let mut optimizer = BbCmopso::new(owned.params)?;
        optimizer.initial_positions = owned.initial_positions;
        if owned.initial.is_some() == owned.state.is_some() {
            return Err(inconsistent(
                "needs exactly one of an initial batch and a swarm".to_owned(),
            ));
        }
        if let Some(initial) = owned.initial {
            if initial.swarm.is_empty() || initial.swarm.len() > owned.params.swarm_size {
                return Err(inconsistent(format!(
                    "initial swarm of {} for a swarm size of {}",
                    initial.swarm.len(),
                    owned.params.swarm_size
                )));
            }
            optimizer.initial = Some(initial);
        }
        if let Some(s) = owned.state {
            check_state(&s, &owned.params)?;
            optimizer.state = Some(rebuild_state(s));
        }
        Ok(optimizer)
    }

    /// The consistency checks of a checkpointed state against the parameters.
    fn check_state(s: &StateOwned, params: &BbCmopsoParams) -> Result<()> {
        let inconsistent = |reason: String| MooError::InvalidCheckpoint {
            reason: format!("bb-cmopso state: {reason}"),
        };
        let shape = |p: &Population| (p.num_variables(), p.num_objectives(), p.num_constraints());
        let expected = shape(&s.swarm);
        for (what, set) in [
            ("personal bests", &s.personal_bests),
            ("feasible reserve", &s.feasible),
            ("infeasible reserve", &s.infeasible),
            ("candidates", &s.candidates),
        ] {
            if shape(set) != expected {
                return Err(inconsistent(format!(
                    "{what} have shape {:?}, the swarm {expected:?}",
                    shape(set)
                )));
            }
        }
        let size = s.swarm.len();
        if size == 0 || size > params.swarm_size || s.personal_bests.len() != size {
            return Err(inconsistent(format!(
                "{size} particles and {} personal bests for a swarm size of {}",
                s.personal_bests.len(),
                params.swarm_size
            )));
        }
        match s.pending_from {
            Some(first) if first + s.candidates.len() != size || s.candidates.is_empty() => {
                return Err(inconsistent(format!(
                    "{} candidates from particle {first} in a swarm of {size}",
                    s.candidates.len()
                )));
            }
            _ => {}
        }
        let (_, _, nc) = expected;
        if s.num_inequality > nc || !s.equality_tolerance.is_finite() {
            return Err(inconsistent(format!(
                "{} inequality constraints of {nc}, equality tolerance {}",
                s.num_inequality, s.equality_tolerance
            )));
        }
        Ok(())
    }

    /// The state of a checked checkpoint, its scratch buffers rebuilt.
    fn rebuild_state(s: StateOwned) -> State {
        let size = s.swarm.len();
        let (nv, nc) = (s.swarm.num_variables(), s.swarm.num_constraints());
        State {
            scale: ViolationScale::new(nc, s.num_inequality, s.equality_tolerance),
            scratch: ReserveScratch::default(),
            feasible_rows: Vec::with_capacity(size),
            infeasible_rows: Vec::with_capacity(size),
            feasible_angles: LeaderSet::default(),
            infeasible_angles: LeaderSet::default(),
            feasible_frame: None,
            mapped_swarm: Vec::new(),
            leader: vec![0.0; nv],
            swarm: s.swarm,
            personal_bests: s.personal_bests,
            feasible: s.feasible,
            infeasible: s.infeasible,
            iteration: s.iteration,
            horizon: s.horizon,
            evaluations: s.evaluations,
            pending_from: s.pending_from,
            candidates: s.candidates,
            num_inequality: s.num_inequality,
            equality_tolerance: s.equality_tolerance,
        }
    }
}

#[cfg(test)]
mod tests;
