//! The scalable DTLZ1 and DTLZ2 problems (Deb, Thiele, Laumanns and Zitzler, 2002) as pymoo
//! defines them.

use super::sampling::{lattice_divisions_for, simplex_lattice};
use super::test_problem::{TestProblem, check_buffers, evaluate_all};
use crate::error::{MooError, Result};
use crate::problem::{Bounds, Problem};
use std::f64::consts::{FRAC_PI_2, PI};

/// Which DTLZ problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum DtlzKind {
    /// Linear front `sum f_i = 0.5`; multimodal `g` with `11^k - 1` local fronts.
    Dtlz1,
    /// Spherical front `sum f_i^2 = 1`.
    Dtlz2,
}

impl DtlzKind {
    /// pymoo's default size `k` of the distance vector: 5 for DTLZ1 (7 variables with three
    /// objectives), 8 for DTLZ2 (10 variables).
    pub fn default_k(self) -> usize {
        match self {
            DtlzKind::Dtlz1 => 5,
            DtlzKind::Dtlz2 => 8,
        }
    }
}

/// A DTLZ problem with `M` objectives and `n = M + k - 1` variables in `[0, 1]`; the last `k`
/// variables `x_M` enter `g`, and the Pareto set is `x_M = 0.5` (`g = 0`).
///
/// DTLZ1: `g = 100 (k + sum((x - 0.5)^2 - cos(20 pi (x - 0.5))))`,
/// `f_1 = 0.5 (1 + g) x_1 ... x_{M-1}`, `f_i = 0.5 (1 + g) x_1 ... x_{M-i} (1 - x_{M-i+1})`.
/// DTLZ2: `g = sum (x - 0.5)^2`, the same products with `cos(x pi / 2)` and `sin(x pi / 2)`.
#[derive(Debug, Clone)]
pub struct Dtlz {
    kind: DtlzKind,
    num_objectives: usize,
    bounds: Bounds,
}

impl Dtlz {
    /// A DTLZ problem with `num_objectives >= 2` objectives and `k >= 1` distance variables.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] for fewer than 2 objectives or `k = 0`.
    pub fn new(kind: DtlzKind, num_objectives: usize, k: usize) -> Result<Self> {
        if num_objectives < 2 {
            return Err(MooError::InvalidParameter {
                name: "num_objectives",
                reason: format!("a DTLZ problem needs at least 2 objectives, got {num_objectives}"),
            });
        }
        if k == 0 {
            return Err(MooError::InvalidParameter {
                name: "k",
                reason: "a DTLZ problem needs at least one distance variable, got k = 0".into(),
            });
        }
        Ok(Self {
            kind,
            num_objectives,
            bounds: Bounds::uniform(num_objectives + k - 1, 0.0, 1.0)?,
        })
    }

    /// Three objectives and pymoo's default `k`.
    ///
    /// # Errors
    /// None in practice.
    pub fn standard(kind: DtlzKind) -> Result<Self> {
        Self::new(kind, 3, kind.default_k())
    }

    /// Which DTLZ problem this is.
    pub fn kind(&self) -> DtlzKind {
        self.kind
    }
}

impl Problem for Dtlz {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn num_objectives(&self) -> usize {
        self.num_objectives
    }
    fn name(&self) -> &str {
        match self.kind {
            DtlzKind::Dtlz1 => "dtlz1",
            DtlzKind::Dtlz2 => "dtlz2",
        }
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
        check_buffers(self, x, objectives, constraints)?;
        let m = self.num_objectives;
        let (position, distance) = x.split_at(m - 1);
        match self.kind {
            DtlzKind::Dtlz1 => {
                let sum: f64 = distance
                    .iter()
                    .map(|&v| (v - 0.5).powi(2) - (20.0 * PI * (v - 0.5)).cos())
                    .sum();
                let g = 100.0 * (distance.len() as f64 + sum);
                for (i, f) in objectives.iter_mut().enumerate() {
                    let mut value = 0.5 * (1.0 + g);
                    value *= position[..m - 1 - i].iter().product::<f64>();
                    if i > 0 {
                        value *= 1.0 - position[m - 1 - i];
                    }
                    *f = value;
                }
            }
            DtlzKind::Dtlz2 => {
                let g: f64 = distance.iter().map(|&v| (v - 0.5).powi(2)).sum();
                for (i, f) in objectives.iter_mut().enumerate() {
                    let mut value = 1.0 + g;
                    value *= position[..m - 1 - i]
                        .iter()
                        .map(|&v| (v * FRAC_PI_2).cos())
                        .product::<f64>();
                    if i > 0 {
                        value *= (position[m - 1 - i] * FRAC_PI_2).sin();
                    }
                    *f = value;
                }
            }
        }
        Ok(())
    }
}

impl TestProblem for Dtlz {
    fn reference_front(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        let m = self.num_objectives;
        let lattice = simplex_lattice(m, lattice_divisions_for(m, n)?);
        Ok(match self.kind {
            DtlzKind::Dtlz1 => lattice
                .into_iter()
                .map(|w| w.into_iter().map(|v| 0.5 * v).collect())
                .collect(),
            DtlzKind::Dtlz2 => lattice
                .into_iter()
                .map(|w| {
                    let norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
                    w.into_iter().map(|v| v / norm).collect()
                })
                .collect(),
        })
    }

    fn pareto_set(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        let m = self.num_objectives;
        let front = self.reference_front(n)?;
        Ok(front
            .iter()
            .map(|f| {
                let mut x = vec![0.5; self.num_variables()];
                for (j, xj) in x.iter_mut().enumerate().take(m - 1) {
                    // f_{M-1-j} is the first objective that involves x_j through (1 - x_j) or
                    // sin; the objectives before it share the prefix product up to x_j.
                    let head = &f[..m - 1 - j];
                    let value = match self.kind {
                        // Partial sums S_j = sum_{i <= M-1-j} f_i = 0.5 x_0 ... x_{j-1}, so
                        // x_j = S_{j+1} / S_j.
                        DtlzKind::Dtlz1 => {
                            let whole: f64 = f[..m - j].iter().sum();
                            let part: f64 = head.iter().sum();
                            if whole > 0.0 { part / whole } else { 0.5 }
                        }
                        // Norms C_j = |(f_0 .. f_{M-1-j})| = cos(t_0) ... cos(t_{j-1}), so
                        // t_j = atan2(f_{M-1-j}, C_{j+1}).
                        DtlzKind::Dtlz2 => {
                            let part = head.iter().map(|v| v * v).sum::<f64>().sqrt();
                            f[m - 1 - j].atan2(part) / FRAC_PI_2
                        }
                    };
                    *xj = value.clamp(0.0, 1.0);
                }
                x
            })
            .collect())
    }
}

impl Dtlz {
    /// Objective vectors of the decision vectors `xs` (a convenience for tests and examples).
    ///
    /// # Errors
    /// [`MooError::DimensionMismatch`] for vectors of the wrong length.
    pub fn evaluate_many(&self, xs: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
        evaluate_all(self, xs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems::test_support::*;

    #[test]
    fn hand_computed_values() {
        // DTLZ1, M = 3, k = 1 at (0.5, 0.5, 0.5): g = 100 (1 + 0 - cos 0) = 0,
        // f = 0.5 (0.25, 0.25, 0.5).
        let p = Dtlz::new(DtlzKind::Dtlz1, 3, 1).unwrap();
        let mut f = [0.0; 3];
        p.evaluate(&[0.5, 0.5, 0.5], &mut f, &mut []).unwrap();
        assert_eq!(f, [0.125, 0.125, 0.25]);
        // DTLZ1 at (1, 0, 0): g = 100 (1 + 0.25 - cos(-10 pi)) = 25, f = 13 (0, 1, 0).
        p.evaluate(&[1.0, 0.0, 0.0], &mut f, &mut []).unwrap();
        assert!(
            f[0] == 0.0 && (f[1] - 13.0).abs() < 1e-12 && f[2] == 0.0,
            "{f:?}"
        );
        // DTLZ2, k = 1 at (0, 0.5, 1): g = 0.25, f = 1.25 (cos 0 cos(pi/4), cos 0 sin(pi/4), sin 0).
        let p = Dtlz::new(DtlzKind::Dtlz2, 3, 1).unwrap();
        p.evaluate(&[0.0, 0.5, 1.0], &mut f, &mut []).unwrap();
        let c = 1.25 * std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (f[0] - c).abs() < 1e-15 && (f[1] - c).abs() < 1e-15 && f[2] == 0.0,
            "{f:?}"
        );
    }

    // Computed once with pymoo 0.6.2 (`get_problem("dtlz1")`, `get_problem("dtlz2")`, by
    // `crates/moo/benches/compare/problems_pymoo_values.py`).
    #[rustfmt::skip]
    const PYMOO_DTLZ1: [(&[f64], &[f64], &[f64]); 3] = [
        (&[0.42503867102511494, 0.5350823422141456, 0.05028994714280477, 0.6714645791739088, 0.3552836588006649, 0.29125173878477517, 0.9338072757446564], &[83.38473164118615, 72.45059511645651, 210.80266969053125], &[]),
        (&[0.054820105666925634, 0.7135538766410112, 0.291778230111884, 0.43017757683518965, 0.044076717640572194, 0.1776155364883908, 0.6989037491982759], &[9.055614375195416, 3.635248461713105, 218.80928993578567], &[]),
        (&[0.2612162964765412, 0.49374323941614173, 0.6577505910819751, 0.8134583802669093, 0.5707353784032412, 0.2515350748101539, 0.5675333986545925], &[46.02525121472482, 47.19172380482243, 263.6404503284103], &[]),
    ];
    #[rustfmt::skip]
    const PYMOO_DTLZ2: [(&[f64], &[f64], &[f64]); 3] = [
        (&[0.9383617196986577, 0.9534581950244253, 0.9163059011133355, 0.2811146025563742, 0.4191276402856067, 0.31728278131801735, 0.430488481158497, 0.2860260834324261, 0.03630379198308564, 0.9300344643345337], &[0.012086413458569256, 0.16502876577569034, 1.7036910416460227], &[]),
        (&[0.7880508287038966, 0.5667942884816815, 0.6020139908971878, 0.26512624751330927, 0.2390502443923267, 0.10124390136602357, 0.8028477451715366, 0.6650545568372189, 0.6704925913275882, 0.3064758308399107], &[0.30393615413655695, 0.3754837756663993, 1.3969862298564044], &[]),
        (&[0.19831607003390195, 0.9218796379974076, 0.20533946572437722, 0.8531367562746832, 0.30944590042482967, 0.458964254237864, 0.8588961617990524, 0.6994957822743167, 0.4777388444221209, 0.5218494725238167], &[0.16534288557451104, 1.340645094274225, 0.4349555015321446], &[]),
    ];

    #[test]
    fn agrees_with_pymoo() {
        for (kind, cases) in [
            (DtlzKind::Dtlz1, &PYMOO_DTLZ1),
            (DtlzKind::Dtlz2, &PYMOO_DTLZ2),
        ] {
            let p = Dtlz::standard(kind).unwrap();
            for (x, f_pymoo, _) in cases.iter() {
                let mut f = [0.0; 3];
                p.evaluate(x, &mut f, &mut []).unwrap();
                for i in 0..3 {
                    assert!(
                        (f[i] - f_pymoo[i]).abs() <= 1e-12 * (1.0 + f_pymoo[i].abs()),
                        "{kind:?}: {f:?} vs {f_pymoo:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn fronts_lie_on_the_simplex_and_the_sphere() {
        let p1 = Dtlz::standard(DtlzKind::Dtlz1).unwrap();
        let front = p1.reference_front(100).unwrap();
        assert_eq!(front.len(), 91); // H = 12
        for f in &front {
            assert!((f.iter().sum::<f64>() - 0.5).abs() < 1e-14);
        }
        let p2 = Dtlz::standard(DtlzKind::Dtlz2).unwrap();
        assert_eq!(p2.reference_front(1000).unwrap().len(), 990); // H = 43
        for f in p2.reference_front(100).unwrap() {
            assert!((f.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn pareto_sets_map_onto_the_fronts() {
        for kind in [DtlzKind::Dtlz1, DtlzKind::Dtlz2] {
            for m in [2, 3, 5] {
                let p = Dtlz::new(kind, m, 4).unwrap();
                let front = p.reference_front(60).unwrap();
                let images = p.evaluate_many(&p.pareto_set(60).unwrap()).unwrap();
                for (a, b) in front.iter().zip(&images) {
                    for (u, v) in a.iter().zip(b) {
                        assert!((u - v).abs() < 1e-12, "{kind:?} M={m}: {a:?} vs {b:?}");
                    }
                }
                assert_front_is_feasible_and_non_dominated(&p, 60);
            }
        }
    }

    #[test]
    fn too_few_points_or_objectives_is_an_error() {
        let p = Dtlz::standard(DtlzKind::Dtlz2).unwrap();
        assert!(matches!(
            p.reference_front(2),
            Err(MooError::InvalidParameter { name: "n", .. })
        ));
        assert!(Dtlz::new(DtlzKind::Dtlz1, 1, 5).is_err());
        assert!(Dtlz::new(DtlzKind::Dtlz1, 3, 0).is_err());
    }
}
