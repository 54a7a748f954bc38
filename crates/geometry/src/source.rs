//! Options for reading a DEM file. (Which terrain a scenario uses is named by
//! `skyfront_trajectory::scenario::TerrainSource`, the one such enum of the workspace.)

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::{LengthUnit, NoDataPolicy};

/// Options for reading a DEM file.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct ReadOptions {
    /// The unit of the file's coordinates and heights: files do not say it reliably, so the
    /// caller does. Default: metres, the usual unit of DEMs (not the paper's kilometres).
    pub unit: LengthUnit,
    /// What to do with no-data cells (refuse the file by default).
    pub no_data: NoDataPolicy,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            unit: LengthUnit::Metre,
            no_data: NoDataPolicy::Error,
        }
    }
}

impl ReadOptions {
    /// Options for a file in `unit` with the given no-data policy.
    #[must_use]
    pub fn new(unit: LengthUnit, no_data: NoDataPolicy) -> Self {
        ReadOptions { unit, no_data }
    }
}

/// The largest DEM file read (2 GiB: an ESRI ASCII grid of [`crate::MAX_GRID_CELLS`] cells at
/// about 20 characters a value); docs/limits.md.
pub const MAX_DEM_FILE_BYTES: u64 = 2 << 30;

/// The largest `.prj` sidecar read (1 MiB; a WKT string is a few kB).
pub const MAX_SIDECAR_BYTES: u64 = 1 << 20;

/// Opens a file after checking that it is a regular file (symbolic links followed) of at most
/// `limit` bytes: `/dev/zero`, a FIFO or a directory is refused before any byte is read.
///
/// On Unix the file is opened non-blocking and checked again once open, so a FIFO or device
/// put in its place between the check and the open is refused too (the open never waits for
/// a FIFO's writer), and a read of a "regular" file that would wait for data (`/proc/kmsg`)
/// fails instead of hanging ([`read_regular_file`] names it; regular files on disk ignore the
/// flag).
///
/// # Errors
/// [`Error::InputFile`] for a non-regular or too large file, [`Error::Io`] naming the path.
pub fn open_regular_file(path: &Path, limit: u64) -> Result<std::fs::File> {
    let io = |source| Error::Io {
        path: Some(path.to_owned()),
        source,
    };
    let check = |metadata: &std::fs::Metadata| {
        if !metadata.is_file() {
            return Err(Error::InputFile {
                path: path.to_owned(),
                reason: "is not a regular file".to_owned(),
            });
        }
        if metadata.len() > limit {
            return Err(too_large(path, limit, metadata.len()));
        }
        Ok(())
    };
    check(&std::fs::metadata(path).map_err(io)?)?;
    let file = open_without_waiting(path).map_err(io)?;
    check(&file.metadata().map_err(io)?)?;
    Ok(file)
}

/// An error of decoding the GeoTIFF `path`, in an [`Error::InFile`] naming it; a read that
/// would wait for data is [`read_error`]'s.
pub(crate) fn in_geotiff(path: &Path, error: Error) -> Error {
    match error {
        Error::Tiff {
            source: tiff::TiffError::IoError(source),
        } if source.kind() == std::io::ErrorKind::WouldBlock => read_error(path, source),
        error => Error::InFile {
            path: path.to_owned(),
            source: Box::new(error),
        },
    }
}

/// `path` opened for reading, non-blocking on Unix (`O_NONBLOCK`): the open of a FIFO does not
/// wait for a writer, and a read that would wait for data fails with
/// [`std::io::ErrorKind::WouldBlock`]; regular files on disk read as usual. Check the opened
/// file's metadata before reading it ([`open_regular_file`] does).
///
/// # Errors
/// The open's.
#[cfg(unix)]
pub fn open_without_waiting(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt as _;
    let flags = rustix::fs::OFlags::NONBLOCK.bits();
    let flags = i32::try_from(flags).map_err(|_| std::io::Error::other("O_NONBLOCK"))?;
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(flags)
        .open(path)
}

/// `path` opened for reading.
///
/// # Errors
/// The open's.
#[cfg(not(unix))]
pub fn open_without_waiting(path: &Path) -> std::io::Result<std::fs::File> {
    std::fs::File::open(path)
}

/// The error of a failed read of the file `path`: a read that would wait for data (a special
/// file such as `/proc/kmsg`, opened non-blocking) is said as such.
pub(crate) fn read_error(path: &Path, source: std::io::Error) -> Error {
    if source.kind() == std::io::ErrorKind::WouldBlock {
        Error::InputFile {
            path: path.to_owned(),
            reason: "cannot be read to its end without waiting for more data (a special file, \
                     not a file on disk)"
                .to_owned(),
        }
    } else {
        Error::Io {
            path: Some(path.to_owned()),
            source,
        }
    }
}

fn too_large(path: &Path, limit: u64, size: u64) -> Error {
    Error::InputFile {
        path: path.to_owned(),
        reason: format!("is larger than the limit of {limit} bytes (found {size}; docs/limits.md)"),
    }
}

/// Reads a whole file checked by [`open_regular_file`]; a file that grows while it is read is
/// cut at `limit + 1` bytes and refused.
///
/// # Errors
/// As [`open_regular_file`].
pub fn read_regular_file(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let file = open_regular_file(path, limit)?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|source| read_error(path, source))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, limit, bytes.len() as u64));
    }
    Ok(bytes)
}

/// The content digest of a file checked by [`open_regular_file`] of at most `limit` bytes:
/// the FNV-1a 64 hash of its bytes, written `"fnv1a64:"` and 16 lowercase hexadecimal digits
/// (the form of [`crate::Dem::digest`]). Read in blocks, never whole in memory.
///
/// # Errors
/// As [`open_regular_file`]; [`Error::Io`] when a read fails; [`Error::InputFile`] when the
/// file grows past `limit` while it is read.
pub fn file_digest(path: &Path, limit: u64) -> Result<String> {
    let mut hash = Fnv1a64::default();
    hash.file(path, limit)?;
    Ok(format!("fnv1a64:{:016x}", hash.finish()))
}

/// The FNV-1a 64 hash (Fowler, Noll, Vo; offset basis `0xcbf29ce484222325`, prime
/// `0x100000001b3`) of a stream of bytes: [`crate::Dem::digest`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a64 {
    /// Hashes `bytes` on.
    pub(crate) fn update(&mut self, bytes: &[u8]) {
        let mut hash = self.0;
        for &byte in bytes {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
        self.0 = hash;
    }

    /// Hashes on the bytes of a file checked by [`open_regular_file`], read in blocks.
    pub(crate) fn file(&mut self, path: &Path, limit: u64) -> Result<()> {
        let file = open_regular_file(path, limit)?;
        let mut reader = file.take(limit.saturating_add(1));
        let mut buffer = vec![0u8; 1 << 16];
        let mut total = 0u64;
        loop {
            let read = match reader.read(&mut buffer) {
                Ok(0) => break,
                Ok(read) => read,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(source) => return Err(read_error(path, source)),
            };
            total += read as u64;
            self.update(&buffer[..read]);
        }
        if total > limit {
            return Err(too_large(path, limit, total));
        }
        Ok(())
    }

    /// The hash of the bytes so far.
    pub(crate) fn finish(self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The published FNV-1a 64 test vectors (the empty string, "a", "foobar").
    #[test]
    fn fnv1a64_gives_the_reference_values() {
        let of = |bytes: &[u8]| {
            let mut hash = Fnv1a64::default();
            hash.update(bytes);
            hash.finish()
        };
        assert_eq!(of(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(of(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(of(b"foobar"), 0x8594_4171_f739_67e8);
        // In pieces, the same.
        let mut hash = Fnv1a64::default();
        hash.update(b"foo");
        hash.update(b"bar");
        assert_eq!(hash.finish(), of(b"foobar"));
    }

    /// The open of a FIFO with no writer returns at once (a blocking open would wait for
    /// ever), so a FIFO put in place of a checked file is refused by the second check.
    #[cfg(unix)]
    #[test]
    fn a_fifo_is_opened_without_waiting_and_refused() {
        let path = std::env::temp_dir().join(format!("skyfront-fifo-{}", std::process::id()));
        let made = std::process::Command::new("mkfifo").arg(&path).status();
        if !made.is_ok_and(|status| status.success()) {
            return; // no mkfifo here: nothing to test
        }
        let (sender, receiver) = std::sync::mpsc::channel();
        let opened = path.clone();
        std::thread::spawn(move || {
            let file = open_without_waiting(&opened);
            let regular = file.as_ref().map(|f| f.metadata().unwrap().is_file());
            sender.send(regular.map_err(|e| e.kind())).unwrap();
        });
        let result = receiver.recv_timeout(std::time::Duration::from_secs(10));
        std::fs::remove_file(&path).unwrap();
        assert_eq!(
            result,
            Ok(Ok(false)),
            "the open waited, or the FIFO looked regular"
        );
    }

    #[test]
    fn a_read_that_would_wait_is_named() {
        let error = read_error(
            Path::new("/proc/kmsg"),
            std::io::Error::from(std::io::ErrorKind::WouldBlock),
        );
        assert_eq!(
            error.to_string(),
            "/proc/kmsg: cannot be read to its end without waiting for more data (a special \
             file, not a file on disk)"
        );
        let other = read_error(Path::new("f"), std::io::Error::other("disk"));
        assert!(matches!(other, Error::Io { .. }));
        // The GeoTIFF reader's, through tiff's error.
        let waits = Error::Tiff {
            source: tiff::TiffError::IoError(std::io::ErrorKind::WouldBlock.into()),
        };
        assert_eq!(
            in_geotiff(Path::new("k.tif"), waits).to_string(),
            "k.tif: cannot be read to its end without waiting for more data (a special file, \
             not a file on disk)"
        );
        let broken = Error::Tiff {
            source: tiff::TiffError::IoError(std::io::Error::other("disk")),
        };
        assert!(matches!(
            in_geotiff(Path::new("k.tif"), broken),
            Error::InFile { .. }
        ));
    }

    #[test]
    fn a_file_digest_is_the_hash_of_its_bytes() {
        let dir = std::env::temp_dir();
        let path = dir.join(format!("skyfront-digest-{}.geojson", std::process::id()));
        std::fs::write(&path, b"foobar").unwrap();
        assert_eq!(file_digest(&path, 100).unwrap(), "fnv1a64:85944171f73967e8");
        assert!(file_digest(&path, 3).is_err());
        assert!(file_digest(&dir, 100).is_err());
        std::fs::remove_file(&path).unwrap();
    }
}
