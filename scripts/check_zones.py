#!/usr/bin/env python3
"""Checks a written plan against no-fly zones with an independent polygon library (shapely).

Not part of CI (it needs shapely: `python3 -m venv /tmp/venv && /tmp/venv/bin/pip install
shapely`). Usage:

    python3 scripts/check_zones.py OUT/trajectories.geojson ZONES.geojson [ZONES.geojson ...]

Each zone file is a GeoJSON FeatureCollection of Polygon/MultiPolygon features in WGS84 with
the properties skyfront reads (`lower`, `upper` in metres, `lower_reference`,
`upper_reference`: docs/scenario.md, "Airspace"). The zones that skyfront itself wrote into
trajectories.geojson (`kind = "no_fly_zone"`, circles as their outer polygons) are checked as
well. Every segment of every Pareto trajectory (`kind = "pareto_trajectory"`, [longitude,
latitude, altitude in metres]) is intersected with every zone's polygon in longitude/latitude;
where it crosses, the altitude along the crossing is compared with the zone's floor and
ceiling (an AGL limit is taken as unbounded: the script has no DEM, so it checks the stricter
column). A segment is taken as straight in longitude/latitude; skyfront's are straight in its
planning frame, which differs by centimetres over the segments of a plan.

Prints, per zone, how many trajectories come within 1 km and the smallest horizontal distance
(metres, local equirectangular scale); exits 1 when any trajectory enters a zone.
"""

import json
import math
import sys

from shapely.geometry import LineString, Point, shape
from shapely.ops import nearest_points


def zones_of(path):
    """(name, polygon, lower, upper) of each polygon of a zone file."""
    with open(path, encoding="utf-8") as f:
        collection = json.load(f)
    zones = []
    for index, feature in enumerate(collection["features"]):
        properties = feature.get("properties") or {}
        if collection.get("type") != "FeatureCollection":
            raise SystemExit(f"{path}: not a FeatureCollection")
        name = properties.get("name") or f"{path}#{index}"

        def limit(key, unbounded):
            value = properties.get(key)
            if value is None:
                return unbounded
            if str(properties.get(key + "_reference", "AMSL")).upper() == "AGL":
                return unbounded
            return float(value)

        lower = limit("lower", -math.inf)
        upper = limit("upper", math.inf)
        geometry = shape(feature["geometry"])
        polygons = list(geometry.geoms) if geometry.geom_type == "MultiPolygon" else [geometry]
        for polygon in polygons:
            zones.append((name, polygon, lower, upper))
    return zones


def written_zones(collection):
    """The zones skyfront wrote into trajectories.geojson."""
    zones = []
    for feature in collection["features"]:
        properties = feature["properties"]
        if properties.get("kind") != "no_fly_zone":
            continue
        lower = properties.get("lower_m")
        upper = properties.get("upper_m")
        zones.append(
            (
                "written: " + (properties.get("name") or "?"),
                shape(feature["geometry"]),
                -math.inf if lower is None else lower,
                math.inf if upper is None else upper,
            )
        )
    return zones


def metres_between(a, b):
    """Approximate horizontal distance in metres between two (lon, lat) points."""
    lat = math.radians(0.5 * (a[1] + b[1]))
    dx = (b[0] - a[0]) * 111_320.0 * math.cos(lat)
    dy = (b[1] - a[1]) * 110_574.0
    return math.hypot(dx, dy)


def enters(segment, polygon, lower, upper):
    """Whether the 3-D segment enters the prism (polygon between lower and upper)."""
    (x0, y0, z0), (x1, y1, z1) = segment
    line = LineString([(x0, y0), (x1, y1)])
    if not line.intersects(polygon):
        return False
    crossing = line.intersection(polygon)
    pieces = getattr(crossing, "geoms", [crossing])
    length = line.length
    for piece in pieces:
        if piece.is_empty:
            continue
        coords = list(piece.coords) if hasattr(piece, "coords") else [(piece.x, piece.y)]
        for c in coords:
            t = 0.0 if length == 0.0 else line.project(Point(c)) / length
            z = z0 + t * (z1 - z0)
            if lower <= z <= upper:
                return True
        # A crossing whose ends are both below the floor or above the ceiling may still pass
        # the band in between if the altitude changes sign across it: check the range.
        ts = [0.0 if length == 0.0 else line.project(Point(c)) / length for c in coords]
        zs = [z0 + t * (z1 - z0) for t in ts]
        if min(zs) <= upper and max(zs) >= lower:
            return True
    return False


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    with open(argv[0], encoding="utf-8") as f:
        collection = json.load(f)
    trajectories = [
        f for f in collection["features"] if f["properties"].get("kind") == "pareto_trajectory"
    ]
    zones = [z for path in argv[1:] for z in zones_of(path)] + written_zones(collection)
    print(f"{len(trajectories)} Pareto trajectories, {len(zones)} zone polygons")
    violations = 0
    for name, polygon, lower, upper in zones:
        nearest = math.inf
        close = 0
        for trajectory in trajectories:
            points = trajectory["geometry"]["coordinates"]
            line = LineString([(p[0], p[1]) for p in points])
            # The horizontal distance: shapely's nearest points, converted to metres.
            p, q = nearest_points(line, polygon)
            distance = 0.0 if line.intersects(polygon) else metres_between((p.x, p.y), (q.x, q.y))
            nearest = min(nearest, distance)
            close += distance < 1000.0
            for segment in zip(points, points[1:]):
                if enters(segment, polygon, lower, upper):
                    violations += 1
                    print(
                        f"VIOLATION: trajectory {trajectory['properties']['index']} enters "
                        f"{name!r} on segment {segment}"
                    )
        limits = f"[{lower:g}, {upper:g}] m"
        print(
            f"zone {name!r} {limits}: {close} trajectories within 1 km, "
            f"nearest {nearest:.1f} m horizontally"
        )
    print("violations:", violations)
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
