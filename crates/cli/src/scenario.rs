//! `skyfront scenario paper`: print a built-in scenario, ready to edit and to pass to
//! `skyfront eval` or `skyfront plan`.

/// The built-in scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BuiltIn {
    /// The paper's scenario (Tables 2 and 3, Section 6, with the project's readings).
    Paper,
}

/// The output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// TOML (the default).
    Toml,
    /// Pretty-printed JSON.
    Json,
}

/// Options of `skyfront scenario`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which scenario to print.
    #[arg(value_enum)]
    pub name: BuiltIn,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Toml)]
    pub format: Format,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenario = match args.name {
        BuiltIn::Paper => skyfront_trajectory::Scenario::paper(),
    };
    let text = match args.format {
        Format::Toml => scenario.to_toml_string()?,
        Format::Json => scenario.to_json_string()?,
    };
    let newline = if text.ends_with('\n') { "" } else { "\n" };
    crate::stdout::print(&format!("{text}{newline}"))
}
