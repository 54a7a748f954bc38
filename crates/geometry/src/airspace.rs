//! No-fly zones: prisms of airspace that a trajectory must not enter, and the exact length of
//! a 3-D segment inside them.
//!
//! A [`Zone`] is a ground footprint ([`Footprint`]: a polygon with holes, or a circle) between
//! a lower and an upper limit (heights in the frame's unit; `-inf` and `+inf` for "from the
//! ground" and "unlimited"). The zone is a closed set: a point on its side, its floor or its
//! ceiling is inside, so that a path flying along a boundary counts as entering it (the safe
//! side).
//!
//! [`Zone::length_inside`] clips the segment `a + t (b - a)`, `t` in `[0, 1]`, first against
//! the floor and the ceiling (an interval of `t`), then against the footprint: for a polygon
//! every crossing of the segment's ground projection with an edge of any ring splits the
//! interval, and each piece is inside or outside as a whole, decided at its midpoint with
//! `geo`'s point-in-polygon predicate (boundary included); for a circle the interval is the
//! root interval of a quadratic. The result is the sum of the inside pieces times the
//! segment's 3-D length: exact up to rounding, zero when the segment is clear. A polygon's
//! clip runs first as a kernel over flat rings that gives the same bits with the pieces'
//! sides from crossing parity instead of the predicate, and hands the rare degenerate
//! segment (a vertex on its line) to the general clip (`polygon_fraction_flat`).
//!
//! A convex polygon without holes is clipped instead by one Cyrus-Beck pass over its edges
//! (`convex.rs`; equal to the general clip up to rounding, proptested).
//!
//! [`Airspace`] holds many zones behind a uniform grid (`index.rs`): for zones of one size a
//! loose grid listing each zone once by its bounding disc's centre (`loose.rs`), for zones of
//! many sizes a grid listing each zone in every cell its box meets. A segment visits a few
//! contiguous runs of zone records and rejects on a flat record those whose vertical band or
//! disc misses it before any clip. Whatever the index, the zones a query returns and their
//! lengths are handed on in zone order, so sums of them do not depend on it. With 1,000 zones
//! of which a segment touches a few, the cost is mostly that of the few (docs/benchmarks.md,
//! "No-fly zones"). Grids rather than `rstar`'s R*-tree: the tree's descent cost as much as
//! the rest of an evaluation (measured).

use geo::{BoundingRect, Coord, Intersects, LineString, Polygon, Validation};
use nalgebra::{Point2, Point3};

mod convex;
mod index;
mod loose;

use convex::ConvexRing;
use index::{Candidates, Entered, Segment, ZoneIndex};

/// What is wrong with a zone's geometry or limits (the caller adds the file, the feature and
/// the name).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ZoneError {
    /// A ring has fewer than four positions (three distinct corners and the closing one).
    #[error("ring {ring} has {count} positions (a closed ring needs at least 4)")]
    TooFewPositions {
        /// The ring: 0 the exterior, `k >= 1` the `k`-th hole.
        ring: usize,
        /// Its number of positions.
        count: usize,
    },
    /// A ring's last position differs from its first.
    #[error("ring {ring} is not closed (its last position differs from its first)")]
    NotClosed {
        /// The ring.
        ring: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("ring {ring} position {position} is not finite")]
    NonFinite {
        /// The ring.
        ring: usize,
        /// The position's index in the ring.
        position: usize,
    },
    /// The polygon is not valid in the OGC sense (a self-intersecting ring, a hole outside
    /// the exterior, rings crossing each other): `geo`'s validation message.
    #[error("invalid polygon: {reason}")]
    InvalidPolygon {
        /// `geo`'s description of the first problem.
        reason: String,
    },
    /// A circle's centre is not finite or its radius is not finite and positive.
    #[error(
        "invalid circle: centre ({}, {}), radius {} (need a finite centre and radius > 0)",
        crate::short_number(*x), crate::short_number(*y), crate::short_number(*radius)
    )]
    InvalidCircle {
        /// Centre x.
        x: f64,
        /// Centre y.
        y: f64,
        /// The radius.
        radius: f64,
    },
    /// The lower limit is above the upper one, or a limit is NaN (or `+inf` below, `-inf`
    /// above).
    #[error("invalid vertical limits: lower {lower} must be <= upper {upper}")]
    InvalidLimits {
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
    },
}

/// The ground footprint of a zone, in the planning frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Footprint {
    /// A valid polygon, possibly with holes (a hole is not part of the zone).
    Polygon(Polygon<f64>),
    /// A disc.
    Circle {
        /// The centre.
        centre: Point2<f64>,
        /// The radius, `> 0`.
        radius: f64,
    },
}

/// A no-fly zone: a footprint between two heights (see the module docs).
///
/// ```
/// use nalgebra::{Point2, Point3};
/// use skyfront_geometry::Zone;
/// let square = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.0, 0.0)];
/// let ring: Vec<Point2<f64>> = square.iter().map(|&(x, y)| Point2::new(x, y)).collect();
/// let zone = Zone::polygon(&ring, &[], 0.0, 1.0)?;
/// // Level at 0.5, from x = -1 to x = 3 through the middle: 2 of its 4 units are inside.
/// let inside = zone.length_inside(&Point3::new(-1.0, 1.0, 0.5), &Point3::new(3.0, 1.0, 0.5));
/// assert!((inside - 2.0).abs() < 1e-12);
/// // Above the ceiling: clear.
/// assert_eq!(zone.length_inside(&Point3::new(-1.0, 1.0, 1.5), &Point3::new(3.0, 1.0, 1.5)), 0.0);
/// # Ok::<(), skyfront_geometry::ZoneError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    footprint: Footprint,
    lower: f64,
    upper: f64,
    /// The ground bounding box `[x_min, y_min, x_max, y_max]`.
    bounds: [f64; 4],
    /// A polygon's rings as flat vertex arrays for the clip's kernel (empty for a circle).
    rings: FlatRings,
    /// A convex polygon without holes: its edges for the one-pass clip (`convex.rs`).
    convex: Option<ConvexRing>,
    /// The radius of the disc around the ground box's centre that holds the footprint.
    reach: f64,
}

/// A polygon's rings as one flat array of vertices (each ring closed, its first vertex
/// repeated last, the exterior first), built once: the exact clip walks it without `geo`'s
/// iterators (see [`polygon_fraction`]).
#[derive(Debug, Clone, PartialEq, Default)]
struct FlatRings {
    /// Every ring's positions, one ring after the other.
    vertices: Vec<[f64; 2]>,
    /// `ends[k]` is one past the last vertex of ring `k`.
    ends: Vec<usize>,
    /// `1 +` the largest coordinate magnitude of the footprint, for the kernel's margins.
    scale: f64,
}

impl FlatRings {
    fn new(polygon: &Polygon<f64>) -> Self {
        let mut vertices = Vec::new();
        let mut ends = Vec::new();
        for ring in std::iter::once(polygon.exterior()).chain(polygon.interiors()) {
            vertices.extend(ring.coords().map(|c| [c.x, c.y]));
            ends.push(vertices.len());
        }
        let scale = 1.0
            + vertices
                .iter()
                .fold(0.0f64, |m, v| m.max(v[0].abs()).max(v[1].abs()));
        Self {
            vertices,
            ends,
            scale,
        }
    }
}

fn check_limits(lower: f64, upper: f64) -> Result<(), ZoneError> {
    if lower.is_nan()
        || upper.is_nan()
        || lower > upper
        || lower == f64::INFINITY
        || upper == f64::NEG_INFINITY
    {
        return Err(ZoneError::InvalidLimits { lower, upper });
    }
    Ok(())
}

/// A ring of positions as a `geo` line string, after the checks of [`Zone::polygon`].
fn checked_ring(ring: usize, points: &[Point2<f64>]) -> Result<LineString<f64>, ZoneError> {
    if let Some(position) = points
        .iter()
        .position(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        return Err(ZoneError::NonFinite { ring, position });
    }
    if points.len() < 4 {
        return Err(ZoneError::TooFewPositions {
            ring,
            count: points.len(),
        });
    }
    if points.first() != points.last() {
        return Err(ZoneError::NotClosed { ring });
    }
    Ok(LineString::from(
        points
            .iter()
            .map(|p| Coord { x: p.x, y: p.y })
            .collect::<Vec<_>>(),
    ))
}

impl Zone {
    /// A polygon zone: `exterior` and each of `holes` a closed ring (first position repeated
    /// last, at least four positions, as in GeoJSON), between `lower` and `upper`.
    ///
    /// # Errors
    /// [`ZoneError::NonFinite`], [`ZoneError::TooFewPositions`], [`ZoneError::NotClosed`] for
    /// a bad ring; [`ZoneError::InvalidPolygon`] for a self-intersecting ring or misplaced
    /// holes (`geo`'s OGC validity check); [`ZoneError::InvalidLimits`].
    pub fn polygon(
        exterior: &[Point2<f64>],
        holes: &[Vec<Point2<f64>>],
        lower: f64,
        upper: f64,
    ) -> Result<Self, ZoneError> {
        check_limits(lower, upper)?;
        let outer = checked_ring(0, exterior)?;
        let inner = holes
            .iter()
            .enumerate()
            .map(|(k, ring)| checked_ring(k + 1, ring))
            .collect::<Result<Vec<_>, _>>()?;
        let polygon = Polygon::new(outer, inner);
        if let Some(problem) = polygon.validation_errors().into_iter().next() {
            return Err(ZoneError::InvalidPolygon {
                reason: problem.to_string(),
            });
        }
        let Some(rect) = polygon.bounding_rect() else {
            return Err(ZoneError::TooFewPositions { ring: 0, count: 0 });
        };
        let bounds = [rect.min().x, rect.min().y, rect.max().x, rect.max().y];
        let (cx, cy) = (0.5 * (bounds[0] + bounds[2]), 0.5 * (bounds[1] + bounds[3]));
        // The footprint lies in the hull of the exterior's vertices, so in the disc that
        // holds them.
        let reach = polygon
            .exterior()
            .coords()
            .fold(0.0f64, |m, c| m.max((c.x - cx).hypot(c.y - cy)));
        Ok(Self {
            bounds,
            reach,
            convex: ConvexRing::of(&polygon),
            rings: FlatRings::new(&polygon),
            footprint: Footprint::Polygon(polygon),
            lower,
            upper,
        })
    }

    /// A circular zone of `radius` around `centre`, between `lower` and `upper`.
    ///
    /// # Errors
    /// [`ZoneError::InvalidCircle`], [`ZoneError::InvalidLimits`].
    pub fn circle(
        centre: Point2<f64>,
        radius: f64,
        lower: f64,
        upper: f64,
    ) -> Result<Self, ZoneError> {
        check_limits(lower, upper)?;
        if !(centre.x.is_finite() && centre.y.is_finite() && radius.is_finite() && radius > 0.0) {
            return Err(ZoneError::InvalidCircle {
                x: centre.x,
                y: centre.y,
                radius,
            });
        }
        Ok(Self {
            footprint: Footprint::Circle { centre, radius },
            lower,
            upper,
            rings: FlatRings::default(),
            convex: None,
            reach: radius,
            bounds: [
                centre.x - radius,
                centre.y - radius,
                centre.x + radius,
                centre.y + radius,
            ],
        })
    }

    /// The footprint.
    #[must_use]
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// The lower limit (`-inf`: from the ground).
    #[must_use]
    pub fn lower(&self) -> f64 {
        self.lower
    }

    /// The upper limit (`+inf`: unlimited).
    #[must_use]
    pub fn upper(&self) -> f64 {
        self.upper
    }

    /// The ground bounding box `[x_min, y_min, x_max, y_max]`.
    #[must_use]
    pub fn bounds(&self) -> [f64; 4] {
        self.bounds
    }

    /// The radius of a disc around the ground box's centre that holds the footprint (the
    /// index's bound).
    fn reach(&self) -> f64 {
        self.reach
    }

    /// The same footprint between other limits.
    ///
    /// # Errors
    /// [`ZoneError::InvalidLimits`].
    pub fn with_limits(&self, lower: f64, upper: f64) -> Result<Self, ZoneError> {
        check_limits(lower, upper)?;
        Ok(Self {
            lower,
            upper,
            ..self.clone()
        })
    }

    /// Whether the ground point `(x, y)` is in the footprint (boundary included).
    #[must_use]
    pub fn footprint_contains(&self, x: f64, y: f64) -> bool {
        match &self.footprint {
            Footprint::Polygon(polygon) => polygon.intersects(&Coord { x, y }),
            Footprint::Circle { centre, radius } => {
                let (dx, dy) = (x - centre.x, y - centre.y);
                dx * dx + dy * dy <= radius * radius
            }
        }
    }

    /// Whether `p` is in the zone (boundary included).
    #[must_use]
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        p.z >= self.lower && p.z <= self.upper && self.footprint_contains(p.x, p.y)
    }

    /// The parameter interval of `a + t (b - a)` between the floor and the ceiling, within
    /// `[0, 1]`; `None` when empty.
    #[inline]
    fn vertical_interval(&self, a: &Point3<f64>, b: &Point3<f64>) -> Option<(f64, f64)> {
        if self.lower == f64::NEG_INFINITY && self.upper == f64::INFINITY {
            // From the ground up, unlimited: what the general case gives, `[0, 1]` (its
            // parameters are infinite, or NaN for a NaN altitude, and clamp to it).
            return Some((0.0, 1.0));
        }
        let dz = b.z - a.z;
        if dz == 0.0 {
            return (a.z >= self.lower && a.z <= self.upper).then_some((0.0, 1.0));
        }
        let at = |z: f64| (z - a.z) / dz;
        let (mut t0, mut t1) = (at(self.lower), at(self.upper));
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        let (t0, t1) = (t0.max(0.0), t1.min(1.0));
        (t0 <= t1).then_some((t0, t1))
    }

    /// `[t0, t1]` narrowed to where the ground projection of `a + t (b - a)` is in the
    /// zone's (closed) ground bounding box (Liang-Barsky); `None` when it misses the box, and
    /// so the zone.
    #[inline]
    fn box_interval(
        &self,
        a: &Point3<f64>,
        b: &Point3<f64>,
        (t0, t1): (f64, f64),
    ) -> Option<(f64, f64)> {
        clip_to_box(a, b, self.bounds, (t0, t1))
    }

    /// The length of segment `a -> b` inside the zone (see the module docs): in `[0, |b - a|]`,
    /// zero when clear.
    #[must_use]
    pub fn length_inside(&self, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
        self.length_inside_of(a, b, (b - a).norm())
    }

    /// [`Zone::length_inside`] of a segment whose length `length = |b - a|` is known.
    #[inline]
    fn length_inside_of(&self, a: &Point3<f64>, b: &Point3<f64>, length: f64) -> f64 {
        if let Some(convex) = &self.convex {
            // The box clip is one of the half-plane clips' consequences: not needed.
            let Some((t0, t1)) = self.vertical_interval(a, b) else {
                return 0.0;
            };
            return convex.fraction(a, b, t0, t1) * length;
        }
        if let Footprint::Circle { centre, radius } = &self.footprint {
            // The disc lies in its box: the box clip only narrows the interval to where the
            // roots are anyway (it moved the result by rounding only; not done since issue
            // 23's ninth round).
            let Some((t0, t1)) = self.vertical_interval(a, b) else {
                return 0.0;
            };
            return circle_fraction(a, b, *centre, *radius, t0, t1) * length;
        }
        let Some((t0, t1)) = self
            .vertical_interval(a, b)
            .and_then(|interval| self.box_interval(a, b, interval))
        else {
            return 0.0;
        };
        let fraction = match &self.footprint {
            Footprint::Circle { centre, radius } => circle_fraction(a, b, *centre, *radius, t0, t1),
            Footprint::Polygon(polygon) => {
                polygon_fraction_flat(&self.rings, polygon, a, b, t0, t1)
                    .unwrap_or_else(|| polygon_fraction(polygon, a, b, t0, t1))
            }
        };
        fraction * length
    }
}

/// The part of `[t0, t1]` where the ground projection of `a + t (b - a)` is in the disc.
fn circle_fraction(
    a: &Point3<f64>,
    b: &Point3<f64>,
    centre: Point2<f64>,
    radius: f64,
    t0: f64,
    t1: f64,
) -> f64 {
    let (rx, ry) = (b.x - a.x, b.y - a.y);
    let (qx, qy) = (a.x - centre.x, a.y - centre.y);
    // |q + t r|^2 <= R^2: A t^2 + 2 B t + C <= 0.
    let big_a = rx * rx + ry * ry;
    let big_b = rx * qx + ry * qy;
    let big_c = qx * qx + qy * qy - radius * radius;
    if big_a == 0.0 {
        return if big_c <= 0.0 { t1 - t0 } else { 0.0 };
    }
    let discriminant = big_b * big_b - big_a * big_c;
    if discriminant < 0.0 {
        return 0.0;
    }
    let root = discriminant.sqrt();
    let (low, high) = ((-big_b - root) / big_a, (-big_b + root) / big_a);
    (high.min(t1) - low.max(t0)).max(0.0)
}

/// The most cuts the flat kernel keeps on its stack (more: the general clip).
const FLAT_CUTS: usize = 30;

/// [`polygon_fraction`] in one pass over the flat rings, with at most a rare point-in-polygon
/// test: the same cuts (the same arithmetic on the same numbers) and the same sum, each piece
/// classified by the parity of the crossings of the segment's line before its midpoint (the
/// line far out is outside the bounded polygon) instead of `geo`'s test there, except a piece
/// no wider than twice a margin of `1e-6` times the coordinates' scale (in length along the
/// line; a crossing at the very end of the interval), which gets `geo`'s test as before.
/// `None` when the parity could disagree with that test, and the caller runs
/// [`polygon_fraction`]: a vertex within `1e-8` times the scale of the line (vertices on the
/// segment, a segment along an edge), a vertical segment, or more than [`FLAT_CUTS`] cuts.
///
/// Why the margins make it exact: every vertex off the line by more than the side margin
/// means that an edge is crossed exactly when its ends' sides differ, and then the old
/// clip's `u` is in `[0, 1]` with room far above its rounding (and outside it otherwise),
/// so the cuts are those of [`polygon_fraction`], bit for bit. The crossings' parameters
/// are off by at most about `1e-8` of the scale (the side margin bounds the crossing
/// angle), far below the piece margin, so a wide piece's midpoint has the same crossings
/// before it as the exact line point, and lies farther from the boundary than its rounding:
/// its side is the parity's.
fn polygon_fraction_flat(
    rings: &FlatRings,
    polygon: &Polygon<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    t0: f64,
    t1: f64,
) -> Option<f64> {
    let (px, py) = (a.x, a.y);
    let (rx, ry) = (b.x - a.x, b.y - a.y);
    let reach = rx.abs().max(ry.abs());
    if reach == 0.0 {
        return None;
    }
    let scale = rings
        .scale
        .max(1.0 + px.abs().max(py.abs()).max(b.x.abs()).max(b.y.abs()));
    let side_margin = 1e-8 * scale * (rx.abs() + ry.abs());
    // A vertex's side of the line, `cross(v - a, r)`, as `cross(v, r) - cross(a, r)`: two
    // products and two subtractions a vertex. Its rounding (a few ulp of `|v| |r|`) is far
    // below the side margin (`1e-8` of `scale |r|`, `scale >= |v|`), so every side beyond the
    // margin has the sign of the exact value, as the former relative form's had: the same
    // crossings, and the crossings' parameters keep the relative arithmetic, to the bit.
    let offset = px * ry - py * rx;
    if !(side_margin > 0.0 && offset.is_finite()) {
        return None;
    }
    let side_of = |v: &[f64; 2]| v[0] * ry - v[1] * rx - offset;
    let mut cuts = [0.0f64; FLAT_CUTS + 2];
    cuts[0] = t0;
    let mut count = 1;
    // Crossings of the line at or before `t0`: with the cuts before a piece, their parity is
    // its side.
    let mut before = 0usize;
    let mut start = 0;
    for &end in &rings.ends {
        let ring = rings.vertices.get(start..end)?;
        start = end;
        let (first, rest) = ring.split_first()?;
        let mut side = side_of(first);
        if side.abs() <= side_margin {
            return None;
        }
        let mut previous = first;
        for vertex in rest {
            let next_side = side_of(vertex);
            if next_side.abs() <= side_margin {
                return None;
            }
            // Both beyond the margin (non-zero, not NaN): the sign bits are the sides.
            if side.is_sign_negative() != next_side.is_sign_negative() {
                // The old clip's arithmetic and test, to the bit.
                let (qx, qy) = (previous[0] - px, previous[1] - py);
                let (sx, sy) = (vertex[0] - previous[0], vertex[1] - previous[1]);
                let denominator = rx * sy - ry * sx;
                let t = (qx * sy - qy * sx) / denominator;
                if t > t0 && t < t1 {
                    if count > FLAT_CUTS {
                        return None;
                    }
                    // Insertion into the sorted cuts (a few; `cuts[0] = t0 < t` stops it).
                    let mut k = count;
                    while cuts[k - 1] > t {
                        cuts[k] = cuts[k - 1];
                        k -= 1;
                    }
                    cuts[k] = t;
                    count += 1;
                } else if t <= t0 {
                    before += 1;
                }
            }
            (side, previous) = (next_side, vertex);
        }
    }
    cuts[count] = t1;
    let cuts = &cuts[..=count];
    let narrow = 2e-6 * scale / reach;
    let mut inside = before % 2 == 1;
    Some(
        cuts.windows(2)
            .filter(|w| {
                let parity = inside;
                inside = !inside;
                w[1] > w[0]
                    && if w[1] - w[0] > narrow {
                        parity
                    } else {
                        let t = 0.5 * (w[0] + w[1]);
                        polygon.intersects(&Coord {
                            x: px + t * rx,
                            y: py + t * ry,
                        })
                    }
            })
            .map(|w| w[1] - w[0])
            .sum(),
    )
}

/// How far outside `[0, 1]` an edge parameter of [`polygon_fraction`] still cuts.
const EDGE_MARGIN: f64 = 1e-10;

/// The part of `[t0, t1]` where the ground projection of `a + t (b - a)` is in the polygon:
/// split at every crossing with a ring edge (and a hair beyond its ends), each piece
/// classified at its midpoint.
fn polygon_fraction(
    polygon: &Polygon<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    t0: f64,
    t1: f64,
) -> f64 {
    let (px, py) = (a.x, a.y);
    let (rx, ry) = (b.x - a.x, b.y - a.y);
    let rr = rx * rx + ry * ry;
    let inside = |t: f64| {
        polygon.intersects(&Coord {
            x: px + t * rx,
            y: py + t * ry,
        })
    };
    if rr == 0.0 {
        // A vertical segment: one ground point.
        return if inside(t0) { t1 - t0 } else { 0.0 };
    }
    // The cuts on the stack unless there are many (a long segment across a detailed zone).
    let mut stack = [0.0f64; 48];
    let mut heap: Vec<f64> = Vec::new();
    stack[0] = t0;
    stack[1] = t1;
    let mut count = 2;
    for ring in std::iter::once(polygon.exterior()).chain(polygon.interiors()) {
        for edge in ring.lines() {
            let (qx, qy) = (edge.start.x - px, edge.start.y - py);
            let (sx, sy) = (edge.end.x - edge.start.x, edge.end.y - edge.start.y);
            let denominator = rx * sy - ry * sx;
            let mut push = |t: f64| {
                if t > t0 && t < t1 {
                    if count < stack.len() {
                        stack[count] = t;
                    } else {
                        if heap.is_empty() {
                            heap.extend_from_slice(&stack);
                        }
                        heap.push(t);
                    }
                    count += 1;
                }
            };
            if denominator != 0.0 {
                let t = (qx * sy - qy * sx) / denominator;
                let u = (qx * ry - qy * rx) / denominator;
                // Where the line passes through a vertex, the rounding may put both edges'
                // `u` a hair outside `[0, 1]` and lose the crossing (a piece of both sides,
                // judged whole at its midpoint: found by the convex kernel's proptest). A
                // cut where there is no crossing splits a piece into two of the same side,
                // harmless, so the test is widened (and stays far inside the flat kernel's
                // margins, so its bits are unchanged).
                if (-EDGE_MARGIN..=1.0 + EDGE_MARGIN).contains(&u) {
                    push(t);
                }
            } else if qx * ry - qy * rx == 0.0 {
                // Collinear: the edge's ends split the segment where it runs along the edge.
                push((qx * rx + qy * ry) / rr);
                push(((qx + sx) * rx + (qy + sy) * ry) / rr);
            }
        }
    }
    let cuts: &mut [f64] = if heap.is_empty() {
        &mut stack[..count]
    } else {
        &mut heap
    };
    cuts.sort_unstable_by(f64::total_cmp);
    cuts.windows(2)
        .filter(|w| w[1] > w[0] && inside(0.5 * (w[0] + w[1])))
        .map(|w| w[1] - w[0])
        .sum()
}

/// Many zones behind a spatial index (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct Airspace {
    zones: Vec<Zone>,
    index: ZoneIndex,
}

impl Airspace {
    /// The airspace of `zones`, indexed by a uniform grid (see the module docs).
    #[must_use]
    pub fn new(zones: Vec<Zone>) -> Self {
        let index = ZoneIndex::new(&zones);
        Self { zones, index }
    }

    /// The zones, in the order given.
    #[must_use]
    pub fn zones(&self) -> &[Zone] {
        &self.zones
    }

    /// Whether there is no zone.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.zones.is_empty()
    }

    /// Calls `visit(zone index, length inside)`, in ascending zone order, for every zone
    /// whose vertical range meets the segment's altitudes and whose ground box meets the
    /// segment's ground box (both closed, the boxes to a rounding margin of `1e-9` times the
    /// coordinates' magnitude): the zones near the segment, whatever the index, with their
    /// lengths (`0` for a zone the segment passes by). Zones not visited are clear of it. For
    /// reports; an optimiser's evaluation, which needs the violations only, uses
    /// [`Airspace::segment_entries`] or, for a whole path, [`Airspace::path_entries`].
    pub fn segment_lengths(
        &self,
        a: &Point3<f64>,
        b: &Point3<f64>,
        mut visit: impl FnMut(usize, f64),
    ) {
        if self.zones.is_empty() {
            return;
        }
        let segment = Segment::new(a, b);
        let (z_low, z_high) = (a.z.min(b.z), a.z.max(b.z));
        let m = segment.margin;
        let (x_low, x_high) = (a.x.min(b.x) - m, a.x.max(b.x) + m);
        let (y_low, y_high) = (a.y.min(b.y) - m, a.y.max(b.y) + m);
        let mut found = Candidates::new();
        self.index.near_box(&segment, &mut found);
        for &id in found.sorted() {
            let zone = &self.zones[id as usize];
            let [x0, y0, x1, y1] = zone.bounds;
            if zone.upper >= z_low
                && zone.lower <= z_high
                && x1 >= x_low
                && x0 <= x_high
                && y1 >= y_low
                && y0 <= y_high
            {
                visit(id as usize, zone.length_inside(a, b));
            }
        }
    }

    /// Calls `visit(zone index, length inside)`, in ascending zone order, for every zone
    /// that segment `a -> b` enters (a length `> 0`): the visits of
    /// [`Airspace::segment_lengths`] with a positive length, with its lengths, bit for bit
    /// (tested). The zones of the index near the segment whose vertical band misses its
    /// altitudes, or whose bounding disc misses the rectangle around it, are rejected before
    /// any clip.
    #[inline]
    pub fn segment_entries(
        &self,
        a: &Point3<f64>,
        b: &Point3<f64>,
        mut visit: impl FnMut(usize, f64),
    ) {
        if self.zones.is_empty() {
            return;
        }
        // Each candidate is clipped as the index finds it, the segment's length taken once
        // (the same bits as `length_inside`'s own), and the few it enters are handed out in
        // zone order.
        let length = (b - a).norm();
        let mut entered = Entered::new();
        self.index.each_near(&Segment::new(a, b), |id| {
            if let Some(zone) = self.zones.get(id as usize) {
                let inside = zone.length_inside_of(a, b, length);
                if inside > 0.0 {
                    entered.push(id, inside);
                }
            }
        });
        entered.drain_sorted(|id, inside| visit(id as usize, inside));
    }

    /// Calls `visit(segment, zone index, length inside)` for every segment `path[k - 1] ->
    /// path[k]` (`segment = k`, from 1) and every zone it enters: segment by segment in
    /// path order, each segment's zones in ascending order, the calls and lengths of
    /// [`Airspace::segment_entries`] on each segment, bit for bit (tested). One call a path:
    /// the setup is paid once and the loop over the segments keeps its own registers (an
    /// evaluation's segment loop holds many values of its own).
    #[inline]
    pub fn path_entries(&self, path: &[Point3<f64>], mut visit: impl FnMut(usize, usize, f64)) {
        if self.zones.is_empty() {
            return;
        }
        self.path_entries_of(path, &mut visit);
    }

    /// [`Airspace::path_entries`] for a non-empty airspace (not inlined: see there).
    #[inline(never)]
    fn path_entries_of<V: FnMut(usize, usize, f64)>(&self, path: &[Point3<f64>], visit: &mut V) {
        let mut entered = Entered::new();
        for (k, pair) in path.windows(2).enumerate() {
            let (a, b) = (&pair[0], &pair[1]);
            let length = (b - a).norm();
            self.index.each_near(&Segment::new(a, b), |id| {
                if let Some(zone) = self.zones.get(id as usize) {
                    let inside = zone.length_inside_of(a, b, length);
                    if inside > 0.0 {
                        entered.push(id, inside);
                    }
                }
            });
            entered.drain_sorted(|id, inside| visit(k + 1, id as usize, inside));
        }
    }

    /// The total length of segment `a -> b` inside any zone (overlapping zones count each),
    /// summed in zone order.
    #[must_use]
    pub fn total_length_inside(&self, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
        let mut total = 0.0;
        self.segment_entries(a, b, |_, length| total += length);
        total
    }

    /// The first zone (lowest index) that contains `p`, if any.
    #[must_use]
    pub fn zone_containing(&self, p: &Point3<f64>) -> Option<usize> {
        let mut found = Candidates::new();
        self.index.near_box(&Segment::new(p, p), &mut found);
        found
            .sorted()
            .iter()
            .map(|&id| id as usize)
            .find(|&id| self.zones[id].contains(p))
    }
}

/// `[t0, t1]` narrowed to where the ground projection of `a + t (b - a)` lies in the closed
/// box `[x_min, y_min, x_max, y_max]` (Liang-Barsky); `None` when it misses the box. The two
/// axes are written out (`clip_to_slab`): the arithmetic of the former loop over an array of
/// them, the same operations in the same order, about 35 instructions a call fewer (it runs
/// for every segment and every clip; callgrind).
#[inline]
fn clip_to_box(
    a: &Point3<f64>,
    b: &Point3<f64>,
    [x_min, y_min, x_max, y_max]: [f64; 4],
    interval: (f64, f64),
) -> Option<(f64, f64)> {
    let interval = clip_to_slab(a.x, b.x - a.x, x_min, x_max, interval)?;
    clip_to_slab(a.y, b.y - a.y, y_min, y_max, interval)
}

/// `[t0, t1]` narrowed to where `start + t step` is in `[low, high]`; `None` when empty.
#[inline]
fn clip_to_slab(
    start: f64,
    step: f64,
    low: f64,
    high: f64,
    (t0, t1): (f64, f64),
) -> Option<(f64, f64)> {
    if step == 0.0 {
        return if start < low || start > high {
            None
        } else {
            Some((t0, t1))
        };
    }
    let (mut enter, mut leave) = ((low - start) / step, (high - start) / step);
    if enter > leave {
        std::mem::swap(&mut enter, &mut leave);
    }
    let (t0, t1) = (t0.max(enter), t1.min(leave));
    if t0 > t1 { None } else { Some((t0, t1)) }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use proptest::prelude::*;

    fn ring(points: &[(f64, f64)]) -> Vec<Point2<f64>> {
        points.iter().map(|&(x, y)| Point2::new(x, y)).collect()
    }

    fn square(lower: f64, upper: f64) -> Zone {
        let exterior = ring(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0), (0.0, 0.0)]);
        Zone::polygon(&exterior, &[], lower, upper).unwrap()
    }

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }

    #[test]
    fn the_top_rows_zones_are_found_from_north_of_their_centres() {
        // Two zones of one size (the loose grid): the grid's rows end at the northern
        // centre, so a point or a segment north of it within its reach lies past the last
        // row. The index once returned nothing there (a proptest found the point case).
        let zones = vec![
            Zone::circle(Point2::new(0.0, 0.0), 1.0, 0.0, 1.0).unwrap(),
            Zone::circle(Point2::new(0.0, 10.0), 1.0, 0.0, 1.0).unwrap(),
        ];
        let airspace = Airspace::new(zones);
        assert_eq!(airspace.zone_containing(&p(0.0, 10.9, 0.5)), Some(1));
        assert_eq!(airspace.zone_containing(&p(0.0, 11.1, 0.5)), None);
        let mut entered = Vec::new();
        airspace.segment_lengths(&p(-5.0, 10.9, 0.5), &p(5.0, 10.9, 0.5), |zone, length| {
            entered.push((zone, length));
        });
        assert_eq!(entered.len(), 1, "{entered:?}");
        assert_eq!(entered[0].0, 1);
        close(entered[0].1, 2.0 * (1.0f64 - 0.81).sqrt());
        // A steep segment whose northern end is over the zone's northern edge.
        let mut entered = Vec::new();
        airspace.segment_lengths(&p(0.3, 10.5, 0.5), &p(0.4, 30.0, 0.5), |zone, length| {
            entered.push((zone, length));
        });
        assert!(
            entered
                .iter()
                .any(|&(zone, length)| zone == 1 && length > 0.0),
            "{entered:?}"
        );
    }

    #[test]
    fn through_the_side() {
        let zone = square(0.0, 10.0);
        // Level at 5, x from -2 to 6 at y = 1: inside for x in [0, 4].
        close(
            zone.length_inside(&p(-2.0, 1.0, 5.0), &p(6.0, 1.0, 5.0)),
            4.0,
        );
        // Diagonal from outside to the centre: (-1, -1) -> (2, 2), inside from (0, 0).
        close(
            zone.length_inside(&p(-1.0, -1.0, 1.0), &p(2.0, 2.0, 1.0)),
            2.0 * 2f64.sqrt(),
        );
        // Ending inside.
        close(
            zone.length_inside(&p(-3.0, 2.0, 1.0), &p(1.0, 2.0, 1.0)),
            1.0,
        );
    }

    #[test]
    fn through_the_floor_and_the_ceiling() {
        let zone = square(2.0, 6.0);
        // Vertical climb at (1, 1) from 0 to 10: inside from 2 to 6.
        close(
            zone.length_inside(&p(1.0, 1.0, 0.0), &p(1.0, 1.0, 10.0)),
            4.0,
        );
        // A climb from (1, 1, 0) to (3, 1, 8) (inside the footprint): z = 4 s, inside for
        // s in [0.5, 1.5] / 2 -> [0.25, 0.75], half of its length sqrt(4 + 64).
        close(
            zone.length_inside(&p(1.0, 1.0, 0.0), &p(3.0, 1.0, 8.0)),
            0.5 * 68f64.sqrt(),
        );
        // Through the ceiling and out of the side: (2, 2, 8) -> (6, 2, 4): z = 8 - 4 s <= 6
        // for s >= 0.5, x = 2 + 4 s <= 4 for s <= 0.5: only the point s = 0.5.
        close(
            zone.length_inside(&p(2.0, 2.0, 8.0), &p(6.0, 2.0, 4.0)),
            0.0,
        );
        // (2, 2, 8) -> (3, 2, 4): z <= 6 for s >= 0.5, all in the footprint: half of sqrt(17).
        close(
            zone.length_inside(&p(2.0, 2.0, 8.0), &p(3.0, 2.0, 4.0)),
            0.5 * 17f64.sqrt(),
        );
        // Level below the floor and above the ceiling: clear.
        assert_eq!(
            zone.length_inside(&p(-1.0, 1.0, 1.0), &p(5.0, 1.0, 1.0)),
            0.0
        );
        assert_eq!(
            zone.length_inside(&p(-1.0, 1.0, 7.0), &p(5.0, 1.0, 7.0)),
            0.0
        );
    }

    #[test]
    fn across_a_hole() {
        let exterior = ring(&[
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (0.0, 0.0),
        ]);
        let hole = ring(&[(3.0, 3.0), (7.0, 3.0), (7.0, 7.0), (3.0, 7.0), (3.0, 3.0)]);
        let zone = Zone::polygon(&exterior, &[hole], f64::NEG_INFINITY, f64::INFINITY).unwrap();
        // x from -1 to 11 at y = 5: inside [0, 3] and [7, 10].
        close(
            zone.length_inside(&p(-1.0, 5.0, 0.0), &p(11.0, 5.0, 0.0)),
            6.0,
        );
        // Wholly in the hole: clear.
        assert_eq!(
            zone.length_inside(&p(4.0, 4.0, 0.0), &p(6.0, 6.0, 0.0)),
            0.0
        );
        // From the hole out through the ring: x 5 -> 12 at y = 5: inside [7, 10].
        close(
            zone.length_inside(&p(5.0, 5.0, 0.0), &p(12.0, 5.0, 0.0)),
            3.0,
        );
    }

    #[test]
    fn through_a_vertex() {
        // A diamond with vertices (0, 2), (2, 0), (4, 2), (2, 4).
        let diamond = ring(&[(2.0, 0.0), (4.0, 2.0), (2.0, 4.0), (0.0, 2.0), (2.0, 0.0)]);
        let zone = Zone::polygon(&diamond, &[], 0.0, 1.0).unwrap();
        // Along y = 2 from x = -1 to 5: enters and leaves through the vertices (0, 2), (4, 2).
        close(
            zone.length_inside(&p(-1.0, 2.0, 0.5), &p(5.0, 2.0, 0.5)),
            4.0,
        );
        // Touching the vertex (2, 4) only: length 0.
        close(
            zone.length_inside(&p(0.0, 4.0, 0.5), &p(4.0, 4.0, 0.5)),
            0.0,
        );
        // Along an edge (closed zone: on the boundary counts), (2, 0) -> (4, 2) extended.
        close(
            zone.length_inside(&p(1.0, -1.0, 0.5), &p(5.0, 3.0, 0.5)),
            2.0 * 2f64.sqrt(),
        );
    }

    #[test]
    fn a_concave_polygon_is_entered_twice() {
        // A U shape: the segment at y = 3 crosses both arms.
        let u = ring(&[
            (0.0, 0.0),
            (5.0, 0.0),
            (5.0, 4.0),
            (4.0, 4.0),
            (4.0, 1.0),
            (1.0, 1.0),
            (1.0, 4.0),
            (0.0, 4.0),
            (0.0, 0.0),
        ]);
        let zone = Zone::polygon(&u, &[], 0.0, 1.0).unwrap();
        close(
            zone.length_inside(&p(-1.0, 3.0, 0.5), &p(6.0, 3.0, 0.5)),
            2.0,
        );
    }

    #[test]
    fn a_circle() {
        let zone = Zone::circle(Point2::new(0.0, 0.0), 2.0, 0.0, 1.0).unwrap();
        // A chord at distance 1 from the centre: 2 sqrt(3).
        close(
            zone.length_inside(&p(-5.0, 1.0, 0.5), &p(5.0, 1.0, 0.5)),
            2.0 * 3f64.sqrt(),
        );
        // Tangent: 0; clear: 0; starting at the centre: 2.
        close(
            zone.length_inside(&p(-5.0, 2.0, 0.5), &p(5.0, 2.0, 0.5)),
            0.0,
        );
        assert_eq!(
            zone.length_inside(&p(-5.0, 3.0, 0.5), &p(5.0, 3.0, 0.5)),
            0.0
        );
        close(
            zone.length_inside(&p(0.0, 0.0, 0.5), &p(5.0, 0.0, 0.5)),
            2.0,
        );
    }

    #[test]
    fn bad_rings_and_limits_are_typed_errors() {
        let open = ring(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        assert_eq!(
            Zone::polygon(&open, &[], 0.0, 1.0),
            Err(ZoneError::NotClosed { ring: 0 })
        );
        let short = ring(&[(0.0, 0.0), (1.0, 0.0), (0.0, 0.0)]);
        assert_eq!(
            Zone::polygon(&short, &[], 0.0, 1.0),
            Err(ZoneError::TooFewPositions { ring: 0, count: 3 })
        );
        let bowtie = ring(&[(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0), (0.0, 0.0)]);
        assert!(matches!(
            Zone::polygon(&bowtie, &[], 0.0, 1.0),
            Err(ZoneError::InvalidPolygon { reason }) if reason.contains("self-intersection")
        ));
        let nan = ring(&[(0.0, 0.0), (f64::NAN, 0.0), (1.0, 1.0), (0.0, 0.0)]);
        assert_eq!(
            Zone::polygon(&nan, &[], 0.0, 1.0),
            Err(ZoneError::NonFinite {
                ring: 0,
                position: 1
            })
        );
        let good = ring(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 0.0)]);
        assert_eq!(
            Zone::polygon(&good, &[], 2.0, 1.0),
            Err(ZoneError::InvalidLimits {
                lower: 2.0,
                upper: 1.0
            })
        );
        assert!(matches!(
            Zone::circle(Point2::new(0.0, 0.0), 0.0, 0.0, 1.0),
            Err(ZoneError::InvalidCircle { .. })
        ));
        // A hole outside the exterior.
        let hole = ring(&[(5.0, 5.0), (6.0, 5.0), (6.0, 6.0), (5.0, 5.0)]);
        assert!(matches!(
            Zone::polygon(&good, &[hole], 0.0, 1.0),
            Err(ZoneError::InvalidPolygon { .. })
        ));
    }

    #[test]
    fn a_path_through_many_zones_gets_them_in_zone_order() {
        // 30 zones of one size along a line, numbered out of the grid's order, crossed by a
        // path's second segment (more than the entered-zone buffer holds on its stack), and a
        // first segment clear of them all.
        let zones: Vec<Zone> = (0..30)
            .map(|k| {
                let x = f64::from((k * 7) % 30) * 1.5;
                Zone::circle(Point2::new(x, 0.0), 1.0, f64::NEG_INFINITY, f64::INFINITY).unwrap()
            })
            .collect();
        let airspace = Airspace::new(zones);
        let path = [p(-5.0, 10.0, 1.0), p(-5.0, 0.5, 1.0), p(50.0, 0.5, 1.0)];
        let mut entries = Vec::new();
        airspace.path_entries(&path, |segment, zone, length| {
            entries.push((segment, zone, length))
        });
        assert_eq!(entries.len(), 30);
        for (k, &(segment, zone, length)) in entries.iter().enumerate() {
            assert_eq!((segment, zone), (2, k));
            // Each chord 0.5 off the centre: 2 sqrt(1 - 0.25).
            close(length, 2.0 * 0.75f64.sqrt());
        }
    }

    #[test]
    fn the_index_finds_the_zones_a_segment_touches() {
        let zones: Vec<Zone> = (0..100)
            .map(|k| {
                let (x, y) = ((k % 10) as f64 * 10.0, (k / 10) as f64 * 10.0);
                Zone::circle(Point2::new(x, y), 1.0, 0.0, 1.0).unwrap()
            })
            .collect();
        let airspace = Airspace::new(zones);
        // Along y = 0 from x = -5 to 15: through the discs 0 and 1.
        let mut seen = Vec::new();
        airspace.segment_lengths(&p(-5.0, 0.0, 0.5), &p(15.0, 0.0, 0.5), |zone, length| {
            seen.push((zone, length));
        });
        seen.sort_by_key(|s| s.0);
        assert_eq!(seen.len(), 2);
        assert_eq!((seen[0].0, seen[1].0), (0, 1));
        close(seen[0].1 + seen[1].1, 4.0);
        close(
            airspace.total_length_inside(&p(-5.0, 0.0, 0.5), &p(15.0, 0.0, 0.5)),
            4.0,
        );
        // Above the zones: no candidate at all.
        let mut count = 0;
        airspace.segment_lengths(&p(-5.0, 0.0, 2.0), &p(15.0, 0.0, 2.0), |_, _| count += 1);
        assert_eq!(count, 0);
        assert_eq!(airspace.zone_containing(&p(10.5, 10.0, 0.5)), Some(11));
        assert_eq!(airspace.zone_containing(&p(15.0, 15.0, 0.5)), None);
    }

    /// A star-shaped polygon around `(cx, cy)` (always simple): `radii` at equal angles.
    fn star(cx: f64, cy: f64, radii: &[f64]) -> Vec<Point2<f64>> {
        let n = radii.len();
        let mut points: Vec<Point2<f64>> = radii
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let angle = std::f64::consts::TAU * k as f64 / n as f64;
                Point2::new(cx + r * angle.cos(), cy + r * angle.sin())
            })
            .collect();
        points.push(points[0]);
        points
    }

    fn dense_estimate(zone: &Zone, a: &Point3<f64>, b: &Point3<f64>, samples: usize) -> f64 {
        let inside = (0..samples)
            .filter(|&k| {
                let t = (k as f64 + 0.5) / samples as f64;
                zone.contains(&(a + (b - a) * t))
            })
            .count();
        inside as f64 / samples as f64 * (b - a).norm()
    }

    fn point() -> impl Strategy<Value = Point3<f64>> {
        (-12.0..12.0f64, -12.0..12.0f64, -1.0..5.0f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// A circle's clip (since issue 23's ninth round without the box clip first) against
        /// the former box-then-disc clip to `1e-12` of the segment's length, and against dense
        /// sampling; segments through the centre, tangent and along a diameter among them.
        #[test]
        fn the_circle_clip_is_the_box_clipped_one_to_a_tolerance(
            (cx, cy) in (-3.0..3.0f64, -3.0..3.0f64),
            radius in 0.1..6.0f64,
            a in point(),
            b in point(),
            lower in -0.5..2.0f64,
            height in 0.1..3.0f64,
            limited in any::<bool>(),
            snap in 0usize..4,
        ) {
            let (lower, upper) = if limited { (lower, lower + height) } else { (f64::NEG_INFINITY, f64::INFINITY) };
            let zone = Zone::circle(Point2::new(cx, cy), radius, lower, upper).unwrap();
            let (mut a, mut b) = (a, b);
            match snap {
                // Through the centre; tangent at the top (y = cy + radius, level); a diameter.
                1 => (b.x, b.y) = (2.0 * cx - a.x, 2.0 * cy - a.y),
                2 => (a.y, b.y) = (cy + radius, cy + radius),
                3 => (a.x, a.y, b.x, b.y) = (cx - radius, cy, cx + radius, cy),
                _ => {}
            }
            let full = (b - a).norm();
            let length = zone.length_inside(&a, &b);
            prop_assert!(length >= 0.0 && length <= full * (1.0 + 1e-12));
            let boxed = zone
                .vertical_interval(&a, &b)
                .and_then(|i| zone.box_interval(&a, &b, i))
                .map_or(0.0, |(t0, t1)| {
                    circle_fraction(&a, &b, Point2::new(cx, cy), radius, t0, t1) * full
                });
            prop_assert!((length - boxed).abs() <= 1e-12 * full, "disc {length} boxed {boxed}");
            if snap == 0 {
                let samples = 20_000;
                let estimate = dense_estimate(&zone, &a, &b, samples);
                prop_assert!((length - estimate).abs() <= full * 4.0 / samples as f64 + 1e-9);
            }
        }

        #[test]
        fn the_length_inside_is_at_most_the_length_and_matches_dense_sampling(
            radii in proptest::collection::vec(1.0..8.0f64, 3..12),
            a in point(),
            b in point(),
            lower in -0.5..2.0f64,
            height in 0.1..3.0f64,
        ) {
            let exterior = star(0.5, -0.5, &radii);
            let zone = Zone::polygon(&exterior, &[], lower, lower + height).unwrap();
            let length = zone.length_inside(&a, &b);
            let full = (b - a).norm();
            prop_assert!(length >= 0.0 && length <= full * (1.0 + 1e-12) + 1e-12);
            let samples = 20_000;
            let estimate = dense_estimate(&zone, &a, &b, samples);
            // Each change between inside and outside costs at most one sample.
            let changes = (radii.len() + 4) as f64;
            prop_assert!(
                (length - estimate).abs() <= full * changes / samples as f64 + 1e-9,
                "exact {length}, sampled {estimate}"
            );
            let circle = Zone::circle(Point2::new(1.0, 2.0), radii[0], lower, lower + height).unwrap();
            let estimate = dense_estimate(&circle, &a, &b, samples);
            prop_assert!((circle.length_inside(&a, &b) - estimate).abs() <= full * 6.0 / samples as f64 + 1e-9);
        }

        #[test]
        fn the_grid_index_misses_no_zone(
            centres in proptest::collection::vec((-50.0..50.0f64, -50.0..50.0f64, 0.1..6.0f64), 1..60),
            a in (-60.0..60.0f64, -60.0..60.0f64, 0.0..2.0f64),
            b in (-60.0..60.0f64, -60.0..60.0f64, 0.0..2.0f64),
            one_size in any::<bool>(),
            along in 0usize..3,
        ) {
            // Zones of one size class (the loose grid) or of many (the listed grid), and
            // segments along the grids' lines (level or upright) as well as across them.
            let mut b = b;
            match along {
                1 => b.1 = a.1,
                2 => b.0 = a.0,
                _ => {}
            }
            let zones: Vec<Zone> = centres
                .iter()
                .enumerate()
                .map(|(k, &(x, y, r))| {
                    let r = if one_size { 1.0 + r / 6.0 } else { r };
                    if k % 2 == 0 {
                        Zone::circle(Point2::new(x, y), r, 0.5, 1.5).unwrap()
                    } else {
                        Zone::polygon(&star(x, y, &[r, 0.5 * r, r, 0.7 * r, r]), &[], 0.0, 1.0).unwrap()
                    }
                })
                .collect();
            let (a, b) = (Point3::new(a.0, a.1, a.2), Point3::new(b.0, b.1, b.2));
            let brute: Vec<f64> = zones.iter().map(|z| z.length_inside(&a, &b)).collect();
            let airspace = Airspace::new(zones);
            let mut seen = vec![0usize; brute.len()];
            let mut indexed = vec![0.0; brute.len()];
            airspace.segment_lengths(&a, &b, |zone, length| {
                seen[zone] += 1;
                indexed[zone] = length;
            });
            prop_assert!(seen.iter().all(|&n| n <= 1), "a zone visited twice: {seen:?}");
            for (k, (x, y)) in brute.iter().zip(&indexed).enumerate() {
                prop_assert_eq!(x.to_bits(), y.to_bits(), "zone {}", k);
            }
            // Points: the first zone that contains one.
            let expected = airspace.zones().iter().position(|z| z.contains(&a));
            prop_assert_eq!(airspace.zone_containing(&a), expected);
        }

        #[test]
        fn the_entries_are_the_candidates_with_a_length(
            centres in proptest::collection::vec((-50.0..50.0f64, -50.0..50.0f64, 0.1..6.0f64), 1..60),
            a in (-60.0..60.0f64, -60.0..60.0f64, 0.0..2.0f64),
            b in (-60.0..60.0f64, -60.0..60.0f64, 0.0..2.0f64),
            snap in 0usize..6,
            corner in 0usize..4,
        ) {
            let zones: Vec<Zone> = centres
                .iter()
                .enumerate()
                .map(|(k, &(x, y, r))| {
                    if k % 2 == 0 {
                        Zone::circle(Point2::new(x, y), r, 0.5, 1.5).unwrap()
                    } else {
                        Zone::polygon(&star(x, y, &[r, 0.5 * r, r, 0.7 * r, r]), &[], 0.0, 1.0).unwrap()
                    }
                })
                .collect();
            let (mut a, mut b) = (Point3::new(a.0, a.1, a.2), Point3::new(b.0, b.1, b.2));
            // Near-misses and grazes: an end on a corner of the first zone's box, along its
            // side, or level through a corner.
            let [x0, y0, x1, y1] = zones[0].bounds();
            let corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
            let (cx, cy) = corners[corner];
            match snap {
                1 => (a.x, a.y) = (cx, cy),
                2 => (a.x, a.y, b.x, b.y) = (cx, cy, corners[(corner + 1) % 4].0, corners[(corner + 1) % 4].1),
                3 => (a.x, b.x) = (cx, cx),
                4 => (a.y, b.y) = (cy, cy),
                5 => (b.x, b.y) = (2.0 * cx - a.x, 2.0 * cy - a.y),
                _ => {}
            }
            let airspace = Airspace::new(zones);
            let mut expected = Vec::new();
            airspace.segment_lengths(&a, &b, |zone, length| {
                if length > 0.0 {
                    expected.push((zone, length.to_bits()));
                }
            });
            let mut entries = Vec::new();
            airspace.segment_entries(&a, &b, |zone, length| entries.push((zone, length.to_bits())));
            prop_assert_eq!(entries, expected);
        }

        #[test]
        fn the_path_entries_are_each_segments_entries(
            centres in proptest::collection::vec((-50.0..50.0f64, -50.0..50.0f64, 0.1..6.0f64), 1..80),
            nodes in proptest::collection::vec((-60.0..60.0f64, -60.0..60.0f64, 0.0..2.0f64), 2..8),
            one_size in any::<bool>(),
            unbanded in any::<bool>(),
        ) {
            // Both grids, zones with and without limits, and every zone the brute force way:
            // the entered zones of each segment, in segment and zone order, to the bit.
            let zones: Vec<Zone> = centres
                .iter()
                .enumerate()
                .map(|(k, &(x, y, r))| {
                    let r = if one_size { 1.0 + r / 6.0 } else { r };
                    let (lower, upper) = if unbanded {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    } else {
                        (0.5, 1.5)
                    };
                    if k % 2 == 0 {
                        Zone::circle(Point2::new(x, y), r, lower, upper).unwrap()
                    } else {
                        Zone::polygon(&star(x, y, &[r, 0.5 * r, r, 0.7 * r, r]), &[], lower, upper).unwrap()
                    }
                })
                .collect();
            let path: Vec<Point3<f64>> = nodes.iter().map(|&(x, y, z)| Point3::new(x, y, z)).collect();
            let airspace = Airspace::new(zones);
            let mut expected = Vec::new();
            let mut brute = Vec::new();
            for (k, pair) in path.windows(2).enumerate() {
                airspace.segment_entries(&pair[0], &pair[1], |zone, length| {
                    expected.push((k + 1, zone, length.to_bits()));
                });
                for (zone, z) in airspace.zones().iter().enumerate() {
                    let length = z.length_inside(&pair[0], &pair[1]);
                    if length > 0.0 {
                        brute.push((k + 1, zone, length.to_bits()));
                    }
                }
            }
            let mut entries = Vec::new();
            airspace.path_entries(&path, |segment, zone, length| {
                entries.push((segment, zone, length.to_bits()));
            });
            prop_assert_eq!(&entries, &expected);
            prop_assert_eq!(&entries, &brute);
        }

        #[test]
        fn a_segment_outside_by_a_margin_has_no_length_inside(
            radii in proptest::collection::vec(1.0..8.0f64, 3..12),
            a in point(),
            b in point(),
        ) {
            use geo::{Distance, Euclidean, Line};
            let exterior = star(0.0, 0.0, &radii);
            let zone = Zone::polygon(&exterior, &[], 0.0, 3.0).unwrap();
            let Footprint::Polygon(polygon) = zone.footprint() else { unreachable!() };
            let line = Line::new(Coord { x: a.x, y: a.y }, Coord { x: b.x, y: b.y });
            let ground_gap = Euclidean.distance(&line, polygon);
            let above = a.z.min(b.z) - zone.upper();
            let below = zone.lower() - a.z.max(b.z);
            if ground_gap > 1e-6 || above > 1e-6 || below > 1e-6 {
                prop_assert_eq!(zone.length_inside(&a, &b), 0.0);
            }
            // Lifted above the ceiling by a margin: always clear.
            let lift = nalgebra::Vector3::new(0.0, 0.0, 3.0 + 1e-3 - a.z.min(b.z));
            prop_assert_eq!(zone.length_inside(&(a + lift), &(b + lift)), 0.0);
        }

        /// The flat kernel against the general clip (`geo`'s point-in-polygon test once a
        /// piece): the same bits whenever it answers, on stars with holes between a floor and
        /// a ceiling, with segments snapped to vertices, along edges and starting inside
        /// (that it answers at all: the unit test below).
        #[test]
        fn the_flat_kernel_is_the_general_clip_to_the_bit(
            radii in proptest::collection::vec(1.0..8.0f64, 3..16),
            hole_radii in proptest::collection::vec(0.1..0.45f64, 3..9),
            holed in any::<bool>(),
            a in point(),
            b in point(),
            lower in -0.5..2.0f64,
            height in 0.1..3.0f64,
            snap in 0usize..7,
            vertex in 0usize..16,
        ) {
            let (cx, cy) = (0.5, -0.5);
            let exterior = star(cx, cy, &radii);
            let smallest = radii.iter().copied().fold(f64::INFINITY, f64::min);
            let hole_radii: Vec<f64> = hole_radii.iter().map(|r| r * smallest).collect();
            let holes = if holed { vec![star(cx, cy, &hole_radii)] } else { Vec::new() };
            let zone = Zone::polygon(&exterior, &holes, lower, lower + height).unwrap();
            let (mut a, mut b) = (a, b);
            let v = exterior[vertex % (exterior.len() - 1)];
            let w = exterior[(vertex + 1) % (exterior.len() - 1)];
            match snap {
                // An end on a vertex, through a vertex, along an edge, along an edge and
                // beyond, from the centre (inside, or in the hole).
                1 => (a.x, a.y) = (v.x, v.y),
                2 => (b.x, b.y) = (2.0 * v.x - a.x, 2.0 * v.y - a.y),
                3 => (a.x, a.y, b.x, b.y) = (v.x, v.y, w.x, w.y),
                4 => (a.x, a.y, b.x, b.y) = (2.0 * v.x - w.x, 2.0 * v.y - w.y, 2.0 * w.x - v.x, 2.0 * w.y - v.y),
                5 => (a.x, a.y) = (cx, cy),
                _ => {}
            }
            let Footprint::Polygon(polygon) = zone.footprint() else { unreachable!() };
            let interval = zone.vertical_interval(&a, &b).and_then(|i| zone.box_interval(&a, &b, i));
            if let Some((t0, t1)) = interval {
                let general = polygon_fraction(polygon, &a, &b, t0, t1);
                if let Some(flat) = polygon_fraction_flat(&zone.rings, polygon, &a, &b, t0, t1) {
                    prop_assert_eq!(flat.to_bits(), general.to_bits(), "flat {} general {}", flat, general);
                }
                // A convex star (a triangle, or a lucky draw) has its own kernel: the next
                // test.
                if zone.convex.is_none() {
                    prop_assert_eq!(
                        zone.length_inside(&a, &b).to_bits(),
                        (general * (b - a).norm()).to_bits()
                    );
                }
            } else if zone.convex.is_none() {
                prop_assert_eq!(zone.length_inside(&a, &b), 0.0);
            }
        }

        /// The convex kernel against the general clip and dense sampling, on random convex
        /// polygons (vertices at sorted random angles on an ellipse, some edges split by a
        /// straight vertex) between a floor and a ceiling, with segments snapped to a vertex,
        /// through a vertex, along an edge, along an edge and beyond, from the centroid. A
        /// generic segment (no vertex within `1e-3` of its line) gets the general clip's
        /// length to `1e-12` of its own; every segment, generic or not, a length between the
        /// general clip's on the polygon shrunk and grown by `1e-9` about its centroid (where
        /// the rounding decides whether a segment along an edge is on it, either answer is
        /// right).
        #[test]
        fn the_convex_kernel_is_the_general_clip_to_a_tolerance(
            angles in proptest::collection::vec(0.0..1.0f64, 3..14),
            (rx, ry) in (1.0..8.0f64, 1.0..8.0f64),
            split in proptest::collection::vec(any::<bool>(), 14),
            a in point(),
            b in point(),
            lower in -0.5..2.0f64,
            height in 0.1..3.0f64,
            snap in 0usize..7,
            vertex in 0usize..32,
        ) {
            let (cx, cy) = (0.5, -0.5);
            let mut turns: Vec<f64> = angles.iter().map(|u| std::f64::consts::TAU * u).collect();
            turns.sort_by(f64::total_cmp);
            turns.dedup_by(|x, y| *x - *y < 1e-3);
            prop_assume!(turns.len() >= 3 && turns[0] + std::f64::consts::TAU - turns[turns.len() - 1] >= 1e-3);
            let corners: Vec<Point2<f64>> = turns
                .iter()
                .map(|t| Point2::new(cx + rx * t.cos(), cy + ry * t.sin()))
                .collect();
            let mut exterior = Vec::new();
            for (k, &c) in corners.iter().enumerate() {
                exterior.push(c);
                if split[k] {
                    // The edge's midpoint, rounded: straight or a hair off either way.
                    let next = corners[(k + 1) % corners.len()];
                    exterior.push(Point2::from((c.coords + next.coords) * 0.5));
                }
            }
            // The vertices' centroid, inside: the centre of the scalings below.
            let inner = exterior.iter().fold(nalgebra::Vector2::zeros(), |s, q| s + q.coords)
                / exterior.len() as f64;
            let (cx, cy) = (inner.x, inner.y);
            exterior.push(exterior[0]);
            let Ok(zone) = Zone::polygon(&exterior, &[], lower, lower + height) else {
                return Err(TestCaseError::reject("invalid"));
            };
            let (mut a, mut b) = (a, b);
            let n = exterior.len() - 1;
            let (v, w) = (exterior[vertex % n], exterior[(vertex + 1) % n]);
            match snap {
                1 => (a.x, a.y) = (v.x, v.y),
                2 => (b.x, b.y) = (2.0 * v.x - a.x, 2.0 * v.y - a.y),
                3 => (a.x, a.y, b.x, b.y) = (v.x, v.y, w.x, w.y),
                4 => (a.x, a.y, b.x, b.y) = (2.0 * v.x - w.x, 2.0 * v.y - w.y, 2.0 * w.x - v.x, 2.0 * w.y - v.y),
                5 => (a.x, a.y) = (cx, cy),
                _ => {}
            }
            let full = (b - a).norm();
            let length = zone.length_inside(&a, &b);
            prop_assert!(length >= 0.0 && length <= full * (1.0 + 1e-12));
            // The general clip on the same prism, and on the prism shrunk and grown.
            let general_on = |factor: f64| {
                let ring: Vec<Point2<f64>> = exterior
                    .iter()
                    .map(|q| Point2::new(cx + factor * (q.x - cx), cy + factor * (q.y - cy)))
                    .collect();
                let scaled = Zone::polygon(&ring, &[], lower, lower + height).unwrap();
                let Footprint::Polygon(polygon) = scaled.footprint() else { unreachable!() };
                scaled
                    .vertical_interval(&a, &b)
                    .and_then(|i| scaled.box_interval(&a, &b, i))
                    .map_or(0.0, |(t0, t1)| polygon_fraction(polygon, &a, &b, t0, t1) * full)
            };
            let tolerance = 1e-12 * full;
            let (shrunk, grown) = (general_on(1.0 - 1e-9), general_on(1.0 + 1e-9));
            prop_assert!(
                shrunk - tolerance <= length && length <= grown + tolerance,
                "convex {length} outside [{shrunk}, {grown}]"
            );
            let (rx_, ry_) = (b.x - a.x, b.y - a.y);
            let scale = 1.0 + a.x.abs().max(a.y.abs()).max(b.x.abs()).max(b.y.abs()).max(9.0);
            let generic = rx_.hypot(ry_) > 0.0
                && exterior.iter().all(|q| {
                    ((q.x - a.x) * ry_ - (q.y - a.y) * rx_).abs() > 1e-3 * scale * rx_.hypot(ry_)
                });
            if generic {
                let general = general_on(1.0);
                prop_assert!(
                    (length - general).abs() <= tolerance,
                    "convex {length} general {general}"
                );
            }
            if snap == 0 {
                let samples = 20_000;
                let estimate = dense_estimate(&zone, &a, &b, samples);
                prop_assert!((length - estimate).abs() <= full * 4.0 / samples as f64 + 1e-9);
            }
        }
    }

    #[test]
    fn the_flat_kernel_answers_for_a_generic_segment_and_declines_degenerate_ones() {
        let zone = square(0.0, 10.0);
        let Footprint::Polygon(polygon) = zone.footprint() else {
            unreachable!()
        };
        let (a, b) = (p(-2.0, 1.0, 5.0), p(6.0, 1.3, 5.0));
        let (t0, t1) = zone
            .vertical_interval(&a, &b)
            .and_then(|i| zone.box_interval(&a, &b, i))
            .unwrap();
        let flat = polygon_fraction_flat(&zone.rings, polygon, &a, &b, t0, t1).unwrap();
        // x from -2 to 6: inside for x in [0, 4], half of the segment.
        close(flat, 0.5);
        // Starting inside: the crossing at x = 0 lies before t0 = 0 (parity one).
        let (a, b) = (p(1.0, 1.0, 5.0), p(6.0, 1.0, 5.0));
        close(
            polygon_fraction_flat(&zone.rings, polygon, &a, &b, 0.0, 1.0).unwrap(),
            0.6,
        );
        // Through the vertex (4, 4) and along the edge y = 0: the general clip decides.
        let (a, b) = (p(2.0, 2.0, 5.0), p(6.0, 6.0, 5.0));
        assert!(polygon_fraction_flat(&zone.rings, polygon, &a, &b, 0.0, 1.0).is_none());
        let (a, b) = (p(-1.0, 0.0, 5.0), p(5.0, 0.0, 5.0));
        assert!(polygon_fraction_flat(&zone.rings, polygon, &a, &b, 0.0, 1.0).is_none());
        close(zone.length_inside(&a, &b), 4.0);
        // On a star, the kernel answers for nearly every segment of a pseudo-random sweep.
        let radii = [3.0, 5.0, 2.5, 6.0, 4.0, 3.5, 5.5];
        let zone = Zone::polygon(&star(0.0, 0.0, &radii), &[], 0.0, 10.0).unwrap();
        let Footprint::Polygon(polygon) = zone.footprint() else {
            unreachable!()
        };
        let value = |k: usize| 8.0 * (k as f64 * 12.9898).sin();
        let answered = (0..400)
            .filter(|&k| {
                let (a, b) = (
                    p(value(4 * k), value(4 * k + 1), 5.0),
                    p(value(4 * k + 2), value(4 * k + 3), 5.0),
                );
                polygon_fraction_flat(&zone.rings, polygon, &a, &b, 0.0, 1.0).is_some()
            })
            .count();
        assert!(answered >= 390, "{answered} of 400");
    }
}
