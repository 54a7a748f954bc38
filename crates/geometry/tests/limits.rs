//! Issue 15, defects 4 and 10: sizes past their documented limits and files that are not
//! regular are refused before anything of that size is allocated, read or decoded.
#![allow(clippy::unwrap_used, clippy::panic)]

use std::io::Cursor;

use skyfront_geometry::{
    Error, GridSpec, HeightGrid, MAX_GRID_CELLS, ReadOptions, read_regular_file,
};

/// A little-endian TIFF header with one IFD declaring a `width x height` 8-bit grey image whose
/// single strip is one byte long: the declared raster is huge, the file is 100 bytes.
fn huge_tiff(width: u32, height: u32) -> Vec<u8> {
    let entries: [(u16, u16, u32); 8] = [
        (256, 4, width),  // ImageWidth, LONG
        (257, 4, height), // ImageLength
        (258, 3, 8),      // BitsPerSample, SHORT
        (259, 3, 1),      // Compression: none
        (262, 3, 1),      // PhotometricInterpretation: black is zero
        (273, 4, 8),      // StripOffsets
        (278, 4, height), // RowsPerStrip
        (279, 4, 1),      // StripByteCounts
    ];
    let mut bytes = b"II*\0".to_vec();
    let ifd_offset: u32 = 16;
    bytes.extend(ifd_offset.to_le_bytes());
    bytes.resize(ifd_offset as usize, 0);
    bytes.extend((entries.len() as u16).to_le_bytes());
    for (tag, kind, value) in entries {
        bytes.extend(tag.to_le_bytes());
        bytes.extend(kind.to_le_bytes());
        bytes.extend(1u32.to_le_bytes());
        if kind == 3 {
            bytes.extend((value as u16).to_le_bytes());
            bytes.extend([0, 0]);
        } else {
            bytes.extend(value.to_le_bytes());
        }
    }
    bytes.extend(0u32.to_le_bytes());
    bytes
}

#[test]
fn a_huge_declared_raster_is_refused_before_decoding() {
    let bytes = huge_tiff(16384, 16383);
    assert!(bytes.len() < 200);
    match HeightGrid::read_geotiff(Cursor::new(bytes), &ReadOptions::default()) {
        Err(Error::GridTooLarge { columns, rows }) => assert_eq!((columns, rows), (16384, 16383)),
        other => panic!("expected GridTooLarge, got {other:?}"),
    }
}

#[test]
fn grids_past_the_cell_limit_are_too_large() {
    let spec = GridSpec {
        columns: 1_000_000,
        rows: 1_000_000,
        ..GridSpec::default()
    };
    let error = spec.validate().unwrap_err();
    assert!(matches!(error, Error::GridTooLarge { .. }));
    assert!(error.to_string().contains(&MAX_GRID_CELLS.to_string()));
    let at_limit = GridSpec {
        columns: 10_000,
        rows: 10_000,
        ..GridSpec::default()
    };
    at_limit.validate().unwrap();
}

#[test]
fn devices_and_oversized_files_are_refused_before_reading() {
    let error = read_regular_file(std::path::Path::new("/dev/zero"), 1 << 20).unwrap_err();
    assert!(matches!(error, Error::InputFile { .. }), "{error}");
    assert!(error.to_string().contains("not a regular file"), "{error}");
    let path = std::env::temp_dir().join(format!("skyfront-limits-{}.asc", std::process::id()));
    std::fs::write(&path, vec![b'1'; 1001]).unwrap();
    let error = read_regular_file(&path, 1000).unwrap_err();
    assert!(
        error.to_string().contains("larger than the limit"),
        "{error}"
    );
    assert_eq!(read_regular_file(&path, 1001).unwrap().len(), 1001);
    std::fs::remove_file(&path).unwrap();
    let error = HeightGrid::load_asc("/dev/zero", &ReadOptions::default()).unwrap_err();
    assert!(matches!(error, Error::InputFile { .. }), "{error}");
}
