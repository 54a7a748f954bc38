//! Quality indicators of approximation fronts.
