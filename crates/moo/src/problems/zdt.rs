//! The unconstrained ZDT problems (Zitzler, Deb and Thiele, 2000) as pymoo defines them.

use super::sampling::{Piece, SampledFront, sample_front_2d};
use super::test_problem::{TestProblem, check_buffers};
use crate::error::{MooError, Result};
use crate::problem::{Bounds, Problem};
use std::f64::consts::PI;

/// Which ZDT problem (ZDT5 is binary and not offered).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum ZdtKind {
    /// Convex front `f2 = 1 - sqrt(f1)`, `f1 in [0, 1]`.
    Zdt1,
    /// Concave front `f2 = 1 - f1^2`, `f1 in [0, 1]`.
    Zdt2,
    /// Disconnected front `f2 = 1 - sqrt(f1) - f1 sin(10 pi f1)`, five pieces.
    Zdt3,
    /// Multimodal `g` (Rastrigin-like, `21^9` local fronts); front as ZDT1. `x2.. in [-5, 5]`.
    Zdt4,
    /// Non-uniform `f1 = 1 - exp(-4 x1) sin^6(6 pi x1)`; front `f2 = 1 - f1^2`,
    /// `f1 in [0.2807753191, 1]`.
    Zdt6,
}

impl ZdtKind {
    /// pymoo's default number of variables: 30 for ZDT1-3, 10 for ZDT4 and ZDT6.
    pub fn default_num_variables(self) -> usize {
        match self {
            ZdtKind::Zdt1 | ZdtKind::Zdt2 | ZdtKind::Zdt3 => 30,
            ZdtKind::Zdt4 | ZdtKind::Zdt6 => 10,
        }
    }
}

/// A ZDT problem: minimise `f1(x1)` and `f2 = g(x2..xn) h(f1, g)`; `x in [0, 1]^n` (ZDT4:
/// `x1 in [0, 1]`, the rest in `[-5, 5]`). The Pareto set is `x2 = ... = xn = 0` (`g = 1`).
#[derive(Debug, Clone)]
pub struct Zdt {
    kind: ZdtKind,
    bounds: Bounds,
}

impl Zdt {
    /// A ZDT problem with `num_variables` variables.
    ///
    /// # Errors
    /// [`MooError::InvalidParameter`] when `num_variables < 2`.
    pub fn new(kind: ZdtKind, num_variables: usize) -> Result<Self> {
        if num_variables < 2 {
            return Err(MooError::InvalidParameter {
                name: "num_variables",
                reason: format!("a ZDT problem needs at least 2 variables, got {num_variables}"),
            });
        }
        let bounds = match kind {
            ZdtKind::Zdt4 => {
                let mut lower = vec![-5.0; num_variables];
                let mut upper = vec![5.0; num_variables];
                lower[0] = 0.0;
                upper[0] = 1.0;
                Bounds::new(lower, upper)?
            }
            _ => Bounds::uniform(num_variables, 0.0, 1.0)?,
        };
        Ok(Self { kind, bounds })
    }

    /// A ZDT problem with pymoo's default number of variables.
    ///
    /// # Errors
    /// None in practice.
    pub fn standard(kind: ZdtKind) -> Result<Self> {
        Self::new(kind, kind.default_num_variables())
    }

    /// Which ZDT problem this is.
    pub fn kind(&self) -> ZdtKind {
        self.kind
    }
}

/// The `x1` where ZDT6's `f1` is smallest: `d/dx ln(exp(-4x) sin^6(6 pi x)) = 0` gives
/// `tan(6 pi x) = 9 pi`.
pub(crate) fn zdt6_x1_at_min_f1() -> f64 {
    (9.0 * PI).atan() / (6.0 * PI)
}

impl Problem for Zdt {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn name(&self) -> &str {
        match self.kind {
            ZdtKind::Zdt1 => "zdt1",
            ZdtKind::Zdt2 => "zdt2",
            ZdtKind::Zdt3 => "zdt3",
            ZdtKind::Zdt4 => "zdt4",
            ZdtKind::Zdt6 => "zdt6",
        }
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64], constraints: &mut [f64]) -> Result<()> {
        check_buffers(self, x, objectives, constraints)?;
        let rest = &x[1..];
        let m = rest.len() as f64;
        let (f1, g) = match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt2 | ZdtKind::Zdt3 => {
                (x[0], 1.0 + 9.0 / m * rest.iter().sum::<f64>())
            }
            ZdtKind::Zdt4 => {
                let mut g = 1.0 + 10.0 * m;
                for &v in rest {
                    g += v * v - 10.0 * (4.0 * PI * v).cos();
                }
                (x[0], g)
            }
            ZdtKind::Zdt6 => (
                1.0 - (-4.0 * x[0]).exp() * (6.0 * PI * x[0]).sin().powi(6),
                1.0 + 9.0 * (rest.iter().sum::<f64>() / m).powf(0.25),
            ),
        };
        let ratio = f1 / g;
        let h = match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt4 => 1.0 - ratio.sqrt(),
            ZdtKind::Zdt2 | ZdtKind::Zdt6 => 1.0 - ratio * ratio,
            ZdtKind::Zdt3 => 1.0 - ratio.sqrt() - ratio * (10.0 * PI * f1).sin(),
        };
        objectives[0] = f1;
        objectives[1] = g * h;
        Ok(())
    }
}

impl TestProblem for Zdt {
    fn reference_front(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.front)
    }
    fn pareto_set(&self, n: usize) -> Result<Vec<Vec<f64>>> {
        Ok(self.sample(n)?.set)
    }
}

impl Zdt {
    fn sample(&self, n: usize) -> Result<SampledFront> {
        let dimension = self.num_variables();
        let with_x1 = move |x1: f64| {
            let mut x = vec![0.0; dimension];
            x[0] = x1;
            x
        };
        let x1_min = zdt6_x1_at_min_f1();
        // x1 = t^2 where the front has a square-root slope at f1 = 0, so that the dense sweep
        // is roughly even in arc length there; ZDT6 sweeps x1 from its f1-minimiser down to 0,
        // where f1 rises monotonically from 0.2808 to 1.
        let map = move |t: f64| match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt3 | ZdtKind::Zdt4 => with_x1(t * t),
            ZdtKind::Zdt2 => with_x1(t),
            ZdtKind::Zdt6 => with_x1(x1_min * (1.0 - t)),
        };
        let pieces: [Piece<'_>; 1] = [&map];
        sample_front_2d(self, &pieces, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems::test_support::*;

    fn zdt(kind: ZdtKind) -> Zdt {
        Zdt::standard(kind).unwrap()
    }

    #[test]
    fn hand_computed_values() {
        // ZDT1 with 3 variables at (0.25, 0.5, 0.5): g = 1 + 9/2 * 1 = 5.5,
        // f2 = 5.5 (1 - sqrt(0.25 / 5.5)).
        let p = Zdt::new(ZdtKind::Zdt1, 3).unwrap();
        let mut f = [0.0; 2];
        p.evaluate(&[0.25, 0.5, 0.5], &mut f, &mut []).unwrap();
        assert!((f[1] - 5.5 * (1.0 - (0.25f64 / 5.5).sqrt())).abs() < 1e-14);
        // ZDT2 there: 5.5 (1 - (0.25 / 5.5)^2).
        let p = Zdt::new(ZdtKind::Zdt2, 3).unwrap();
        p.evaluate(&[0.25, 0.5, 0.5], &mut f, &mut []).unwrap();
        assert!((f[1] - 5.5 * (1.0 - (0.25f64 / 5.5).powi(2))).abs() < 1e-14);
        // ZDT4 at x2.. = 0: g = 1, so f2 = 1 - sqrt(f1).
        let p = zdt(ZdtKind::Zdt4);
        let mut x = vec![0.0; 10];
        x[0] = 0.36;
        p.evaluate(&x, &mut f, &mut []).unwrap();
        assert_eq!(f, [0.36, 1.0 - 0.6]);
        // ZDT6 at x1 = 1/12: sin(pi/2) = 1, f1 = 1 - exp(-1/3); rest 0, g = 1.
        let p = zdt(ZdtKind::Zdt6);
        let mut x = vec![0.0; 10];
        x[0] = 1.0 / 12.0;
        p.evaluate(&x, &mut f, &mut []).unwrap();
        let f1 = 1.0 - (-1.0f64 / 3.0).exp();
        assert!((f[0] - f1).abs() < 1e-15 && (f[1] - (1.0 - f1 * f1)).abs() < 1e-15);
    }

    // Computed once with pymoo 0.6.2 (`get_problem("zdt1")` ... `get_problem("zdt6")`, by
    // `crates/moo/benches/compare/problems_pymoo_values.py`).
    #[rustfmt::skip]
    const PYMOO_ZDT1: [(&[f64], &[f64], &[f64]); 3] = [
        (&[0.40711700240283333, 0.23608692682710963, 0.6719499724036689, 0.8961867853515726, 0.9643993857651832, 0.29741808219216326, 0.24923339271269496, 0.5358734883420356, 0.4397915801317075, 0.34182098377878023, 0.8851488103895837, 0.08650235821034358, 0.7901245424600475, 0.2698239056130579, 0.29423901152217014, 0.6869811743632798, 0.6615479405791209, 0.07116515599066109, 0.25757381620734554, 0.12431061635773122, 0.5958357197717856, 0.43287763887750064, 0.9931430120822895, 0.6083209131238992, 0.38774726176761354, 0.7100633931726945, 0.806836184407741, 0.9320492064332068, 0.3739383780530565, 0.972032838168753], &[0.40711700240283333, 4.291995516700721], &[]),
        (&[0.866190189894947, 0.9690396143234827, 0.7477137927124543, 0.1739533159324569, 0.6867068934944249, 0.8703003531580352, 0.413401472365583, 0.9011278278797153, 0.779622500123395, 0.6130615625433762, 0.6134278753825712, 0.9710278187862523, 0.24518971617423801, 0.12247131928544075, 0.09497065510863067, 0.2648795329651643, 0.200554494474107, 0.48992967790084774, 0.9109192423617389, 0.4051266832927911, 0.9179333286230132, 0.009268309721624846, 0.5023035455045097, 0.6902654630309892, 0.6604589494987214, 0.8374101855834251, 0.982437316249644, 0.6446132296581127, 0.7877038835713026, 0.8667858179739358], &[0.866190189894947, 4.038573604551869], &[]),
        (&[0.5556167479015585, 0.6326347867562635, 0.18282181443853696, 0.35959621362826055, 0.8587640683489394, 0.7297803286912975, 0.5110901828262471, 0.9020398020002656, 0.6856866229104704, 0.2782042835270172, 0.9933432785828105, 0.755739269957838, 0.5583235577577919, 0.7400493218815024, 0.3729654224689225, 0.018075725159533818, 0.8929318499241614, 0.7141222091351689, 0.7367148524913862, 0.9012650253394578, 0.10115704429826522, 0.6159855243686685, 0.4705507444106759, 0.05750557233102749, 0.3492679369028524, 0.29982799478115263, 0.008880440044301219, 0.4917766176774302, 0.22275830789398188, 0.004267072695566476], &[0.5556167479015585, 3.737828510641999], &[]),
    ];
    #[rustfmt::skip]
    const PYMOO_ZDT2: [(&[f64], &[f64], &[f64]); 3] = [
        (&[0.6597854252580416, 0.6890616828205336, 0.6640413607251677, 0.23974950948142504, 0.5313340428719069, 0.7011215444809719, 0.3130144454988457, 0.7571559912401826, 0.6785107178176629, 0.9717843769344578, 0.8807109764446508, 0.3790898946993534, 0.902093990347125, 0.6143599099529649, 0.14300594248496556, 0.41200144483055945, 0.7782468918058644, 0.039664404111060314, 0.7627382389961908, 0.14644332852764008, 0.7406646339039211, 0.7407790978202052, 0.48361370261092884, 0.9858606036642144, 0.0035144050200823784, 0.3304461657731729, 0.32077801237601844, 0.1381826205756046, 0.4575042556263057, 0.7096299038787978], &[0.6597854252580416, 5.740171076767979], &[]),
        (&[0.5701803603470411, 0.15694156987255492, 0.5738787040981577, 0.26459245828402644, 0.13510523055953827, 0.5486113303346816, 0.3772725965251652, 0.4688286031331841, 0.056386876895586746, 0.653461363478397, 0.7070907875964795, 0.0001779054481573228, 0.5198237458645921, 0.20245114605009873, 0.7082328424000842, 0.7067260704266021, 0.06756200413219304, 0.3003923649086603, 0.2647971868985146, 0.6544498583140419, 0.33381724021465486, 0.867134125947273, 0.8337278393727032, 0.04276175454270703, 0.3601662618065371, 0.7761240338908276, 0.4560250945995612, 0.23185285210891982, 0.7415465779687981, 0.5489408846659861], &[0.5701803603470411, 4.83120240358101], &[]),
        (&[0.11563687866380978, 0.3437730343556731, 0.7954661005044042, 0.37727541594877556, 0.8479672937055707, 0.3759483549414816, 0.39298424979794144, 0.5030282723444593, 0.13095468635036311, 0.17204191211414088, 0.4277664239518413, 0.9251710338348276, 0.6438071302415884, 0.4648330045971847, 0.6609756565787193, 0.05397613012312252, 0.625757976169159, 0.35239736043168923, 0.14705258100530927, 0.43972180628449653, 0.5239451841668924, 0.20779376996101884, 0.9603683683382029, 0.26937222121809623, 0.10214341652845427, 0.6998092930814048, 0.5696945984474335, 0.9715090878241976, 0.7828810509093396, 0.8105207985876732], &[0.11563687866380978, 5.5220769738749125], &[]),
    ];
    #[rustfmt::skip]
    const PYMOO_ZDT3: [(&[f64], &[f64], &[f64]); 3] = [
        (&[0.3036668653734633, 0.011492081735302806, 0.7720631057307379, 0.7967651458671731, 0.9747697083596728, 0.2508547439240041, 0.20546507320308738, 0.5599721887044568, 0.9049248155394451, 0.27921324092387645, 0.41172545576764497, 0.4672816877323387, 0.5638506075438444, 0.34359354440122714, 0.9689531432435369, 0.011315086512850181, 0.9738508008515736, 0.9168100277874144, 0.4216817683909203, 0.29337382040686244, 0.30436046523334104, 0.7676559996429583, 0.07471164165849375, 0.7886513310039105, 0.6672480932825696, 0.42297715785498047, 0.6320875143696336, 0.0023307010533899497, 0.7420472517585244, 0.5999591944859882], &[0.3036668653734633, 4.4152980039462815], &[]),
        (&[0.9691591575011477, 0.09048938772374548, 0.5114902610429989, 0.5876416742541231, 0.01879744164377606, 0.8225006569597355, 0.94932054092498, 0.054098286186483824, 0.9252641720625222, 0.2144414729410158, 0.6207527361343688, 0.7369550840254259, 0.7675285800901086, 0.46797866070744576, 0.3455490785319921, 0.3333829801849193, 0.38861499221861795, 0.875387123381459, 0.44852713028232427, 0.8698621040745061, 0.03654445978626697, 0.2359611551384283, 0.3207421994377846, 0.5291214681820804, 0.3617375810340526, 0.8759504390343782, 0.9432354615180857, 0.9838912711353095, 0.47646196765141735, 0.17226979093748385], &[0.9691591575011477, 4.104172423767344], &[]),
        (&[0.5633199777397762, 0.12157252020513598, 0.31728775030148926, 0.2811940050953786, 0.22158361171245844, 0.09030426635416022, 0.9648727929297721, 0.9430557187708624, 0.11986622023623517, 0.30283407257784567, 0.7157505895475652, 0.6518492292111071, 0.3264545069381316, 0.7533399510996585, 0.8305182520131903, 0.4104857182015895, 0.17600874412945433, 0.8478563692650979, 0.29624519908664204, 0.6165587950194068, 0.9981170832186597, 0.7021026553284342, 0.838479034365705, 0.5456418244902578, 0.6859070728799708, 0.5621960242583287, 0.6933858828914617, 0.8519477944251144, 0.4143442275058342, 0.34332428519881497], &[0.5633199777397762, 4.548154201144326], &[]),
    ];
    #[rustfmt::skip]
    const PYMOO_ZDT4: [(&[f64], &[f64], &[f64]); 3] = [
        (&[0.9403371314148301, -4.710452093807248, 0.8915648214926728, -4.470183350811055, -1.989711816013886, -3.600957606829448, 4.909245963955131, 0.9420761876920469, -0.17039226074524194, -0.5556357388103841], &[0.9403371314148301, 135.10008478185927], &[]),
        (&[0.7100615091522795, -3.986075601253738, -0.6040187089704148, -4.580035286316314, -3.560275161599008, 1.3998991696883945, -3.5561195004655213, 4.090463806563164, 2.0895567455629696, -3.002496505669341], &[0.7100615091522795, 121.69234532532822], &[]),
        (&[0.24023421909167275, 0.9867645534463936, 4.86476204059117, 1.7662227273931999, -0.617124809152978, -1.775144921720997, 3.7904405270430566, 4.141205278410897, 4.511036686237009, 0.0885203888816708], &[0.24023421909167275, 173.74381790592983], &[]),
    ];
    #[rustfmt::skip]
    const PYMOO_ZDT6: [(&[f64], &[f64], &[f64]); 3] = [
        (&[0.18568804554288776, 0.15140396331217354, 0.9147952708670051, 0.15995297293310862, 0.2713635300915024, 0.9679283910018393, 0.4050995859994503, 0.9507505010588413, 0.7421971709870048, 0.5216654070678411], &[0.9991115889477105, 8.68953791436915], &[]),
        (&[0.13630310884660468, 0.6237574598684218, 0.18087875940996956, 0.611854325254647, 0.1750407016109825, 0.1727026946785981, 0.9704108125525512, 0.7705956366454445, 0.37747036510756937, 0.8128480368339737], &[0.9853684458091024, 8.536721259148448], &[]),
        (&[0.3766922276606427, 0.4540093282043409, 0.6473027129955148, 0.2702850146864004, 0.9609350631480252, 0.6559069155307156, 0.025555066195969367, 0.02996482904077158, 0.9367760466590416, 0.22199503423187783], &[0.966653518066364, 8.329144863576099], &[]),
    ];

    #[test]
    fn agrees_with_pymoo() {
        for (kind, cases) in [
            (ZdtKind::Zdt1, &PYMOO_ZDT1),
            (ZdtKind::Zdt2, &PYMOO_ZDT2),
            (ZdtKind::Zdt3, &PYMOO_ZDT3),
            (ZdtKind::Zdt4, &PYMOO_ZDT4),
            (ZdtKind::Zdt6, &PYMOO_ZDT6),
        ] {
            let p = zdt(kind);
            for (x, f_pymoo, _) in cases.iter() {
                let mut f = [0.0; 2];
                p.evaluate(x, &mut f, &mut []).unwrap();
                for i in 0..2 {
                    assert!(
                        (f[i] - f_pymoo[i]).abs() <= 1e-12 * (1.0 + f_pymoo[i].abs()),
                        "{kind:?}: {f:?} vs {f_pymoo:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn fronts_follow_their_closed_forms() {
        for kind in [ZdtKind::Zdt1, ZdtKind::Zdt2, ZdtKind::Zdt4, ZdtKind::Zdt6] {
            let front = zdt(kind).reference_front(500).unwrap();
            for f in &front {
                let expected = match kind {
                    ZdtKind::Zdt1 | ZdtKind::Zdt4 => 1.0 - f[0].sqrt(),
                    _ => 1.0 - f[0] * f[0],
                };
                assert!((f[1] - expected).abs() < 1e-14, "{kind:?} {f:?}");
            }
            let low = if kind == ZdtKind::Zdt6 {
                0.2807753191
            } else {
                0.0
            };
            assert!((front[0][0] - low).abs() < 1e-9, "{kind:?} {:?}", front[0]);
            assert_eq!(front[499][0], 1.0);
        }
    }

    #[test]
    fn zdt3_front_has_pymoos_five_regions() {
        // pymoo's region bounds in f1 (= x1).
        let regions = [
            [0.0, 0.0830015349],
            [0.182228780, 0.2577623634],
            [0.4093136748, 0.4538821041],
            [0.6183967944, 0.6525117038],
            [0.8233317983, 0.8518328654],
        ];
        let front = zdt(ZdtKind::Zdt3).reference_front(2000).unwrap();
        for f in &front {
            let inside = regions
                .iter()
                .any(|r| f[0] >= r[0] - 1e-6 && f[0] <= r[1] + 1e-6);
            assert!(inside, "{f:?}");
        }
        for r in regions {
            let inside: Vec<f64> = front
                .iter()
                .map(|f| f[0])
                .filter(|&v| v >= r[0] - 1e-6 && v <= r[1] + 1e-6)
                .collect();
            let lowest = inside.iter().copied().fold(f64::INFINITY, f64::min);
            let highest = inside.iter().copied().fold(0.0, f64::max);
            assert!(
                (lowest - r[0]).abs() < 1e-6 && (highest - r[1]).abs() < 1e-6,
                "{r:?}: {lowest} {highest}"
            );
        }
    }

    #[test]
    fn fronts_are_feasible_and_non_dominated() {
        for kind in [
            ZdtKind::Zdt1,
            ZdtKind::Zdt2,
            ZdtKind::Zdt3,
            ZdtKind::Zdt4,
            ZdtKind::Zdt6,
        ] {
            assert_front_is_feasible_and_non_dominated(&zdt(kind), 300);
        }
    }

    #[test]
    fn too_few_variables_is_an_error() {
        assert!(matches!(
            Zdt::new(ZdtKind::Zdt1, 1),
            Err(MooError::InvalidParameter {
                name: "num_variables",
                ..
            })
        ));
    }
}
