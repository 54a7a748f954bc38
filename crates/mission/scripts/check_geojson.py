#!/usr/bin/env python3
"""Opens the trajectories.geojson of a `skyfront plan` run with GDAL (through pyogrio) and checks
it against the DEM, independently of skyfront: every vertex lies on the DEM and at least the
minimum clearance above its cell height. Outside CI; its output is recorded in docs/plan.md.

    pip install pyogrio numpy
    skyfront plan --scenario crates/mission/tests/fixtures/jacksboro.toml --out /tmp/jb
    python3 crates/mission/scripts/check_geojson.py /tmp/jb \
        crates/geometry/tests/fixtures/jacksboro_dem.asc [--planar OTHER_RUN/trajectories.planar.json]

The DEM is an ESRI ASCII grid in longitude/latitude (its .prj says WGS84), heights in metres,
read here with numpy alone. The minimum clearance comes from the run's front.json
(`scenario.uav.min_altitude` in `length_unit`). With --planar, the planar file of a run with no
place on the Earth must NOT open as GeoJSON.
"""

import json
import struct
import sys
from pathlib import Path

import numpy as np
import pyogrio
from pyogrio.raw import read

METRES = {"km": 1000.0, "m": 1.0, "ft": 0.3048}


def read_ascii_grid(path):
    header = {}
    with open(path) as f:
        while True:
            position = f.tell()
            line = f.readline()
            key, *rest = line.split()
            if not key[0].isalpha():
                f.seek(position)
                break
            header[key.lower()] = float(rest[0])
        heights = np.loadtxt(f)
    cell = header["cellsize"]
    if "xllcenter" in header:
        west, south = header["xllcenter"] - cell / 2, header["yllcenter"] - cell / 2
    else:
        west, south = header["xllcorner"], header["yllcorner"]
    return heights, west, south, cell


def wkb_points(blob):
    """The (x, y, z) points of an ISO or extended WKB LineString Z."""
    order = "<" if blob[0] == 1 else ">"
    (kind,) = struct.unpack(order + "I", blob[1:5])
    assert kind in (1002, 0x80000002), f"not a LineString Z: {kind}"
    (count,) = struct.unpack(order + "I", blob[5:9])
    return [struct.unpack(order + "3d", blob[9 + 24 * k : 33 + 24 * k]) for k in range(count)]


def main():
    run, dem_path = Path(sys.argv[1]), Path(sys.argv[2])
    geojson = run / "trajectories.geojson"
    info = pyogrio.read_info(geojson)
    print(f"GDAL {pyogrio.__gdal_version_string__}, pyogrio {pyogrio.__version__}")
    print(f"{geojson.name}: driver {info['driver']}, crs {info['crs']}, "
          f"{info['features']} features, geometry {info['geometry_type']}")
    assert info["crs"] == "EPSG:4326", info["crs"]
    front = json.loads((run / "front.json").read_text())
    clearance = front["scenario"]["uav"]["min_altitude"] * METRES[front["length_unit"]]

    heights, west, south, cell = read_ascii_grid(dem_path)
    rows, columns = heights.shape
    east, north = west + columns * cell, south + rows * cell
    print(f"DEM {dem_path.name}: {columns} x {rows} cells of {cell:.6g} deg, "
          f"lon [{west:.5f}, {east:.5f}], lat [{south:.5f}, {north:.5f}]")

    meta, _, geometry, fields = read(geojson, where="kind = 'pareto_trajectory'")
    lines = [wkb_points(blob) for blob in geometry]
    vertices = [p for line in lines for p in line]
    margins = []
    for lon, lat, altitude in vertices:
        assert west <= lon <= east and south <= lat <= north, (lon, lat)
        column = min(int((lon - west) / cell), columns - 1)
        row = min(int((north - lat) / cell), rows - 1)
        margins.append(altitude - (heights[row, column] + clearance))
    lons = [p[0] for p in vertices]
    lats = [p[1] for p in vertices]
    print(f"{len(lines)} trajectories, {len(vertices)} vertices, lon [{min(lons):.5f}, "
          f"{max(lons):.5f}], lat [{min(lats):.5f}, {max(lats):.5f}]")
    print(f"minimum clearance {clearance:g} m; smallest margin above DEM + clearance "
          f"{min(margins):.3f} m; vertices below: {sum(m < -1e-6 for m in margins)}")
    assert min(margins) >= -1e-6

    if "--planar" in sys.argv:
        planar = Path(sys.argv[sys.argv.index("--planar") + 1])
        try:
            pyogrio.read_info(planar)
        except Exception as error:  # GDAL refuses it: what we want
            print(f"{planar.name}: GDAL refuses it ({type(error).__name__}: {error})")
        else:
            raise AssertionError(f"{planar} opened as a vector data set")
    print("ok")


if __name__ == "__main__":
    main()
