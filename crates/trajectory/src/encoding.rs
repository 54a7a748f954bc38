//! Decision encodings: how a decision vector of the optimiser becomes a trajectory.
//!
//! The paper's encoding (Section 3.1.2) is [`CartesianNodes`]: the coordinates
//! `(x_i, y_i, h_i)` of the `N` intermediate nodes, `3 N` bounded variables, with the start
//! `P_0` and the target `P_{N+1}` fixed. Another encoding (polar offsets from the straight line,
//! splines, ...) implements [`Encoding`] and is given to
//! [`TrajectoryProblem::with_encoding`](crate::TrajectoryProblem::with_encoding).

use nalgebra::Point3;
use skyfront_moo::Bounds;

use crate::error::{Result, TrajectoryError};
use crate::scenario::PlanningSpace;

/// A map between decision vectors and trajectories `P_0, ..., P_{N+1}`.
///
/// Implementations are immutable and thread safe: the problem decodes on every evaluation,
/// possibly from several threads.
pub trait Encoding: std::fmt::Debug + Send + Sync {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// The number `N` of intermediate nodes of the trajectories it produces.
    fn num_nodes(&self) -> usize;

    /// The box of the decision variables.
    fn bounds(&self) -> &Bounds;

    /// Writes the `N + 2` points of the trajectory of `x` (start and target included) into
    /// `path`, without allocating.
    ///
    /// # Errors
    /// [`TrajectoryError::DimensionMismatch`] for a wrong length of `x` or `path`.
    fn decode(&self, x: &[f64], path: &mut [Point3<f64>]) -> Result<()>;

    /// Writes the decision vector of a trajectory of `N + 2` points into `x`; the inverse of
    /// [`Encoding::decode`] for trajectories it can represent (the start and target of `path`
    /// are not stored).
    ///
    /// # Errors
    /// [`TrajectoryError::DimensionMismatch`] for a wrong length of `path` or `x`.
    fn encode(&self, path: &[Point3<f64>], x: &mut [f64]) -> Result<()>;
}

/// The paper's encoding: `x = (x_1, y_1, h_1, x_2, y_2, h_2, ..., x_N, y_N, h_N)`, the
/// intermediate nodes' coordinates interleaved node by node, each bounded by the planning
/// space; start and target fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianNodes {
    start: Point3<f64>,
    target: Point3<f64>,
    nodes: usize,
    bounds: Bounds,
}

impl CartesianNodes {
    /// The encoding of `nodes` intermediate nodes between `start` and `target` in `space`.
    ///
    /// # Errors
    /// [`TrajectoryError::InvalidCount`] for `nodes == 0`; [`TrajectoryError::Moo`] for an
    /// invalid space (NaN or reversed bounds).
    pub fn new(
        start: Point3<f64>,
        target: Point3<f64>,
        nodes: usize,
        space: &PlanningSpace,
    ) -> Result<Self> {
        if nodes == 0 {
            return Err(TrajectoryError::InvalidCount {
                field: "nodes".to_owned(),
                value: 0,
                minimum: 1,
            });
        }
        let lower = [space.x[0], space.y[0], space.h[0]];
        let upper = [space.x[1], space.y[1], space.h[1]];
        let bounds = Bounds::new(
            lower.iter().copied().cycle().take(3 * nodes).collect(),
            upper.iter().copied().cycle().take(3 * nodes).collect(),
        )?;
        Ok(Self {
            start,
            target,
            nodes,
            bounds,
        })
    }

    /// The fixed start point.
    pub fn start(&self) -> Point3<f64> {
        self.start
    }

    /// The fixed target point.
    pub fn target(&self) -> Point3<f64> {
        self.target
    }

    fn check(&self, x_len: usize, path_len: usize) -> Result<()> {
        if x_len != 3 * self.nodes {
            return Err(TrajectoryError::DimensionMismatch {
                what: "decision vector",
                expected: 3 * self.nodes,
                actual: x_len,
            });
        }
        if path_len != self.nodes + 2 {
            return Err(TrajectoryError::DimensionMismatch {
                what: "path",
                expected: self.nodes + 2,
                actual: path_len,
            });
        }
        Ok(())
    }
}

impl Encoding for CartesianNodes {
    fn name(&self) -> &str {
        "cartesian nodes"
    }

    fn num_nodes(&self) -> usize {
        self.nodes
    }

    fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    #[inline]
    fn decode(&self, x: &[f64], path: &mut [Point3<f64>]) -> Result<()> {
        self.check(x.len(), path.len())?;
        let last = path.len() - 1;
        path[0] = self.start;
        path[last] = self.target;
        for (point, coordinates) in path[1..last].iter_mut().zip(x.chunks_exact(3)) {
            *point = Point3::new(coordinates[0], coordinates[1], coordinates[2]);
        }
        Ok(())
    }

    fn encode(&self, path: &[Point3<f64>], x: &mut [f64]) -> Result<()> {
        self.check(x.len(), path.len())?;
        let last = path.len() - 1;
        for (point, coordinates) in path[1..last].iter().zip(x.chunks_exact_mut(3)) {
            coordinates.copy_from_slice(&[point.x, point.y, point.z]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn encoding() -> CartesianNodes {
        CartesianNodes::new(
            Point3::new(0.0, 0.0, 0.5),
            Point3::new(100.0, 100.0, 0.5),
            2,
            &PlanningSpace::default(),
        )
        .unwrap()
    }

    #[test]
    fn decode_interleaves_nodes_between_fixed_ends() {
        let e = encoding();
        let mut path = [Point3::origin(); 4];
        e.decode(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &mut path)
            .unwrap();
        assert_eq!(
            path,
            [
                Point3::new(0.0, 0.0, 0.5),
                Point3::new(1.0, 2.0, 3.0),
                Point3::new(4.0, 5.0, 6.0),
                Point3::new(100.0, 100.0, 0.5)
            ]
        );
        let mut x = [0.0; 6];
        e.encode(&path, &mut x).unwrap();
        assert_eq!(x, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }

    #[test]
    fn bounds_follow_the_space() {
        let e = encoding();
        assert_eq!(e.bounds().lower(), &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(e.bounds().upper(), &[100.0, 100.0, 7.0, 100.0, 100.0, 7.0]);
    }

    #[test]
    fn wrong_lengths_are_errors() {
        let e = encoding();
        let mut path = [Point3::origin(); 4];
        assert!(matches!(
            e.decode(&[0.0; 5], &mut path),
            Err(TrajectoryError::DimensionMismatch {
                expected: 6,
                actual: 5,
                ..
            })
        ));
        let mut short = [Point3::origin(); 3];
        assert!(matches!(
            e.decode(&[0.0; 6], &mut short),
            Err(TrajectoryError::DimensionMismatch { what: "path", .. })
        ));
        assert!(matches!(
            CartesianNodes::new(
                Point3::origin(),
                Point3::origin(),
                0,
                &PlanningSpace::default()
            ),
            Err(TrajectoryError::InvalidCount { .. })
        ));
    }
}
