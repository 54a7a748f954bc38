//! `front.svg`: the trade-offs of the front in two panels: the six objectives as parallel
//! coordinates (each axis scaled to the front's range, the real range written at its ends) and
//! E f1 against E f3.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FONT, choice_colour, finite_min_max, padded_range, tick_label};
use crate::result::{OBJECTIVE_NAMES, PlanResult};

/// What each objective measures (Section 3.3 of the paper).
const OBJECTIVE_MEANINGS: [&str; 6] = ["fuel", "fuel", "altitude", "altitude", "threat", "threat"];

/// Draws the picture into an SVG string.
pub fn front_svg(report: &PlanResult) -> crate::error::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1400, 600)).into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(860);
        draw_parallel_coordinates(&left, report)?;
        draw_scatter(&right, report)?;
        root.present()?;
    }
    Ok(crate::output::mark_svg(super::xml_safe(svg)))
}

/// Per objective, the range over the front (an empty front gives [0, 1]).
fn objective_ranges(report: &PlanResult) -> [(f64, f64); 6] {
    std::array::from_fn(|m| {
        finite_min_max(report.front.iter().map(|t| t.objectives[m])).unwrap_or((0.0, 1.0))
    })
}

/// `value` scaled to [0, 1] on `range`; the middle for a degenerate range.
fn normalised(value: f64, (low, high): (f64, f64)) -> f64 {
    if high > low {
        (value - low) / (high - low)
    } else {
        0.5
    }
}

fn draw_parallel_coordinates(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    report: &PlanResult,
) -> crate::error::Result<()> {
    let ranges = objective_ranges(report);
    let mut chart = ChartBuilder::on(area)
        .caption(
            "The six objectives (each axis scaled to the front's range)",
            (FONT, 20),
        )
        .margin(14)
        .margin_left(40)
        .build_cartesian_2d(-0.35..6.1, -0.16..1.1)?;
    // Axes with their real ranges.
    for (m, name) in OBJECTIVE_NAMES.iter().enumerate() {
        let x = m as f64;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, 0.0), (x, 1.0)],
            BLACK.stroke_width(1),
        )))?;
        for k in 0..=4 {
            let t = k as f64 / 4.0;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x - 0.03, t), (x, t)],
                BLACK.stroke_width(1),
            )))?;
        }
        let (low, high) = ranges[m];
        chart.draw_series([
            Text::new(
                tick_label(high),
                (x, 1.02),
                (FONT, 14)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Center, VPos::Bottom)),
            ),
            Text::new(
                tick_label(low),
                (x, -0.02),
                (FONT, 14)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Center, VPos::Top)),
            ),
            Text::new(
                name.to_string(),
                (x, -0.085),
                (FONT, 16)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Center, VPos::Top)),
            ),
            Text::new(
                format!("({})", OBJECTIVE_MEANINGS[m]),
                (x, -0.13),
                (FONT, 12)
                    .into_font()
                    .color(&RGBColor(90, 90, 90))
                    .pos(Pos::new(HPos::Center, VPos::Top)),
            ),
        ])?;
    }
    let polyline = |objectives: &[f64; 6]| -> Vec<(f64, f64)> {
        objectives
            .iter()
            .enumerate()
            .map(|(m, &v)| (m as f64, normalised(v, ranges[m])))
            .collect()
    };
    for trajectory in &report.front {
        chart.draw_series(std::iter::once(PathElement::new(
            polyline(&trajectory.objectives),
            RGBColor(90, 90, 110).mix(0.3).stroke_width(1),
        )))?;
    }
    for (k, (index, labels)) in report.distinct_chosen().iter().enumerate() {
        let Some(trajectory) = report.front.get(*index) else {
            continue;
        };
        let colour = choice_colour(k);
        let line = polyline(&trajectory.objectives);
        chart
            .draw_series(std::iter::once(PathElement::new(
                line.clone(),
                colour.stroke_width(3),
            )))?
            .label(labels.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
            });
        chart.draw_series(line.into_iter().map(|p| Circle::new(p, 3, colour.filled())))?;
    }
    super::draw_legend(&mut chart, 13)?;
    Ok(())
}

fn draw_scatter(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    report: &PlanResult,
) -> crate::error::Result<()> {
    let ranges = objective_ranges(report);
    let (x_low, x_high) = padded_range(ranges[0].0, ranges[0].1, 0.06);
    let (y_low, y_high) = padded_range(ranges[4].0, ranges[4].1, 0.06);
    let mut chart = ChartBuilder::on(area)
        .caption("E f1 (fuel) against E f3 (threat)", (FONT, 20))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x_low..x_high, y_low..y_high)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(RGBColor(225, 225, 225))
        .x_desc("E f1")
        .y_desc("E f3")
        .x_labels(6)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 16))
        .draw()?;
    chart
        .draw_series(report.front.iter().map(|t| {
            Circle::new(
                (t.objectives[0], t.objectives[4]),
                3,
                RGBColor(90, 90, 110).mix(0.55).filled(),
            )
        }))?
        .label("Pareto trajectories")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, RGBColor(90, 90, 110).filled()));
    for (k, (index, labels)) in report.distinct_chosen().iter().enumerate() {
        let Some(trajectory) = report.front.get(*index) else {
            continue;
        };
        let colour = choice_colour(k);
        let p = (trajectory.objectives[0], trajectory.objectives[4]);
        chart
            .draw_series(std::iter::once(Circle::new(p, 7, colour.filled())))?
            .label(labels.clone())
            .legend(move |(x, y)| Circle::new((x + 10, y), 6, colour.filled()));
        chart.draw_series(std::iter::once(Circle::new(p, 7, BLACK.stroke_width(1))))?;
    }
    super::draw_legend(&mut chart, 13)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation_maps_the_range_to_the_unit_interval() {
        assert_eq!(normalised(5.0, (5.0, 15.0)), 0.0);
        assert_eq!(normalised(15.0, (5.0, 15.0)), 1.0);
        assert_eq!(normalised(10.0, (5.0, 15.0)), 0.5);
        assert_eq!(normalised(3.0, (3.0, 3.0)), 0.5);
    }

    #[test]
    fn the_axes_carry_the_real_ranges() {
        let report = crate::sample::sample_result(20, false);
        let svg = front_svg(&report).unwrap();
        let (low, high) = objective_ranges(&report)[2];
        assert!(svg.contains(&tick_label(low)) && svg.contains(&tick_label(high)));
        assert!(svg.contains("sigma f3"));
    }
}
