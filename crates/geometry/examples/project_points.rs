//! Projects points read from stdin, for the pyproj cross-check
//! (`crates/geometry/scripts/crosscheck_pyproj.py`); not part of CI.
//!
//! Input lines: `tm LON0 LAT0 LON LAT` (the local frame centred on LON0, LAT0, metres) or
//! `crs CODE LON LAT` (EPSG code). Output per line: `x y lon_back lat_back` with full
//! precision, the back values from the inverse of the forward result.
#![allow(clippy::print_stdout)]

use std::io::BufRead;

use skyfront_geometry::{Crs, CrsTransform, LengthUnit, LocalFrame};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for line in std::io::stdin().lock().lines() {
        let line = line?;
        let words: Vec<&str> = line.split_whitespace().collect();
        let number = |i: usize| -> Result<f64, Box<dyn std::error::Error>> {
            Ok(words.get(i).ok_or("missing value")?.parse::<f64>()?)
        };
        let (forward, back) = match words.first().copied() {
            Some("tm") => {
                let frame = LocalFrame::new(number(1)?, number(2)?, LengthUnit::Metre)?;
                let p = frame.from_wgs84(number(3)?, number(4)?)?;
                (p, frame.to_wgs84(p.x, p.y)?)
            }
            Some("crs") => {
                let transform = CrsTransform::new(Crs::from_epsg(words[1].parse()?)?)?;
                let p = transform.from_wgs84(number(2)?, number(3)?)?;
                (p, transform.to_wgs84(p.x, p.y)?)
            }
            _ => return Err(format!("bad line {line:?}").into()),
        };
        println!("{:?} {:?} {:?} {:?}", forward.x, forward.y, back.x, back.y);
    }
    Ok(())
}
