//! Writes the GeoTIFF test fixtures of `tests/fixtures/` from an analytic surface.
//!
//! Run from the crate directory: `cargo run -p skyfront-geometry --example make_geotiff_fixtures`.
//! The surface, in metres, with `east` and `south` the distances from the image's north-west
//! corner:
//!
//! `h = 800 + 0.2 east + 0.2 south + 400 exp(-((east - e0)^2 + (south - s0)^2) / (2 * 300^2))`
//!
//! evaluated at pixel centres, with the hill centred on one pixel centre `(e0, s0)`.
//!
//! - `dem_int16_strips.tif`: 64 x 48 pixels of 30 m, int16 (rounded), 6 strips of 8 rows,
//!   PixelIsArea, north-west corner (500000, 4100000); hill on pixel (column 32, row 24), whose
//!   height is 800 + 0.2 * 975 + 0.2 * 735 + 400 = 1542 m.
//! - `dem_float32_tiles.tif`: 40 x 36 pixels of 25 m (x) by 20 m (y), float32, 16 x 16 tiles
//!   (3 x 3, the last row and column partial), PixelIsPoint with the tiepoint on the first
//!   pixel's centre (600012.5, 4199990), GDAL_NODATA -9999 on pixels (0, 0) and (39, 35); hill
//!   on pixel (20, 18), height 800 + 0.2 * 512.5 + 0.2 * 370 + 400 = 1376.5 m.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use std::fs::File;
use std::path::Path;

use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

fn surface(east: f64, south: f64, hill_east: f64, hill_south: f64) -> f64 {
    let r2 = (east - hill_east).powi(2) + (south - hill_south).powi(2);
    800.0 + 0.2 * east + 0.2 * south + 400.0 * (-r2 / (2.0 * 300.0 * 300.0)).exp()
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    std::fs::create_dir_all(&dir).unwrap();

    // int16, strips.
    let (width, height, pixel) = (64u32, 48u32, 30.0);
    let data: Vec<i16> = (0..height)
        .flat_map(|row| {
            (0..width).map(move |column| {
                let east = (f64::from(column) + 0.5) * pixel;
                let south = (f64::from(row) + 0.5) * pixel;
                surface(east, south, 32.5 * pixel, 24.5 * pixel).round() as i16
            })
        })
        .collect();
    let path = dir.join("dem_int16_strips.tif");
    let mut tiff = TiffEncoder::new(File::create(&path).unwrap()).unwrap();
    let mut image = tiff.new_image::<colortype::GrayI16>(width, height).unwrap();
    image.rows_per_strip(8).unwrap();
    let tags = image.encoder();
    tags.write_tag(Tag::ModelPixelScaleTag, &[pixel, pixel, 0.0][..])
        .unwrap();
    tags.write_tag(
        Tag::ModelTiepointTag,
        &[0.0, 0.0, 0.0, 500_000.0, 4_100_000.0, 0.0][..],
    )
    .unwrap();
    tags.write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 1, 1025, 0, 1, 1][..])
        .unwrap();
    image.write_data(&data).unwrap();
    println!("wrote {}", path.display());

    // float32, tiles, PixelIsPoint, no-data.
    let (width, height, pixel_x, pixel_y, tile) = (40usize, 36usize, 25.0, 20.0, 16usize);
    let mut values = vec![0f32; width * height];
    for row in 0..height {
        for column in 0..width {
            let east = (column as f64 + 0.5) * pixel_x;
            let south = (row as f64 + 0.5) * pixel_y;
            values[row * width + column] =
                surface(east, south, 20.5 * pixel_x, 18.5 * pixel_y) as f32;
        }
    }
    values[0] = -9999.0;
    values[width * height - 1] = -9999.0;
    let tiles_across = width.div_ceil(tile);
    let tiles_down = height.div_ceil(tile);
    let path = dir.join("dem_float32_tiles.tif");
    let mut tiff = TiffEncoder::new(File::create(&path).unwrap()).unwrap();
    let mut directory = tiff.image_directory().unwrap();
    let mut offsets = Vec::new();
    let mut counts = Vec::new();
    for tile_row in 0..tiles_down {
        for tile_column in 0..tiles_across {
            // Padding outside the image is zero, as TIFF requires full tiles.
            let mut block = vec![0f32; tile * tile];
            for r in 0..tile {
                for c in 0..tile {
                    let (row, column) = (tile_row * tile + r, tile_column * tile + c);
                    if row < height && column < width {
                        block[r * tile + c] = values[row * width + column];
                    }
                }
            }
            offsets.push(u32::try_from(directory.write_data(&block[..]).unwrap()).unwrap());
            counts.push(u32::try_from(block.len() * 4).unwrap());
        }
    }
    directory.write_tag(Tag::ImageWidth, width as u32).unwrap();
    directory
        .write_tag(Tag::ImageLength, height as u32)
        .unwrap();
    directory.write_tag(Tag::BitsPerSample, 32u16).unwrap();
    directory.write_tag(Tag::Compression, 1u16).unwrap();
    directory
        .write_tag(Tag::PhotometricInterpretation, 1u16)
        .unwrap();
    directory.write_tag(Tag::SamplesPerPixel, 1u16).unwrap();
    directory.write_tag(Tag::PlanarConfiguration, 1u16).unwrap();
    directory.write_tag(Tag::SampleFormat, 3u16).unwrap();
    directory.write_tag(Tag::TileWidth, tile as u32).unwrap();
    directory.write_tag(Tag::TileLength, tile as u32).unwrap();
    directory.write_tag(Tag::TileOffsets, &offsets[..]).unwrap();
    directory
        .write_tag(Tag::TileByteCounts, &counts[..])
        .unwrap();
    directory
        .write_tag(Tag::ModelPixelScaleTag, &[pixel_x, pixel_y, 0.0][..])
        .unwrap();
    // PixelIsPoint: raster (0, 0) is the first pixel's centre.
    directory
        .write_tag(
            Tag::ModelTiepointTag,
            &[
                0.0,
                0.0,
                0.0,
                600_000.0 + 0.5 * pixel_x,
                4_200_000.0 - 0.5 * pixel_y,
                0.0,
            ][..],
        )
        .unwrap();
    directory
        .write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 1, 1025, 0, 1, 2][..])
        .unwrap();
    directory.write_tag(Tag::GdalNodata, "-9999").unwrap();
    directory.finish().unwrap();
    println!("wrote {}", path.display());
}
