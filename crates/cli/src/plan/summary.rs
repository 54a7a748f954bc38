//! The summary `skyfront plan` prints on stdout: the run, a table like the paper's Table 4 and
//! the chosen trajectories.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Duration;

use skyfront_mission::build::spread_indices;
use skyfront_mission::{FlightOutcome, OBJECTIVE_NAMES, PlanResult};

/// Rows of the Table-4-like table.
const TABLE_ROWS: usize = 10;

fn objective_header(out: &mut String, first: &str, width: usize) {
    let _ = write!(out, "{first:>width$}");
    for name in OBJECTIVE_NAMES {
        let _ = write!(out, " {name:>10}");
    }
    out.push('\n');
}

fn objective_row(out: &mut String, first: &str, width: usize, objectives: &[f64; 6]) {
    let _ = write!(out, "{first:>width$}");
    for value in objectives {
        let _ = write!(out, " {value:>10.3}");
    }
    out.push('\n');
}

/// Wall times of a run.
#[derive(Debug, Clone, Copy)]
pub struct Timings {
    /// The optimiser's run (initial population included).
    pub optimisation: Duration,
    /// The whole command: reading, optimising, post-processing, writing.
    pub total: Duration,
}

/// The missions of the chosen trajectories: length, flight time at the cruise speed, highest
/// and lowest altitude above the ground, or why one is refused.
fn missions(out: &mut String, report: &PlanResult) {
    if report.flights.is_empty() {
        return;
    }
    let m = &report.mission;
    let _ = writeln!(
        out,
        "Missions ({}, {}, cruise {} m/s):",
        m.vehicle.label(),
        m.firmware.label(),
        m.cruise_speed
    );
    for flight in &report.flights {
        match &flight.outcome {
            FlightOutcome::Flyable(f) => {
                let _ = writeln!(
                    out,
                    "  {} (#{}): {:.2} km, {:.1} min, {:.0} to {:.0} m above the ground",
                    flight.label,
                    flight.index,
                    f.length_m / 1000.0,
                    f.flight_time_s / 60.0,
                    f.lowest_above_ground_m,
                    f.highest_above_ground_m
                );
            }
            FlightOutcome::Refused { reason } => {
                let _ = writeln!(
                    out,
                    "  {} (#{}): refused, no mission file written: {reason}",
                    flight.label, flight.index
                );
            }
        }
    }
    out.push('\n');
}

/// Which altitude check planned, and what the check of every trajectory against the terrain
/// as the user gave it found.
fn terrain_lines(out: &mut String, report: &PlanResult) {
    let Some(v) = &report.verification else {
        return;
    };
    let check = match v.altitude_check.as_str() {
        "sampled" => "sampled (the paper's k + 1 points a segment; not a safety check)",
        "exact" => "exact (every terrain cell each segment crosses)",
        other => other,
    };
    let _ = writeln!(out, "altitude check: {check}");
    let lowest = v.margins_m.iter().copied().fold(f64::INFINITY, f64::min);
    let below = (0..v.margins_m.len()).filter(|&i| !v.passes(i)).count();
    let _ = writeln!(
        out,
        "terrain verification: {}, every {:.1} m along each segment: smallest margin {lowest:.2} m \
         (required {:.2} m), {below} of {} trajectories below it",
        v.reference,
        v.step_m,
        v.required_m,
        v.margins_m.len()
    );
}

/// The summary text.
pub fn summary(report: &PlanResult, timings: Timings, out_dir: &Path, files: &[&str]) -> String {
    let settings = &report.settings;
    let threads = report.threads;
    let mut out = String::new();
    // The reserve sets are named only when they are not the population's size (the paper's
    // M_a = M, the default).
    let reserve = match settings.reserve {
        Some(r) if r.feasible == r.infeasible && r.feasible != settings.population => {
            format!(", reserve sets of {}", r.feasible)
        }
        Some(r) if r.feasible != r.infeasible => format!(
            ", reserve sets of {} (feasible) and {} (infeasible)",
            r.feasible, r.infeasible
        ),
        _ => String::new(),
    };
    let _ = writeln!(
        out,
        "skyfront plan: scenario \"{}\", {} with M = {}{reserve}, {} generations, seed {}, {} thread{}",
        report.scenario_name,
        settings.algorithm,
        settings.population,
        settings.generations,
        settings.seed,
        threads,
        if threads == 1 { "" } else { "s" }
    );
    let _ = writeln!(
        out,
        "run time {:.2} s (optimisation {:.2} s), {} evaluations, {} Pareto trajectories (all feasible)",
        timings.total.as_secs_f64(),
        timings.optimisation.as_secs_f64(),
        settings.evaluations,
        report.front.len()
    );
    if let Some(last) = report.convergence.last().and_then(|r| r.hypervolume) {
        let _ = writeln!(out, "final hypervolume (normalised) {last:.4}");
    }
    let map = &report.map;
    if !map.zones.is_empty() || map.ignored_zones > 0 {
        let _ = writeln!(
            out,
            "no-fly zones: {} in the planning space (no trajectory enters one), {} outside it ignored",
            map.zones.len(),
            map.ignored_zones
        );
    }
    terrain_lines(&mut out, report);
    out.push('\n');
    let shown = spread_indices(report.front.len(), TABLE_ROWS);
    let _ = writeln!(
        out,
        "{} of the Pareto trajectories, spread along E f1 (like the paper's Table 4):",
        shown.len()
    );
    objective_header(&mut out, "#", 5);
    for &index in &shown {
        objective_row(
            &mut out,
            &index.to_string(),
            5,
            &report.front[index].objectives,
        );
    }
    out.push('\n');
    let _ = writeln!(out, "Chosen trajectories:");
    objective_header(&mut out, "choice     #", 12);
    for choice in &report.choices {
        match choice.index {
            Some(index) => {
                let first = format!("{:<6} {:>5}", choice.label, index);
                objective_row(&mut out, &first, 12, &report.front[index].objectives);
            }
            None => {
                let _ = writeln!(out, "{:<12} none satisfies the bounds", choice.label);
            }
        }
    }
    for (index, labels) in report.distinct_chosen() {
        if let Some(margin) = report.terrain_margin(index) {
            let _ = writeln!(
                out,
                "  {labels}: terrain margin {margin:.2} m (trajectory {index})"
            );
        }
    }
    for (label, index, margin) in report.refused_missions() {
        let why = match margin {
            Some(m) => format!(
                "its smallest height above the terrain is {m:.2} m, below the required {:.2} m",
                report.verification.as_ref().map_or(0.0, |v| v.required_m)
            ),
            None => "it was not verified against the terrain".to_owned(),
        };
        let _ = writeln!(
            out,
            "  no mission_{label}.plan: trajectory {index} is not flyable ({why})"
        );
    }
    for choice in &report.choices {
        match choice.fitness {
            Some(fitness) => {
                let _ = writeln!(
                    out,
                    "  {}: {} (normalised fitness {fitness:.3})",
                    choice.label, choice.rule
                );
            }
            None => {
                let _ = writeln!(out, "  {}: {}", choice.label, choice.rule);
            }
        }
    }
    out.push('\n');
    missions(&mut out, report);
    let _ = writeln!(out, "wrote {}: {}", out_dir.display(), files.join(", "));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_lists_ten_rows_and_every_choice() {
        let mut scenario = skyfront_trajectory::Scenario::paper();
        scenario.nodes = 4;
        let config = skyfront_mission::PlanConfig {
            population: 40,
            generations: 21,
            threads: Some(2),
            ..Default::default()
        };
        let report =
            skyfront_mission::plan(&scenario, &config, |_| std::ops::ControlFlow::Continue(()))
                .unwrap();
        assert!(report.front.len() >= 10, "{}", report.front.len());
        let timings = Timings {
            optimisation: Duration::from_millis(1500),
            total: Duration::from_millis(2000),
        };
        let text = summary(&report, timings, Path::new("out"), &["a"]);
        assert!(text.contains("run time 2.00 s (optimisation 1.50 s)"));
        assert!(text.contains("2 threads"));
        assert!(text.contains("10 of the Pareto trajectories"));
        for label in ["7a", "7b", "7c", "8a", "8b", "8c"] {
            assert!(text.contains(&format!("\n  {label}: ")), "{text}");
        }
        assert!(
            text.contains("altitude check: sampled (the paper's"),
            "{text}"
        );
        assert!(
            text.contains(
                "terrain verification: the scenario's terrain grid (500 x 500 cells), every 50.0 m"
            ),
            "{text}"
        );
    }
}
