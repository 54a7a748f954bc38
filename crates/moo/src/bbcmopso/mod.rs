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
//!    member of smallest objective-space angle (Definition 16, [`leader`]); its personal best
//!    is updated (Section 5.1.2); its new position comes from Eq. (67) and the time-varying
//!    mutation of Algorithm 1, clamped to the box (Remark 3, [`motion`]);
//! 3. the swarm is evaluated (serially or in parallel, with the same results);
//! 4. the feasible reserve set takes the new feasible positions, then the infeasible reserve
//!    set is updated against it with rules (a) and (b) (Section 5.1.3, [`reserve`]).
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
//! is a pure function of the seed whatever [`crate::Evaluation`] mode is chosen.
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

pub mod leader;
pub mod motion;
pub mod params;
pub mod reserve;
pub mod violation;

pub use params::{AngleSpace, BbCmopsoParams, DuplicateObjectives, InitialSwarm, IterationHorizon};

use rand::Rng;

use crate::algorithm::{Budget, Optimizer, StepOutcome, seed_initial_population};
use crate::error::{MooError, Result};
use crate::evaluate::evaluate_population;
use crate::feasible_start::rejection_sample;
use crate::population::Population;
use crate::problem::{Problem, validate_problem};

use leader::{
    AngleCandidates, AngleFrame, LeaderSource, PersonalBestChoice, choose_leader_source,
    infeasible_leader_probability, update_personal_best,
};
use motion::{backbone_position, mutation_probability, time_varying_mutation};
use reserve::{ReserveScratch, update_feasible_reserve, update_infeasible_reserve};
use violation::ViolationScale;

const NAME: &str = "bb-cmopso";

/// The BB-CMOPSO optimiser. Create it with [`BbCmopso::new`], then drive it with the runner
/// ([`crate::run`]) or by hand ([`Optimizer::init`], [`Optimizer::step`]).
#[derive(Debug, Clone)]
pub struct BbCmopso {
    params: BbCmopsoParams,
    /// Positions for the first particles of the initial swarm (Step 2), for problems with a
    /// feasible-biased initialiser of their own (the trajectory problem); the remaining
    /// particles are drawn uniformly in the box. Empty by default. Checked by `init`: at most
    /// `swarm_size` positions, each of the problem's dimension, finite and inside the box.
    pub initial_positions: Vec<Vec<f64>>,
    state: Option<State>,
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
    feasible_angles: AngleCandidates,
    infeasible_angles: AngleCandidates,
    mapped_swarm: Vec<f64>,
    /// The chosen global leader's decision vector.
    leader: Vec<f64>,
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

/// Copies row `j` of `source` over row `i` of `target` (same shape).
fn copy_row(target: &mut Population, i: usize, source: &Population, j: usize) {
    target.variables_mut(i).copy_from_slice(source.variables(j));
    let (_, objectives, constraints, violations, (_, no, nc)) = target.rows_mut(i);
    objectives[..no].copy_from_slice(source.objectives(j));
    constraints[..nc].copy_from_slice(source.constraints(j));
    violations[0] = source.violation(j);
}

impl State {
    /// Step 4: sorts the rows `start..` of the swarm into feasible and infeasible and updates
    /// both reserve sets.
    fn update_reserves(&mut self, params: &BbCmopsoParams, start: usize) -> Result<()> {
        self.feasible_rows.clear();
        self.infeasible_rows.clear();
        for i in start..self.swarm.len() {
            if self.swarm.is_feasible(i) {
                self.feasible_rows.push(i);
            } else {
                self.infeasible_rows.push(i);
            }
        }
        update_feasible_reserve(
            &mut self.feasible,
            &self.swarm,
            &self.feasible_rows,
            params.feasible_capacity,
            params.duplicates,
            &mut self.scratch,
        )?;
        update_infeasible_reserve(
            &mut self.infeasible,
            &self.swarm,
            &self.infeasible_rows,
            &self.feasible,
            params.infeasible_capacity,
            params.sparse_factor,
            params.duplicates,
            &mut self.scratch,
        )
    }

    /// Maps the swarm's and the reserve sets' objective vectors into the angle frame.
    fn map_for_angles(&mut self, space: AngleSpace) {
        let m = self.swarm.num_objectives();
        let frame_for = |set: &Population, swarm: &Population| match space {
            AngleSpace::Raw => AngleFrame::identity(m),
            AngleSpace::Normalised => {
                let mut points = swarm.all_objectives().to_vec();
                points.extend_from_slice(set.all_objectives());
                AngleFrame::normalising(&points, m)
            }
        };
        let feasible_frame = frame_for(&self.feasible, &self.swarm);
        let infeasible_frame = frame_for(&self.infeasible, &self.swarm);
        self.feasible_angles
            .prepare(&feasible_frame, self.feasible.all_objectives(), m);
        self.infeasible_angles
            .prepare(&infeasible_frame, self.infeasible.all_objectives(), m);
        // The swarm is mapped twice (once per frame) only in the normalised space; with raw
        // angles both frames are the identity.
        let swarm_objectives = self.swarm.all_objectives();
        self.mapped_swarm.clear();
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

impl<P: Problem + ?Sized, R: Rng + ?Sized> Optimizer<P, R> for BbCmopso {
    fn name(&self) -> &str {
        NAME
    }

    fn init(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<()> {
        self.params.validate()?;
        validate_problem(problem)?;
        let params = self.params;
        // Checked before any evaluation (a wall-time-only run needs a fixed horizon).
        params.iteration_horizon(budget.run_evaluations, budget.run_generations)?;
        let size = params.swarm_size.min(budget.max_evaluations);
        if size == 0 {
            return Err(MooError::InvalidParameter {
                name: "budget",
                reason: "no evaluation left for the initial swarm".to_owned(),
            });
        }
        let mut swarm = Population::for_problem(problem, size);
        swarm.resize(size);
        // Step 2: the caller's positions first, then uniform in the box, particle by particle,
        // dimension by dimension, or feasible samples by rejection (each an evaluation).
        let used = match params.initial_swarm {
            InitialSwarm::Uniform => {
                seed_initial_population(
                    problem,
                    &self.initial_positions,
                    params.swarm_size,
                    &mut swarm,
                    rng,
                )?;
                evaluate_population(problem, &mut swarm, 0, params.evaluation)?;
                size
            }
            InitialSwarm::Feasible { max_samples } => {
                let bound = max_samples.min(budget.max_evaluations);
                let positions = &self.initial_positions;
                rejection_sample(
                    problem,
                    positions,
                    bound,
                    params.evaluation,
                    &mut swarm,
                    rng,
                )?
                .samples
            }
        };
        // T_max from what the sampling left of the budget.
        let extra = used - size;
        let horizon = params.iteration_horizon(
            budget.run_evaluations.map(|e| e.saturating_sub(extra)),
            budget.run_generations,
        )?;
        let empty = Population::for_problem(problem, 0);
        let mut state = State {
            personal_bests: swarm.clone(),
            feasible: empty.clone(),
            infeasible: empty,
            iteration: 0,
            horizon,
            evaluations: used,
            scale: ViolationScale::new(
                problem.num_constraints(),
                problem.num_inequality_constraints(),
                problem.equality_tolerance(),
            ),
            scratch: ReserveScratch::default(),
            feasible_rows: Vec::with_capacity(size),
            infeasible_rows: Vec::with_capacity(size),
            feasible_angles: AngleCandidates::default(),
            infeasible_angles: AngleCandidates::default(),
            mapped_swarm: Vec::new(),
            leader: vec![0.0; problem.num_variables()],
            swarm,
        };
        state.update_reserves(&params, 0)?;
        self.state = Some(state);
        Ok(())
    }

    fn step(&mut self, problem: &P, rng: &mut R, budget: &Budget) -> Result<StepOutcome> {
        let params = self.params;
        let state = self
            .state
            .as_mut()
            .ok_or(MooError::NotInitialized { algorithm: NAME })?;
        if problem.num_variables() != state.swarm.num_variables()
            || problem.num_objectives() != state.swarm.num_objectives()
            || problem.num_constraints() != state.swarm.num_constraints()
        {
            return Err(MooError::ProblemMismatch {
                reason: format!(
                    "the swarm has {} variables, {} objectives and {} constraints",
                    state.swarm.num_variables(),
                    state.swarm.num_objectives(),
                    state.swarm.num_constraints()
                ),
            });
        }
        let size = state.swarm.len();
        let moving = size.min(budget.max_evaluations);
        if moving == 0 {
            return Ok(StepOutcome::Finished);
        }
        // A partial iteration (a budget smaller than the swarm) moves the last `moving`
        // particles, so that the rows to evaluate are contiguous.
        let first_moving = size - moving;
        let m = state.swarm.num_objectives();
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
        state.map_for_angles(params.angle_space);
        let swarm_len_flat = size * m;

        // Step 6, particle by particle.
        for i in first_moving..size {
            // (1) The global leader (Section 5.1.4).
            let source = choose_leader_source(
                leader_probability,
                state.feasible.len(),
                state.infeasible.len(),
                rng,
            );
            let chosen = match source {
                LeaderSource::Feasible => state
                    .feasible_angles
                    .closest(&state.mapped_swarm[i * m..(i + 1) * m], rng)
                    .map(|j| state.feasible.variables(j)),
                LeaderSource::Infeasible => state
                    .infeasible_angles
                    .closest(
                        &state.mapped_swarm[swarm_len_flat + i * m..swarm_len_flat + (i + 1) * m],
                        rng,
                    )
                    .map(|j| state.infeasible.variables(j)),
                LeaderSource::None => None,
            };
            match chosen {
                Some(x) => state.leader.copy_from_slice(x),
                None => state
                    .leader
                    .copy_from_slice(state.personal_bests.variables(i)),
            }
            // (2) The personal best (Section 5.1.2), by the normalised violation degree.
            let position_degree = state.scale.degree(state.swarm.constraints(i));
            let best_degree = state.scale.degree(state.personal_bests.constraints(i));
            if update_personal_best(
                state.swarm.objectives(i),
                position_degree,
                state.personal_bests.objectives(i),
                best_degree,
                rng,
            ) == PersonalBestChoice::Replace
            {
                copy_row(&mut state.personal_bests, i, &state.swarm, i);
            }
            // (3) Eq. (67) and (4) Algorithm 1, clamped to the box (Remark 3).
            let position = state.swarm.variables_mut(i);
            backbone_position(
                state.personal_bests.variables(i),
                &state.leader,
                params.gaussian_probability,
                bounds,
                position,
                rng,
            );
            time_varying_mutation(position, bounds, mutation, rng);
        }

        // Steps 7 and 3-4: evaluate the moved particles and update the reserve sets.
        evaluate_population(problem, &mut state.swarm, first_moving, params.evaluation)?;
        state.evaluations += moving;
        state.iteration += 1;
        state.update_reserves(&params, first_moving)?;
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

    fn archive_len(&self) -> usize {
        self.state.as_ref().map_or(0, |s| s.feasible.len())
    }
}

#[cfg(test)]
mod tests;
