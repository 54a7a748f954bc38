//! `skyfront dem info FILE`: the figures of a DEM to check before planning over it.

use std::path::PathBuf;

use anyhow::Context as _;
use skyfront_geometry::{Crs, DemInfo, LengthUnit, dem_info};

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
    /// The unit of the file's heights.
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
        e.x_min, e.x_max, e.y_min, e.y_max
    );
    if let Some(w) = &info.wgs84_extent {
        out += &format!(
            "wgs84       lon [{:.6}, {:.6}]  lat [{:.6}, {:.6}]\n",
            w.x_min, w.x_max, w.y_min, w.y_max
        );
    }
    out += &format!(
        "cell        {} x {} ({:.3} m x {:.3} m at the centre)\n",
        info.cell_size[0], info.cell_size[1], info.cell_size_metres[0], info.cell_size_metres[1]
    );
    out += &format!(
        "heights     min {} {unit}, mean {:.3} {unit}, max {} {unit}\n",
        info.min_height, info.mean_height, info.max_height
    );
    out += &format!("no data     {} cells\n", info.no_data_count);
    let d = &info.data_extent;
    out += &format!(
        "data        x [{}, {}]  y [{}, {}]\n",
        d.x_min, d.x_max, d.y_min, d.y_max
    );
    if let Some(w) = &info.data_wgs84_extent {
        out += &format!(
            "data wgs84  lon [{:.6}, {:.6}]  lat [{:.6}, {:.6}]\n",
            w.x_min, w.x_max, w.y_min, w.y_max
        );
    }
    out
}
