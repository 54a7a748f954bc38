//! Moving a particle: the bare-bones position update of Eq. (67) (Section 5.1.5) and the
//! time-varying mutation of Algorithm 1 (Section 5.1.6), with the bounds of Remark 3.

use rand::Rng;
use rand_distr::StandardNormal;

use crate::problem::Bounds;

/// Eq. (67), per dimension `j`:
///
/// ```text
/// x_ij = N(r3 xp_ij + (1 - r3) xg_ij, |xp_ij - xg_ij|)   if U(0, 1) < 0.5,
///        xg_ij                                           otherwise,
/// ```
///
/// with `r3 ~ U(0, 1)` drawn afresh for each dimension (the paper writes `r3` inside the
/// per-dimension formula) and no halving of the mean (docs/paper-readings.md: the `2` printed next to the
/// mean in the flattened text belongs to Eq. (66)). `gaussian_probability` is the `0.5`.
///
/// The new position is clamped to `bounds` (Remark 3 states this for the mutation; a Gaussian
/// draw can leave the box just as well, and the problem is only defined inside it).
///
/// Random draws per dimension, in order: `U(0, 1)`; then, for a Gaussian coordinate, `r3` and
/// one standard normal.
pub fn backbone_position<R: Rng + ?Sized>(
    leaders: Leaders<'_>,
    gaussian_probability: f64,
    bounds: &Bounds,
    position: &mut [f64],
    rng: &mut R,
) {
    for (j, x) in position.iter_mut().enumerate() {
        let (xp, xg) = (leaders.personal_best[j], leaders.global[j]);
        let u: f64 = rng.random();
        *x = if u < gaussian_probability {
            let r3: f64 = rng.random();
            let z: f64 = rng.sample(StandardNormal);
            let mean = r3 * xp + (1.0 - r3) * xg;
            mean + (xp - xg).abs() * z
        } else {
            xg
        };
    }
    bounds.clamp(position);
}

/// The two leaders of Eq. (67): the personal best `xp` and the global leader `xg` (decision
/// vectors of the particle's dimension).
#[derive(Debug, Clone, Copy)]
pub struct Leaders<'a> {
    /// `xp`.
    pub personal_best: &'a [f64],
    /// `xg`.
    pub global: &'a [f64],
}

/// The mutation probability `p_m = exp(-chi t / T_max)` of Algorithm 1, with `t / T_max`
/// capped at 1.
pub fn mutation_probability(chi: f64, t: usize, t_max: usize) -> f64 {
    let progress = if t_max == 0 {
        1.0
    } else {
        (t as f64 / t_max as f64).min(1.0)
    };
    (-chi * progress).exp()
}

/// Algorithm 1 for one particle: if `p_m > r4` (`r4 ~ U(0, 1)`), one dimension `c` chosen
/// uniformly moves by `N(0, 1) (ub_c - lb_c) p_m`, and the particle is clamped to the bounds
/// (Remark 3). Returns whether it mutated.
///
/// Random draws, in order: `r4`; then, on a mutation, `c` and one standard normal.
pub fn time_varying_mutation<R: Rng + ?Sized>(
    position: &mut [f64],
    bounds: &Bounds,
    probability: f64,
    rng: &mut R,
) -> bool {
    let r4: f64 = rng.random();
    if probability <= r4 || position.is_empty() {
        return false;
    }
    let c = rng.random_range(0..position.len());
    let range = (bounds.upper()[c] - bounds.lower()[c]) * probability;
    let z: f64 = rng.sample(StandardNormal);
    position[c] = (position[c] + z * range).clamp(bounds.lower()[c], bounds.upper()[c]);
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leaders<'a>(personal_best: &'a [f64], global: &'a [f64]) -> Leaders<'a> {
        Leaders {
            personal_best,
            global,
        }
    }
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn rng() -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(11)
    }

    fn wide() -> Bounds {
        Bounds::uniform(1, -1e9, 1e9).unwrap()
    }

    #[test]
    fn equal_leaders_give_the_leader() {
        let mut r = rng();
        let b = Bounds::uniform(3, -10.0, 10.0).unwrap();
        let mut x = [0.0; 3];
        for _ in 0..100 {
            backbone_position(
                leaders(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]),
                0.5,
                &b,
                &mut x,
                &mut r,
            );
            assert_eq!(x, [1.0, 2.0, 3.0]);
        }
    }

    #[test]
    fn probability_zero_copies_the_global_leader() {
        let mut r = rng();
        let b = Bounds::uniform(2, -10.0, 10.0).unwrap();
        let mut x = [0.0; 2];
        backbone_position(leaders(&[5.0, 5.0], &[1.0, -1.0]), 0.0, &b, &mut x, &mut r);
        assert_eq!(x, [1.0, -1.0]);
    }

    /// With xp = 1, xg = 0 and probability 1: x = r3 + Z with r3 ~ U(0, 1), Z ~ N(0, 1), so
    /// E x = 0.5 and Var x = 1/12 + 1.
    #[test]
    fn gaussian_branch_has_the_stated_moments() {
        let mut r = rng();
        let n = 200_000;
        let b = wide();
        let mut x = [0.0];
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        for _ in 0..n {
            backbone_position(leaders(&[1.0], &[0.0]), 1.0, &b, &mut x, &mut r);
            sum += x[0];
            sum_sq += x[0] * x[0];
        }
        let mean = sum / n as f64;
        let var = sum_sq / n as f64 - mean * mean;
        // Standard error of the mean: sqrt(13/12 / n) = 0.0023; 5 se.
        assert!((mean - 0.5).abs() < 0.012, "mean {mean}");
        assert!((var - 13.0 / 12.0).abs() < 0.02, "var {var}");
    }

    /// With probability 0.5 the coordinate is exactly xg; the Gaussian branch hits it with
    /// probability zero.
    #[test]
    fn half_of_the_coordinates_are_the_leaders() {
        let mut r = rng();
        let n = 20_000;
        let b = wide();
        let mut x = [0.0];
        let copies = (0..n)
            .filter(|_| {
                backbone_position(leaders(&[1.0], &[0.0]), 0.5, &b, &mut x, &mut r);
                x[0] == 0.0
            })
            .count();
        assert!((copies as i64 - 10_000).abs() < 354, "{copies}");
    }

    #[test]
    fn positions_are_clamped_to_the_box() {
        let mut r = rng();
        let b = Bounds::uniform(2, 0.0, 1.0).unwrap();
        let mut x = [0.0; 2];
        for _ in 0..1000 {
            backbone_position(leaders(&[0.0, 1.0], &[1.0, 0.0]), 1.0, &b, &mut x, &mut r);
            assert!(b.contains(&x));
        }
    }

    #[test]
    fn mutation_probability_schedule() {
        assert_eq!(mutation_probability(5.0, 0, 100), 1.0);
        assert!((mutation_probability(5.0, 100, 100) - (-5.0f64).exp()).abs() < 1e-16);
        assert!((mutation_probability(2.0, 50, 100) - (-1.0f64).exp()).abs() < 1e-16);
        assert_eq!(
            mutation_probability(5.0, 300, 100),
            mutation_probability(5.0, 100, 100)
        );
    }

    #[test]
    fn mutation_moves_one_dimension_within_bounds() {
        let mut r = rng();
        let b = Bounds::new(vec![0.0, 0.0, 0.0], vec![1.0, 10.0, 100.0]).unwrap();
        for _ in 0..500 {
            let mut x = [0.5, 5.0, 50.0];
            // p_m = 1 > r4 always.
            assert!(time_varying_mutation(&mut x, &b, 1.0, &mut r));
            let changed = x
                .iter()
                .zip([0.5, 5.0, 50.0])
                .filter(|(a, b)| *a != b)
                .count();
            assert!(changed <= 1);
            assert!(b.contains(&x));
        }
        let mut x = [0.5, 5.0, 50.0];
        assert!(!time_varying_mutation(&mut x, &b, 0.0, &mut r));
        assert_eq!(x, [0.5, 5.0, 50.0]);
    }

    /// Replays the draws of Algorithm 1 (r4, c, z) on a clone of the generator: the step is
    /// `z (ub_c - lb_c) p_m` exactly.
    #[test]
    fn mutation_step_is_z_times_range_times_probability() {
        let b = Bounds::new(vec![-100.0, 0.0], vec![100.0, 1.0]).unwrap();
        let p = 0.9;
        let mut r = rng();
        for _ in 0..200 {
            let mut replay = r.clone();
            let r4: f64 = replay.random();
            let mut x = [1.0, 0.5];
            let mutated = time_varying_mutation(&mut x, &b, p, &mut r);
            assert_eq!(mutated, p > r4);
            if mutated {
                let c = replay.random_range(0..2);
                let z: f64 = replay.sample(StandardNormal);
                let mut expected = [1.0, 0.5];
                expected[c] = (expected[c] + z * ((b.upper()[c] - b.lower()[c]) * p))
                    .clamp(b.lower()[c], b.upper()[c]);
                assert_eq!(x, expected);
            }
        }
    }
}
