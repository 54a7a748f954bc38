//! OSY (Osyczka and Kundu, 1995), Section 5.3.1 of the paper ("test function 1").

use super::sampling::{Piece, SampledFront, nudge, sample_front_2d};
use super::test_problem::{TestProblem, check_buffers};
use crate::error::Result;
use crate::problem::{Bounds, Problem};

/// OSY, the standard Osyczka-Kundu problem in Deb's form: six variables, two objectives,
/// six inequality constraints.
///
/// ```text
/// f1 = -(25 (x1 - 2)^2 + (x2 - 2)^2 + (x3 - 1)^2 + (x4 - 4)^2 + (x5 - 1)^2)
/// f2 = x1^2 + x2^2 + x3^2 + x4^2 + x5^2 + x6^2
/// g1 = 2 - x1 - x2 <= 0           g4 = x1 - 3 x2 - 2 <= 0
/// g2 = x1 + x2 - 6 <= 0           g5 = (x3 - 3)^2 + x4 - 4 <= 0
/// g3 = x2 - x1 - 2 <= 0           g6 = 4 - (x5 - 3)^2 - x6 <= 0
/// x1, x2, x6 in [0, 10], x3, x5 in [1, 5], x4 in [0, 6]
/// ```
///
/// The paper prints `x4^2` and `x6^2` in `g5` and `g6`: those are typos (the quoted feasible rate
/// of 3.25 % matches the standard form; uniform sampling gives 3.26 %). pymoo divides the
/// constraints by (2, 6, 2, 2, 4, 4), which changes no feasible set.
///
/// The Pareto front has five pieces (Deb, *Multi-Objective Optimization Using Evolutionary
/// Algorithms*, 2001): with `x4 = x6 = 0` throughout,
///
/// | piece | x1 | x2 | x3 | x5 |
/// |---|---|---|---|---|
/// | AB | 5 | 1 | 1 ... 5 | 5 |
/// | BC | 5 | 1 | 1 ... 5 | 1 |
/// | CD | x1* ... 5 | (x1 - 2) / 3 | 1 | 1 |
/// | DE | 0 | 2 | 1 ... x3* | 1 |
/// | EF | 0 ... 1 | 2 - x1 | 1 | 1 |
///
/// where D is the crossing of the images of CD and DE in objective space; Deb rounds it to
/// `x1* = 4.056`, `x3* = 3.732`, we solve for it ([`Osy::crossing`]).
#[derive(Debug, Clone)]
pub struct Osy {
    bounds: Bounds,
    crossing: (f64, f64),
}

impl Osy {
    /// The standard OSY.
    ///
    /// # Errors
    /// None in practice (the box is constant); the signature follows [`Bounds::new`].
    pub fn new() -> Result<Self> {
        let bounds = Bounds::new(
            vec![0.0, 0.0, 1.0, 0.0, 1.0, 0.0],
            vec![10.0, 10.0, 5.0, 6.0, 5.0, 10.0],
        )?;
        Ok(Self {
            bounds,
            crossing: crossing(),
        })
    }

    /// The point D where pieces CD and DE of the front meet: `(x1*, x3*)`, about
    /// `(4.0560, 3.7318)`.
    pub fn crossing(&self) -> (f64, f64) {
        self.crossing
    }
}

/// `25 (x1 - 2)^2 + (x2 - 2)^2` on piece CD (`x2 = (x1 - 2) / 3`).
fn first_pair_gain_on_cd(x1: f64) -> f64 {
    25.0 * (x1 - 2.0).powi(2) + ((x1 - 2.0) / 3.0 - 2.0).powi(2)
}

/// Solves for D: on CD (x3 = x5 = 1) f1 = -(A(x1) + 16) and f2 = x1^2 + ((x1 - 2)/3)^2 + 2;
/// on DE (x1 = 0, x2 = 2) f1 = -(116 + (x3 - 1)^2) and f2 = 5 + x3^2. Equal f1 gives
/// x3 = 1 + sqrt(A(x1) - 100); D is where the two f2 agree too. Bisection on [4, 4.2], where
/// the difference changes sign once (CD is dominated before D, DE after).
fn crossing() -> (f64, f64) {
    let x3_at = |x1: f64| 1.0 + (first_pair_gain_on_cd(x1) - 100.0).max(0.0).sqrt();
    let difference = |x1: f64| {
        let f2_cd = x1 * x1 + ((x1 - 2.0) / 3.0).powi(2) + 2.0;
        let x3 = x3_at(x1);
        f2_cd - (5.0 + x3 * x3)
    };
    let (mut low, mut high) = (4.0_f64, 4.2_f64);
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if mid <= low || mid >= high {
            break;
        }
        if difference(mid) > 0.0 {
            low = mid;
        } else {
            high = mid;
        }
    }
    (high, x3_at(high))
}

impl Problem for Osy {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn num_inequality_constraints(&self) -> usize {
        6
    }
    fn name(&self) -> &str {
        "osy"
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
        check_buffers(self, x, objectives, constraints)?;
        let (x1, x2, x3, x4, x5, x6) = (x[0], x[1], x[2], x[3], x[4], x[5]);
        objectives[0] = -(25.0 * (x1 - 2.0).powi(2)
            + (x2 - 2.0).powi(2)
            + (x3 - 1.0).powi(2)
            + (x4 - 4.0).powi(2)
            + (x5 - 1.0).powi(2));
        objectives[1] = x.iter().map(|v| v * v).sum();
        constraints[0] = 2.0 - x1 - x2;
        constraints[1] = x1 + x2 - 6.0;
        constraints[2] = x2 - x1 - 2.0;
        constraints[3] = x1 - 3.0 * x2 - 2.0;
        constraints[4] = (x3 - 3.0).powi(2) + x4 - 4.0;
        constraints[5] = 4.0 - (x5 - 3.0).powi(2) - x6;
        Ok(())
    }
}

impl TestProblem for Osy {
    fn reference_front(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.front)
    }
    fn pareto_set(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.set)
    }
}

impl Osy {
    fn sample(&self, n: usize) -> Result<SampledFront> {
        let (x1_star, x3_star) = self.crossing;
        // Pieces in order of increasing f2 (F to A). Points on an active linear constraint are
        // moved by an ulp or two onto its feasible side when rounding puts them outside.
        let ef = |t: f64| {
            let x1 = 1.0 - t;
            let x2 = nudge(2.0 - x1, true, |x2| 2.0 - x1 - x2 <= 0.0);
            vec![x1, x2, 1.0, 0.0, 1.0, 0.0]
        };
        let de = move |t: f64| vec![0.0, 2.0, 1.0 + (x3_star - 1.0) * t, 0.0, 1.0, 0.0];
        let cd = move |t: f64| {
            let x1 = if t >= 1.0 {
                5.0
            } else {
                x1_star + (5.0 - x1_star) * t
            };
            let x2 = nudge((x1 - 2.0) / 3.0, true, |x2| x1 - 3.0 * x2 - 2.0 <= 0.0);
            vec![x1, x2, 1.0, 0.0, 1.0, 0.0]
        };
        let bc = |t: f64| vec![5.0, 1.0, 1.0 + 4.0 * t, 0.0, 1.0, 0.0];
        let ab = |t: f64| vec![5.0, 1.0, 1.0 + 4.0 * t, 0.0, 5.0, 0.0];
        let pieces: [Piece<'_>; 5] = [&ef, &de, &cd, &bc, &ab];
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
        let p = Osy::new().unwrap();
        let (mut f, mut g) = ([0.0; 2], [0.0; 6]);
        p.evaluate(&[1.0; 6], &mut f, &mut g).unwrap();
        // f1 = -(25 + 1 + 0 + 9 + 0), f2 = 6.
        assert_eq!(f, [-35.0, 6.0]);
        assert_eq!(g, [0.0, -4.0, -2.0, -4.0, 1.0, -1.0]);
    }

    // Computed once with pymoo 0.6.2 (`get_problem("osy")`, by
    // `crates/moo/benches/compare/problems_pymoo_values.py`); pymoo's G is
    // (g1 / 2, g2 / 6, g3 / 2, g4 / 2, g5 / 4, g6 / 4).
    #[rustfmt::skip]
    const PYMOO_OSY: [(&[f64], &[f64], &[f64]); 3] = [
        (&[5.9874049881028455, 5.406810756493656, 4.1637369278384195, 4.391700113766862, 2.4441949414549065, 1.4814015423912419], &[-421.33968236586463, 109.87499558323243], &[-4.69710787229825, 0.8990359574327503, -1.2902971158045946, -6.116513640689062, 0.4364959377454162, 0.5524197986261108]),
        (&[7.481182276596617, 9.736423430620412, 4.814517669985435, 4.752911801029294, 1.1903048022681668, 1.8941702874673572], &[-826.089863382301, 201.54048705918987], &[-7.608802853608514, 1.8696009512028382, 0.12762057701189766, -11.86404400763231, 1.011346543929666, -0.2922917490402539]),
        (&[5.978251673974553, 0.08030974223651066, 3.8327080543415963, 2.129694957906141, 1.16315901629484, 1.5307781675699628], &[-410.8962669589971, 58.66741507112026], &[-2.0292807081055315, 0.009760236035177247, -3.9489709658690213, 1.8686612236325104, -0.2942255845821231, -0.22619074174722575]),
    ];

    #[test]
    fn agrees_with_pymoo() {
        let p = Osy::new().unwrap();
        let scale = [2.0, 6.0, 2.0, 2.0, 4.0, 4.0];
        for (x, f_pymoo, g_pymoo) in PYMOO_OSY {
            let (mut f, mut g) = ([0.0; 2], [0.0; 6]);
            p.evaluate(x, &mut f, &mut g).unwrap();
            for i in 0..2 {
                assert!((f[i] - f_pymoo[i]).abs() <= 1e-12 * (1.0 + f_pymoo[i].abs()));
            }
            for i in 0..6 {
                assert!((g[i] / scale[i] - g_pymoo[i]).abs() < 1e-12, "{i}");
            }
        }
    }

    #[test]
    fn crossing_matches_debs_rounded_values() {
        let (x1, x3) = Osy::new().unwrap().crossing();
        // Deb's table truncates to three decimals.
        assert!((x1 - 4.056).abs() < 1e-3, "{x1}");
        assert!((x3 - 3.732).abs() < 1e-3, "{x3}");
    }

    #[test]
    fn front_end_points_are_known() {
        let p = Osy::new().unwrap();
        let front = p.reference_front(500).unwrap();
        // F: x = (1, 1, 1, 0, 1, 0), f = (-(25 + 1 + 16), 1 + 1 + 1 + 1) = (-42, 4).
        assert_eq!(front[0], vec![-42.0, 4.0]);
        // A: x = (5, 1, 5, 0, 5, 0), f = (-(225 + 1 + 16 + 16 + 16), 25 + 1 + 25 + 25) = (-274, 76).
        assert_eq!(front[499], vec![-274.0, 76.0]);
    }

    #[test]
    fn front_is_feasible_and_non_dominated() {
        let p = Osy::new().unwrap();
        assert_front_is_feasible_and_non_dominated(&p, 400);
        // Every piece contributes points.
        let set = p.pareto_set(400).unwrap();
        let on = |f: &dyn Fn(&Vec<f64>) -> bool| set.iter().filter(|x| f(x)).count();
        assert!(on(&|x| x[0] < 1.0 && x[0] > 0.0) > 3); // EF
        assert!(on(&|x| x[0] == 0.0 && x[2] > 1.0) > 3); // DE
        assert!(on(&|x| x[0] > 4.1 && x[0] < 5.0) > 3); // CD
        assert!(on(&|x| x[0] == 5.0 && x[4] == 1.0 && x[2] > 1.0) > 3); // BC
        assert!(on(&|x| x[4] == 5.0 && x[2] > 1.0) > 3); // AB
    }

    #[test]
    fn no_feasible_point_dominates_the_front_and_the_front_covers_all() {
        let p = Osy::new().unwrap();
        let front = p.reference_front(3000).unwrap();
        let mut candidates = feasible_candidates(&p, 200_000, 100_000, 0.01, 11);
        candidates.extend(feasible_candidates(&p, 0, 100_000, 0.1, 12));
        let checked = assert_front_optimal_and_complete_2d(&front, &candidates, 1e-9, [0.5, 0.5]);
        assert!(checked > 20_000, "{checked}");
    }

    /// The paper quotes 3.25 %; uniform sampling of the box gives 3.26 % (4e6 samples, numpy).
    #[test]
    fn feasible_rate_matches_the_paper() {
        let p = Osy::new().unwrap();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let samples = 400_000;
        let mut feasible = 0;
        let (mut x, mut f, mut g) = ([0.0; 6], [0.0; 2], [0.0; 6]);
        for _ in 0..samples {
            for (i, v) in x.iter_mut().enumerate() {
                *v = rng.random_range(p.bounds().lower()[i]..p.bounds().upper()[i]);
            }
            p.evaluate(&x, &mut f, &mut g).unwrap();
            if g.iter().all(|&v| v <= 0.0) {
                feasible += 1;
            }
        }
        let rate = feasible as f64 / samples as f64;
        let tolerance = 4.0 * (0.0325 * 0.9675 / samples as f64).sqrt() + 0.0005;
        assert!((rate - 0.0325).abs() < tolerance, "{rate}");
    }
}
