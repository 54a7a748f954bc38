//! The pictures of a plan (feature `plot`), drawn with plotters as SVG: each as a string
//! (`map_svg`, ...) or into any writer (`write_map_svg`, ...).
//!
//! - `map.svg` ([`map_svg`]): shaded-relief terrain with a colour bar, the threats with their
//!   uncertain extents, the Pareto trajectories (faint) and the chosen ones (bold);
//! - `front.svg` ([`front_svg`]): two panels, the six objectives as parallel coordinates and
//!   E f1 against E f3;
//! - `profile.svg` ([`profile_svg`]): the altitude profile of each chosen trajectory over the
//!   terrain under it, with the minimum-clearance line;
//! - `convergence.svg` ([`convergence_svg`]): the front's size and hypervolume against the
//!   generation;
//! - for a benchmark report ([`skyfront_moo::benchmark`], `skyfront bench`):
//!   `PROBLEM.svg` ([`benchmark_front_svg`]) and `PROBLEM-gd-vs-k.svg`
//!   ([`benchmark_set_size_svg`]).
//!
//! The SVG backend has no font metrics here (plotters' font features are off), so text sizes
//! are estimates; layouts keep generous margins for that reason.

mod benchmark;
mod convergence;
mod front;
mod map;
mod profile;

pub use benchmark::{
    benchmark_front_svg, benchmark_set_size_svg, write_benchmark_front_svg,
    write_benchmark_set_size_svg,
};
pub use convergence::convergence_svg;
pub use front::front_svg;
pub use map::map_svg;
pub use profile::profile_svg;

use std::io::Write;

use plotters::style::RGBColor;

use crate::error::Result;
use crate::result::PlanResult;

/// `svg` with every character XML 1.0 does not allow in a document (the control characters
/// but tab, line feed and carriage return; U+FFFE, U+FFFF) written as its Rust escape
/// (`\u{1b}`), so that a scenario name, label or unit from a file cannot make a picture that
/// no SVG reader opens (nor drive a terminal that prints it). plotters escapes `<`, `&` and
/// quotes itself.
pub(crate) fn xml_safe(svg: String) -> String {
    let allowed = |c: char| {
        matches!(c, '\t' | '\n' | '\r') || !(c.is_control() || c == '\u{fffe}' || c == '\u{ffff}')
    };
    if svg.chars().all(allowed) {
        return svg;
    }
    svg.chars()
        .map(|c| {
            if allowed(c) {
                c.to_string()
            } else {
                c.escape_unicode().to_string()
            }
        })
        .collect()
}

fn write_svg(svg: &str, mut writer: impl Write) -> Result<()> {
    writer.write_all(svg.as_bytes())?;
    writer.flush()?;
    Ok(())
}

/// Writes `map.svg` ([`map_svg`]) to `writer`.
///
/// # Errors
/// Drawing or writing errors.
pub fn write_map_svg(result: &PlanResult, writer: impl Write) -> Result<()> {
    write_svg(&map_svg(result)?, writer)
}

/// Writes `front.svg` ([`front_svg`]) to `writer`.
///
/// # Errors
/// Drawing or writing errors.
pub fn write_front_svg(result: &PlanResult, writer: impl Write) -> Result<()> {
    write_svg(&front_svg(result)?, writer)
}

/// Writes `profile.svg` ([`profile_svg`]) to `writer`.
///
/// # Errors
/// Drawing or writing errors.
pub fn write_profile_svg(result: &PlanResult, writer: impl Write) -> Result<()> {
    write_svg(&profile_svg(result)?, writer)
}

/// Writes `convergence.svg` ([`convergence_svg`]) to `writer`.
///
/// # Errors
/// Drawing or writing errors.
pub fn write_convergence_svg(result: &PlanResult, writer: impl Write) -> Result<()> {
    write_svg(&convergence_svg(result)?, writer)
}

/// Font family of every text.
pub(crate) const FONT: &str = "sans-serif";

/// Draws a chart's legend in the style every picture shares: upper right, on a translucent
/// white box with a grey border, labels in [`FONT`] at `font_size`.
pub(crate) fn draw_legend<'a, CT>(
    chart: &mut plotters::chart::ChartContext<'a, plotters::prelude::SVGBackend<'a>, CT>,
    font_size: u32,
) -> crate::error::Result<()>
where
    CT: plotters::coord::CoordTranslate,
{
    use plotters::prelude::*;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .margin(4)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT, font_size))
        .draw()?;
    Ok(())
}

/// Colours of the chosen trajectories, in the order of the distinct choices; chosen to stand
/// out on the terrain colours and from the threat colours.
pub(crate) const CHOICE_COLOURS: [RGBColor; 6] = [
    RGBColor(31, 95, 214),
    RGBColor(255, 127, 0),
    RGBColor(231, 41, 138),
    RGBColor(0, 176, 176),
    RGBColor(240, 190, 0),
    RGBColor(150, 60, 230),
];

/// Colour of the `k`-th distinct chosen trajectory.
pub(crate) fn choice_colour(k: usize) -> RGBColor {
    CHOICE_COLOURS[k % CHOICE_COLOURS.len()]
}

/// Colour stops of the terrain colour map, low to high: green lowlands, yellow-tan hills,
/// brown mountains, white summits.
const TERRAIN_STOPS: [(f64, [f64; 3]); 6] = [
    (0.0, [96.0, 153.0, 96.0]),
    (0.25, [158.0, 190.0, 110.0]),
    (0.5, [222.0, 210.0, 140.0]),
    (0.7, [196.0, 160.0, 110.0]),
    (0.88, [150.0, 115.0, 90.0]),
    (1.0, [245.0, 245.0, 245.0]),
];

/// The terrain colour at relative height `t` in [0, 1] (clamped), scaled by `light` (1 = as is).
pub(crate) fn terrain_colour(t: f64, light: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut colour = TERRAIN_STOPS[TERRAIN_STOPS.len() - 1].1;
    for pair in TERRAIN_STOPS.windows(2) {
        let (t0, c0) = pair[0];
        let (t1, c1) = pair[1];
        if t <= t1 {
            let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
            colour = [
                c0[0] + s * (c1[0] - c0[0]),
                c0[1] + s * (c1[1] - c0[1]),
                c0[2] + s * (c1[2] - c0[2]),
            ];
            break;
        }
    }
    let channel = |v: f64| (v * light).round().clamp(0.0, 255.0) as u8;
    RGBColor(channel(colour[0]), channel(colour[1]), channel(colour[2]))
}

/// Tick label of a number: few digits, no trailing noise.
pub(crate) fn tick_label(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude != 0.0 && !(1e-3..1e5).contains(&magnitude) {
        format!("{value:.2e}")
    } else if magnitude >= 100.0 {
        format!("{value:.0}")
    } else if magnitude >= 10.0 {
        format!("{value:.1}")
    } else {
        format!("{value:.2}")
    }
}

/// A range `(low, high)` widened so it is never empty and padded by `pad` of its width.
pub(crate) fn padded_range(low: f64, high: f64, pad: f64) -> (f64, f64) {
    if !(low.is_finite() && high.is_finite()) {
        return (0.0, 1.0);
    }
    let width = high - low;
    if width <= f64::EPSILON * low.abs().max(1.0) {
        let half = (low.abs() * 0.05).max(0.5);
        return (low - half, high + half);
    }
    (low - pad * width, high + pad * width)
}

/// The smallest and largest finite value of `values`, if any.
pub(crate) fn finite_min_max(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |range, v| match range {
            None => Some((v, v)),
            Some((low, high)) => Some((low.min(v), high.max(v))),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_from_files_cannot_break_the_pictures() {
        let mut report = crate::sample::sample_result(30, false);
        report.scenario_name = "evil\u{1b}[31m <b>&\"name\u{7}\u{fffe}".into();
        for svg in [
            map_svg(&report).unwrap(),
            front_svg(&report).unwrap(),
            profile_svg(&report).unwrap(),
            convergence_svg(&report).unwrap(),
        ] {
            assert!(
                svg.chars()
                    .all(|c| matches!(c, '\t' | '\n' | '\r') || !c.is_control()),
                "a control character reached the SVG"
            );
            assert!(!svg.contains('\u{fffe}'));
            assert!(!svg.contains("<b>"), "markup from the name reached the SVG");
        }
        let map = map_svg(&report).unwrap();
        assert!(
            map.contains("evil\\u{1b}[31m &lt;b&gt;&amp;"),
            "the name is not shown escaped"
        );
        assert_eq!(xml_safe("plain <svg/>".into()), "plain <svg/>");
    }

    #[test]
    fn terrain_colour_hits_its_stops_and_clamps() {
        assert_eq!(terrain_colour(0.0, 1.0), RGBColor(96, 153, 96));
        assert_eq!(terrain_colour(1.0, 1.0), RGBColor(245, 245, 245));
        assert_eq!(terrain_colour(-3.0, 1.0), terrain_colour(0.0, 1.0));
        assert_eq!(terrain_colour(f64::NAN, 1.0), terrain_colour(0.0, 1.0));
        // Halfway between the stops at 0.0 and 0.25.
        assert_eq!(terrain_colour(0.125, 1.0), RGBColor(127, 172, 103));
        assert_eq!(terrain_colour(1.0, 0.5), RGBColor(123, 123, 123));
    }

    #[test]
    fn padded_range_is_never_empty() {
        let (low, high) = padded_range(3.0, 3.0, 0.1);
        assert!(low < 3.0 && high > 3.0);
        assert_eq!(padded_range(0.0, 10.0, 0.1), (-1.0, 11.0));
        assert_eq!(padded_range(f64::NAN, 1.0, 0.1), (0.0, 1.0));
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(1234.5678), "1235");
        assert_eq!(tick_label(12.345), "12.3");
        assert_eq!(tick_label(0.5), "0.50");
        assert_eq!(tick_label(123456789.0), "1.23e8");
    }
}
