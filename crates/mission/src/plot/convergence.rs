//! `convergence.svg`: the front's size and its hypervolume against the generation.

use plotters::prelude::*;

use super::{FONT, finite_min_max, padded_range, tick_label};
use crate::result::PlanResult;

/// Draws the picture into an SVG string: two panels side by side.
pub fn convergence_svg(report: &PlanResult) -> crate::error::Result<String> {
    let history = &report.convergence;
    let last_generation = history.last().map_or(2, |r| r.generation.max(2)) as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1300, 480)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!(
                "Convergence: {} (M = {}, seed {})",
                report.settings.algorithm, report.settings.population, report.settings.seed
            ),
            (FONT, 22),
        )?;
        let (left, right) = root.split_horizontally(650);

        let top_size = history
            .iter()
            .map(|r| r.front_size)
            .max()
            .unwrap_or(1)
            .max(1) as f64;
        let mut chart = ChartBuilder::on(&left)
            .caption(
                "front size (feasible non-dominated trajectories)",
                (FONT, 16),
            )
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(1.0..last_generation, 0.0..top_size * 1.08)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(RGBColor(220, 220, 220))
            .x_desc("generation")
            .y_desc("trajectories")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .draw()?;
        chart.draw_series(LineSeries::new(
            history
                .iter()
                .map(|r| (r.generation as f64, r.front_size as f64)),
            RGBColor(31, 95, 214).stroke_width(2),
        ))?;

        let points: Vec<(f64, f64)> = history
            .iter()
            .filter_map(|r| r.hypervolume.map(|h| (r.generation as f64, h)))
            .filter(|(_, h)| h.is_finite())
            .collect();
        let (low, high) = finite_min_max(points.iter().map(|p| p.1)).unwrap_or((0.0, 1.0));
        let (low, high) = padded_range(low, high, 0.08);
        let mut chart = ChartBuilder::on(&right)
            .caption("hypervolume of the front (normalised)", (FONT, 16))
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(1.0..last_generation, low..high)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(RGBColor(220, 220, 220))
            .x_desc("generation")
            .y_desc("hypervolume")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| tick_label(*v))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .draw()?;
        chart.draw_series(LineSeries::new(
            points,
            RGBColor(214, 80, 20).stroke_width(2),
        ))?;
        root.present()?;
    }
    Ok(crate::output::mark_svg(super::xml_safe(svg)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_history_still_draws() {
        let mut report = crate::sample::sample_result(5, false);
        report.convergence.clear();
        assert!(convergence_svg(&report).unwrap().starts_with("<svg"));
    }
}
