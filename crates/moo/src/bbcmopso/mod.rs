//! BB-CMOPSO: the bare-bones constrained multi-objective particle swarm optimiser of the paper
//! (Section 5).
