//! Test problems with analytic reference Pareto fronts.
