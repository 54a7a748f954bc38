//! ESRI ASCII grid (`.asc`) reading and writing.
//!
//! Header keys (case-insensitive, one per line, in any order before the data): `ncols`,
//! `nrows`, `xllcorner` or `xllcenter`, `yllcorner` or `yllcenter`, `cellsize` (or GDAL's `dx`
//! and `dy`), and the optional `NODATA_value`. Then `nrows` rows of `ncols` values, the northern
//! row first.

use std::fmt::Write as _;
use std::io::{Read, Write};
use std::path::Path;

use nalgebra::Point2;

use crate::error::{AscHeaderProblem, Error, Result, truncated};
use crate::grid::{GridSpec, HeightGrid};
use crate::source::ReadOptions;

#[derive(Default)]
struct Header {
    ncols: Option<usize>,
    nrows: Option<usize>,
    x: Option<(f64, bool)>, // (value, is_centre)
    y: Option<(f64, bool)>,
    cellsize: Option<f64>,
    dx: Option<f64>,
    dy: Option<f64>,
    nodata: Option<f64>,
}

/// The header keys this reader knows (lowercase).
const HEADER_KEYS: [&str; 10] = [
    "ncols",
    "nrows",
    "xllcorner",
    "xllcenter",
    "yllcorner",
    "yllcenter",
    "cellsize",
    "dx",
    "dy",
    "nodata_value",
];

fn header_error(line: usize, problem: AscHeaderProblem) -> Error {
    Error::AscHeader { line, problem }
}

impl Header {
    fn set(&mut self, line: usize, key_text: &str, value_text: &str) -> Result<()> {
        let key = key_text.to_ascii_lowercase();
        let invalid = || {
            header_error(
                line,
                AscHeaderProblem::InvalidValue {
                    key: truncated(key_text),
                    value: truncated(value_text),
                },
            )
        };
        let duplicate = || {
            header_error(
                line,
                AscHeaderProblem::DuplicateKey {
                    key: truncated(key_text),
                },
            )
        };
        let count = || value_text.parse::<usize>().map_err(|_| invalid());
        let number = || match value_text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(invalid()),
        };
        fn put<T>(slot: &mut Option<T>, value: T, duplicate: impl Fn() -> Error) -> Result<()> {
            if slot.is_some() {
                return Err(duplicate());
            }
            *slot = Some(value);
            Ok(())
        }
        match key.as_str() {
            "ncols" => put(&mut self.ncols, count()?, duplicate),
            "nrows" => put(&mut self.nrows, count()?, duplicate),
            "xllcorner" => put(&mut self.x, (number()?, false), duplicate),
            "xllcenter" => put(&mut self.x, (number()?, true), duplicate),
            "yllcorner" => put(&mut self.y, (number()?, false), duplicate),
            "yllcenter" => put(&mut self.y, (number()?, true), duplicate),
            "cellsize" if self.dx.is_some() || self.dy.is_some() => Err(duplicate()),
            "cellsize" => put(&mut self.cellsize, number()?, duplicate),
            "dx" | "dy" if self.cellsize.is_some() => Err(duplicate()),
            "dx" => put(&mut self.dx, number()?, duplicate),
            "dy" => put(&mut self.dy, number()?, duplicate),
            // A NaN no-data marker is common ("nodata_value nan"), so it is allowed here.
            "nodata_value" => match value_text.parse::<f64>() {
                Ok(v) => put(&mut self.nodata, v, duplicate),
                Err(_) => Err(invalid()),
            },
            _ => Err(header_error(
                line,
                AscHeaderProblem::UnknownKey {
                    key: truncated(key_text),
                },
            )),
        }
    }

    fn spec(&self, line: usize, options: &ReadOptions) -> Result<GridSpec> {
        let missing = |key| header_error(line, AscHeaderProblem::MissingKey { key });
        let columns = self.ncols.ok_or_else(|| missing("ncols"))?;
        let rows = self.nrows.ok_or_else(|| missing("nrows"))?;
        let (x, x_centre) = self.x.ok_or_else(|| missing("xllcorner"))?;
        let (y, y_centre) = self.y.ok_or_else(|| missing("yllcorner"))?;
        let (dx, dy) = match (self.cellsize, self.dx, self.dy) {
            (Some(size), _, _) => (size, size),
            (None, Some(dx), Some(dy)) => (dx, dy),
            (None, Some(_), None) => return Err(missing("dy")),
            (None, None, _) => return Err(missing("cellsize")),
        };
        let spec = GridSpec {
            columns,
            rows,
            origin: Point2::new(
                if x_centre { x - 0.5 * dx } else { x },
                if y_centre { y - 0.5 * dy } else { y },
            ),
            cell_size_x: dx,
            cell_size_y: dy,
            unit: options.unit,
        };
        spec.validate()?;
        Ok(spec)
    }
}

impl HeightGrid {
    /// Read an ESRI ASCII grid from text.
    ///
    /// # Errors
    /// [`Error::NotEsriAscii`] for a text that does not start with a header key;
    /// [`Error::AscHeader`] for a malformed header (missing, duplicate, unknown key, bad value),
    /// the [`GridSpec::validate`] errors for its numbers, [`Error::AscShortFile`],
    /// [`Error::AscTooManyValues`], [`Error::AscInvalidValue`], [`Error::NonFiniteHeight`], and
    /// the no-data policy's errors.
    pub fn from_asc_str(text: &str, options: &ReadOptions) -> Result<Self> {
        let mut header = Header::default();
        let mut lines = text.lines().enumerate().peekable();
        // Header lines start with a letter; the first line that does not begins the data.
        let mut data_line = 1;
        let mut keys_read = 0_usize;
        while let Some(&(index, line)) = lines.peek() {
            let mut tokens = line.split_whitespace();
            let Some(key) = tokens.next() else {
                lines.next();
                continue;
            };
            // "nan" and "inf" start with a letter but are data (rejected there).
            if !key.starts_with(|c: char| c.is_ascii_alphabetic()) || is_number(key) {
                break;
            }
            if !HEADER_KEYS.contains(&key.to_ascii_lowercase().as_str()) {
                return Err(if keys_read == 0 {
                    Error::NotEsriAscii
                } else {
                    header_error(
                        index + 1,
                        AscHeaderProblem::UnknownKey {
                            key: truncated(key),
                        },
                    )
                });
            }
            let value = tokens.next();
            let (Some(value), None) = (value, tokens.next()) else {
                return Err(header_error(
                    index + 1,
                    AscHeaderProblem::MissingValue {
                        key: truncated(key),
                    },
                ));
            };
            header.set(index + 1, key, value)?;
            keys_read += 1;
            lines.next();
            data_line = index + 2;
        }
        if keys_read == 0 {
            return Err(Error::NotEsriAscii);
        }
        let spec = header.spec(data_line, options)?;
        let expected = spec.cell_count();
        let nodata = header.nodata;
        let is_nodata = |v: f64| match nodata {
            Some(marker) if marker.is_nan() => v.is_nan(),
            Some(marker) => v == marker,
            None => false,
        };
        // The file's length, not its header, bounds the allocation. No-data is NaN here (a NaN
        // value is no-data or refused below), so the heights are the grid's own vector.
        let mut samples: Vec<f64> = Vec::with_capacity(expected.min(text.len() / 2 + 1));
        for (index, line) in lines {
            for token in line.split_whitespace() {
                if samples.len() == expected {
                    return Err(Error::AscTooManyValues { expected });
                }
                let value: f64 = token.parse().map_err(|_| Error::AscInvalidValue {
                    line: index + 1,
                    index: samples.len(),
                    text: truncated(token),
                })?;
                if is_nodata(value) {
                    samples.push(f64::NAN);
                } else if value.is_finite() {
                    samples.push(value);
                } else {
                    let file_index = samples.len();
                    return Err(Error::NonFiniteHeight {
                        column: file_index % spec.columns,
                        row: spec.rows - 1 - file_index / spec.columns,
                        value,
                    });
                }
            }
        }
        if samples.len() < expected {
            return Err(Error::AscShortFile {
                expected,
                found: samples.len(),
            });
        }
        // File rows run north to south; the grid's run south to north: swapped in place.
        let columns = spec.columns;
        for row in 0..spec.rows / 2 {
            let (south, north) = samples.split_at_mut((spec.rows - 1 - row) * columns);
            south[row * columns..(row + 1) * columns].swap_with_slice(&mut north[..columns]);
        }
        HeightGrid::from_nan_samples(spec, samples, options.no_data)
    }

    /// Read an ESRI ASCII grid from a reader (bytes that are not UTF-8 become invalid values).
    ///
    /// # Errors
    /// [`Error::Io`], and as [`HeightGrid::from_asc_str`].
    pub fn read_asc(mut reader: impl Read, options: &ReadOptions) -> Result<Self> {
        let mut bytes = Vec::new();
        reader
            .read_to_end(&mut bytes)
            .map_err(|source| Error::Io { path: None, source })?;
        Self::from_asc_str(&String::from_utf8_lossy(&bytes), options)
    }

    /// Read an ESRI ASCII grid file.
    ///
    /// # Errors
    /// [`Error::Io`] naming the path, and the errors of [`HeightGrid::from_asc_str`] in an
    /// [`Error::InFile`] naming it.
    pub fn load_asc(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Self> {
        let path = path.as_ref();
        let bytes = crate::source::read_regular_file(path, crate::source::MAX_DEM_FILE_BYTES)?;
        Self::from_asc_str(&String::from_utf8_lossy(&bytes), options).map_err(|e| Error::InFile {
            path: path.to_owned(),
            source: Box::new(e),
        })
    }

    /// The grid as ESRI ASCII text: `xllcorner`/`yllcorner`, `cellsize` when the cell is square
    /// (else `dx`/`dy`), and `NODATA_value` only if some cell held no data (those cells are
    /// written as the marker). Values are written in Rust's shortest round-trip form, so
    /// reading the text back gives the same grid bit for bit. The unit is not stored.
    #[must_use]
    pub fn to_asc_string(&self) -> String {
        let spec = self.spec();
        let mut text = String::with_capacity(self.heights().len() * 8 + 128);
        // Writing into a String cannot fail.
        let _ = writeln!(text, "ncols {}", spec.columns);
        let _ = writeln!(text, "nrows {}", spec.rows);
        let _ = writeln!(text, "xllcorner {:?}", spec.origin.x);
        let _ = writeln!(text, "yllcorner {:?}", spec.origin.y);
        if spec.cell_size_x == spec.cell_size_y {
            let _ = writeln!(text, "cellsize {:?}", spec.cell_size_x);
        } else {
            let _ = writeln!(text, "dx {:?}", spec.cell_size_x);
            let _ = writeln!(text, "dy {:?}", spec.cell_size_y);
        }
        let marker = (self.no_data_count() > 0).then(|| self.no_data_marker());
        if let Some(marker) = marker {
            let _ = writeln!(text, "NODATA_value {marker:?}");
        }
        for row in (0..spec.rows).rev() {
            for column in 0..spec.columns {
                if column > 0 {
                    text.push(' ');
                }
                let value = match marker {
                    Some(marker) if self.is_no_data(column, row) => marker,
                    _ => self.heights()[row * spec.columns + column],
                };
                let _ = write!(text, "{value:?}");
            }
            text.push('\n');
        }
        text
    }

    /// Write the grid as ESRI ASCII (see [`HeightGrid::to_asc_string`]).
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn write_asc(&self, mut writer: impl Write) -> Result<()> {
        writer
            .write_all(self.to_asc_string().as_bytes())
            .map_err(|source| Error::Io { path: None, source })
    }

    /// Write the grid to an ESRI ASCII file.
    ///
    /// # Errors
    /// [`Error::Io`] naming the path.
    pub fn save_asc(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_asc_string()).map_err(|source| Error::Io {
            path: Some(path.to_owned()),
            source,
        })
    }

    /// A no-data marker no data cell holds: -9999 unless taken, else below the lowest height.
    fn no_data_marker(&self) -> f64 {
        let taken = |marker: f64| {
            self.heights().iter().enumerate().any(|(i, &h)| {
                h == marker && !self.is_no_data(i % self.columns(), i / self.columns())
            })
        };
        if taken(-9999.0) {
            (self.min_height() - 1.0).floor()
        } else {
            -9999.0
        }
    }
}

fn is_number(token: &str) -> bool {
    token.parse::<f64>().is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    // Issue 15, defect 11: a file that is no ESRI ASCII grid is named, and its text is not
    // echoed back (it may be anything: a password file, binary data).
    #[test]
    fn a_file_that_is_not_a_grid_is_named_and_not_echoed() {
        let options = ReadOptions::default();
        for text in [
            "secret-token hunter2\nmore\n",
            "\u{0}\u{1}binary",
            "",
            "12 13\n",
        ] {
            let error = HeightGrid::from_asc_str(text, &options).unwrap_err();
            assert!(matches!(error, Error::NotEsriAscii), "{text:?}: {error}");
        }
        let path = std::env::temp_dir().join(format!("passwords-{}.asc", std::process::id()));
        std::fs::write(&path, "root:x:0:0 hunter2\n").unwrap();
        let error = HeightGrid::load_asc(&path, &options)
            .unwrap_err()
            .to_string();
        std::fs::remove_file(&path).unwrap();
        assert!(error.contains(".asc: not an esri ascii grid"), "{error}");
        assert!(
            !error.contains("root") && !error.contains("hunter2"),
            "{error}"
        );
        // After a header key, an unknown key is named (it is a grid with a typo).
        let error = HeightGrid::from_asc_str("ncols 2\nnrowz 2\n", &options).unwrap_err();
        assert!(
            error.to_string().contains("unknown key \"nrowz\""),
            "{error}"
        );
    }
}
