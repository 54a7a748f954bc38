#!/usr/bin/env python3
"""The checks of scripts/check-missions.sh on what MAVSDK and pymavlink read.

usage: check_missions.py WORK_DIR DEM.asc
WORK_DIR holds one folder per VEHICLE-FIRMWARE (a plan's out/ folder inside) and
mavsdk-px4.json, mavsdk-ardupilot.json (mavsdk_import.py's results). Exits 1 on any failure.
"""
import glob
import json
import math
import os
import sys

from pymavlink import mavwp

TAKEOFF = {"multirotor": 22, "fixed_wing": 22, "vtol": 84}
END = {("multirotor", "land"): 21, ("vtol", "land"): 85, ("fixed_wing", "loiter"): 17}
WAYPOINT, CHANGE_SPEED, LAND_START = 16, 178, 189


def dem_cell(path, lon, lat):
    """The height of the DEM cell holding (lon, lat) (ESRI ASCII, row 0 the northern one)."""
    with open(path) as f:
        header = {}
        for _ in range(5):
            key, value = f.readline().split()
            header[key.lower()] = float(value)
        rows = [line.split() for line in f]
    size = header["cellsize"]
    column = int((lon - header["xllcorner"]) // size)
    row_from_south = int((lat - header["yllcorner"]) // size)
    return float(rows[int(header["nrows"]) - 1 - row_from_south][column])


def main():
    work, dem = sys.argv[1], sys.argv[2]
    failures = []
    imported = {}
    for autopilot in ("px4", "ardupilot"):
        path = os.path.join(work, f"mavsdk-{autopilot}.json")
        for plan, entry in json.load(open(path))["plans"].items():
            imported[(autopilot, plan)] = entry
    ground = dem_cell(dem, -84.37, 36.47)
    shown = set()
    for run in sorted(glob.glob(os.path.join(work, "*-*"))):
        if not os.path.isdir(run):
            continue
        vehicle, firmware = os.path.basename(run).rsplit("-", 1)
        end = "loiter" if vehicle == "fixed_wing" else "land"
        plans = sorted(glob.glob(os.path.join(run, "out", "mission_*.plan")))
        if not plans:
            failures.append(f"{vehicle} {firmware}: no mission written")
        for plan in plans:
            name = os.path.relpath(plan, work)
            data = json.load(open(plan))
            items = data["mission"]["items"]
            commands = [i["command"] for i in items]
            home = data["mission"]["plannedHomePosition"]
            if commands[0] != TAKEOFF[vehicle]:
                failures.append(f"{name}: first command {commands[0]}")
            if commands[-1] != END[(vehicle, end)]:
                failures.append(f"{name}: last command {commands[-1]}")
            if abs(home[2] - ground) > 1e-6:
                failures.append(f"{name}: home {home[2]} m, DEM cell at the start {ground} m")
            autopilot = "ardupilot" if firmware == "ardupilot" else "px4"
            result = imported.get((autopilot, plan), {}).get("file", {})
            if not result.get("accepted"):
                failures.append(f"{name}: MAVSDK refused it: {result.get('error')}")
                continue
            read = result["items"]
            # MAVSDK puts plannedHomePosition first for ArduPilot.
            if autopilot == "ardupilot":
                read = read[1:]
            if [i["command"] for i in read] != commands:
                failures.append(f"{name}: MAVSDK read {[i['command'] for i in read]}")
            loader = mavwp.MAVWPLoader()
            waypoints = plan[: -len(".plan")] + ".waypoints"
            loader.load(waypoints)
            wpl = [loader.wp(k) for k in range(loader.count())]
            if [w.command for w in wpl[1:]] != commands:
                failures.append(f"{name}: mavwp read {[w.command for w in wpl[1:]]}")
            for mission_item, w in zip(items, wpl[1:]):
                x, y, z = mission_item["params"][4:7]
                for a, b in ((x, w.x), (y, w.y), (z, w.z)):
                    if a is not None and abs(a - b) > 1e-9 * max(1.0, abs(a)):
                        failures.append(f"{name}: .waypoints {b} != .plan {a}")
            if abs(wpl[0].z - home[2]) > 1e-9:
                failures.append(f"{name}: .waypoints home {wpl[0].z} != {home[2]}")
            key = vehicle
            if key not in shown and firmware == ("ardupilot" if vehicle == "multirotor" else "px4"):
                shown.add(key)
                print(f"\n{vehicle} ({firmware}) {name}: vehicleType {data['mission']['vehicleType']}, "
                      f"firmwareType {data['mission']['firmwareType']}, cruiseSpeed "
                      f"{data['mission']['cruiseSpeed']}, hoverSpeed {data['mission']['hoverSpeed']}, "
                      f"home {home}, geofence {len(data['geoFence']['polygons'])} polygon(s), "
                      f"MAVSDK read {result['geofence_items']} fence items")
                print(f"  MAVSDK ({imported[(autopilot, plan)].get('client', autopilot)} heartbeat {autopilot}):")
                for i in result["items"]:
                    print(f"    seq {i['seq']:2} cmd {i['command']:3} frame {i['frame']} "
                          f"p1..p4 {[round(i[f'param{k}'], 3) if not math.isnan(i[f'param{k}']) else 'nan' for k in range(1, 5)]} "
                          f"x {i['x']} y {i['y']} z {i['z']:.2f}")
                print("  pymavlink mavwp:")
                for w in wpl:
                    print(f"    seq {w.seq:2} cmd {w.command:3} frame {w.frame} current {w.current} "
                          f"p1..p4 {[w.param1, w.param2, w.param3, w.param4]} "
                          f"lat {w.x:.7f} lon {w.y:.7f} alt {w.z:.2f}")
    print()
    if failures:
        print("FAILED:")
        for failure in failures:
            print("  " + failure)
        sys.exit(1)
    print(f"all missions pass ({len(imported)} imports by MAVSDK, every .waypoints by mavwp)")


main()
