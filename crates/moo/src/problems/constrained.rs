//! The classic two-variable constrained problems SRN, TNK and CONSTR (Deb, 2001).

use super::sampling::{Piece, SampledFront, nudge, sample_front_2d};
use super::test_problem::{TestProblem, check_buffers};
use crate::error::Result;
use crate::problem::{Bounds, Problem};
use std::f64::consts::{FRAC_PI_2, PI};

/// SRN (Srinivas and Deb, 1994): minimise `f1 = 2 + (x1 - 2)^2 + (x2 - 1)^2` and
/// `f2 = 9 x1 - (x2 - 1)^2` subject to `g1 = x1^2 + x2^2 - 225 <= 0` and
/// `g2 = x1 - 3 x2 + 10 <= 0`, `x in [-20, 20]^2` (as pymoo, which uses the raw constraints).
///
/// The Pareto set usually quoted (and pymoo's) is the segment `x1 = -2.5`,
/// `x2 in [2.5, 14.79]`, where `f1 + f2` reaches its minimum `-0.25`. The true front is longer:
/// it starts at the feasible minimum of `f1` (the foot of the perpendicular from `(2, 1)` to the
/// line `g2 = 0`, `x = (1.1, 3.7)`, `f = (10.1, 2.61)`), follows `g2 = 0` down to `x2 = 2.5`,
/// then the segment, then the circle `g1 = 0` from the segment's end to the feasible minimum of
/// `f2` (about `x = (-4.84, 14.20)`, `f = (222.8, -217.7)`). A dense grid of the feasible set
/// confirms both end pieces (see `docs/problems-and-indicators.md`).
#[derive(Debug, Clone)]
pub struct Srn {
    bounds: Bounds,
}

impl Srn {
    /// SRN in its box `[-20, 20]^2`.
    ///
    /// # Errors
    /// None in practice (the box is constant).
    pub fn new() -> Result<Self> {
        Ok(Self {
            bounds: Bounds::uniform(2, -20.0, 20.0)?,
        })
    }
}

impl Problem for Srn {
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
        "srn"
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
        check_buffers(self, x, objectives, constraints)?;
        let (x1, x2) = (x[0], x[1]);
        objectives[0] = 2.0 + (x1 - 2.0).powi(2) + (x2 - 1.0).powi(2);
        objectives[1] = 9.0 * x1 - (x2 - 1.0).powi(2);
        constraints[0] = x1 * x1 + x2 * x2 - 225.0;
        constraints[1] = x1 - 3.0 * x2 + 10.0;
        Ok(())
    }
}

/// The angle in `[theta_start, pi]` where `f2 = 135 cos(theta) - (15 sin(theta) - 1)^2` is
/// smallest on the circle `g1 = 0` (its derivative changes sign from negative to positive).
fn srn_circle_end(theta_start: f64) -> f64 {
    let derivative = |theta: f64| {
        let (s, c) = theta.sin_cos();
        -135.0 * s - 30.0 * c * (15.0 * s - 1.0)
    };
    let (mut low, mut high) = (theta_start, 2.5_f64);
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if mid <= low || mid >= high {
            break;
        }
        if derivative(mid) < 0.0 {
            low = mid;
        } else {
            high = mid;
        }
    }
    low
}

impl TestProblem for Srn {
    fn reference_front(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.front)
    }
    fn pareto_set(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.set)
    }
}

impl Srn {
    fn sample(&self, n: usize) -> Result<SampledFront> {
        let g1_ok = |x1: f64, x2: f64| x1 * x1 + x2 * x2 - 225.0 <= 0.0;
        // Along g2 = 0 (x1 = 3 x2 - 10) from x2 = 3.7 down to 2.5.
        let along_g2 = move |t: f64| {
            let x2 = 3.7 - 1.2 * t;
            let x1 = nudge(3.0 * x2 - 10.0, false, |x1| x1 - 3.0 * x2 + 10.0 <= 0.0);
            vec![x1, x2]
        };
        let top = (225.0_f64 - 6.25).sqrt();
        let segment = move |t: f64| {
            let x2 = nudge(2.5 + (top - 2.5) * t, false, |x2| g1_ok(-2.5, x2));
            vec![-2.5, x2]
        };
        let theta_start = top.atan2(-2.5);
        let theta_end = srn_circle_end(theta_start);
        let along_g1 = move |t: f64| {
            let (s, c) = (theta_start + (theta_end - theta_start) * t).sin_cos();
            let r = nudge(15.0, false, |r| g1_ok(r * c, r * s));
            vec![r * c, r * s]
        };
        let pieces: [Piece<'_>; 3] = [&along_g2, &segment, &along_g1];
        sample_front_2d(self, &pieces, n)
    }
}

/// TNK (Tanaka et al., 1995): minimise `f1 = x1`, `f2 = x2` subject to
/// `g1 = -(x1^2 + x2^2 - 1 - 0.1 cos(16 atan(x1 / x2))) <= 0` and
/// `g2 = (x1 - 0.5)^2 + (x2 - 0.5)^2 - 0.5 <= 0`, `x in [0, pi]^2`.
///
/// `atan(x1 / x2)` is computed as `atan2(x1, x2)`, equal for `x2 > 0` and defined at `x2 = 0`
/// (pymoo instead moves the lower bound of `x2` to `1e-30`). pymoo's `g2` is twice ours.
///
/// The Pareto front is the part of the wavy curve `g1 = 0` that is feasible for `g2` and not
/// dominated; it is sampled by sweeping the angle `phi = atan(x1 / x2)` (on `g1 = 0` the radius
/// is `sqrt(1 + 0.1 cos(16 phi))`) and filtering.
#[derive(Debug, Clone)]
pub struct Tnk {
    bounds: Bounds,
}

impl Tnk {
    /// TNK in its box `[0, pi]^2`.
    ///
    /// # Errors
    /// None in practice (the box is constant).
    pub fn new() -> Result<Self> {
        Ok(Self {
            bounds: Bounds::uniform(2, 0.0, PI)?,
        })
    }
}

fn tnk_g1(x1: f64, x2: f64) -> f64 {
    -(x1 * x1 + x2 * x2 - 1.0 - 0.1 * (16.0 * x1.atan2(x2)).cos())
}

impl Problem for Tnk {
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
        "tnk"
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
        check_buffers(self, x, objectives, constraints)?;
        let (x1, x2) = (x[0], x[1]);
        objectives[0] = x1;
        objectives[1] = x2;
        constraints[0] = tnk_g1(x1, x2);
        constraints[1] = (x1 - 0.5).powi(2) + (x2 - 0.5).powi(2) - 0.5;
        Ok(())
    }
}

impl TestProblem for Tnk {
    fn reference_front(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.front)
    }
    fn pareto_set(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.set)
    }
}

impl Tnk {
    fn sample(&self, n: usize) -> Result<SampledFront> {
        // phi from pi/2 (on the x1 axis) to 0 (on the x2 axis): increasing f1 is not monotone in
        // phi, but the order only fixes the direction of the arc-length sweep.
        let boundary = |t: f64| {
            let phi = FRAC_PI_2 * t;
            let (s, c) = phi.sin_cos();
            let radius = (1.0 + 0.1 * (16.0 * phi).cos()).sqrt();
            let r = nudge(radius, true, |r| tnk_g1(r * s, r * c) <= 0.0);
            vec![r * s, r * c]
        };
        let pieces: [Piece<'_>; 1] = [&boundary];
        sample_front_2d(self, &pieces, n)
    }
}

/// CONSTR (Deb, 2001): minimise `f1 = x1`, `f2 = (1 + x2) / x1` subject to
/// `g1 = 6 - x2 - 9 x1 <= 0` and `g2 = 1 + x2 - 9 x1 <= 0`, `x1 in [0.1, 1]`, `x2 in [0, 5]`.
///
/// For fixed `x1` the smallest feasible `x2` is `max(0, 6 - 9 x1)`, feasible when
/// `x1 >= 7/18`; so the Pareto set is `x2 = 6 - 9 x1` for `x1 in [7/18, 2/3]` then `x2 = 0` for
/// `x1 in [2/3, 1]`, and the front is `f2 = 7 / f1 - 9`, then `f2 = 1 / f1`.
#[derive(Debug, Clone)]
pub struct Constr {
    bounds: Bounds,
}

impl Constr {
    /// CONSTR in its box.
    ///
    /// # Errors
    /// None in practice (the box is constant).
    pub fn new() -> Result<Self> {
        Ok(Self {
            bounds: Bounds::new(vec![0.1, 0.0], vec![1.0, 5.0])?,
        })
    }
}

impl Problem for Constr {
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
        "constr"
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
        check_buffers(self, x, objectives, constraints)?;
        let (x1, x2) = (x[0], x[1]);
        objectives[0] = x1;
        objectives[1] = (1.0 + x2) / x1;
        constraints[0] = 6.0 - x2 - 9.0 * x1;
        constraints[1] = 1.0 + x2 - 9.0 * x1;
        Ok(())
    }
}

impl TestProblem for Constr {
    fn reference_front(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.front)
    }
    fn pareto_set(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.set)
    }
}

impl Constr {
    fn sample(&self, n: usize) -> Result<SampledFront> {
        let (start, knee) = (7.0 / 18.0, 2.0 / 3.0);
        let on_g1 = move |t: f64| {
            let mut x1 = start + (knee - start) * t;
            let mut x2 = 0.0;
            // At x1 = 7/18 both constraints are active; step x1 up by ulps until rounding
            // leaves the point feasible for both.
            for _ in 0..64 {
                x2 = nudge((6.0 - 9.0 * x1).max(0.0), true, |x2| {
                    6.0 - x2 - 9.0 * x1 <= 0.0
                });
                if 1.0 + x2 - 9.0 * x1 <= 0.0 {
                    break;
                }
                x1 = x1.next_up();
            }
            vec![x1, x2]
        };
        let on_bound = move |t: f64| {
            let x1 = nudge(knee + (1.0 - knee) * t, true, |x1| 6.0 - 9.0 * x1 <= 0.0).min(1.0);
            vec![x1, 0.0]
        };
        let pieces: [Piece<'_>; 2] = [&on_g1, &on_bound];
        sample_front_2d(self, &pieces, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems::test_support::*;

    fn eval(p: &dyn TestProblem, x: &[f64]) -> ([f64; 2], [f64; 2]) {
        let (mut f, mut g) = ([0.0; 2], [0.0; 2]);
        p.evaluate(x, &mut f, &mut g).unwrap();
        (f, g)
    }

    #[test]
    fn hand_computed_values() {
        // SRN at (0, 0): f1 = 2 + 4 + 1, f2 = -1, g1 = -225, g2 = 10.
        assert_eq!(
            eval(&Srn::new().unwrap(), &[0.0, 0.0]),
            ([7.0, -1.0], [-225.0, 10.0])
        );
        // TNK at (1, 1): atan(1) = pi/4, cos(4 pi) = 1, g1 = -(2 - 1 - 0.1), g2 = 0.
        let (f, g) = eval(&Tnk::new().unwrap(), &[1.0, 1.0]);
        assert_eq!(f, [1.0, 1.0]);
        assert!((g[0] + 0.9).abs() < 1e-12 && g[1] == 0.0, "{g:?}");
        // CONSTR at (0.5, 1): f2 = 2 / 0.5, g1 = 6 - 1 - 4.5, g2 = 1 + 1 - 4.5.
        assert_eq!(
            eval(&Constr::new().unwrap(), &[0.5, 1.0]),
            ([0.5, 4.0], [0.5, -2.5])
        );
    }

    // Computed once with pymoo 0.6.2 (`get_problem("srn")`, `get_problem("tnk")`, by
    // `crates/moo/benches/compare/problems_pymoo_values.py`).
    #[rustfmt::skip]
    const PYMOO_SRN: [(&[f64], &[f64], &[f64]); 3] = [
        (&[-10.382720725213797, -19.091343516381034], &[558.9938568518655, -497.1065708201504], &[247.2802869182483, 56.891309823929305]),
        (&[0.0440563140476371, 5.056994451679884], &[22.284919683578277, -16.06269715453263], &[-199.42486615687142, -5.126927040992015]),
        (&[-16.218759150063214, -13.864382652139508], &[554.873056597238, -366.9187039797949], &[230.2692546927061, 35.374388806355306]),
    ];
    #[rustfmt::skip]
    const PYMOO_TNK: [(&[f64], &[f64], &[f64]); 3] = [
        (&[2.9042500005065226, 2.116150698388819], &[2.9042500005065226, 2.116150698388819], &[-11.992354827110484, 15.784722289676562]),
        (&[0.5332777057180302, 0.7822425324298405], &[0.5332777057180302, 0.7822425324298405], &[0.004818827244627691, -0.8384634943794692]),
        (&[0.01014858864435451, 2.664995310972047], &[0.01014858864435451, 2.664995310972047], &[-6.002488563682008, 8.854318203476137]),
    ];

    #[test]
    fn agrees_with_pymoo() {
        // pymoo's SRN constraints are ours; its TNK g2 is twice ours.
        for (problem, cases, g_scale) in [
            (
                &Srn::new().unwrap() as &dyn TestProblem,
                &PYMOO_SRN,
                [1.0, 1.0],
            ),
            (&Tnk::new().unwrap(), &PYMOO_TNK, [1.0, 2.0]),
        ] {
            for (x, f_pymoo, g_pymoo) in cases.iter() {
                let (f, g) = eval(problem, x);
                for i in 0..2 {
                    assert!((f[i] - f_pymoo[i]).abs() <= 1e-12 * (1.0 + f_pymoo[i].abs()));
                    assert!(
                        (g[i] * g_scale[i] - g_pymoo[i]).abs() <= 1e-11 * (1.0 + g_pymoo[i].abs())
                    );
                }
            }
        }
    }

    #[test]
    fn srn_front_includes_both_constraint_arcs() {
        let p = Srn::new().unwrap();
        let front = p.reference_front(1000).unwrap();
        // Starts at the feasible minimum of f1: x = (1.1, 3.7), f = (10.1, 2.61).
        assert!((front[0][0] - 10.1).abs() < 1e-9 && (front[0][1] - 2.61).abs() < 1e-9);
        // Ends at the feasible minimum of f2, on the circle; a 4001^2 grid of the box (numpy)
        // finds its best feasible f2 at -217.729 (f1 = 223.3).
        let last = &front[999];
        assert!(
            (last[0] - 223.0).abs() < 0.5 && (last[1] + 217.73).abs() < 0.02,
            "{last:?}"
        );
        assert!(front.iter().all(|f| f[1] >= last[1]));
        assert_front_is_feasible_and_non_dominated(&p, 400);
    }

    #[test]
    fn constr_front_follows_its_closed_form() {
        let p = Constr::new().unwrap();
        for f in p.reference_front(300).unwrap() {
            let expected = if f[0] <= 2.0 / 3.0 {
                7.0 / f[0] - 9.0
            } else {
                1.0 / f[0]
            };
            assert!((f[1] - expected).abs() < 1e-12, "{f:?}");
        }
        let front = p.reference_front(2).unwrap();
        assert!((front[0][0] - 7.0 / 18.0).abs() < 1e-15 && front[1] == vec![1.0, 1.0]);
        assert_front_is_feasible_and_non_dominated(&p, 400);
    }

    #[test]
    fn tnk_front_is_on_the_wavy_boundary() {
        let p = Tnk::new().unwrap();
        for x in p.pareto_set(300).unwrap() {
            assert!(tnk_g1(x[0], x[1]).abs() < 1e-12, "{x:?}");
        }
        assert_front_is_feasible_and_non_dominated(&p, 400);
    }

    #[test]
    fn no_feasible_point_dominates_the_fronts_and_the_fronts_cover_all() {
        let cases: [(Box<dyn TestProblem>, f64, [f64; 2]); 3] = [
            (Box::new(Srn::new().unwrap()), 0.01, [0.5, 0.5]),
            (Box::new(Tnk::new().unwrap()), 0.02, [0.01, 0.01]),
            (Box::new(Constr::new().unwrap()), 0.02, [0.005, 0.02]),
        ];
        for (p, step, slack) in cases {
            let front = p.reference_front(4000).unwrap();
            let candidates = feasible_candidates(p.as_ref(), 200_000, 100_000, step, 17);
            let checked = assert_front_optimal_and_complete_2d(&front, &candidates, 1e-9, slack);
            assert!(checked > 10_000, "{}: {checked}", p.name());
        }
    }
}
