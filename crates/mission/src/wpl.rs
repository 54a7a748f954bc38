//! QGC WPL 110 text missions (`mission_<label>.waypoints`), the format of ArduPilot's tools
//! (Mission Planner, MAVProxy, pymavlink's `mavwp`): a `QGC WPL 110` line, then one
//! tab-separated line per item, `seq current frame command param1 param2 param3 param4 x y z
//! autocontinue` (x the latitude, y the longitude, z the altitude in the frame). Line 0 is
//! home (`MAV_CMD_NAV_WAYPOINT` at home, frame `MAV_FRAME_GLOBAL`, AMSL, current = 1), as
//! ArduPilot stores it; the items after it are the `.plan`'s, in its order, with the same
//! values ([`crate::qgc::mavlink_items`]). A parameter the `.plan` writes as `null` (NaN:
//! "the vehicle's default", e.g. its current yaw) is written `NaN`, which pymavlink and
//! QGroundControl read back as NaN.

use std::io::Write;

use crate::error::{MissionError, Result};
use crate::geo::Placement;
use crate::qgc::{flight_of, mav_cmd, mav_frame, mavlink_items};
use crate::result::PlanResult;

/// The number as the file writes it: Rust's shortest round-trip form (a value read back is
/// the same `f64`), `NaN` for none.
fn number(value: Option<f64>) -> String {
    match value {
        Some(v) if v.is_finite() => v.to_string(),
        _ => "NaN".to_owned(),
    }
}

/// One line: `seq current frame command p1 p2 p3 p4 x y z autocontinue`.
fn line(seq: usize, current: bool, frame: u32, command: u32, params: &[Option<f64>; 7]) -> String {
    let mut fields = vec![
        seq.to_string(),
        u8::from(current).to_string(),
        frame.to_string(),
        command.to_string(),
    ];
    fields.extend(params.iter().map(|p| number(*p)));
    fields.push("1".to_owned());
    fields.join("\t")
}

/// The QGC WPL 110 mission of the chosen trajectory `index` (see the module docs).
///
/// # Errors
/// [`MissionError::NoGeographicOrigin`]; [`flight_of`]'s errors; projection and writer errors.
pub fn write_qgc_wpl(report: &PlanResult, index: usize, mut writer: impl Write) -> Result<()> {
    let placement = Placement::of(report)?.ok_or(MissionError::NoGeographicOrigin)?;
    let flight = flight_of(report, index)?;
    let home = flight.flight.home;
    let [longitude, latitude, altitude] = placement.to_wgs84([home.x, home.y, home.z])?;
    let mut text = String::from("QGC WPL 110\n");
    let home_params = [
        Some(0.0),
        Some(0.0),
        Some(0.0),
        Some(0.0),
        Some(latitude),
        Some(longitude),
        Some(altitude),
    ];
    text.push_str(&line(
        0,
        true,
        mav_frame::GLOBAL,
        mav_cmd::NAV_WAYPOINT,
        &home_params,
    ));
    text.push('\n');
    for (k, item) in mavlink_items(report, flight)?.iter().enumerate() {
        text.push_str(&line(k + 1, false, item.frame, item.command, &item.params));
        text.push('\n');
    }
    writer.write_all(text.as_bytes())?;
    writer.flush()?;
    Ok(())
}
