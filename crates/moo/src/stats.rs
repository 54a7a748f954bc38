//! Statistics for comparing algorithms over independent runs.
