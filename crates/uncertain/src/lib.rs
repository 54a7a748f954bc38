//! # skyfront-uncertain
//!
//! Liu's uncertainty theory (B. Liu, *Uncertainty Theory*), as used in Section 2.1 of
//! Yu, Jiang et al., "Multi-Objective UAV Trajectory Planning in Uncertain Environment"
//! (Symmetry 2021): uncertain variables given by their uncertainty distributions, their
//! inverse distributions, the operational law (Theorem 1), expected values and variances
//! (Theorem 2 and Definition 11: closed forms and quadrature), chance measures and
//! least-squares fitting to expert data.
//!
//! This is *not* probability theory. Liu's normal uncertainty distribution
//! `N(e, sigma)` is a **logistic** curve, and variances of sums do not add: all increasing
//! terms of a function sit at the same belief level `alpha` (Theorem 1), so
//! `N(e1, s1) + N(e2, s2) = N(e1 + e2, s1 + s2)`.
//!
//! ## Map
//! - [`UncertaintyDistribution`]: the object-safe trait (`cdf`, `inverse`, moments with
//!   numeric defaults, chance measures); families [`Linear`], [`Zigzag`], [`Normal`],
//!   [`Lognormal`], [`Exponential`], [`Empirical`], [`Constant`]; the serde enum
//!   [`Distribution`] (`{ type = "normal", e = 4.39, sigma = 1.23 }`).
//! - [`quadrature`]: tanh-sinh integration over `alpha` in (0, 1) on [`BeliefLevel`]s.
//! - [`Transform`], [`Transformed`]: non-decreasing `g(xi)`, e.g. `max(xi, 0)^4`.
//! - [`MonotoneFunction`]: the operational law for `f(xi_1, .., xi_n)`.
//! - [`MonotoneSum`]: the fast path for `sum_j A_j g_j(xi_j) + c` (precomputed means and
//!   Gram matrix; `E` and `V` in `O(n^2)` with no allocation).
//! - [`fit`]: Liu's principle of least squares.
//!
//! ## Example
//! ```
//! use skyfront_uncertain::{
//!     Error, Linear, MonotoneSum, Normal, Transformed, UncertaintyDistribution,
//! };
//!
//! let fuel = Linear::new(4.36, 7.59)?;
//! assert!((fuel.expected_value()? - 5.975).abs() < 1e-12);
//! let radius = Normal::new(4.39, 1.23)?;
//! assert!((radius.inverse(0.5)? - 4.39).abs() < 1e-12);
//! // The closed form agrees with quadrature of the inverse distribution.
//! assert!((radius.numeric_variance()? / radius.variance()? - 1.0).abs() < 1e-10);
//!
//! // f = 3 xi_fuel + 2 max(xi_radius, 0)^4 + 1, E and V for many coefficient vectors.
//! let sum = MonotoneSum::new([
//!     Transformed::identity(fuel),
//!     Transformed::clamped_power(radius, 4.0)?,
//! ])?;
//! let moments = sum.moments(&[3.0, 2.0], 1.0)?;
//! assert!(moments.expected_value > 3.0 * 5.975 + 2.0 * 4.39f64.powi(4));
//! // The chance that f stays below its 90 % belief-level bound is 0.9.
//! let f = sum.weighted(&[3.0, 2.0], 1.0)?;
//! let bound = f.belief_level_inverse(0.9)?;
//! assert!((f.chance_at_most(bound) - 0.9).abs() < 1e-12);
//! # Ok::<(), Error>(())
//! ```
//!
//! With the `serde` feature (on by default) a scenario file names distributions by family:
//! ```
//! # #[cfg(feature = "serde")] {
//! use skyfront_uncertain::{Distribution, Normal};
//! let parsed: Distribution =
//!     serde_json::from_str(r#"{ "type": "normal", "e": 4.39, "sigma": 1.23 }"#).unwrap();
//! assert_eq!(parsed, Distribution::Normal(Normal::new(4.39, 1.23).unwrap()));
//! // Invalid parameters are rejected while parsing.
//! assert!(serde_json::from_str::<Distribution>(r#"{ "type": "normal", "e": 1, "sigma": -1 }"#).is_err());
//! # }
//! ```
//!
//! Design notes (quadrature, Gram fast path, fitting, moments that do not exist):
//! `docs/uncertain.md` in the repository.

mod distribution;
mod error;
mod families;
pub mod fit;
mod law;
mod level;
pub mod quadrature;
mod sum;
mod transform;

pub use distribution::{Distribution, UncertaintyDistribution};
pub use error::{Error, Moment, Result};
pub use families::{Constant, Empirical, Exponential, Linear, Lognormal, Normal, Zigzag};
pub use law::{Argument, MonotoneFunction, Monotonicity};
pub use level::BeliefLevel;
pub use sum::{Moments, MonotoneSum, WeightedSum, closed_form_gram_entry};
pub use transform::{Transform, Transformed};

/// The README's examples, compiled and run as doctests (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
