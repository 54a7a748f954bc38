//! `profile.svg`: the altitude of each chosen trajectory along its horizontal path, over the
//! terrain under it, with the minimum-clearance line terrain + h_min.

use plotters::prelude::*;

use super::{FONT, choice_colour, finite_min_max, tick_label};
use crate::result::PlanResult;

/// Draws the picture into an SVG string: one panel per distinct chosen trajectory (one column up
/// to three, two columns beyond), all on the same altitude scale.
pub fn profile_svg(report: &PlanResult) -> crate::error::Result<String> {
    let panels = report.profiles.len();
    let columns = if panels > 3 { 2 } else { 1 };
    let rows = panels.div_ceil(columns).max(1);
    let width = if columns == 2 { 1400 } else { 1000 };
    let height = 60 + 280 * rows as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!(
                "Altitude profiles of the chosen trajectories (h_min = {:.0} m)",
                report.map.minimum_clearance * report.map.metres_per_unit
            ),
            (FONT, 22),
        )?;
        if panels == 0 {
            root.draw(&Text::new(
                "no trajectory was chosen",
                (40, 60),
                (FONT, 18).into_font(),
            ))?;
        }
        let altitude_top = finite_min_max(
            report
                .profiles
                .iter()
                .flat_map(|p| p.samples.iter().flat_map(|s| [s.altitude, s.terrain])),
        )
        .map_or(1.0, |(_, high)| high * 1.1)
        .max(report.map.minimum_clearance * 2.0);
        let distance_end = finite_min_max(
            report
                .profiles
                .iter()
                .flat_map(|p| p.samples.iter().map(|s| s.distance)),
        )
        .map_or(1.0, |(_, high)| high.max(1e-9));
        let distinct = report.distinct_chosen();
        for (panel, (area, profile)) in root
            .split_evenly((rows, columns))
            .iter()
            .zip(&report.profiles)
            .enumerate()
        {
            let k = distinct
                .iter()
                .position(|(index, _)| *index == profile.index)
                .unwrap_or(panel);
            let colour = choice_colour(k);
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{}  (trajectory #{})", profile.label, profile.index),
                    (FONT, 16),
                )
                .margin(10)
                .x_label_area_size(42)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..distance_end, 0.0..altitude_top)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(RGBColor(220, 220, 220))
                .x_desc(format!(
                    "horizontal distance flown ({})",
                    report.map.unit_label
                ))
                .y_desc(format!("altitude ({})", report.map.unit_label))
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_label_formatter(&|v| tick_label(*v))
                .label_style((FONT, 12))
                .axis_desc_style((FONT, 14))
                .draw()?;
            chart
                .draw_series(AreaSeries::new(
                    profile.samples.iter().map(|s| (s.distance, s.terrain)),
                    0.0,
                    RGBColor(176, 150, 110).mix(0.8),
                ))?
                .label("terrain under the path")
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 5), (x + 24, y + 5)],
                        RGBColor(176, 150, 110).filled(),
                    )
                });
            let clearance = report.map.minimum_clearance;
            chart
                .draw_series(DashedLineSeries::new(
                    profile
                        .samples
                        .iter()
                        .map(|s| (s.distance, s.terrain + clearance)),
                    5,
                    3,
                    RGBColor(200, 30, 30).stroke_width(1),
                ))?
                .label("terrain + h_min")
                .legend(|(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 24, y)],
                        RGBColor(200, 30, 30).stroke_width(1),
                    )
                });
            chart
                .draw_series(LineSeries::new(
                    profile.samples.iter().map(|s| (s.distance, s.altitude)),
                    colour.stroke_width(3),
                ))?
                .label("trajectory")
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
            super::draw_legend(&mut chart, 12)?;
        }
        root.present()?;
    }
    Ok(crate::output::mark_svg(super::xml_safe(svg)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_panel_per_distinct_chosen_trajectory() {
        let report = crate::sample::sample_result(20, false);
        let svg = profile_svg(&report).unwrap();
        for profile in &report.profiles {
            assert!(svg.contains(&format!("(trajectory #{})", profile.index)));
        }
    }

    #[test]
    fn no_choice_gives_a_note_not_an_error() {
        let mut report = crate::sample::sample_result(5, false);
        report.profiles.clear();
        assert!(
            profile_svg(&report)
                .unwrap()
                .contains("no trajectory was chosen")
        );
    }
}
