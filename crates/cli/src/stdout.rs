//! Standard output that reports its failures instead of panicking: `println!` panics on a
//! full disk (`> /dev/full`) and on a closed pipe (`| head -1`).
//!
//! Every command prints through [`print`]; `main` turns a closed pipe into a quiet, successful
//! exit (the reader chose to stop reading, as `head` does) and any other write error into the
//! usual one-line error.

use std::io::{self, Write};

use anyhow::Context as _;

/// Writes `text` to standard output and flushes it.
///
/// # Errors
/// The write or flush error (a full disk, a closed pipe), as "cannot write to standard output".
pub fn print(text: &str) -> anyhow::Result<()> {
    write_to(&mut io::stdout().lock(), text).context("cannot write to standard output")
}

/// [`print`] of text meant for a terminal, with every control character but the line break
/// escaped (`\u{1b}` for ESC): a scenario's name or a file name cannot move the cursor,
/// recolour or retitle the terminal.
///
/// # Errors
/// As [`print`].
pub fn print_for_terminal(text: &str) -> anyhow::Result<()> {
    print(&escape_controls(text))
}

/// Writes `text` to standard error, ignoring a failure (a full disk, a closed pipe): for
/// messages about the run, whose loss must not turn a result into a panic or an error.
pub fn eprint(text: &str) {
    let _ = write_to(&mut io::stderr().lock(), text);
}

/// `text` with its control characters other than `\n` escaped as Rust does (`\t`, `\u{1b}`).
pub fn escape_controls(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() && c != '\n' {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// Writes `text` to `out` and flushes it.
fn write_to(out: &mut impl Write, text: &str) -> io::Result<()> {
    out.write_all(text.as_bytes())?;
    out.flush()
}

/// Whether `error` comes from a closed pipe (`EPIPE`) anywhere in its chain.
pub fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<io::Error>()
            .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Closed;

    impl Write for Closed {
        fn write(&mut self, _: &[u8]) -> io::Result<usize> {
            Err(io::ErrorKind::BrokenPipe.into())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn control_characters_but_line_breaks_are_escaped() {
        assert_eq!(
            escape_controls("a\u{1b}[31mb\tc\nd\u{7}"),
            "a\\u{1b}[31mb\\tc\nd\\u{7}"
        );
    }

    #[test]
    fn a_closed_pipe_is_recognised_through_the_context() {
        let error = anyhow::Error::from(write_to(&mut Closed, "x").unwrap_err())
            .context("cannot write to standard output");
        assert!(is_broken_pipe(&error));
        assert!(!is_broken_pipe(&anyhow::anyhow!("other")));
    }
}
