//! `skyfront`: the command-line tool of the skyfront workspace.
//!
//! Each subcommand lives in its own module with its own clap `Args` struct and a `run` function.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use clap::{Parser, Subcommand};

mod bench;
mod checks;
mod dem;
mod eval;
mod interrupt;
mod optimize;
mod plan;
mod scenario;
mod stdout;

/// Multi-objective UAV trajectory planning under uncertainty.
#[derive(Debug, Parser)]
#[command(name = "skyfront", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Optimise a test problem and write its feasible non-dominated set as CSV.
    Optimize(optimize::Args),
    /// Compare BB-CMOPSO with NSGA-II on BNH and OSY (the paper's Table 1, and more).
    Bench(bench::Args),
    /// Plan UAV trajectories on a scenario: Pareto set, chosen trajectories, files and pictures.
    Plan(plan::Args),
    /// Evaluate one trajectory of a scenario and print objectives and constraints as JSON.
    Eval(eval::Args),
    /// Print a built-in scenario (TOML by default), ready to edit.
    Scenario(scenario::Args),
    /// Inspect a DEM file: extent, CRS, size, cell size, heights.
    Dem(dem::Args),
}

fn main() -> std::process::ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => return parse_failure(&error),
    };
    #[cfg(unix)]
    remove_staging_on_signals();
    #[cfg(unix)]
    fail_writes_past_the_file_size_limit();
    let result = match cli.command {
        Command::Optimize(args) => optimize::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Scenario(args) => scenario::run(args),
        Command::Dem(args) => dem::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // The reader closed the pipe (`skyfront eval ... | head -1`): end quietly, as Unix
        // tools do.
        Err(error) if stdout::is_broken_pipe(&error) => std::process::ExitCode::SUCCESS,
        // A checkpointed plan stopped by a signal: said, and the status the signal gives.
        Err(error) if error.is::<interrupt::Interrupted>() => {
            stdout::eprint(&format!("{error}\n"));
            let signal = error
                .downcast_ref::<interrupt::Interrupted>()
                .map_or(2, |stop| stop.signal);
            // Ended by the signal, as without a checkpoint (a shell loop sees the Ctrl-C).
            #[cfg(unix)]
            let _ = signal_hook::low_level::emulate_default_handler(signal);
            std::process::ExitCode::from(u8::try_from(128 + signal).unwrap_or(1))
        }
        Err(error) => {
            // A standard error that cannot be written (`2>/dev/full`, a closed pipe) changes
            // nothing: the exit status still says the command failed.
            stdout::eprint(&format!("error: {}\n", one_line(&error)));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The end of a command line that did not parse into a command: `--help` and `--version`
/// printed through [`stdout::print`] (clap's own printing ignores a full disk, so `skyfront
/// --help > /dev/full` exited 0 with nothing written), a usage error as clap formats it, on
/// standard error with clap's exit code 2.
fn parse_failure(error: &clap::Error) -> std::process::ExitCode {
    use clap::error::ErrorKind;
    match error.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            match stdout::print(&error.render().to_string()) {
                Ok(()) => std::process::ExitCode::SUCCESS,
                Err(error) if stdout::is_broken_pipe(&error) => std::process::ExitCode::SUCCESS,
                Err(error) => {
                    stdout::eprint(&format!("error: {}\n", one_line(&error)));
                    std::process::ExitCode::FAILURE
                }
            }
        }
        _ => {
            stdout::eprint(&error.render().to_string());
            std::process::ExitCode::from(2)
        }
    }
}

/// Catches SIGXFSZ, so that a write past the file size limit (`ulimit -f`) fails with `EFBIG`
/// ("File too large") instead of killing the process: the write's error is then reported as
/// any other, and the temporary file of the write is removed (`write_atomically`). Without
/// the handler (it cannot be installed) the signal keeps its default action.
#[cfg(unix)]
fn fail_writes_past_the_file_size_limit() {
    let caught = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    drop(signal_hook::flag::register(
        signal_hook::consts::SIGXFSZ,
        caught,
    ));
}

/// On SIGINT, SIGTERM or SIGHUP, removes the staging folders of the output folders being
/// written (`skyfront_mission::output::remove_staged_dirs`, which first lets a swap under way
/// finish, so the output folder is whole, old or new) and the temporary files of the single
/// files being written (`skyfront_moo::remove_temporary_files`: checkpoints, `optimize
/// --output`), and then ends as the signal would have
/// (the shell sees 128 + the signal's number). The first signal during a checkpointed `plan`
/// only asks it to stop after the generation under way and write its checkpoint
/// ([`interrupt`]); a second one ends the process so. Without a handler thread (it cannot be
/// started), the signals keep their default action and a stale staging folder is removed by
/// the next run instead.
#[cfg(unix)]
fn remove_staging_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let spawned = std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            for signal in signals.forever() {
                if interrupt::take(signal) {
                    stdout::eprint(
                        "\nstopping after this generation to write its checkpoint (signal again to stop now)\n",
                    );
                    continue;
                }
                skyfront_mission::output::remove_staged_dirs();
                skyfront_moo::remove_temporary_files();
                let _ = signal_hook::low_level::emulate_default_handler(signal);
                std::process::exit(128 + signal);
            }
        });
    drop(spawned);
}

/// An error as one line: the chain joined by ": " (as `{:#}` does), with the source snippets
/// some parsers add (TOML's `  |` lines) left out, the remaining lines joined, a cause that
/// repeats the text before it left out (`i/o error on f: No such file (os error 2)` is not
/// followed by `No such file (os error 2)` again), and control characters escaped (a scenario
/// name cannot drive the terminal).
fn one_line(error: &anyhow::Error) -> String {
    let is_snippet = |line: &str| {
        let rest = line
            .trim_start()
            .trim_start_matches(|c: char| c.is_ascii_digit());
        rest.trim_start().starts_with('|')
    };
    let mut parts: Vec<String> = Vec::new();
    for cause in error.chain() {
        let text = cause
            .to_string()
            .lines()
            .filter(|line| !line.trim().is_empty() && !is_snippet(line))
            .map(str::trim)
            .collect::<Vec<_>>()
            .join(": ");
        if text.is_empty() || parts.last().is_some_and(|last| last.ends_with(&text)) {
            continue;
        }
        parts.push(excerpt(text));
    }
    // The parts have no line break left: every control character is escaped.
    stdout::escape_controls(&parts.join(": "))
}

/// The longest cause of an error printed whole (characters): a longer one (a message that
/// quotes a whole file, a path of thousands of characters) keeps its first
/// [`MAX_CAUSE_HEAD`] and last [`MAX_CAUSE_TAIL`] characters, saying how many were left out
/// between them: the end of a message is where it says the way out.
const MAX_CAUSE_CHARS: usize = 400;
/// The characters kept from the start of a cut cause.
const MAX_CAUSE_HEAD: usize = 250;
/// The characters kept from the end of a cut cause.
const MAX_CAUSE_TAIL: usize = 150;

/// `text`, or its first [`MAX_CAUSE_HEAD`] and last [`MAX_CAUSE_TAIL`] characters around a
/// note of how many were left out.
fn excerpt(text: String) -> String {
    let total = text.chars().count();
    if total <= MAX_CAUSE_CHARS {
        return text;
    }
    let head: String = text.chars().take(MAX_CAUSE_HEAD).collect();
    let tail: String = text.chars().skip(total - MAX_CAUSE_TAIL).collect();
    format!(
        "{head} ... ({} characters left out) ... {tail}",
        total - MAX_CAUSE_HEAD - MAX_CAUSE_TAIL
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_become_one_line_without_source_snippets() {
        let parse: Result<toml::Table, _> = toml::from_str("nodes = [1,\n");
        let error = anyhow::Error::from(parse.unwrap_err()).context("scenario file s.toml");
        let line = one_line(&error);
        assert!(!line.contains('\n'), "{line}");
        assert!(
            line.starts_with("scenario file s.toml: TOML parse error at line 1"),
            "{line}"
        );
        assert!(line.contains("unclosed array"), "{line}");
        assert!(!line.contains("nodes = [1,"), "{line}");
    }

    #[test]
    fn a_cause_quoting_a_whole_file_is_cut_to_an_excerpt() {
        let error = anyhow::anyhow!("bad text {}: the way out", "x".repeat(1 << 20))
            .context("dem file d.asc");
        let line = one_line(&error);
        assert!(line.len() < 500, "{} bytes", line.len());
        assert!(line.starts_with("dem file d.asc: bad text xxx"), "{line}");
        // The end, where a message says how to fix it, is kept (QA of 2026-12-25).
        assert!(
            line.contains(" ... (1048198 characters left out) ... xxx"),
            "{line}"
        );
        assert!(line.ends_with("xxx: the way out"), "{line}");
    }

    #[test]
    fn repeated_causes_are_left_out_and_control_characters_escaped() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let error = anyhow::Error::from(skyfront_geometry::Error::Io {
            path: Some("f".into()),
            source: io,
        })
        .context("scenario file f");
        assert_eq!(
            one_line(&error),
            "scenario file f: i/o error on f: no such file"
        );
        let error = anyhow::anyhow!("name \u{1b}[31mred");
        assert_eq!(one_line(&error), "name \\u{1b}[31mred");
    }
}
