//! BNH (Binh and Korn, 1997), Section 5.3.1 of the paper ("test function 2").

use super::sampling::{Piece, SampledFront, sample_front_2d};
use super::test_problem::{TestProblem, check_buffers};
use crate::error::Result;
use crate::problem::{Bounds, Problem, check_batch};

/// Which box BNH is posed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum BnhBox {
    /// The usual box `x1 in [0, 5], x2 in [0, 3]` (Deb's book, pymoo, jMetal). Its Pareto set
    /// is `x1 = x2 = s, s in [0, 3]`, then `x2 = 3, x1 in [3, 5]`.
    Standard,
    /// The paper's box `[-15, 30]^2` (Section 5.3.1; its quoted feasible rate of 3.16 % holds
    /// for this box only). Its Pareto set is `x1 = x2 = s, s in [0, 5]`: without the bound
    /// `x2 <= 3` the unconstrained trade-off segment runs to `(5, 5)`, where `g1` becomes
    /// active.
    Paper,
}

/// BNH: minimise `f1 = 4 x1^2 + 4 x2^2` and `f2 = (x1 - 5)^2 + (x2 - 5)^2` subject to
/// `g1 = (x1 - 5)^2 + x2^2 - 25 <= 0` and `g2 = 7.7 - (x1 - 8)^2 - (x2 + 3)^2 <= 0`.
///
/// The constraints are Deb's raw form (as the paper prints them); pymoo divides `g1` by 25 and
/// `g2` by 7.7, which changes no feasible set.
#[derive(Debug, Clone)]
pub struct Bnh {
    bounds: Bounds,
    variant: BnhBox,
}

impl Bnh {
    /// BNH in the given box.
    ///
    /// # Errors
    /// None in practice (the boxes are constants); the signature follows [`Bounds::new`].
    pub fn new(variant: BnhBox) -> Result<Self> {
        let bounds = match variant {
            BnhBox::Standard => Bounds::new(vec![0.0, 0.0], vec![5.0, 3.0])?,
            BnhBox::Paper => Bounds::uniform(2, -15.0, 30.0)?,
        };
        Ok(Self { bounds, variant })
    }

    /// The box this instance uses.
    pub fn variant(&self) -> BnhBox {
        self.variant
    }
}

impl Problem for Bnh {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn num_inequality_constraints(&self) -> usize {
        2
    }
    fn name(&self) -> &str {
        match self.variant {
            BnhBox::Standard => "bnh",
            BnhBox::Paper => "bnh-paper",
        }
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
        check_buffers(self, x, objectives, constraints)?;
        let (f, g) = bnh_values([x[0], x[1]]);
        objectives.copy_from_slice(&f);
        constraints.copy_from_slice(&g);
        Ok(())
    }

    /// Every row by `bnh_values`, the function [`Problem::evaluate`] uses (the same bits),
    /// the rows taken as pairs: one length check for the batch instead of a call and its
    /// buffer checks per row (the optimisers' 25,000 evaluations of a BNH run cost about a
    /// third of what they did).
    fn evaluate_batch(
        &self,
        variables: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<()> {
        check_batch(self, variables, objectives, constraints)?;
        let (xs, _) = variables.as_chunks::<2>();
        let (fs, _) = objectives.as_chunks_mut::<2>();
        let (gs, _) = constraints.as_chunks_mut::<2>();
        for ((&x, f), g) in xs.iter().zip(fs).zip(gs) {
            (*f, *g) = bnh_values(x);
        }
        Ok(())
    }
}

/// BNH's objectives `(f1, f2)` and constraint values `(g1, g2)` at `(x1, x2)`.
#[inline(always)]
fn bnh_values([x1, x2]: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    (
        [
            4.0 * x1 * x1 + 4.0 * x2 * x2,
            (x1 - 5.0).powi(2) + (x2 - 5.0).powi(2),
        ],
        [
            (x1 - 5.0).powi(2) + x2 * x2 - 25.0,
            7.7 - (x1 - 8.0).powi(2) - (x2 + 3.0).powi(2),
        ],
    )
}

impl TestProblem for Bnh {
    fn reference_front(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.front)
    }
    fn pareto_set(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.set)
    }
}

impl Bnh {
    fn sample(&self, n: usize) -> Result<SampledFront> {
        // Without constraints the Pareto set of (f1, f2) is the segment from (0, 0) to (5, 5)
        // (the two objectives are squared distances to those points); neither constraint is
        // active on it except g1 at (5, 5). The usual box cuts it at x2 = 3, after which the
        // set follows the bound x2 = 3 up to x1 = 5.
        let diagonal_end = match self.variant {
            BnhBox::Standard => 3.0,
            BnhBox::Paper => 5.0,
        };
        let diagonal = move |t: f64| vec![diagonal_end * t, diagonal_end * t];
        let bound_segment = |t: f64| vec![3.0 + 2.0 * t, 3.0];
        let pieces: Vec<Piece<'_>> = match self.variant {
            BnhBox::Standard => vec![&diagonal, &bound_segment],
            BnhBox::Paper => vec![&diagonal],
        };
        sample_front_2d(self, &pieces, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems::test_support::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn hand_computed_values() {
        let p = Bnh::new(BnhBox::Standard).unwrap();
        let (mut f, mut g) = ([0.0; 2], [0.0; 2]);
        p.evaluate(&[1.0, 2.0], &mut f, &mut g).unwrap();
        // f1 = 4 + 16, f2 = 16 + 9, g1 = 16 + 4 - 25, g2 = 7.7 - 49 - 25.
        assert_eq!(f, [20.0, 25.0]);
        assert_eq!(g[0], -5.0);
        assert!((g[1] + 66.3).abs() < 1e-12);
    }

    /// The batch gives every row the bits `evaluate` gives it (both boxes, points inside and
    /// outside them, signed zeros), and refuses buffers of the wrong widths.
    #[test]
    fn batch_is_evaluate_row_by_row() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        for variant in [BnhBox::Standard, BnhBox::Paper] {
            let p = Bnh::new(variant).unwrap();
            let mut x: Vec<f64> = (0..2 * 97).map(|_| rng.random_range(-20.0..35.0)).collect();
            x.extend([0.0, -0.0, 5.0, 3.0, -15.0, 30.0]);
            let rows = x.len() / 2;
            let (mut f, mut g) = (vec![0.0; 2 * rows], vec![0.0; 2 * rows]);
            p.evaluate_batch(&x, &mut f, &mut g).unwrap();
            for i in 0..rows {
                let (mut fi, mut gi) = ([0.0; 2], [0.0; 2]);
                p.evaluate(&x[2 * i..2 * i + 2], &mut fi, &mut gi).unwrap();
                let bits = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&f[2 * i..2 * i + 2]), bits(&fi), "row {i}");
                assert_eq!(bits(&g[2 * i..2 * i + 2]), bits(&gi), "row {i}");
            }
            assert!(p.evaluate_batch(&x[..3], &mut f[..2], &mut g[..2]).is_err());
            assert!(p.evaluate_batch(&x, &mut f[..2], &mut g).is_err());
            assert!(p.evaluate_batch(&x, &mut f, &mut g[..3]).is_err());
        }
    }

    /// Values computed once with pymoo 0.6.2 (`get_problem("bnh")`, by
    /// `crates/moo/benches/compare/problems_pymoo_values.py`); pymoo scales the constraints:
    /// `G1 = g1 / 25`, `G2 = g2 / 7.7`.
    #[test]
    fn agrees_with_pymoo() {
        let p = Bnh::new(BnhBox::Standard).unwrap();
        for (x, f_pymoo, g_pymoo) in PYMOO_BNH {
            let (mut f, mut g) = ([0.0; 2], [0.0; 2]);
            p.evaluate(x, &mut f, &mut g).unwrap();
            for i in 0..2 {
                assert!((f[i] - f_pymoo[i]).abs() <= 1e-12 * (1.0 + f_pymoo[i].abs()));
            }
            assert!((g[0] / 25.0 - g_pymoo[0]).abs() < 1e-12);
            assert!((g[1] / 7.7 - g_pymoo[1]).abs() < 1e-12);
        }
    }

    #[rustfmt::skip]
    const PYMOO_BNH: [(&[f64], &[f64], &[f64]); 3] = [
        (&[3.9591065353733015, 1.742602845294401], &[74.84475693945491, 11.694095428186705], &[-0.8351950447547715, -4.04170152476069]),
        (&[2.074306267672476, 2.8411098691281684], &[49.49860712225119, 13.220490412556352], &[-0.3347364358464786, -7.99122217046392]),
        (&[0.7137221202850702, 1.392317467086352], &[9.791788776551885, 31.387551320423746], &[-0.1875709603485093, -8.400298450921422]),
    ];

    #[test]
    fn standard_front_has_both_segments() {
        let p = Bnh::new(BnhBox::Standard).unwrap();
        let set = p.pareto_set(101).unwrap();
        assert_eq!(set[0], vec![0.0, 0.0]);
        assert_eq!(set[100], vec![5.0, 3.0]);
        // Points past (3, 3) follow x2 = 3.
        let on_bound = set.iter().filter(|x| x[1] == 3.0 && x[0] > 3.0).count();
        assert!(on_bound > 5, "{on_bound}");
        for x in &set {
            assert!(x[0] == x[1] || x[1] == 3.0, "{x:?}");
        }
        assert_front_is_feasible_and_non_dominated(&p, 300);
    }

    #[test]
    fn paper_front_is_the_diagonal_to_five() {
        let p = Bnh::new(BnhBox::Paper).unwrap();
        let set = p.pareto_set(51).unwrap();
        assert_eq!(set[0], vec![0.0, 0.0]);
        assert_eq!(set[50], vec![5.0, 5.0]);
        for (k, x) in set.iter().enumerate() {
            // The diagonal is a straight line in x and the front f1 = 8 s^2, f2 = 2 (s - 5)^2 is
            // not, so only the ends are at known parameters; all points are on x1 = x2.
            assert_eq!(x[0], x[1], "{k}");
        }
        assert_front_is_feasible_and_non_dominated(&p, 300);
    }

    #[test]
    fn points_are_evenly_spread_by_arc_length() {
        let p = Bnh::new(BnhBox::Standard).unwrap();
        let front = p.reference_front(200).unwrap();
        let gaps: Vec<f64> = front
            .windows(2)
            .map(|w| ((w[0][0] - w[1][0]).powi(2) + (w[0][1] - w[1][1]).powi(2)).sqrt())
            .collect();
        let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
        for gap in gaps {
            assert!((gap - mean).abs() < 0.01 * mean, "{gap} vs {mean}");
        }
    }

    #[test]
    fn no_feasible_point_dominates_the_front_and_the_front_covers_all() {
        for variant in [BnhBox::Standard, BnhBox::Paper] {
            let p = Bnh::new(variant).unwrap();
            let front = p.reference_front(2000).unwrap();
            let candidates = feasible_candidates(&p, 200_000, 50_000, 0.02, 7);
            let checked =
                assert_front_optimal_and_complete_2d(&front, &candidates, 1e-9, [0.2, 0.2]);
            assert!(checked > 50_000, "{checked}");
        }
    }

    /// The paper quotes feasible rates of 3.16 % (BNH) in its box; uniform sampling of
    /// `[-15, 30]^2` gives 3.155 % (4e6 samples in numpy). The usual box is 93.6 % feasible.
    #[test]
    fn feasible_rate_matches_the_paper() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        for (variant, expected) in [(BnhBox::Paper, 0.0316), (BnhBox::Standard, 0.936)] {
            let p = Bnh::new(variant).unwrap();
            let samples = 400_000;
            let mut feasible = 0;
            let (mut f, mut g) = ([0.0; 2], [0.0; 2]);
            for _ in 0..samples {
                let x = [
                    rng.random_range(p.bounds().lower()[0]..p.bounds().upper()[0]),
                    rng.random_range(p.bounds().lower()[1]..p.bounds().upper()[1]),
                ];
                p.evaluate(&x, &mut f, &mut g).unwrap();
                if g.iter().all(|&v| v <= 0.0) {
                    feasible += 1;
                }
            }
            let rate = feasible as f64 / samples as f64;
            // Four standard errors of the estimate plus the paper's rounding.
            let tolerance = 4.0 * (expected * (1.0 - expected) / samples as f64).sqrt() + 0.0005;
            assert!((rate - expected).abs() < tolerance, "{variant:?}: {rate}");
        }
    }
}
