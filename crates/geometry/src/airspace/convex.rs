//! The clip of a segment against a convex polygon without holes: one Cyrus-Beck pass over its
//! edges, each edge's inner half-plane narrowing the parameter interval (docs/geometry.md,
//! "No-fly zones").
//!
//! A polygon is taken as convex only when its exterior ring turns the same way at every
//! vertex by `geo`'s robust orientation predicate (exact for the ring's coordinates), straight
//! vertices allowed, reversals not; anything else (a concave ring, holes, a degenerate ring)
//! keeps the general clip of the parent module.

use geo::algorithm::kernels::{Kernel, Orientation, RobustKernel};
use geo::{Coord, Polygon};
use nalgebra::Point3;

/// A convex ring, counter-clockwise, one record per edge: the edge's outward normal (not
/// unit) and offset, `[nx, ny, c]`, so that `nx x + ny y - c` is `> 0` strictly outside the
/// edge's line and `<= 0` on its inner side (the inside is on the left of every edge). For an
/// edge from `v` along `e`, `n = (e_y, -e_x)` and `c = n . v`.
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct ConvexRing {
    edges: Vec<[f64; 3]>,
}

impl ConvexRing {
    /// The ring of `polygon` when it has no holes and its exterior is convex (see the module
    /// docs); `None` otherwise.
    pub(super) fn of(polygon: &Polygon<f64>) -> Option<Self> {
        if !polygon.interiors().is_empty() {
            return None;
        }
        let coords: Vec<Coord<f64>> = polygon.exterior().coords().copied().collect();
        // A closed ring: the last position repeats the first.
        let ring = coords.split_last()?.1;
        let n = ring.len();
        if n < 3 {
            return None;
        }
        let (mut left, mut right) = (false, false);
        for k in 0..n {
            let (p, q, r) = (ring[k], ring[(k + 1) % n], ring[(k + 2) % n]);
            match RobustKernel::orient2d(p, q, r) {
                Orientation::CounterClockwise => left = true,
                Orientation::Clockwise => right = true,
                // Straight on (exactly collinear: the signs of the rounded differences are
                // exact, so is the sign of this dot product) is harmless; a reversal is a
                // spike.
                Orientation::Collinear => {
                    if (q.x - p.x) * (r.x - q.x) + (q.y - p.y) * (r.y - q.y) < 0.0 {
                        return None;
                    }
                }
            }
        }
        if left == right {
            // Both ways (concave), or no turn at all (a degenerate ring).
            return None;
        }
        let mut vertices: Vec<Coord<f64>> = ring.to_vec();
        if right {
            vertices.reverse();
        }
        let edges = (0..n)
            .map(|k| {
                let (v, w) = (vertices[k], vertices[(k + 1) % n]);
                let (nx, ny) = (w.y - v.y, v.x - w.x);
                [nx, ny, nx * v.x + ny * v.y]
            })
            .collect();
        Some(Self { edges })
    }

    /// The part of `[t0, t1]` where the ground projection of `a + t (b - a)` is in the closed
    /// polygon: for each edge, the signed offsets `s_a`, `s_b` of the segment's ends from its
    /// line (`n . p - c`, `> 0` outside); both outside: nothing; both inside (or on it): no
    /// bound; else the segment crosses the line at `t = s_a / (s_a - s_b)`, a lower bound on
    /// `t` where it enters the inner side (`s_a > 0`), an upper bound where it leaves it. The
    /// pass stops as soon as the bounds cross. The result is `max(0, hi - lo)` of the narrowed
    /// interval. Two products and two additions an end and an edge, a division only for an
    /// edge the segment crosses (the former kernel, relative to each edge's start with a
    /// division an edge, differed in the last bits: tested against the general clip to a
    /// tolerance).
    #[inline]
    pub(super) fn fraction(&self, a: &Point3<f64>, b: &Point3<f64>, t0: f64, t1: f64) -> f64 {
        let (mut low, mut high) = (t0, t1);
        for &[nx, ny, c] in &self.edges {
            let from = nx * a.x + ny * a.y - c;
            let to = nx * b.x + ny * b.y - c;
            if from > 0.0 {
                if to > 0.0 {
                    return 0.0;
                }
                let t = from / (from - to);
                if t > low {
                    low = t;
                }
            } else if to > 0.0 {
                let t = from / (from - to);
                if t < high {
                    high = t;
                }
            } else {
                continue;
            }
            if low >= high {
                return 0.0;
            }
        }
        if high > low { high - low } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use geo::LineString;

    fn polygon(points: &[(f64, f64)]) -> Polygon<f64> {
        Polygon::new(LineString::from(points.to_vec()), Vec::new())
    }

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    #[test]
    fn convexity_is_detected_exactly_either_way_round() {
        let square = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0), (0.0, 0.0)];
        assert!(ConvexRing::of(&polygon(&square)).is_some());
        let mut clockwise = square;
        clockwise.reverse();
        let ring = ConvexRing::of(&polygon(&clockwise)).unwrap();
        // Stored counter-clockwise: the same clip.
        let (a, b) = (p(-1.0, 1.0, 0.0), p(5.0, 3.0, 0.0));
        let forward = ConvexRing::of(&polygon(&square)).unwrap();
        assert_eq!(
            ring.fraction(&a, &b, 0.0, 1.0),
            forward.fraction(&a, &b, 0.0, 1.0)
        );
        // A straight vertex (2, 0) on the bottom edge is allowed.
        let straight = [
            (0.0, 0.0),
            (2.0, 0.0),
            (4.0, 0.0),
            (4.0, 4.0),
            (0.0, 4.0),
            (0.0, 0.0),
        ];
        assert!(ConvexRing::of(&polygon(&straight)).is_some());
        // A dent of one vertex: concave.
        let dent = [
            (0.0, 0.0),
            (2.0, 0.5),
            (4.0, 0.0),
            (4.0, 4.0),
            (0.0, 4.0),
            (0.0, 0.0),
        ];
        assert!(ConvexRing::of(&polygon(&dent)).is_none());
        // A dent far below the float resolution of the coordinates' differences: still
        // concave by the robust predicate (y = 1e-17 at x = 2 on the edge from 0 to 4).
        let hair = [
            (0.0, 0.0),
            (2.0, 1e-17),
            (4.0, 0.0),
            (4.0, 4.0),
            (0.0, 4.0),
            (0.0, 0.0),
        ];
        assert!(ConvexRing::of(&polygon(&hair)).is_none());
        let bulge = [
            (0.0, 0.0),
            (2.0, -1e-17),
            (4.0, 0.0),
            (4.0, 4.0),
            (0.0, 4.0),
            (0.0, 0.0),
        ];
        assert!(ConvexRing::of(&polygon(&bulge)).is_some());
        // With a hole: not this kernel's.
        let hole = LineString::from(vec![(1.0, 1.0), (2.0, 1.0), (2.0, 2.0), (1.0, 1.0)]);
        let holed = Polygon::new(LineString::from(square.to_vec()), vec![hole]);
        assert!(ConvexRing::of(&holed).is_none());
    }

    #[test]
    fn hand_computed_fractions() {
        // The diamond (2, 0), (4, 2), (2, 4), (0, 2).
        let diamond = ConvexRing::of(&polygon(&[
            (2.0, 0.0),
            (4.0, 2.0),
            (2.0, 4.0),
            (0.0, 2.0),
            (2.0, 0.0),
        ]))
        .unwrap();
        // Along y = 2 from x = -1 to 5 (length 6): inside between the vertices x = 0 and 4.
        let (a, b) = (p(-1.0, 2.0, 0.0), p(5.0, 2.0, 0.0));
        assert!((diamond.fraction(&a, &b, 0.0, 1.0) - 4.0 / 6.0).abs() < 1e-15);
        // The same within [0.5, 1]: x from 2 to 5, inside to 4.
        assert!((diamond.fraction(&a, &b, 0.5, 1.0) - 2.0 / 6.0).abs() < 1e-15);
        // Along the edge (2, 0) -> (4, 2) (closed: inside), and along it beyond both ends
        // from (1, -1) to (5, 3): its middle half.
        let (a, b) = (p(2.0, 0.0, 0.0), p(4.0, 2.0, 0.0));
        assert_eq!(diamond.fraction(&a, &b, 0.0, 1.0), 1.0);
        let (a, b) = (p(1.0, -1.0, 0.0), p(5.0, 3.0, 0.0));
        assert_eq!(diamond.fraction(&a, &b, 0.0, 1.0), 0.5);
        // Touching the vertex (2, 4) only, and clear of it.
        let (a, b) = (p(0.0, 4.0, 0.0), p(4.0, 4.0, 0.0));
        assert_eq!(diamond.fraction(&a, &b, 0.0, 1.0), 0.0);
        let (a, b) = (p(0.0, 5.0, 0.0), p(4.0, 5.0, 0.0));
        assert_eq!(diamond.fraction(&a, &b, 0.0, 1.0), 0.0);
        // A vertical segment: its ground point inside (the centre), on the boundary, outside.
        assert_eq!(
            diamond.fraction(&p(2.0, 2.0, 0.0), &p(2.0, 2.0, 5.0), 0.25, 0.75),
            0.5
        );
        assert_eq!(
            diamond.fraction(&p(1.0, 1.0, 0.0), &p(1.0, 1.0, 5.0), 0.0, 1.0),
            1.0
        );
        assert_eq!(
            diamond.fraction(&p(0.5, 0.5, 0.0), &p(0.5, 0.5, 5.0), 0.0, 1.0),
            0.0
        );
        // Starting inside, leaving through the edge (4, 2) -> (2, 4): from (2, 2) towards
        // (5, 5), inside while x + y <= 6, t <= 1/3.
        let (a, b) = (p(2.0, 2.0, 0.0), p(5.0, 5.0, 0.0));
        assert!((diamond.fraction(&a, &b, 0.0, 1.0) - 1.0 / 3.0).abs() < 1e-15);
    }
}
