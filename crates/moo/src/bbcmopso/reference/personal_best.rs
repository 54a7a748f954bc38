//! The personal best `xp_i` of a particle (Section 5.1.2).

use rand::Rng;

use crate::dominance::{Dominance, constrained_compare};

/// What the personal-best update of Section 5.1.2 decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PersonalBestChoice {
    /// The new position becomes the personal best.
    Replace,
    /// The personal best stays.
    Keep,
}

/// Section 5.1.2 under the constrained dominance of Section 5.1.1 (a smaller violation degree
/// `cv` wins; equal `cv`, then Pareto dominance): the new position replaces the personal best
/// when it dominates it, the personal best stays when it dominates the new position, and a fair
/// coin decides when neither dominates.
///
/// The coin is drawn only in that last case (one `random_bool(0.5)`).
pub fn update_personal_best<R: Rng + ?Sized>(
    position_objectives: &[f64],
    position_degree: f64,
    best_objectives: &[f64],
    best_degree: f64,
    rng: &mut R,
) -> PersonalBestChoice {
    match constrained_compare(
        position_objectives,
        position_degree,
        best_objectives,
        best_degree,
    ) {
        Dominance::FirstDominates => PersonalBestChoice::Replace,
        Dominance::SecondDominates => PersonalBestChoice::Keep,
        Dominance::NonDominated => {
            if rng.random_bool(0.5) {
                PersonalBestChoice::Replace
            } else {
                PersonalBestChoice::Keep
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn rng() -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(7)
    }

    #[test]
    fn dominating_position_replaces_and_dominated_keeps() {
        let mut r = rng();
        assert_eq!(
            update_personal_best(&[1.0, 1.0], 0.0, &[2.0, 2.0], 0.0, &mut r),
            PersonalBestChoice::Replace
        );
        assert_eq!(
            update_personal_best(&[3.0, 3.0], 0.0, &[2.0, 2.0], 0.0, &mut r),
            PersonalBestChoice::Keep
        );
        // Smaller violation degree wins whatever the objectives.
        assert_eq!(
            update_personal_best(&[9.0, 9.0], 0.1, &[0.0, 0.0], 0.2, &mut r),
            PersonalBestChoice::Replace
        );
        // Feasible beats infeasible.
        assert_eq!(
            update_personal_best(&[0.0, 0.0], 0.3, &[9.0, 9.0], 0.0, &mut r),
            PersonalBestChoice::Keep
        );
    }

    #[test]
    fn non_dominated_positions_toss_a_fair_coin() {
        let mut r = rng();
        let n = 20_000;
        let replaced = (0..n)
            .filter(|_| {
                update_personal_best(&[1.0, 2.0], 0.0, &[2.0, 1.0], 0.0, &mut r)
                    == PersonalBestChoice::Replace
            })
            .count();
        // Binomial(20000, 0.5): sd = 70.7; 5 sd either side.
        assert!(
            (replaced as i64 - 10_000).abs() < 354,
            "replaced {replaced}"
        );
    }
}
