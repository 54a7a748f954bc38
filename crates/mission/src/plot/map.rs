//! `map.svg`: the plan view of a run.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FONT, choice_colour, finite_min_max, terrain_colour, tick_label};
use skyfront_geometry::Point3;
use skyfront_trajectory::Georeference;

use crate::files::footprint_outline;
use crate::result::{MapData, PlanResult, ThreatKind};

/// Width of the picture (pixels).
const WIDTH: u32 = 1180;
/// Height of the picture (pixels).
const HEIGHT: u32 = 900;
/// Width of the map panel; the rest holds the colour bar and the legend.
const MAP_WIDTH: u32 = 870;
/// The terrain is drawn with at most this many cells a side (block maxima beyond), which keeps
/// the SVG under about a megabyte whatever the DEM's resolution.
const MAX_DRAWN_CELLS: usize = 120;
/// Vertical exaggeration of the hill shading.
const SHADING_EXAGGERATION: f64 = 12.0;

/// The colour of no-fly zones on the map.
pub(crate) const ZONE_COLOUR: RGBColor = RGBColor(200, 20, 60);

/// Colour of a threat kind.
pub(crate) fn threat_colour(kind: ThreatKind) -> RGBColor {
    match kind {
        ThreatKind::Storm => RGBColor(120, 40, 160),
        ThreatKind::Cloud => RGBColor(70, 90, 120),
        ThreatKind::Radar => RGBColor(215, 30, 30),
    }
}

/// The grid reduced to at most `max_cells` a side by taking block maxima (the paper's grid Q
/// keeps each cell's highest terrain, so the reduction keeps that meaning).
fn reduced_grid(heights: &[Vec<f64>], max_cells: usize) -> Vec<Vec<f64>> {
    let rows = heights.len();
    let columns = heights.iter().map(Vec::len).min().unwrap_or(0);
    if rows == 0 || columns == 0 {
        return Vec::new();
    }
    let block = rows.max(columns).div_ceil(max_cells).max(1);
    (0..rows.div_ceil(block))
        .map(|block_row| {
            (0..columns.div_ceil(block))
                .map(|block_column| {
                    let mut highest = f64::NEG_INFINITY;
                    for row in heights.iter().skip(block_row * block).take(block) {
                        for &h in row.iter().skip(block_column * block).take(block) {
                            highest = highest.max(h);
                        }
                    }
                    highest
                })
                .collect()
        })
        .collect()
}

/// Lambertian hill shade of each cell for a light from the north-west, 45 degrees up,
/// relative to flat ground (flat = 1).
fn hill_shade(grid: &[Vec<f64>], cell_width: f64, cell_height: f64) -> Vec<Vec<f64>> {
    let rows = grid.len();
    let columns = grid.first().map_or(0, Vec::len);
    let at = |r: usize, c: usize| grid[r.min(rows - 1)][c.min(columns - 1)];
    let elevation = std::f64::consts::FRAC_PI_4;
    // Light from azimuth 315 degrees (north-west): east component negative, north positive.
    let light = [
        -elevation.cos() * std::f64::consts::FRAC_1_SQRT_2,
        elevation.cos() * std::f64::consts::FRAC_1_SQRT_2,
        elevation.sin(),
    ];
    (0..rows)
        .map(|r| {
            (0..columns)
                .map(|c| {
                    let dzdx = (at(r, c + 1) - at(r, c.saturating_sub(1)))
                        / (cell_width
                            * ((c + 1).min(columns - 1) - c.saturating_sub(1)).max(1) as f64);
                    let dzdy = (at(r + 1, c) - at(r.saturating_sub(1), c))
                        / (cell_height
                            * ((r + 1).min(rows - 1) - r.saturating_sub(1)).max(1) as f64);
                    let normal = [
                        -SHADING_EXAGGERATION * dzdx,
                        -SHADING_EXAGGERATION * dzdy,
                        1.0,
                    ];
                    let norm = (normal[0].powi(2) + normal[1].powi(2) + 1.0).sqrt();
                    let shade = (normal[0] * light[0] + normal[1] * light[1] + light[2]) / norm;
                    let relative = shade.max(0.0) / light[2];
                    if relative.is_finite() { relative } else { 1.0 }
                })
                .collect()
        })
        .collect()
}

/// The range of terrain heights drawn by the colour bar.
pub(crate) fn height_range(map: &MapData) -> (f64, f64) {
    let (low, high) = finite_min_max(map.heights.iter().flatten().copied()).unwrap_or((0.0, 1.0));
    if high > low {
        (low, high)
    } else {
        (low, low + 1.0)
    }
}

/// Draws the picture into an SVG string.
pub fn map_svg(report: &PlanResult) -> crate::error::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE)?;
        let (map_area, side) = root.split_horizontally(MAP_WIDTH);
        draw_map(&map_area, report)?;
        let (bar_area, legend_area) = side.split_vertically(330);
        draw_colour_bar(&bar_area, height_range(&report.map), &report.map.unit_label)?;
        draw_legend(&legend_area, report)?;
        root.present()?;
    }
    Ok(crate::output::mark_svg(super::xml_safe(svg)))
}

fn draw_map(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    report: &PlanResult,
) -> crate::error::Result<()> {
    let map = &report.map;
    let (x0, x1) = map.x_range;
    let (y0, y1) = map.y_range;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{}: {} Pareto trajectories",
                report.scenario_name,
                report.front.len()
            ),
            (FONT, 22),
        )
        .margin(12)
        .x_label_area_size(48)
        // Room for seven-digit northings when the graticule is in projected metres.
        .y_label_area_size(if report.georeference.is_some() {
            84
        } else {
            58
        })
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let graticule = match &report.georeference {
        Some(georeference) => Graticule::new(georeference, map.x_range, map.y_range),
        None => None,
    };
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh()
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16));
    match &graticule {
        // The planning frame's own ticks would mislead: the axes carry the graticule's
        // labels (drawn below) in the scenario's coordinates.
        Some(graticule) => {
            let (x_desc, y_desc) = graticule.axis_names();
            mesh.x_labels(0).y_labels(0).x_desc(x_desc).y_desc(y_desc);
        }
        None => {
            mesh.x_desc(format!("x ({}, east)", map.unit_label))
                .y_desc(format!("y ({}, north)", map.unit_label))
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_label_formatter(&|v| format!("{v:.0}"));
        }
    }
    mesh.draw()?;

    // Terrain: shaded relief, one rectangle per run of equal colours in a row.
    let grid = reduced_grid(&map.heights, MAX_DRAWN_CELLS);
    if let Some(first_row) = grid.first() {
        let rows = grid.len();
        let columns = first_row.len();
        let cell_width = (x1 - x0) / columns as f64;
        let cell_height = (y1 - y0) / rows as f64;
        let shade = hill_shade(&grid, cell_width, cell_height);
        let (low, high) = height_range(map);
        for (r, row) in grid.iter().enumerate() {
            let colours: Vec<RGBColor> = row
                .iter()
                .zip(&shade[r])
                .map(|(&h, &s)| terrain_colour((h - low) / (high - low), 0.45 + 0.55 * s))
                .collect();
            let mut start = 0;
            while start < columns {
                let mut end = start + 1;
                while end < columns && colours[end] == colours[start] {
                    end += 1;
                }
                chart.draw_series(std::iter::once(Rectangle::new(
                    [
                        (x0 + start as f64 * cell_width, y0 + r as f64 * cell_height),
                        (
                            x0 + end as f64 * cell_width,
                            y0 + (r + 1) as f64 * cell_height,
                        ),
                    ],
                    colours[start].filled(),
                )))?;
                start = end;
            }
        }
    }

    if let Some(graticule) = &graticule {
        graticule.draw(area, &mut chart)?;
    }

    // Threats: nested extents, the widest (belief 0.9) first so the narrower ones sit on top.
    for threat in &map.threats {
        let colour = threat_colour(threat.kind);
        let mut extents = threat.extents.clone();
        extents.sort_by(|a, b| b.1.total_cmp(&a.1));
        for (belief, half_extent) in &extents {
            if !(half_extent.is_finite() && *half_extent > 0.0) {
                continue;
            }
            let outline: Vec<(f64, f64)> = footprint_outline(threat, *half_extent)
                .into_iter()
                .map(|[x, y]| (x, y))
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(
                outline.clone(),
                colour.mix(0.16).filled(),
            )))?;
            if *belief > 0.75 {
                chart.draw_series(std::iter::once(DashedPathElement::new(
                    outline,
                    6,
                    4,
                    colour.mix(0.9).stroke_width(1),
                )))?;
            } else {
                let width = if *belief > 0.25 { 2 } else { 1 };
                chart.draw_series(std::iter::once(PathElement::new(
                    outline,
                    colour.mix(0.9).stroke_width(width),
                )))?;
            }
        }
        let [cx, cy, _] = threat.centre;
        chart.draw_series(std::iter::once(Circle::new((cx, cy), 2, colour.filled())))?;
    }

    // No-fly zones: filled in red, outlined; holes outlined dashed (plotters fills no holes).
    for zone in &map.zones {
        for (k, ring) in zone.rings().into_iter().enumerate() {
            let outline: Vec<(f64, f64)> = ring.into_iter().map(|[x, y]| (x, y)).collect();
            if k == 0 {
                chart.draw_series(std::iter::once(Polygon::new(
                    outline.clone(),
                    ZONE_COLOUR.mix(0.28).filled(),
                )))?;
                chart.draw_series(std::iter::once(PathElement::new(
                    outline,
                    ZONE_COLOUR.stroke_width(2),
                )))?;
            } else {
                chart.draw_series(std::iter::once(DashedPathElement::new(
                    outline,
                    5,
                    3,
                    ZONE_COLOUR.stroke_width(1),
                )))?;
            }
        }
    }

    // The Pareto set, faint: fainter the more there are, so a large front stays readable.
    let faint = (2.2 / (report.front.len().max(1) as f64).sqrt()).clamp(0.08, 0.35);
    for trajectory in &report.front {
        chart.draw_series(std::iter::once(PathElement::new(
            trajectory
                .waypoints
                .iter()
                .map(|p| (p[0], p[1]))
                .collect::<Vec<_>>(),
            RGBColor(30, 30, 30).mix(faint).stroke_width(1),
        )))?;
    }

    // The chosen trajectories, bold on a dark halo, nodes marked.
    for (k, (index, _)) in report.distinct_chosen().iter().enumerate() {
        let Some(trajectory) = report.front.get(*index) else {
            continue;
        };
        let points: Vec<(f64, f64)> = trajectory.waypoints.iter().map(|p| (p[0], p[1])).collect();
        let colour = choice_colour(k);
        chart.draw_series(std::iter::once(PathElement::new(
            points.clone(),
            BLACK.mix(0.55).stroke_width(6),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            points.clone(),
            colour.stroke_width(3),
        )))?;
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }

    // Threat names last, on a light box, so that no trajectory hides them. Text widths are
    // estimates (no font metrics in the SVG backend).
    for threat in &map.threats {
        let colour = threat_colour(threat.kind);
        let top = threat.extents.iter().map(|e| e.1).fold(0.0, f64::max);
        let [cx, cy, _] = threat.centre;
        let width = (threat.name.chars().count() as i32 * 7 + 8) / 2;
        let label = EmptyElement::at((cx, cy + top + 0.006 * (y1 - y0)))
            + Rectangle::new([(-width, -18), (width, 0)], WHITE.mix(0.75).filled())
            + Text::new(
                threat.name.clone(),
                (0, -9),
                (FONT, 13)
                    .into_font()
                    .color(&colour)
                    .pos(Pos::new(HPos::Center, VPos::Center)),
            );
        chart.draw_series(std::iter::once(label))?;
    }

    // Zone names above each zone's box.
    for zone in map.zones.iter().filter(|z| !z.name.is_empty()) {
        let rings = zone.rings();
        let (mut x_low, mut x_high, mut y_high) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for [x, y] in rings.first().into_iter().flatten() {
            (x_low, x_high, y_high) = (x_low.min(*x), x_high.max(*x), y_high.max(*y));
        }
        let width = (zone.name.chars().count() as i32 * 7 + 8) / 2;
        let label = EmptyElement::at((0.5 * (x_low + x_high), y_high + 0.006 * (y1 - y0)))
            + Rectangle::new([(-width, -18), (width, 0)], WHITE.mix(0.75).filled())
            + Text::new(
                zone.name.clone(),
                (0, -9),
                (FONT, 13)
                    .into_font()
                    .color(&ZONE_COLOUR)
                    .pos(Pos::new(HPos::Center, VPos::Center)),
            );
        chart.draw_series(std::iter::once(label))?;
    }

    // Start and target.
    for (point, name, is_start) in [(map.start, "start", true), (map.target, "target", false)] {
        let p = (point[0], point[1]);
        chart.draw_series(std::iter::once(Circle::new(p, 8, WHITE.filled())))?;
        chart.draw_series(std::iter::once(Circle::new(p, 8, BLACK.stroke_width(2))))?;
        chart.draw_series(std::iter::once(Circle::new(p, 3, BLACK.filled())))?;
        let (dy, anchor, v) = if is_start {
            (0.025 * (y1 - y0), HPos::Left, VPos::Bottom)
        } else {
            (-0.025 * (y1 - y0), HPos::Right, VPos::Top)
        };
        chart.draw_series(std::iter::once(Text::new(
            name,
            (p.0, p.1 + dy),
            (FONT, 15)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(anchor, v)),
        )))?;
    }
    Ok(())
}

/// Lines of constant scenario coordinate (meridians and parallels for a geographic `crs`,
/// easting and northing lines for a projected one) across the planning frame, for the axes of
/// a georeferenced map: the picture stays in the conformal planning frame (shapes and
/// distances true), and the graticule says where it is.
struct Graticule<'a> {
    georeference: &'a Georeference,
    /// Values of x (longitude or easting) at which a line is drawn, with the step.
    xs: (Vec<f64>, f64),
    /// Values of y (latitude or northing), with the step.
    ys: (Vec<f64>, f64),
    /// The scenario-coordinate box the frame's rectangle spans: `[x_min, x_max, y_min, y_max]`.
    span: [f64; 4],
    frame_x: (f64, f64),
    frame_y: (f64, f64),
}

/// Samples along each graticule line.
const GRATICULE_SAMPLES: usize = 96;

/// A round step (1, 2 or 5 times a power of ten) giving about `target` intervals over `range`.
fn nice_step(range: f64, target: f64) -> f64 {
    let raw = range / target;
    let power = 10f64.powf(raw.log10().floor());
    let mantissa = raw / power;
    let nice = if mantissa < 1.5 {
        1.0
    } else if mantissa < 3.5 {
        2.0
    } else if mantissa < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * power
}

/// The multiples of `step` in `[low, high]`.
fn multiples(low: f64, high: f64, step: f64) -> Vec<f64> {
    let first = (low / step).ceil() as i64;
    let last = (high / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

impl<'a> Graticule<'a> {
    fn new(
        georeference: &'a Georeference,
        frame_x: (f64, f64),
        frame_y: (f64, f64),
    ) -> Option<Self> {
        let mut span = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for k in 0..=GRATICULE_SAMPLES {
            let s = k as f64 / GRATICULE_SAMPLES as f64;
            let x = frame_x.0 + s * (frame_x.1 - frame_x.0);
            let y = frame_y.0 + s * (frame_y.1 - frame_y.0);
            for (px, py) in [
                (x, frame_y.0),
                (x, frame_y.1),
                (frame_x.0, y),
                (frame_x.1, y),
            ] {
                let p = georeference.to_scenario(&Point3::new(px, py, 0.0)).ok()?;
                span[0] = span[0].min(p.x);
                span[1] = span[1].max(p.x);
                span[2] = span[2].min(p.y);
                span[3] = span[3].max(p.y);
            }
        }
        if !(span[1] > span[0] && span[3] > span[2]) {
            return None;
        }
        let x_step = nice_step(span[1] - span[0], 5.0);
        let y_step = nice_step(span[3] - span[2], 5.0);
        Some(Self {
            georeference,
            xs: (multiples(span[0], span[1], x_step), x_step),
            ys: (multiples(span[2], span[3], y_step), y_step),
            span,
            frame_x,
            frame_y,
        })
    }

    fn geographic(&self) -> bool {
        self.georeference.crs().is_geographic()
    }

    fn axis_names(&self) -> (String, String) {
        let crs = self.georeference.crs();
        if self.geographic() {
            (
                format!("longitude (degrees east, {crs})"),
                format!("latitude (degrees north, {crs})"),
            )
        } else {
            (
                format!("easting (m, {crs})"),
                format!("northing (m, {crs})"),
            )
        }
    }

    fn label(&self, value: f64, step: f64) -> String {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        if self.geographic() {
            format!("{value:.decimals$}\u{b0}")
        } else {
            format!("{value:.decimals$}")
        }
    }

    /// The planning-frame points of one line, split where it leaves the frame's rectangle.
    fn line(&self, along_x: bool, value: f64) -> Vec<Vec<(f64, f64)>> {
        let (low, high) = if along_x {
            (self.span[2], self.span[3])
        } else {
            (self.span[0], self.span[1])
        };
        let inside = |(x, y): (f64, f64)| {
            (self.frame_x.0..=self.frame_x.1).contains(&x)
                && (self.frame_y.0..=self.frame_y.1).contains(&y)
        };
        let mut runs = vec![Vec::new()];
        for k in 0..=GRATICULE_SAMPLES {
            let t = low + (high - low) * k as f64 / GRATICULE_SAMPLES as f64;
            let (sx, sy) = if along_x { (value, t) } else { (t, value) };
            let point = self
                .georeference
                .to_local(&Point3::new(sx, sy, 0.0))
                .ok()
                .map(|p| (p.x, p.y))
                .filter(|&p| inside(p));
            match point {
                Some(p) => runs.last_mut().into_iter().for_each(|run| run.push(p)),
                None if runs.last().is_some_and(|run| !run.is_empty()) => runs.push(Vec::new()),
                None => {}
            }
        }
        runs.retain(|run| run.len() > 1);
        runs
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    ) -> crate::error::Result<()>
    where
        DB::ErrorType: 'static,
    {
        let style = WHITE.mix(0.7).stroke_width(1);
        let base = area.get_base_pixel();
        let font = (FONT, 13).into_font().color(&BLACK);
        for (along_x, (values, step)) in [(true, &self.xs), (false, &self.ys)] {
            for &value in values {
                let runs = self.line(along_x, value);
                for run in &runs {
                    chart.draw_series(std::iter::once(PathElement::new(run.clone(), style)))?;
                }
                // Label where the line meets the bottom (meridians) or left (parallels) edge.
                let Some(&(x, y)) = runs.first().and_then(|run| run.first()) else {
                    continue;
                };
                // Only lines that reach that edge get a label there.
                let near = |offset: f64, size: f64| offset <= 0.05 * size;
                let at_edge = if along_x {
                    near(y - self.frame_y.0, self.frame_y.1 - self.frame_y.0)
                } else {
                    near(x - self.frame_x.0, self.frame_x.1 - self.frame_x.0)
                };
                if !at_edge {
                    continue;
                }
                let (px, py) = if along_x {
                    chart.backend_coord(&(x, self.frame_y.0))
                } else {
                    chart.backend_coord(&(self.frame_x.0, y))
                };
                let (px, py) = (px - base.0, py - base.1);
                let (position, anchor) = if along_x {
                    ((px, py + 6), Pos::new(HPos::Center, VPos::Top))
                } else {
                    ((px - 6, py), Pos::new(HPos::Right, VPos::Center))
                };
                area.draw(&Text::new(
                    self.label(value, *step),
                    position,
                    font.clone().pos(anchor),
                ))?;
            }
        }
        Ok(())
    }
}

fn draw_colour_bar(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    (low, high): (f64, f64),
    unit_label: &str,
) -> crate::error::Result<()> {
    let area = area.margin(40, 10, 20, 170);
    let mut chart = ChartBuilder::on(&area)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..1.0, low..high)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(format!("terrain ({})", unit_label))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()?;
    let strips = 120;
    chart.draw_series((0..strips).map(|k| {
        let a = low + (high - low) * k as f64 / strips as f64;
        let b = low + (high - low) * (k + 1) as f64 / strips as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            terrain_colour((k as f64 + 0.5) / strips as f64, 1.0).filled(),
        )
    }))?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, low), (1.0, high)],
        BLACK.stroke_width(1),
    )))?;
    Ok(())
}

fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    report: &PlanResult,
) -> crate::error::Result<()> {
    let text = |size: u32| (FONT, size).into_font();
    let mut y = 10;
    let x = 8;
    let line = 18;
    area.draw(&Text::new("Legend", (x, y), text(16)))?;
    y += line + 6;
    area.draw(&PathElement::new(
        vec![(x, y + 7), (x + 30, y + 7)],
        RGBColor(30, 30, 30).mix(0.5).stroke_width(1),
    ))?;
    area.draw(&Text::new(
        format!("Pareto trajectories ({})", report.front.len()),
        (x + 38, y),
        text(13),
    ))?;
    y += line + 4;
    area.draw(&Text::new("Chosen trajectories:", (x, y), text(13)))?;
    y += line;
    for (k, (index, labels)) in report.distinct_chosen().iter().enumerate() {
        let colour = choice_colour(k);
        area.draw(&PathElement::new(
            vec![(x, y + 7), (x + 30, y + 7)],
            colour.stroke_width(3),
        ))?;
        area.draw(&Text::new(
            format!("{labels}  (#{index})"),
            (x + 38, y),
            text(13),
        ))?;
        y += line;
    }
    for choice in &report.choices {
        let rule_colour = if choice.index.is_some() {
            RGBColor(60, 60, 60)
        } else {
            RGBColor(170, 60, 60)
        };
        let suffix = if choice.index.is_some() { "" } else { ": none" };
        area.draw(&Text::new(
            format!("{}: {}{suffix}", choice.label, choice.rule),
            (x, y),
            text(11).color(&rule_colour),
        ))?;
        y += line - 4;
    }
    y += 10;
    area.draw(&Text::new("Threats (extent at belief", (x, y), text(13)))?;
    y += line - 2;
    area.draw(&Text::new(
        "degree 0.1 / 0.5 / 0.9 dashed):",
        (x, y),
        text(13),
    ))?;
    y += line + 2;
    for kind in [ThreatKind::Storm, ThreatKind::Cloud, ThreatKind::Radar] {
        let colour = threat_colour(kind);
        area.draw(&Rectangle::new(
            [(x, y + 1), (x + 30, y + 13)],
            colour.mix(0.35).filled(),
        ))?;
        area.draw(&Rectangle::new(
            [(x, y + 1), (x + 30, y + 13)],
            colour.stroke_width(2),
        ))?;
        area.draw(&Text::new(kind.label(), (x + 38, y), text(13)))?;
        y += line;
    }
    y += 6;
    area.draw(&Circle::new((x + 15, y + 7), 7, BLACK.stroke_width(2)))?;
    area.draw(&Circle::new((x + 15, y + 7), 3, BLACK.filled()))?;
    area.draw(&Text::new("start / target", (x + 38, y), text(13)))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_maxima_keep_the_highest_cell() {
        let grid: Vec<Vec<f64>> = (0..5)
            .map(|r| (0..5).map(|c| (r * 5 + c) as f64).collect())
            .collect();
        let reduced = reduced_grid(&grid, 2);
        // Blocks of 3: rows 0..3 and 3..5.
        assert_eq!(reduced, vec![vec![12.0, 14.0], vec![22.0, 24.0]]);
    }

    #[test]
    fn flat_ground_has_relative_shade_one_and_sun_facing_slopes_are_brighter() {
        let flat = vec![vec![1.0; 3]; 3];
        assert!(
            hill_shade(&flat, 1.0, 1.0)
                .iter()
                .flatten()
                .all(|s| (s - 1.0).abs() < 1e-12)
        );
        // Terrain falling towards the north-west faces the light.
        let facing: Vec<Vec<f64>> = (0..3)
            .map(|r| (0..3).map(|c| 0.1 * c as f64 - 0.1 * r as f64).collect())
            .collect();
        assert!(hill_shade(&facing, 1.0, 1.0)[1][1] > 1.0);
    }

    #[test]
    fn the_map_names_every_threat_and_choice() {
        let report = crate::sample::sample_result(30, false);
        let svg = map_svg(&report).unwrap();
        for threat in &report.map.threats {
            assert!(svg.contains(&threat.name), "{}", threat.name);
        }
        assert!(svg.contains("7a") && svg.contains("8c"));
        assert!(svg.len() < 1_500_000, "{} bytes", svg.len());
    }
}
