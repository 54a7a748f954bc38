//! Single-band GeoTIFF DEMs, read with the pure-Rust `tiff` crate.
//!
//! Supported: one gray band of int16 or float32 samples (also u8, i8, u16, u32, i32, f64),
//! stored in strips or tiles with any compression the `tiff` crate decodes; the geotransform
//! from `ModelPixelScaleTag` + `ModelTiepointTag` (or a `ModelTransformationTag` without
//! rotation); `GTRasterTypeGeoKey` PixelIsArea (default) or PixelIsPoint; the `GDAL_NODATA` tag.
//! NaN samples of a float DEM are no-data as well. The coordinate reference system is not
//! interpreted: coordinates are taken as they are, in the unit the caller names.

use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::Path;

use nalgebra::Point2;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};
use tiff::ColorType;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use crate::error::{Error, Result};
use crate::grid::{GridSpec, HeightGrid};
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
}

fn tiff_error(source: tiff::TiffError) -> Error {
    Error::Tiff { source }
}

fn georeference(reason: impl Into<String>) -> Error {
    Error::GeoTiffGeoreference {
        reason: reason.into(),
    }
}

/// `GTRasterTypeGeoKey`.
const RASTER_TYPE_KEY: u16 = 1025;
/// `RasterPixelIsPoint`.
const PIXEL_IS_POINT: u16 = 2;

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
    /// [`Error::Io`] naming the path, and as [`HeightGrid::read_geotiff`].
    pub fn load_geotiff(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Self> {
        let path = path.as_ref();
        let file = File::open(path).map_err(|source| Error::Io {
            path: Some(path.to_owned()),
            source,
        })?;
        Self::read_geotiff(BufReader::new(file), options)
    }

    /// [`HeightGrid::read_geotiff`], also returning what the file held.
    ///
    /// # Errors
    /// As [`HeightGrid::read_geotiff`].
    pub fn read_geotiff_with_info<R: Read + Seek>(
        reader: R,
        options: &ReadOptions,
    ) -> Result<(Self, GeoTiffInfo)> {
        let mut decoder = Decoder::new(reader).map_err(tiff_error)?;
        let (width, height) = decoder.dimensions().map_err(tiff_error)?;
        let (columns, rows) = (width as usize, height as usize);
        match decoder.colortype().map_err(tiff_error)? {
            ColorType::Gray(_) => {}
            other => {
                return Err(Error::GeoTiffUnsupported {
                    reason: format!("color type {other:?} (a dem has one gray band)"),
                });
            }
        }
        let tiled = decoder
            .find_tag(Tag::TileWidth)
            .map_err(tiff_error)?
            .is_some();
        let (origin_x, top_y, scale_x, scale_y, pixel_is_point) = read_geotransform(&mut decoder)?;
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
        let image = decoder.read_image().map_err(tiff_error)?;
        let (sample_type, values) = to_f64(image)?;
        let expected = columns.saturating_mul(rows);
        if values.len() < expected {
            return Err(Error::GeoTiffUnsupported {
                reason: format!(
                    "decoded {} samples for {columns} x {rows} pixels",
                    values.len()
                ),
            });
        }
        let is_no_data =
            |v: f64| v.is_nan() || no_data.is_some_and(|m| v == m || (m.is_nan() && v.is_nan()));
        let spec = GridSpec {
            columns,
            rows,
            origin: Point2::new(origin_x, top_y - rows as f64 * scale_y),
            cell_size_x: scale_x,
            cell_size_y: scale_y,
            unit: options.unit,
        };
        spec.validate()?;
        // Image rows run north to south; the grid's south to north.
        let mut samples = Vec::with_capacity(expected);
        let mut no_data_count = 0;
        for image_row in (0..rows).rev() {
            for &value in &values[image_row * columns..(image_row + 1) * columns] {
                if is_no_data(value) {
                    no_data_count += 1;
                    samples.push(None);
                } else {
                    samples.push(Some(value));
                }
            }
        }
        let grid = HeightGrid::from_samples(spec, samples, options.no_data)?;
        let info = GeoTiffInfo {
            columns,
            rows,
            sample_type: sample_type.to_owned(),
            tiled,
            pixel_is_point,
            no_data,
            no_data_count,
        };
        Ok((grid, info))
    }
}

/// The west edge, north edge, pixel sizes and raster type from the georeferencing tags.
fn read_geotransform<R: Read + Seek>(
    decoder: &mut Decoder<R>,
) -> Result<(f64, f64, f64, f64, bool)> {
    let pixel_is_point = raster_is_point(decoder)?;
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
    if scale_y <= 0.0 {
        return Err(Error::GeoTiffUnsupported {
            reason: format!("pixel scale y = {scale_y} (only north-up images are read)"),
        });
    }
    // PixelIsPoint: raster coordinate (0, 0) is the centre of the first pixel.
    let shift = if pixel_is_point { 0.5 } else { 0.0 };
    let west = tie_x - (tie_i + shift) * scale_x;
    let north = tie_y + (tie_j + shift) * scale_y;
    Ok((west, north, scale_x, scale_y, pixel_is_point))
}

/// Whether `GTRasterTypeGeoKey` says PixelIsPoint (absent keys mean PixelIsArea).
fn raster_is_point<R: Read + Seek>(decoder: &mut Decoder<R>) -> Result<bool> {
    let Some(directory) = decoder
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(tiff_error)?
    else {
        return Ok(false);
    };
    let keys = directory.into_u16_vec().map_err(tiff_error)?;
    // Header: version, revision, minor revision, number of keys; then 4 shorts per key:
    // key id, tag location (0 = value inline), count, value.
    let count = keys.get(3).copied().unwrap_or(0) as usize;
    Ok(keys
        .get(4..)
        .unwrap_or(&[])
        .chunks_exact(4)
        .take(count)
        .any(|key| key[0] == RASTER_TYPE_KEY && key[1] == 0 && key[3] == PIXEL_IS_POINT))
}

fn to_f64(image: DecodingResult) -> Result<(&'static str, Vec<f64>)> {
    fn widen<T: Copy + Into<f64>>(values: Vec<T>) -> Vec<f64> {
        values.into_iter().map(Into::into).collect()
    }
    Ok(match image {
        DecodingResult::I16(v) => ("i16", widen(v)),
        DecodingResult::F32(v) => ("f32", widen(v)),
        DecodingResult::U8(v) => ("u8", widen(v)),
        DecodingResult::I8(v) => ("i8", widen(v)),
        DecodingResult::U16(v) => ("u16", widen(v)),
        DecodingResult::U32(v) => ("u32", widen(v)),
        DecodingResult::I32(v) => ("i32", widen(v)),
        DecodingResult::F64(v) => ("f64", v),
        DecodingResult::F16(v) => ("f16", v.into_iter().map(|h| h.to_f64()).collect()),
        DecodingResult::U64(_) | DecodingResult::I64(_) => {
            return Err(Error::GeoTiffUnsupported {
                reason: "64-bit integer samples".to_owned(),
            });
        }
    })
}
