//! Single-band GeoTIFF DEMs, read with the pure-Rust `tiff` crate.
//!
//! Supported: one gray band of int16 or float32 samples (also u8, i8, u16, u32, i32, f64),
//! stored in strips or tiles with any compression the `tiff` crate decodes; the geotransform
//! from `ModelPixelScaleTag` + `ModelTiepointTag` (or a `ModelTransformationTag` without
//! rotation), north-up or south-up; `GTRasterTypeGeoKey` PixelIsArea (default) or PixelIsPoint;
//! the `GDAL_NODATA` tag. NaN samples of a float DEM are no-data as well. The GeoKeys give the
//! coordinate reference system ([`GeoTiffInfo::crs`]): `GeographicTypeGeoKey` and
//! `ProjectedCSTypeGeoKey` codes that [`Crs::from_epsg`] knows, or a user-defined geographic
//! CRS on the WGS84 datum; anything else is [`Error::UnsupportedCrs`] naming it.

use std::io::{BufReader, Read, Seek};
use std::path::Path;

use nalgebra::Point2;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};
use tiff::ColorType;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use crate::crs::Crs;
use crate::error::{Error, Result};
use crate::grid::{GridSpec, HeightGrid, NanScan};
use crate::source::ReadOptions;

/// What a GeoTIFF file held, besides its heights.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct GeoTiffInfo {
    /// Image width in pixels.
    pub columns: usize,
    /// Image height in pixels.
    pub rows: usize,
    /// The sample type, e.g. `"i16"`, `"f32"`.
    pub sample_type: String,
    /// Whether the image is tiled (else stripped).
    pub tiled: bool,
    /// Whether the tiepoint refers to pixel centres (PixelIsPoint) rather than corners.
    pub pixel_is_point: bool,
    /// The `GDAL_NODATA` marker, if any.
    pub no_data: Option<f64>,
    /// Number of pixels that held no data.
    pub no_data_count: usize,
    /// The coordinate reference system of the GeoKeys (`None` without GeoKeys or a model
    /// type).
    pub crs: Option<Crs>,
    /// Whether the first image row is the southern one (a positive y pixel size in a
    /// ModelTransformation, a negative ModelPixelScale y).
    pub south_up: bool,
}

/// A TIFF colour type in plain words for messages, e.g. "rgb, 3 bands of 8 bits".
fn colour_type_words(colour: ColorType) -> String {
    let kind = match colour {
        ColorType::Gray(_) => "gray",
        ColorType::RGB(_) => "rgb",
        ColorType::Palette(_) => "a palette image",
        ColorType::GrayA(_) => "gray with alpha",
        ColorType::RGBA(_) => "rgb with alpha",
        ColorType::CMYK(_) => "cmyk",
        ColorType::CMYKA(_) => "cmyk with alpha",
        ColorType::YCbCr(_) => "ycbcr",
        ColorType::Lab(_) => "cie lab",
        ColorType::Multiband { .. } => "multiband",
        _ => "of an unknown colour type",
    };
    let bands = colour.num_samples();
    let plural = if bands == 1 { "" } else { "s" };
    format!(
        "{kind}, {bands} band{plural} of {} bits",
        colour.bit_depth()
    )
}

/// The decoder's limits: a raster of [`crate::MAX_GRID_CELLS`] cells of the widest sample
/// (8 bytes) decodes, so that the documented cell limit is the one a user meets (the tiff
/// crate's defaults, 256 MiB, refused an 8193 x 8193 float32 DEM). The file itself is at most
/// [`crate::source::MAX_DEM_FILE_BYTES`], which bounds one compressed strip or tile; the
/// tables of strip and tile offsets of the smallest tiles (16 x 16) fit in 64 MiB.
fn decoder_limits() -> tiff::decoder::Limits {
    let mut limits = tiff::decoder::Limits::default();
    limits.decoding_buffer_size = crate::MAX_GRID_CELLS * std::mem::size_of::<f64>();
    limits.intermediate_buffer_size =
        usize::try_from(crate::source::MAX_DEM_FILE_BYTES).unwrap_or(usize::MAX);
    limits.ifd_value_size = 64 << 20;
    limits
}

fn tiff_error(source: tiff::TiffError) -> Error {
    Error::Tiff { source }
}

fn georeference(reason: impl Into<String>) -> Error {
    Error::GeoTiffGeoreference {
        reason: reason.into(),
    }
}

/// `GTModelTypeGeoKey`.
const MODEL_TYPE_KEY: u16 = 1024;
/// `GTRasterTypeGeoKey`.
const RASTER_TYPE_KEY: u16 = 1025;
/// `GeographicTypeGeoKey`.
const GEOGRAPHIC_TYPE_KEY: u16 = 2048;
/// `GeogGeodeticDatumGeoKey`.
const GEODETIC_DATUM_KEY: u16 = 2050;
/// `GeogAngularUnitsGeoKey`.
const ANGULAR_UNITS_KEY: u16 = 2054;
/// `GeogPrimeMeridianGeoKey`.
const PRIME_MERIDIAN_KEY: u16 = 2051;
/// EPSG's code of the Greenwich meridian.
const GREENWICH: u16 = 8901;
/// `ProjectedCSTypeGeoKey`.
const PROJECTED_TYPE_KEY: u16 = 3072;
/// `ProjLinearUnitsGeoKey`.
const LINEAR_UNITS_KEY: u16 = 3076;
/// `RasterPixelIsPoint`.
const PIXEL_IS_POINT: u16 = 2;
/// The GeoTIFF code of a user-defined value.
const USER_DEFINED: u16 = 32767;

impl HeightGrid {
    /// Read a single-band GeoTIFF DEM.
    ///
    /// # Errors
    /// [`Error::Tiff`] for a file the decoder rejects, [`Error::GeoTiffUnsupported`] (several
    /// bands, an unsupported sample type, a south-up image), [`Error::GeoTiffGeoreference`]
    /// (missing or unusable georeferencing tags), and the grid and no-data policy errors.
    pub fn read_geotiff<R: Read + Seek>(reader: R, options: &ReadOptions) -> Result<Self> {
        Self::read_geotiff_with_info(reader, options).map(|(grid, _)| grid)
    }

    /// Read a GeoTIFF DEM file (see [`HeightGrid::read_geotiff`]).
    ///
    /// # Errors
    /// [`Error::Io`] naming the path, and the errors of [`HeightGrid::read_geotiff`] in an
    /// [`Error::InFile`] naming it.
    pub fn load_geotiff(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Self> {
        let path = path.as_ref();
        let file = crate::source::open_regular_file(path, crate::source::MAX_DEM_FILE_BYTES)?;
        Self::read_geotiff(BufReader::new(file), options)
            .map_err(|e| crate::source::in_geotiff(path, e))
    }

    /// [`HeightGrid::read_geotiff`], also returning what the file held.
    ///
    /// # Errors
    /// As [`HeightGrid::read_geotiff`].
    pub fn read_geotiff_with_info<R: Read + Seek>(
        reader: R,
        options: &ReadOptions,
    ) -> Result<(Self, GeoTiffInfo)> {
        let mut decoder = Decoder::new(reader)
            .map_err(tiff_error)?
            .with_limits(decoder_limits());
        let (width, height) = decoder.dimensions().map_err(tiff_error)?;
        let (columns, rows) = (width as usize, height as usize);
        // The decoded size is checked before anything is decoded: a small deflated file can
        // hold a huge raster.
        if columns
            .checked_mul(rows)
            .is_none_or(|n| n > crate::MAX_GRID_CELLS)
        {
            return Err(Error::GridTooLarge { columns, rows });
        }
        match decoder.colortype().map_err(tiff_error)? {
            ColorType::Gray(_) => {}
            other => {
                return Err(Error::GeoTiffUnsupported {
                    reason: format!(
                        "the image is {} (a dem has one gray band of heights)",
                        colour_type_words(other)
                    ),
                });
            }
        }
        let tiled = decoder
            .find_tag(Tag::TileWidth)
            .map_err(tiff_error)?
            .is_some();
        let keys = read_geokeys(&mut decoder)?;
        let crs = keys.crs()?;
        let pixel_is_point = keys.raster_type == Some(PIXEL_IS_POINT);
        let (origin_x, edge_y, scale_x, scale_y) = read_geotransform(&mut decoder, pixel_is_point)?;
        // scale_y > 0: the first row is the northern one (edge_y its north edge).
        let south_up = scale_y < 0.0;
        let scale_y = scale_y.abs();
        let no_data = match decoder.find_tag(Tag::GdalNodata).map_err(tiff_error)? {
            Some(value) => {
                let text = value.into_string().map_err(tiff_error)?;
                let text = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
                Some(text.parse::<f64>().map_err(|_| Error::GeoTiffUnsupported {
                    reason: format!(
                        "gdal_nodata value {:?} is not a number",
                        crate::error::truncated(text)
                    ),
                })?)
            }
            None => None,
        };
        let spec = GridSpec {
            columns,
            rows,
            origin: Point2::new(
                origin_x,
                if south_up {
                    edge_y
                } else {
                    edge_y - rows as f64 * scale_y
                },
            ),
            cell_size_x: scale_x,
            cell_size_y: scale_y,
            unit: options.unit,
        };
        spec.validate()?;
        // The samples go chunk by chunk (strip or tile) straight into the grid's heights (rows
        // flipped, no-data as NaN): one f64 copy of the raster, never the decoded image whole
        // (26 MB of fresh pages for an int16 SRTM-1 tile) nor a Vec<Option<f64>>.
        let (sample_type, heights, no_data_count, scan) =
            read_grid_heights(&mut decoder, columns, rows, south_up, no_data)?;
        let grid = HeightGrid::from_scanned_nan_samples(spec, heights, options.no_data, &scan)?;
        let info = GeoTiffInfo {
            columns,
            rows,
            sample_type: sample_type.to_owned(),
            tiled,
            pixel_is_point,
            no_data,
            no_data_count,
            crs,
            south_up,
        };
        Ok((grid, info))
    }
}

/// The west edge, the edge of the first row, and the pixel sizes (y positive when rows run
/// southwards) from the georeferencing tags.
fn read_geotransform<R: Read + Seek>(
    decoder: &mut Decoder<R>,
    pixel_is_point: bool,
) -> Result<(f64, f64, f64, f64)> {
    let scale = decoder
        .find_tag(Tag::ModelPixelScaleTag)
        .map_err(tiff_error)?;
    let tiepoint = decoder
        .find_tag(Tag::ModelTiepointTag)
        .map_err(tiff_error)?;
    let (tie_i, tie_j, tie_x, tie_y, scale_x, scale_y) = match (scale, tiepoint) {
        (Some(scale), Some(tiepoint)) => {
            let scale = scale.into_f64_vec().map_err(tiff_error)?;
            let tiepoint = tiepoint.into_f64_vec().map_err(tiff_error)?;
            if scale.len() < 2 {
                return Err(georeference("modelpixelscale has fewer than 2 values"));
            }
            if tiepoint.len() < 6 {
                return Err(georeference("modeltiepoint has fewer than 6 values"));
            }
            if tiepoint.len() > 6 {
                return Err(Error::GeoTiffUnsupported {
                    reason: "several tiepoints (warped raster)".to_owned(),
                });
            }
            (
                tiepoint[0],
                tiepoint[1],
                tiepoint[3],
                tiepoint[4],
                scale[0],
                scale[1],
            )
        }
        (None, None) => {
            let Some(transform) = decoder
                .find_tag(Tag::ModelTransformationTag)
                .map_err(tiff_error)?
            else {
                return Err(georeference(
                    "no modelpixelscale/modeltiepoint or modeltransformation tags",
                ));
            };
            let m = transform.into_f64_vec().map_err(tiff_error)?;
            if m.len() < 16 {
                return Err(georeference("modeltransformation has fewer than 16 values"));
            }
            if m[1] != 0.0 || m[4] != 0.0 {
                return Err(Error::GeoTiffUnsupported {
                    reason: "rotated or sheared geotransform".to_owned(),
                });
            }
            // x = m0 i + m3, y = m5 j + m7 (m5 negative for a north-up image).
            (0.0, 0.0, m[3], m[7], m[0], -m[5])
        }
        _ => {
            return Err(georeference(
                "modelpixelscale and modeltiepoint must come together",
            ));
        }
    };
    if !(scale_x > 0.0 && scale_y != 0.0 && scale_y.is_finite()) {
        return Err(Error::GeoTiffUnsupported {
            reason: format!(
                "pixel size ({scale_x}, {scale_y}) (x must be positive: mirrored images are \
                 not read; y must not be 0)"
            ),
        });
    }
    // PixelIsPoint: raster coordinate (0, 0) is the centre of the first pixel.
    let shift = if pixel_is_point { 0.5 } else { 0.0 };
    let west = tie_x - (tie_i + shift) * scale_x;
    let first_edge = tie_y + (tie_j + shift) * scale_y;
    Ok((west, first_edge, scale_x, scale_y))
}

/// The GeoKeys this reader uses (inline SHORT values only; the others are not needed).
#[derive(Debug, Default)]
struct GeoKeys {
    model_type: Option<u16>,
    raster_type: Option<u16>,
    geographic_type: Option<u16>,
    geodetic_datum: Option<u16>,
    angular_units: Option<u16>,
    projected_type: Option<u16>,
    linear_units: Option<u16>,
    prime_meridian: Option<u16>,
}

fn read_geokeys<R: Read + Seek>(decoder: &mut Decoder<R>) -> Result<GeoKeys> {
    let mut keys = GeoKeys::default();
    let Some(directory) = decoder
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(tiff_error)?
    else {
        return Ok(keys);
    };
    let directory = directory.into_u16_vec().map_err(tiff_error)?;
    // Header: version, revision, minor revision, number of keys; then 4 shorts per key:
    // key id, tag location (0 = value inline), count, value.
    let count = directory.get(3).copied().unwrap_or(0) as usize;
    for key in directory
        .get(4..)
        .unwrap_or(&[])
        .chunks_exact(4)
        .take(count)
        .filter(|key| key[1] == 0)
    {
        let slot = match key[0] {
            MODEL_TYPE_KEY => &mut keys.model_type,
            RASTER_TYPE_KEY => &mut keys.raster_type,
            GEOGRAPHIC_TYPE_KEY => &mut keys.geographic_type,
            GEODETIC_DATUM_KEY => &mut keys.geodetic_datum,
            ANGULAR_UNITS_KEY => &mut keys.angular_units,
            PROJECTED_TYPE_KEY => &mut keys.projected_type,
            LINEAR_UNITS_KEY => &mut keys.linear_units,
            PRIME_MERIDIAN_KEY => &mut keys.prime_meridian,
            _ => continue,
        };
        // A key given twice is read only if both say the same (never by the last one).
        match *slot {
            Some(first) if first != key[3] => {
                return Err(Error::UnsupportedCrs {
                    crs: format!("geotiff GeoKey {}", key[0]),
                    reason: format!(
                        "given twice, as {first} and as {}: the file's crs is ambiguous",
                        key[3]
                    ),
                });
            }
            _ => *slot = Some(key[3]),
        }
    }
    Ok(keys)
}

impl GeoKeys {
    /// The CRS the keys describe.
    fn crs(&self) -> Result<Option<Crs>> {
        let shown = |key: &str, code: u16| format!("geotiff {key} {code}");
        if let Some(meridian) = self.prime_meridian.filter(|&m| m != GREENWICH) {
            return Err(Error::UnsupportedCrs {
                crs: shown("GeogPrimeMeridianGeoKey", meridian),
                reason: "only the greenwich meridian (8901) is read".to_owned(),
            });
        }
        let geographic = || -> Result<Crs> {
            if let Some(unit) = self.angular_units.filter(|&u| u != 9102) {
                return Err(Error::UnsupportedCrs {
                    crs: shown("GeogAngularUnitsGeoKey", unit),
                    reason: "only degrees (9102) are read".to_owned(),
                });
            }
            match self.geographic_type {
                // A user-defined geographic CRS on the WGS84 datum (6326) is WGS 84.
                Some(USER_DEFINED) | None if self.geodetic_datum == Some(6326) => Ok(Crs::WGS84),
                Some(code) => Crs::from_epsg(u32::from(code)).map_err(|e| match e {
                    Error::UnsupportedCrs { reason, .. } => Error::UnsupportedCrs {
                        crs: shown("GeographicTypeGeoKey", code),
                        reason,
                    },
                    other => other,
                }),
                None => Err(Error::UnsupportedCrs {
                    crs: "geotiff geographic model".to_owned(),
                    reason: "no GeographicTypeGeoKey nor a WGS84 datum".to_owned(),
                }),
            }
        };
        let projected = || -> Result<Crs> {
            if let Some(unit) = self.linear_units.filter(|&u| u != 9001) {
                return Err(Error::UnsupportedCrs {
                    crs: shown("ProjLinearUnitsGeoKey", unit),
                    reason: "only metres (9001) are read".to_owned(),
                });
            }
            match self.projected_type {
                Some(code) if code != USER_DEFINED => {
                    Crs::from_epsg(u32::from(code)).map_err(|e| match e {
                        Error::UnsupportedCrs { reason, .. } => Error::UnsupportedCrs {
                            crs: shown("ProjectedCSTypeGeoKey", code),
                            reason,
                        },
                        other => other,
                    })
                }
                code => Err(Error::UnsupportedCrs {
                    crs: format!(
                        "geotiff ProjectedCSTypeGeoKey {}",
                        code.map_or_else(|| "missing".to_owned(), |c| c.to_string())
                    ),
                    reason: "a user-defined projection is not read: give its epsg code".to_owned(),
                }),
            }
        };
        Ok(match self.model_type {
            Some(1) => Some(projected()?),
            Some(2) => Some(geographic()?),
            Some(other) => {
                return Err(Error::UnsupportedCrs {
                    crs: shown("GTModelTypeGeoKey", other),
                    reason: "only projected (1) and geographic (2) models are read".to_owned(),
                });
            }
            None if self.projected_type.is_some() => Some(projected()?),
            None if self.geographic_type.is_some() => Some(geographic()?),
            None => None,
        })
    }
}

/// The heights of the image, decoded one chunk (strip or tile) at a time into one reused
/// buffer and placed in the grid's order (rows south to north, unless the image is south-up
/// already), each sample widened to f64 once; no-data samples (NaN, or equal to the
/// `GDAL_NODATA` marker) become NaN. Returns the sample type's name, the no-data count and
/// the heights' [`NanScan`] (made in the same pass): all as `to_grid_heights` gives them
/// from the whole decoded image.
fn read_grid_heights<R: Read + Seek>(
    decoder: &mut Decoder<R>,
    columns: usize,
    rows: usize,
    south_up: bool,
    no_data: Option<f64>,
) -> Result<(&'static str, Vec<f64>, usize, NanScan)> {
    let (chunk_width, chunk_height) = decoder.chunk_dimensions();
    let (chunk_width, chunk_height) = (chunk_width as usize, chunk_height as usize);
    if chunk_width == 0 || chunk_height == 0 {
        return Err(Error::GeoTiffUnsupported {
            reason: format!("chunks of {chunk_width} x {chunk_height} pixels"),
        });
    }
    // The decoder's row stride is in bytes.
    let sample_bytes = match decoder.colortype().map_err(tiff_error)? {
        ColorType::Gray(bits @ (8 | 16 | 32 | 64)) => usize::from(bits / 8),
        other => {
            return Err(Error::GeoTiffUnsupported {
                reason: format!(
                    "the image is {} (a dem's samples are of 8, 16, 32 or 64 bits)",
                    colour_type_words(other)
                ),
            });
        }
    };
    let across = columns.div_ceil(chunk_width);
    let chunks = across * rows.div_ceil(chunk_height);
    let stored = match decoder.get_chunk_type() {
        tiff::decoder::ChunkType::Strip => decoder.strip_count(),
        tiff::decoder::ChunkType::Tile => decoder.tile_count(),
    }
    .map_err(tiff_error)? as usize;
    if stored < chunks {
        return Err(Error::GeoTiffUnsupported {
            reason: format!("{stored} chunks for the {chunks} of {columns} x {rows} pixels"),
        });
    }
    let mut heights = vec![0.0; columns * rows];
    let mut no_data_count = 0;
    let mut scan = NanScan::default();
    let mut buffer = DecodingResult::U8(Vec::new());
    let mut name = "";
    for chunk in 0..chunks {
        let index = u32::try_from(chunk).map_err(|_| Error::GridTooLarge { columns, rows })?;
        let (x0, y0) = (
            (chunk % across) * chunk_width,
            (chunk / across) * chunk_height,
        );
        // The chunk's data without its padding, clipped to the image; a tile's rows are
        // decoded whole (a stride of the tile's width), padding included.
        let (width, height) = (chunk_width.min(columns - x0), chunk_height.min(rows - y0));
        decoder
            .read_chunk_to_buffer(&mut buffer, index, chunk_width * sample_bytes)
            .map_err(tiff_error)?;
        let place = Placement {
            columns,
            rows,
            south_up,
            no_data,
            x0,
            y0,
            width,
            height,
            stride: chunk_width,
        };
        let (c, n, s) = (&mut no_data_count, &mut heights, &mut scan);
        name = match &buffer {
            DecodingResult::I16(v) => place.put("i16", v, n, c, s, f64::from)?,
            DecodingResult::F32(v) => place.put("f32", v, n, c, s, f64::from)?,
            DecodingResult::U8(v) => place.put("u8", v, n, c, s, f64::from)?,
            DecodingResult::I8(v) => place.put("i8", v, n, c, s, f64::from)?,
            DecodingResult::U16(v) => place.put("u16", v, n, c, s, f64::from)?,
            DecodingResult::U32(v) => place.put("u32", v, n, c, s, f64::from)?,
            DecodingResult::I32(v) => place.put("i32", v, n, c, s, f64::from)?,
            DecodingResult::F64(v) => place.put("f64", v, n, c, s, |x| x)?,
            DecodingResult::F16(v) => place.put("f16", v, n, c, s, |h| h.to_f64())?,
            DecodingResult::U64(_) | DecodingResult::I64(_) => {
                return Err(Error::GeoTiffUnsupported {
                    reason: "64-bit integer samples".to_owned(),
                });
            }
        };
    }
    Ok((name, heights, no_data_count, scan))
}

/// Where one decoded chunk goes in the grid: its pixels `x0..x0 + width` of image rows
/// `y0..y0 + height`, decoded in rows of `stride` samples.
#[derive(Debug, Clone, Copy)]
struct Placement {
    columns: usize,
    rows: usize,
    south_up: bool,
    no_data: Option<f64>,
    x0: usize,
    y0: usize,
    width: usize,
    height: usize,
    stride: usize,
}

impl Placement {
    /// Writes the chunk's samples (the first `width` of each row of `stride`) into
    /// `heights`, counting and scanning them; returns `name`.
    #[allow(clippy::too_many_arguments)]
    fn put<T: Copy>(
        &self,
        name: &'static str,
        values: &[T],
        heights: &mut [f64],
        no_data_count: &mut usize,
        scan: &mut NanScan,
        widen: impl Fn(T) -> f64,
    ) -> Result<&'static str> {
        if values.len() < self.stride * (self.height - 1) + self.width {
            return Err(Error::GeoTiffUnsupported {
                reason: format!(
                    "decoded {} samples for a chunk of {} x {} pixels",
                    values.len(),
                    self.width,
                    self.height
                ),
            });
        }
        for (k, line) in values.chunks(self.stride).take(self.height).enumerate() {
            let image_row = self.y0 + k;
            let grid_row = if self.south_up {
                image_row
            } else {
                self.rows - 1 - image_row
            };
            let start = grid_row * self.columns + self.x0;
            let out = &mut heights[start..start + self.width];
            for (index, (slot, &sample)) in (start..).zip(out.iter_mut().zip(&line[..self.width])) {
                let value = widen(sample);
                let value = if value.is_nan() || self.no_data == Some(value) {
                    *no_data_count += 1;
                    f64::NAN
                } else {
                    value
                };
                scan.add(index, value);
                *slot = value;
            }
        }
        Ok(name)
    }
}

/// The heights of a decoded image in the grid's order (rows south to north, unless the image
/// is south-up already), each sample widened to f64 once; no-data samples (NaN, or equal to
/// the `GDAL_NODATA` marker) become NaN. Returns the sample type's name, the no-data
/// count and the heights' [`NanScan`] (made in the same pass).
#[cfg(test)]
fn to_grid_heights(
    image: DecodingResult,
    columns: usize,
    rows: usize,
    south_up: bool,
    no_data: Option<f64>,
) -> Result<(&'static str, Vec<f64>, usize, NanScan)> {
    fn convert<T: Copy>(
        values: &[T],
        columns: usize,
        rows: usize,
        south_up: bool,
        no_data: Option<f64>,
        widen: impl Fn(T) -> f64,
    ) -> Result<(Vec<f64>, usize, NanScan)> {
        let expected = columns.saturating_mul(rows);
        if values.len() < expected {
            return Err(Error::GeoTiffUnsupported {
                reason: format!(
                    "decoded {} samples for {columns} x {rows} pixels",
                    values.len()
                ),
            });
        }
        let mut heights = Vec::with_capacity(expected);
        let mut no_data_count = 0;
        let mut scan = NanScan::default();
        for grid_row in 0..rows {
            let image_row = if south_up {
                grid_row
            } else {
                rows - 1 - grid_row
            };
            for &sample in &values[image_row * columns..(image_row + 1) * columns] {
                let value = widen(sample);
                let value = if value.is_nan() || no_data == Some(value) {
                    no_data_count += 1;
                    f64::NAN
                } else {
                    value
                };
                scan.add(heights.len(), value);
                heights.push(value);
            }
        }
        Ok((heights, no_data_count, scan))
    }
    let (c, r, s, n) = (columns, rows, south_up, no_data);
    let (name, (heights, count, scan)) = match image {
        DecodingResult::I16(v) => ("i16", convert(&v, c, r, s, n, f64::from)?),
        DecodingResult::F32(v) => ("f32", convert(&v, c, r, s, n, f64::from)?),
        DecodingResult::U8(v) => ("u8", convert(&v, c, r, s, n, f64::from)?),
        DecodingResult::I8(v) => ("i8", convert(&v, c, r, s, n, f64::from)?),
        DecodingResult::U16(v) => ("u16", convert(&v, c, r, s, n, f64::from)?),
        DecodingResult::U32(v) => ("u32", convert(&v, c, r, s, n, f64::from)?),
        DecodingResult::I32(v) => ("i32", convert(&v, c, r, s, n, f64::from)?),
        DecodingResult::F64(v) => ("f64", convert(&v, c, r, s, n, |x| x)?),
        DecodingResult::F16(v) => ("f16", convert(&v, c, r, s, n, |h| h.to_f64())?),
        DecodingResult::U64(_) | DecodingResult::I64(_) => {
            return Err(Error::GeoTiffUnsupported {
                reason: "64-bit integer samples".to_owned(),
            });
        }
    };
    Ok((name, heights, count, scan))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;
    use tiff::encoder::{TiffEncoder, colortype};

    /// The chunk-wise reader against the whole image's conversion, bit for bit: the heights
    /// (NaN where no data), the no-data count, the scan and the sample type, for the committed
    /// strip (int16) and tile (float32, with no-data and edge tiles) fixtures and for strips of
    /// several rows whose last one is short, north-up and south-up, with NaN and a marker.
    #[test]
    fn chunks_read_as_the_whole_image() {
        let read_both = |bytes: &[u8], south_up: bool, no_data: Option<f64>| {
            let open = || Decoder::new(Cursor::new(bytes)).unwrap();
            let mut decoder = open();
            let (w, h) = decoder.dimensions().unwrap();
            let (columns, rows) = (w as usize, h as usize);
            let image = decoder.read_image().unwrap();
            let whole = to_grid_heights(image, columns, rows, south_up, no_data).unwrap();
            let chunked = read_grid_heights(&mut open(), columns, rows, south_up, no_data).unwrap();
            assert_eq!(whole.0, chunked.0);
            let bits = |v: &[f64]| v.iter().map(|h| h.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&whole.1), bits(&chunked.1));
            assert_eq!(whole.2, chunked.2);
            let scan = |s: &NanScan| {
                (
                    s.first_nan,
                    s.first_infinite,
                    s.missing,
                    s.low.to_bits(),
                    s.high.to_bits(),
                )
            };
            assert_eq!(scan(&whole.3), scan(&chunked.3));
            whole.2
        };
        let fixtures = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/");
        for (name, marker) in [
            ("dem_int16_strips.tif", None),
            ("dem_float32_tiles.tif", Some(-9999.0)),
        ] {
            let bytes = std::fs::read(format!("{fixtures}{name}")).unwrap();
            for south_up in [false, true] {
                read_both(&bytes, south_up, marker);
            }
        }
        // 7 x 11 pixels in strips of 4 rows (the last of 3), NaN and -1 as no data.
        let (columns, rows) = (7u32, 11u32);
        let samples: Vec<f32> = (0..columns * rows)
            .map(|k| match k {
                5 | 40 => f32::NAN,
                17 | 76 => -1.0,
                _ => k as f32 * 0.5 + 3.0,
            })
            .collect();
        let mut bytes = Cursor::new(Vec::new());
        let mut encoder = TiffEncoder::new(&mut bytes).unwrap();
        let mut image = encoder
            .new_image::<colortype::Gray32Float>(columns, rows)
            .unwrap();
        image.rows_per_strip(4).unwrap();
        image.write_data(&samples).unwrap();
        let bytes = bytes.into_inner();
        assert_eq!(
            Decoder::new(Cursor::new(&bytes))
                .unwrap()
                .strip_count()
                .unwrap(),
            3
        );
        for south_up in [false, true] {
            assert_eq!(read_both(&bytes, south_up, Some(-1.0)), 4);
        }
    }

    // Issue 15, defect 11: a colour type in plain words, never its Debug form.
    #[test]
    fn an_rgb_image_is_refused_in_plain_words() {
        let mut bytes = Cursor::new(Vec::new());
        TiffEncoder::new(&mut bytes)
            .unwrap()
            .write_image::<colortype::RGB8>(1, 1, &[1, 2, 3])
            .unwrap();
        let error =
            HeightGrid::read_geotiff(Cursor::new(bytes.into_inner()), &ReadOptions::default())
                .unwrap_err()
                .to_string();
        assert_eq!(
            error,
            "unsupported geotiff: the image is rgb, 3 bands of 8 bits (a dem has one gray band of heights)"
        );
        let two_bands = ColorType::Multiband {
            bit_depth: 8,
            num_samples: 2,
        };
        assert_eq!(colour_type_words(two_bands), "multiband, 2 bands of 8 bits");
    }
}
