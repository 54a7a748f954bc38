//! The pictures of a benchmark ([`skyfront_moo::benchmark`]), as `skyfront bench` writes them:
//!
//! - `PROBLEM.svg` ([`benchmark_front_svg`]): the problem's true front (grey) with the
//!   median-IGD run of each algorithm;
//! - `PROBLEM-gd-vs-k.svg` ([`benchmark_set_size_svg`]): section (c), mean GD against the set
//!   size k on log-log axes with a `1 / sqrt(k)` guide line.

use std::io::Write;

use plotters::prelude::*;
use skyfront_moo::AlgorithmKind;
use skyfront_moo::benchmark::{BenchmarkReport, RunRecord, format_statistic};

use crate::error::Result;

/// The two algorithms' colours.
const STYLES: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];

/// Draws `PROBLEM.svg` of `problem`: its reference front of the report's
/// `reference_points` as a grey polyline (broken at the gaps of a disconnected front), and the
/// final feasible set of the median-IGD run of each algorithm
/// ([`BenchmarkReport::median_igd_run`]). `None` for a problem that does not have two
/// objectives.
///
/// # Errors
/// [`crate::MissionError::Moo`] for a problem not in the registry; drawing errors.
pub fn benchmark_front_svg(report: &BenchmarkReport, problem: &str) -> Result<Option<String>> {
    let reference =
        skyfront_moo::problems::by_name(problem)?.reference_front(report.reference_points)?;
    if reference.first().is_none_or(|p| p.len() != 2) {
        return Ok(None);
    }
    let mut points: Vec<&[f64]> = reference.iter().map(Vec::as_slice).collect();
    let chosen: Vec<(AlgorithmKind, &RunRecord)> = report
        .algorithms
        .iter()
        .filter_map(|&a| report.median_igd_run(problem, a).map(|r| (a, r)))
        .collect();
    for (_, r) in &chosen {
        points.extend(r.front.iter().map(Vec::as_slice));
    }
    let range = |k: usize| {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        let pad = 0.05 * (hi - lo).max(1e-9);
        (lo - pad)..(hi + pad)
    };
    let caption = format!(
        "{problem}: median-IGD run of each algorithm ({} evaluations)",
        report.evaluations
    );
    picture(&caption, 60, |mut builder| {
        let mut chart = builder.build_cartesian_2d(range(0), range(1))?;
        chart.configure_mesh().x_desc("f1").y_desc("f2").draw()?;
        // The reference front as a grey polyline, broken where consecutive samples are far
        // apart (a gap of a disconnected front), thinned to about 800 vertices.
        let stride = reference.len().div_ceil(800).max(1);
        let thinned: Vec<(f64, f64)> = reference
            .iter()
            .step_by(stride)
            .map(|p| (p[0], p[1]))
            .collect();
        let gap = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
        let mut steps: Vec<f64> = thinned.windows(2).map(|w| gap(w[0], w[1])).collect();
        steps.sort_by(f64::total_cmp);
        let typical = steps.get(steps.len() / 2).copied().unwrap_or(0.0);
        let grey = RGBColor(150, 150, 150);
        let mut piece_start = 0;
        for end in 1..=thinned.len() {
            let breaks =
                end == thinned.len() || gap(thinned[end - 1], thinned[end]) > 10.0 * typical;
            if breaks {
                let series = chart.draw_series(LineSeries::new(
                    thinned[piece_start..end].iter().copied(),
                    grey.stroke_width(3),
                ))?;
                if piece_start == 0 {
                    series.label("true front").legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(3))
                    });
                }
                piece_start = end;
            }
        }
        for (index, (algorithm, run)) in chosen.iter().enumerate() {
            let color = STYLES[index % STYLES.len()];
            let label = format!(
                "{} (run {}, IGD {})",
                algorithm.name(),
                run.run,
                format_statistic(run.indicators.igd)
            );
            if index % 2 == 0 {
                chart
                    .draw_series(
                        run.front
                            .iter()
                            .map(|p| Circle::new((p[0], p[1]), 4, color.stroke_width(2))),
                    )?
                    .label(label)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.stroke_width(2)));
            } else {
                chart
                    .draw_series(
                        run.front
                            .iter()
                            .map(|p| Cross::new((p[0], p[1]), 4, color.stroke_width(2))),
                    )?
                    .label(label)
                    .legend(move |(x, y)| Cross::new((x + 10, y), 4, color.stroke_width(2)));
            }
        }
        legend(&mut chart)
    })
    .map(Some)
}

/// Draws `PROBLEM-gd-vs-k.svg` of `problem`: section (c)'s mean GD against k on log-log axes,
/// one line per algorithm, with a `1 / sqrt(k)` line through the first algorithm's first point
/// (the GD of sets of equal quality). `None` when the report has no positive mean GD of a set
/// size for `problem`.
///
/// # Errors
/// Drawing errors.
pub fn benchmark_set_size_svg(report: &BenchmarkReport, problem: &str) -> Result<Option<String>> {
    let series: Vec<(AlgorithmKind, Vec<(f64, f64)>)> = report
        .algorithms
        .iter()
        .map(|&a| {
            let points = report
                .set_size_summaries
                .iter()
                .filter(|s| s.problem == problem && s.algorithm == a)
                .filter_map(|s| s.gd.as_ref().map(|g| (s.set_size as f64, g.mean)))
                .filter(|&(_, gd)| gd > 0.0)
                .collect();
            (a, points)
        })
        .collect();
    let reference: Vec<(f64, f64)> = series
        .first()
        .and_then(|(_, points)| points.first().copied().map(|first| (first, points)))
        .map(|((k0, gd0), points)| {
            points
                .iter()
                .map(|&(k, _)| (k, gd0 * (k0 / k).sqrt()))
                .collect()
        })
        .unwrap_or_default();
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|(_, p)| p.iter().copied())
        .chain(reference.iter().copied())
        .collect();
    if all.is_empty() {
        return Ok(None);
    }
    let (k_low, k_high) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let (g_low, g_high) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    let caption = format!(
        "{problem}: mean GD (Definition 18) against the set size k ({} runs)",
        report.runs
    );
    picture(&caption, 70, |mut builder| {
        let mut chart = builder.build_cartesian_2d(
            ((k_low * 0.8)..(k_high * 1.25)).log_scale(),
            ((g_low * 0.7)..(g_high * 1.4)).log_scale(),
        )?;
        chart
            .configure_mesh()
            .x_desc("k (reserve capacity / population)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc("mean GD")
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .draw()?;
        for (index, (algorithm, points)) in series.iter().enumerate() {
            let color = STYLES[index % STYLES.len()];
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(algorithm.name())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        }
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(DashedLineSeries::new(
                reference.iter().copied(),
                6,
                4,
                grey.stroke_width(1),
            ))?
            .label("1 / sqrt(k) through the first point")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(1)));
        legend(&mut chart)
    })
    .map(Some)
}

/// An 800 x 600 SVG picture with `caption` on top: `draw` builds its chart on the builder
/// (margins set, `y_label_area` pixels for the y labels) and draws into it.
fn picture(
    caption: &str,
    y_label_area: u32,
    draw: impl FnOnce(ChartBuilder<'_, '_, SVGBackend<'_>>) -> Result<()>,
) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 600)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(caption, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(y_label_area);
        draw(builder)?;
        root.present()?;
    }
    Ok(crate::output::mark_svg(super::xml_safe(svg)))
}

/// The legend of a benchmark picture: upper right, on a translucent white box, black border.
fn legend<'a, CT>(chart: &mut ChartContext<'a, SVGBackend<'a>, CT>) -> Result<()>
where
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

/// Writes [`benchmark_front_svg`] to `writer`; returns whether there was a picture to write.
///
/// # Errors
/// As [`benchmark_front_svg`], and writing errors.
pub fn write_benchmark_front_svg(
    report: &BenchmarkReport,
    problem: &str,
    writer: impl Write,
) -> Result<bool> {
    benchmark_front_svg(report, problem)?
        .map(|svg| super::write_svg(&svg, writer))
        .transpose()
        .map(|written| written.is_some())
}

/// Writes [`benchmark_set_size_svg`] to `writer`; returns whether there was a picture to write.
///
/// # Errors
/// As [`benchmark_set_size_svg`], and writing errors.
pub fn write_benchmark_set_size_svg(
    report: &BenchmarkReport,
    problem: &str,
    writer: impl Write,
) -> Result<bool> {
    benchmark_set_size_svg(report, problem)?
        .map(|svg| super::write_svg(&svg, writer))
        .transpose()
        .map(|written| written.is_some())
}

#[cfg(test)]
mod tests {
    use super::*;
    use skyfront_moo::benchmark::{self, BenchmarkConfig};

    fn tiny(problems: &[&str]) -> BenchmarkReport {
        let config = BenchmarkConfig {
            problems: problems.iter().map(|&p| p.to_owned()).collect(),
            runs: 2,
            evaluations: 400,
            population: 20,
            reserve: 30,
            set_sizes: vec![10, 20],
            reference_points: 200,
            ..BenchmarkConfig::default()
        };
        benchmark::run(&config, &|_| {}).unwrap()
    }

    #[test]
    fn the_front_picture_shows_the_true_front_and_both_median_runs() {
        let report = tiny(&["bnh"]);
        let svg = benchmark_front_svg(&report, "bnh").unwrap().unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("true front"));
        for algorithm in AlgorithmKind::ALL {
            let run = report.median_igd_run("bnh", algorithm).unwrap();
            let label = format!(
                "{} (run {}, IGD {})",
                algorithm.name(),
                run.run,
                format_statistic(run.indicators.igd)
            );
            assert!(svg.contains(&label), "{label}");
        }
        let mut bytes = Vec::new();
        assert!(write_benchmark_front_svg(&report, "bnh", &mut bytes).unwrap());
        assert_eq!(bytes, svg.as_bytes());
    }

    #[test]
    fn the_set_size_picture_has_its_guide_line_and_is_skipped_without_sizes() {
        let mut report = tiny(&["bnh"]);
        let svg = benchmark_set_size_svg(&report, "bnh").unwrap().unwrap();
        assert!(svg.contains("1 / sqrt(k)"));
        assert!(svg.contains("mean GD"));
        report.set_size_summaries.clear();
        assert!(benchmark_set_size_svg(&report, "bnh").unwrap().is_none());
        let mut bytes = Vec::new();
        assert!(!write_benchmark_set_size_svg(&report, "bnh", &mut bytes).unwrap());
        assert!(bytes.is_empty());
    }

    #[test]
    fn a_three_objective_problem_has_no_front_picture_and_an_unknown_one_is_an_error() {
        let mut report = tiny(&["bnh"]);
        report.problems = vec!["dtlz2".into()];
        assert!(benchmark_front_svg(&report, "dtlz2").unwrap().is_none());
        assert!(benchmark_front_svg(&report, "nope").is_err());
    }
}
