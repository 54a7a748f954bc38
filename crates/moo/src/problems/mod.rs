//! Test problems with analytic reference Pareto fronts.
//!
//! Every problem implements [`Problem`](crate::Problem) exactly as Deb (and pymoo, which follows him) defines it,
//! and [`TestProblem`], which samples its true Pareto front (and the Pareto set that maps onto
//! it). The fronts are computed from the analytic Pareto sets, never read from files: some public
//! reference files are known to be wrong or sparse (for BNH some stop before the `x2 = 3`
//! segment; pymoo ships 100 points for OSY).
//!
//! | name | struct | variables | objectives | constraints |
//! |---|---|---|---|---|
//! | `bnh` | [`Bnh`] (box [0, 5] x [0, 3]) | 2 | 2 | 2 |
//! | `bnh-paper` | [`Bnh`] (box [-15, 30]^2, Section 5.3 of the paper) | 2 | 2 | 2 |
//! | `osy` | [`Osy`] | 6 | 2 | 6 |
//! | `srn` | [`Srn`] | 2 | 2 | 2 |
//! | `tnk` | [`Tnk`] | 2 | 2 | 2 |
//! | `constr` | [`Constr`] | 2 | 2 | 2 |
//! | `zdt1`, `zdt2`, `zdt3` | [`Zdt`] | 30 | 2 | 0 |
//! | `zdt4`, `zdt6` | [`Zdt`] | 10 | 2 | 0 |
//! | `dtlz1` | [`Dtlz`] (k = 5) | 7 | 3 | 0 |
//! | `dtlz2` | [`Dtlz`] (k = 8) | 10 | 3 | 0 |
//!
//! Constraint values are written in Deb's raw form `g(x) <= 0` (as the paper prints them);
//! pymoo divides some of them by constants, which changes no feasible set.
//! See `docs/problems-and-indicators.md` for the derivations of the fronts.
//!
//! ```
//! use skyfront_moo::problems::{self, TestProblem};
//! use skyfront_moo::Problem;
//!
//! let bnh = problems::by_name("bnh")?;
//! let front = bnh.reference_front(200)?;
//! assert_eq!(front.len(), 200);
//! assert_eq!(bnh.num_variables(), 2);
//! // The front starts at x = (0, 0) and ends at x = (5, 3).
//! assert_eq!(front[0], vec![0.0, 50.0]);
//! assert_eq!(front[199], vec![136.0, 4.0]);
//! # Ok::<(), skyfront_moo::MooError>(())
//! ```

mod bnh;
mod constrained;
mod dtlz;
mod osy;
pub(crate) mod sampling;
mod test_problem;
mod zdt;

pub use bnh::{Bnh, BnhBox};
pub use constrained::{Constr, Srn, Tnk};
pub use dtlz::{Dtlz, DtlzKind};
pub use osy::Osy;
pub use test_problem::TestProblem;
pub use zdt::{Zdt, ZdtKind};

use crate::error::{MooError, Result};

/// Names known to [`by_name`], in the order of the table above.
pub const NAMES: &[&str] = &[
    "bnh",
    "bnh-paper",
    "osy",
    "srn",
    "tnk",
    "constr",
    "zdt1",
    "zdt2",
    "zdt3",
    "zdt4",
    "zdt6",
    "dtlz1",
    "dtlz2",
];

/// The test problem called `name` (one of [`NAMES`], case-sensitive) with its standard
/// dimensions.
///
/// # Errors
/// [`MooError::UnknownProblem`] listing the valid names.
pub fn by_name(name: &str) -> Result<Box<dyn TestProblem + Send + Sync>> {
    Ok(match name {
        "bnh" => Box::new(Bnh::new(BnhBox::Standard)?),
        "bnh-paper" => Box::new(Bnh::new(BnhBox::Paper)?),
        "osy" => Box::new(Osy::new()?),
        "srn" => Box::new(Srn::new()?),
        "tnk" => Box::new(Tnk::new()?),
        "constr" => Box::new(Constr::new()?),
        "zdt1" => Box::new(Zdt::standard(ZdtKind::Zdt1)?),
        "zdt2" => Box::new(Zdt::standard(ZdtKind::Zdt2)?),
        "zdt3" => Box::new(Zdt::standard(ZdtKind::Zdt3)?),
        "zdt4" => Box::new(Zdt::standard(ZdtKind::Zdt4)?),
        "zdt6" => Box::new(Zdt::standard(ZdtKind::Zdt6)?),
        "dtlz1" => Box::new(Dtlz::standard(DtlzKind::Dtlz1)?),
        "dtlz2" => Box::new(Dtlz::standard(DtlzKind::Dtlz2)?),
        _ => {
            return Err(MooError::UnknownProblem {
                name: name.to_owned(),
                valid: NAMES,
            });
        }
    })
}

#[cfg(test)]
pub(crate) mod test_support;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_builds_a_problem_with_that_name() {
        for &name in NAMES {
            let problem = by_name(name).unwrap();
            assert_eq!(problem.name(), name);
            crate::problem::validate_problem(problem.as_ref()).unwrap();
        }
    }

    #[test]
    fn unknown_name_lists_the_valid_ones() {
        let error = by_name("bnhh").err().unwrap();
        assert_eq!(
            error,
            MooError::UnknownProblem {
                name: "bnhh".into(),
                valid: NAMES
            }
        );
        let message = error.to_string();
        assert!(message.contains("\"bnhh\""), "{message}");
        assert!(message.contains("bnh, bnh-paper, osy"), "{message}");
        assert!(message.contains("dtlz2"), "{message}");
    }

    #[test]
    fn wrong_buffer_lengths_are_errors_for_every_problem() {
        for &name in NAMES {
            let problem = by_name(name).unwrap();
            let x = vec![0.5; problem.num_variables() + 1];
            let mut f = vec![0.0; problem.num_objectives()];
            let mut g = vec![0.0; problem.num_constraints()];
            assert!(matches!(
                problem.evaluate(&x, &mut f, &mut g),
                Err(MooError::DimensionMismatch {
                    what: "decision vector",
                    ..
                })
            ));
        }
    }

    #[test]
    fn zero_points_is_an_error_for_every_problem() {
        for &name in NAMES {
            let problem = by_name(name).unwrap();
            assert!(matches!(
                problem.reference_front(0),
                Err(MooError::InvalidParameter { name: "n", .. })
            ));
        }
    }
}
