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
//! [`Airspace`] holds many zones behind a uniform grid over their ground bounding boxes (about
//! four cells per zone; each cell lists the zones whose box meets it): a segment visits only
//! the cells its ground projection crosses, and meets only the zones listed there whose
//! vertical range overlaps its own, each once. With 1,000 zones of which a segment touches a
//! few, the cost is mostly that of the few (docs/benchmarks.md, "No-fly zones"). A grid rather than
//! `rstar`'s R*-tree: the tree's descent cost as much as the rest of an evaluation (measured).

use geo::{BoundingRect, Coord, Intersects, LineString, Polygon, Validation};
use nalgebra::{Point2, Point3};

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
        "invalid circle: centre ({x}, {y}), radius {radius} (need a finite centre and radius > 0)"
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
        Ok(Self {
            bounds: [rect.min().x, rect.min().y, rect.max().x, rect.max().y],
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
    fn vertical_interval(&self, a: &Point3<f64>, b: &Point3<f64>) -> Option<(f64, f64)> {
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
        fraction * (b - a).norm()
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
        let (mut qx, mut qy) = (first[0] - px, first[1] - py);
        let mut side = qx * ry - qy * rx;
        if side.abs() <= side_margin {
            return None;
        }
        let mut previous = first;
        for vertex in rest {
            let (nx, ny) = (vertex[0] - px, vertex[1] - py);
            let next_side = nx * ry - ny * rx;
            if next_side.abs() <= side_margin {
                return None;
            }
            if (side < 0.0) != (next_side < 0.0) {
                // The old clip's arithmetic and test, to the bit.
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
            (qx, qy, side, previous) = (nx, ny, next_side, vertex);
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

/// The part of `[t0, t1]` where the ground projection of `a + t (b - a)` is in the polygon:
/// split at every crossing with a ring edge, each piece classified at its midpoint.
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
                if (0.0..=1.0).contains(&u) {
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

/// The cell of coordinate `v` on an axis from `origin` with cells of `cell`, clamped to
/// `0..n`: `floor((v - origin) / cell)`, where the float-to-integer cast, which truncates and
/// saturates (NaN to 0), gives the floor for the non-negative quotients that matter and a
/// value clamped to 0 for the others, without a rounding call (and to a signed integer, one
/// machine conversion where an unsigned one takes several).
#[inline]
fn cell_index(v: f64, origin: f64, cell: f64, n: usize) -> usize {
    (((v - origin) / cell) as i64)
        .max(0)
        .unsigned_abs()
        .min(n as u64 - 1) as usize
}

/// The most (zone, cell) entries of the grid index: the cells grow until it fits.
const MAX_GRID_ENTRIES: usize = 1 << 22;

/// A uniform grid over the zones' ground boxes: each cell lists the zones whose (slightly
/// widened) box meets it, in compressed rows.
#[derive(Debug, Clone, Default)]
struct ZoneGrid {
    origin: [f64; 2],
    cell: f64,
    columns: usize,
    rows: usize,
    /// The grid's extent `[x_min, y_min, x_max, y_max]`.
    extent: [f64; 4],
    /// `starts[k]..starts[k + 1]` of `entries` are the zones of cell `k = row * columns +
    /// column`.
    starts: Vec<u32>,
    entries: Vec<CellEntry>,
}

/// A zone listed in a cell, with which of the cell's four neighbours its cell range covers
/// too: a traversal that comes from such a neighbour has met the zone already.
#[derive(Debug, Clone, Copy, Default)]
struct CellEntry {
    /// The zone.
    id: u32,
    /// [`FROM_LEFT`] (the cell at `column - 1` is in the zone's range), [`FROM_RIGHT`]
    /// (`column + 1`), [`FROM_BELOW`] (`row - 1`), [`FROM_ABOVE`] (`row + 1`).
    neighbours: u32,
}

/// The neighbour bits of a [`CellEntry`].
const FROM_LEFT: u32 = 1;
const FROM_RIGHT: u32 = 2;
const FROM_BELOW: u32 = 4;
const FROM_ABOVE: u32 = 8;

impl ZoneGrid {
    fn new(zones: &[Zone]) -> Self {
        if zones.is_empty() {
            return Self::default();
        }
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for zone in zones {
            b = [
                b[0].min(zone.bounds[0]),
                b[1].min(zone.bounds[1]),
                b[2].max(zone.bounds[2]),
                b[3].max(zone.bounds[3]),
            ];
        }
        let (width, height) = (
            (b[2] - b[0]).max(f64::MIN_POSITIVE),
            (b[3] - b[1]).max(f64::MIN_POSITIVE),
        );
        // Widened so that rounding in the traversal cannot skip a cell a zone meets.
        let pad = 1e-9 * width.max(height);
        // About four cells per zone to start with (one per zone measured no faster: fewer
        // cells to traverse, more boxes to test).
        let mut cell = (width * height / (4.0 * zones.len() as f64))
            .sqrt()
            .max(width.max(height) / 4096.0);
        loop {
            let columns = ((width / cell).floor() as usize + 1).max(1);
            let rows = ((height / cell).floor() as usize + 1).max(1);
            let index = |v: f64, o: f64, n: usize| cell_index(v, o, cell, n);
            let ranges: Vec<[usize; 4]> = zones
                .iter()
                .map(|z| {
                    [
                        index(z.bounds[0] - pad, b[0], columns),
                        index(z.bounds[2] + pad, b[0], columns),
                        index(z.bounds[1] - pad, b[1], rows),
                        index(z.bounds[3] + pad, b[1], rows),
                    ]
                })
                .collect();
            let entries: usize = ranges
                .iter()
                .map(|r| (r[1] - r[0] + 1) * (r[3] - r[2] + 1))
                .sum();
            if entries > MAX_GRID_ENTRIES || columns * rows > MAX_GRID_ENTRIES {
                cell *= 2.0;
                continue;
            }
            let mut counts = vec![0u32; columns * rows + 1];
            for r in &ranges {
                for row in r[2]..=r[3] {
                    for column in r[0]..=r[1] {
                        counts[row * columns + column + 1] += 1;
                    }
                }
            }
            for k in 1..counts.len() {
                counts[k] += counts[k - 1];
            }
            let mut fill = counts.clone();
            let mut list = vec![CellEntry::default(); entries];
            for (id, r) in ranges.iter().enumerate() {
                for row in r[2]..=r[3] {
                    for column in r[0]..=r[1] {
                        let slot = &mut fill[row * columns + column];
                        let bit = |covered: bool, bit: u32| if covered { bit } else { 0 };
                        let neighbours = bit(column > r[0], FROM_LEFT)
                            | bit(column < r[1], FROM_RIGHT)
                            | bit(row > r[2], FROM_BELOW)
                            | bit(row < r[3], FROM_ABOVE);
                        list[*slot as usize] = CellEntry {
                            id: id as u32,
                            neighbours,
                        };
                        *slot += 1;
                    }
                }
            }
            return Self {
                origin: [b[0], b[1]],
                cell,
                columns,
                rows,
                extent: [
                    b[0],
                    b[1],
                    b[0] + columns as f64 * cell,
                    b[1] + rows as f64 * cell,
                ],
                starts: counts,
                entries: list,
            };
        }
    }

    /// Calls `visit(zone)` once for every zone listed in a cell the ground projection of
    /// `a -> b` passes through (a grid traversal, Amanatides and Woo): a zone is visited at
    /// the first such cell in its range, the cells of a straight line inside a rectangle of
    /// cells being consecutive.
    fn for_each_candidate(&self, a: &Point3<f64>, b: &Point3<f64>, mut visit: impl FnMut(usize)) {
        if self.columns == 0 {
            return;
        }
        // The part of the segment over the grid.
        let Some((t0, t1)) = clip_to_box(a, b, self.extent, (0.0, 1.0)) else {
            return;
        };
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let cell_of = |v: f64, o: f64, n: usize| cell_index(v, o, self.cell, n);
        let (x0, y0) = (a.x + t0 * dx, a.y + t0 * dy);
        let (x1, y1) = (a.x + t1 * dx, a.y + t1 * dy);
        let (mut column, mut row) = (
            cell_of(x0, self.origin[0], self.columns),
            cell_of(y0, self.origin[1], self.rows),
        );
        let (end_column, end_row) = (
            cell_of(x1, self.origin[0], self.columns),
            cell_of(y1, self.origin[1], self.rows),
        );
        let axis = |d: f64, position: f64, origin: f64, index: usize| -> (isize, f64, f64) {
            if d > 0.0 {
                let boundary = origin + (index + 1) as f64 * self.cell;
                (1, (boundary - position) / d, self.cell / d)
            } else if d < 0.0 {
                let boundary = origin + index as f64 * self.cell;
                (-1, (boundary - position) / d, -self.cell / d)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        // Parameters along a -> b of the next x and y cell boundaries (relative to t0's point).
        let span = t1 - t0;
        let (step_x, mut next_x, delta_x) = axis(dx * span, x0, self.origin[0], column);
        let (step_y, mut next_y, delta_y) = axis(dy * span, y0, self.origin[1], row);
        // The neighbour the traversal came from (none at the first cell): a zone whose range
        // covers it has been visited there (its cells in a straight line are consecutive).
        let mut came_from = 0u32;
        let (from_x, from_y) = (
            if step_x > 0 { FROM_LEFT } else { FROM_RIGHT },
            if step_y > 0 { FROM_BELOW } else { FROM_ABOVE },
        );
        // The cell as one index into `starts`, stepped with the column and the row (a step off
        // the grid wraps the unsigned index past the bound and ends the traversal).
        let columns = self.columns;
        let mut cell = row * columns + column;
        let end = end_row * columns + end_column;
        let row_step = step_y * columns as isize;
        let limit = self.columns + self.rows + 2;
        for _ in 0..limit {
            // The cell's start and stop in one bounds check; an empty cell (most) reads no
            // entry.
            let Some(&[start, stop]) = self.starts.get(cell..cell + 2) else {
                break;
            };
            if stop > start {
                for entry in self
                    .entries
                    .get(start as usize..stop as usize)
                    .unwrap_or_default()
                {
                    if entry.neighbours & came_from == 0 {
                        visit(entry.id as usize);
                    }
                }
            }
            if cell == end {
                break;
            }
            if next_x < next_y {
                if next_x > 1.0 {
                    break;
                }
                next_x += delta_x;
                column = column.wrapping_add_signed(step_x);
                if column >= columns {
                    break;
                }
                cell = cell.wrapping_add_signed(step_x);
                came_from = from_x;
            } else {
                if next_y > 1.0 {
                    break;
                }
                next_y += delta_y;
                row = row.wrapping_add_signed(step_y);
                if row >= self.rows {
                    break;
                }
                cell = cell.wrapping_add_signed(row_step);
                came_from = from_y;
            }
        }
    }
}

/// A zone's ground box and vertical limits, flat (48 bytes), for the rejects of
/// [`Airspace::segment_entries`] without touching the zone's geometry.
#[derive(Debug, Clone, Copy, Default)]
struct ZoneBox {
    x_min: f64,
    y_min: f64,
    x_max: f64,
    y_max: f64,
    lower: f64,
    upper: f64,
}

/// A segment's ground box (widened by a rounding margin), the line through its ground
/// projection and its altitude range: a zone whose vertical band misses the altitude range,
/// or whose ground box is separated from the segment by more than the margin (on the x or y
/// axis or on the line's normal: the separating-axis test of a segment and a box), is clear
/// of it. The margin, `1e-9` times the coordinates' magnitude (plus `1e-9`), is far above the
/// rounding of the exact clip (a few ulp), so a rejected zone is one that
/// [`Zone::length_inside`] gives no length for (tested against it).
#[derive(Debug, Clone, Copy)]
struct SegmentReject {
    z_low: f64,
    z_high: f64,
    x: [f64; 2],
    y: [f64; 2],
    /// The line's normal `(-dy, dx)` and `n . a`.
    normal: [f64; 2],
    offset: f64,
    /// The margin times `|n|_1`, for the normal axis.
    normal_margin: f64,
}

impl SegmentReject {
    #[inline]
    fn new(a: &Point3<f64>, b: &Point3<f64>) -> Self {
        let scale = a.x.abs().max(a.y.abs()).max(b.x.abs()).max(b.y.abs());
        let margin = 1e-9 * (1.0 + scale);
        let normal = [a.y - b.y, b.x - a.x];
        Self {
            z_low: a.z.min(b.z),
            z_high: a.z.max(b.z),
            x: [a.x.min(b.x) - margin, a.x.max(b.x) + margin],
            y: [a.y.min(b.y) - margin, a.y.max(b.y) + margin],
            normal,
            offset: normal[0] * a.x + normal[1] * a.y,
            normal_margin: margin * (normal[0].abs() + normal[1].abs()),
        }
    }

    /// Whether the zone of `zone_box` is certainly clear of the segment.
    #[inline]
    fn misses(&self, zone_box: &ZoneBox) -> bool {
        // The vertical test of `Airspace::segment_lengths`, unchanged.
        if !(zone_box.upper >= self.z_low && zone_box.lower <= self.z_high) {
            return true;
        }
        if zone_box.x_max < self.x[0]
            || zone_box.x_min > self.x[1]
            || zone_box.y_max < self.y[0]
            || zone_box.y_min > self.y[1]
        {
            return true;
        }
        // The box's centre against the line, beyond the box's reach along the normal.
        let (cx, cy) = (
            0.5 * (zone_box.x_min + zone_box.x_max),
            0.5 * (zone_box.y_min + zone_box.y_max),
        );
        let (hx, hy) = (
            0.5 * (zone_box.x_max - zone_box.x_min),
            0.5 * (zone_box.y_max - zone_box.y_min),
        );
        let distance = self.normal[0] * cx + self.normal[1] * cy - self.offset;
        let reach = self.normal[0].abs() * hx + self.normal[1].abs() * hy;
        distance.abs() > reach + self.normal_margin + 1e-9 * (distance.abs() + reach)
    }
}

/// Many zones behind a spatial index (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct Airspace {
    zones: Vec<Zone>,
    grid: ZoneGrid,
    /// Each zone's box and limits, in the order of `zones`.
    boxes: Vec<ZoneBox>,
}

impl Airspace {
    /// The airspace of `zones`, indexed by a uniform grid over their ground boxes.
    #[must_use]
    pub fn new(zones: Vec<Zone>) -> Self {
        let grid = ZoneGrid::new(&zones);
        let boxes = zones
            .iter()
            .map(|zone| {
                let [x_min, y_min, x_max, y_max] = zone.bounds;
                ZoneBox {
                    x_min,
                    y_min,
                    x_max,
                    y_max,
                    lower: zone.lower,
                    upper: zone.upper,
                }
            })
            .collect();
        Self { zones, grid, boxes }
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

    /// Calls `visit(zone index, length inside)` for every zone listed in a grid cell the
    /// segment's ground projection crosses and whose vertical range overlaps the segment's
    /// (the candidates; the length may be 0). Zones not visited are clear of the segment.
    /// The order is the traversal's, deterministic (callers that need another order sort).
    #[inline]
    pub fn segment_lengths(
        &self,
        a: &Point3<f64>,
        b: &Point3<f64>,
        mut visit: impl FnMut(usize, f64),
    ) {
        if self.zones.is_empty() {
            return;
        }
        let (z_low, z_high) = (a.z.min(b.z), a.z.max(b.z));
        self.grid.for_each_candidate(a, b, |id| {
            let zone = &self.zones[id];
            if zone.upper >= z_low && zone.lower <= z_high {
                visit(id, zone.length_inside(a, b));
            }
        });
    }

    /// Calls `visit(zone index, length inside)` for every zone that segment `a -> b` enters
    /// (a length `> 0`): the visits of [`Airspace::segment_lengths`] with a positive length,
    /// in its order and with its lengths, bit for bit (tested). The candidates whose vertical
    /// band misses the segment's altitudes, or whose ground box the segment clearly misses,
    /// are rejected on a flat copy of the boxes before any clipping. For callers that need
    /// the violations only (an optimiser's aggregate); a report listing every candidate uses
    /// `segment_lengths`.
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
        let reject = SegmentReject::new(a, b);
        self.grid.for_each_candidate(a, b, |id| {
            if reject.misses(&self.boxes[id]) {
                return;
            }
            let length = self.zones[id].length_inside(a, b);
            if length > 0.0 {
                visit(id, length);
            }
        });
    }

    /// The total length of segment `a -> b` inside any zone (overlapping zones count each).
    #[must_use]
    pub fn total_length_inside(&self, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
        let mut total = 0.0;
        self.segment_lengths(a, b, |_, length| total += length);
        total
    }

    /// The first zone (lowest index) that contains `p`, if any.
    #[must_use]
    pub fn zone_containing(&self, p: &Point3<f64>) -> Option<usize> {
        let mut found: Option<usize> = None;
        self.grid.for_each_candidate(p, p, |id| {
            if self.zones[id].contains(p) {
                found = Some(found.map_or(id, |f| f.min(id)));
            }
        });
        found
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
                prop_assert_eq!(
                    zone.length_inside(&a, &b).to_bits(),
                    (general * (b - a).norm()).to_bits()
                );
            } else {
                prop_assert_eq!(zone.length_inside(&a, &b), 0.0);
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

    #[test]
    fn the_cell_index_is_the_clamped_floor() {
        for v in [
            -3.5,
            -0.0,
            0.0,
            0.2,
            0.99,
            1.0,
            7.3,
            1e300,
            f64::NAN,
            f64::INFINITY,
        ] {
            let expected = (((v - 0.5) / 0.25f64).floor().max(0.0) as usize).min(9);
            assert_eq!(cell_index(v, 0.5, 0.25, 10), expected, "{v}");
        }
    }
}
