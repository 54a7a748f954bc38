//! `skyfront dem info FILE`: the figures of a DEM to check before planning over it.

use std::path::PathBuf;

use anyhow::Context as _;
use skyfront_geometry::{Crs, DemInfo, LengthUnit, dem_info, short_number as short};

/// Options of `skyfront dem`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub command: Command,
}

/// The `dem` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Extent (file CRS and WGS84), CRS, size, cell size in metres, heights, no-data count.
    Info(InfoArgs),
}

/// The height units a DEM file may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Unit {
    /// Metres (the usual unit of DEMs).
    Metre,
    /// Kilometres.
    Kilometre,
    /// International feet.
    Foot,
}

/// Options of `skyfront dem info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// The DEM: an ESRI ASCII grid (`.asc`, with its `.prj` if any) or a GeoTIFF.
    pub file: PathBuf,
    /// The CRS when the file does not state it, e.g. `EPSG:4326`.
    #[arg(long)]
    pub crs: Option<String>,
    /// The unit of the file's heights, and of its coordinates when it has no CRS (a planar
    /// grid, read as a scenario's `terrain.unit` reads it).
    #[arg(long, value_enum, default_value_t = Unit::Metre)]
    pub unit: Unit,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let Command::Info(args) = args.command;
    let crs = args
        .crs
        .as_deref()
        .map(str::parse::<Crs>)
        .transpose()
        .context("--crs")?;
    let unit = match args.unit {
        Unit::Metre => LengthUnit::Metre,
        Unit::Kilometre => LengthUnit::Kilometre,
        Unit::Foot => LengthUnit::Foot,
    };
    let info = dem_info(&args.file, unit, crs).map_err(|error| {
        // The readers' errors name the file; others get it in front.
        let shown = args.file.display().to_string();
        let error = anyhow::Error::from(error);
        if format!("{error:#}").contains(&shown) {
            error
        } else {
            error.context(format!("dem file {shown}"))
        }
    })?;
    if args.json {
        crate::stdout::print(&format!("{}\n", serde_json::to_string_pretty(&info)?))
    } else {
        crate::stdout::print_for_terminal(&text(&args.file, &info, unit))
    }
}

/// An ordinary magnitude to three decimals, a huge or tiny one in short form (`1e308`, not its
/// 309 digits).
fn three_places(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude == 0.0 || (1e-4..1e9).contains(&magnitude) {
        format!("{value:.3}")
    } else {
        short(value)
    }
}

fn text(file: &std::path::Path, info: &DemInfo, unit: LengthUnit) -> String {
    let unit = match unit {
        LengthUnit::Kilometre => "km",
        LengthUnit::Foot => "ft",
        _ => "m",
    };
    let e = &info.extent;
    let mut out = format!("file        {}\n", file.display());
    match (info.crs, &info.crs_name) {
        (Some(crs), Some(name)) => out += &format!("crs         {crs} ({name})\n"),
        _ => out += "crs         none (a planar grid: give --crs, a .prj or GeoKeys)\n",
    }
    out += &format!(
        "size        {} columns x {} rows\n",
        info.columns, info.rows
    );
    out += &format!(
        "extent      x [{}, {}]  y [{}, {}]\n",
        short(e.x_min),
        short(e.x_max),
        short(e.y_min),
        short(e.y_max)
    );
    if let Some(w) = &info.wgs84_extent {
        out += &format!(
            "wgs84       lon [{:.6}, {:.6}]  lat [{:.6}, {:.6}]\n",
            w.x_min, w.x_max, w.y_min, w.y_max
        );
    }
    out += &format!(
        "cell        {} x {} ({} m x {} m at the centre)\n",
        short(info.cell_size[0]),
        short(info.cell_size[1]),
        three_places(info.cell_size_metres[0]),
        three_places(info.cell_size_metres[1])
    );
    out += &format!(
        "heights     min {} {unit}, mean {} {unit}, max {} {unit}\n",
        short(info.min_height),
        three_places(info.mean_height),
        short(info.max_height)
    );
    out += &format!("no data     {} cells\n", info.no_data_count);
    let d = &info.data_extent;
    out += &format!(
        "data        x [{}, {}]  y [{}, {}]\n",
        short(d.x_min),
        short(d.x_max),
        short(d.y_min),
        short(d.y_max)
    );
    if let Some(w) = &info.data_wgs84_extent {
        out += &format!(
            "data wgs84  lon [{:.6}, {:.6}]  lat [{:.6}, {:.6}]\n",
            w.x_min, w.x_max, w.y_min, w.y_max
        );
    }
    out
}
