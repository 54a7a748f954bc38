"""Cross-check skyfront-geometry's projections against pyproj (PROJ), outside CI.

    python -m venv /tmp/venv && /tmp/venv/bin/pip install pyproj
    /tmp/venv/bin/python crates/geometry/scripts/crosscheck_pyproj.py

Runs the example `project_points` (cargo) on random points and compares with pyproj:
- the local frame (transverse Mercator, k0 = 1, centred on the space) at 200 random centres
  with 50 points each within +-1 degree (about 110 km): forward difference in metres and
  the round-trip (inverse of forward) in degrees;
- UTM zones (WGS84 north/south) and Web Mercator: forward difference in metres;
- the frame's length error: planar distance / geodesic distance (pyproj.Geod, WGS84) - 1
  between points of a 100 km x 100 km box around the centre.
Prints the largest of each; docs/geometry.md records them.
"""

import math
import random
import subprocess

from pyproj import CRS, Geod, Transformer

random.seed(12)
ROOT = subprocess.run(
    ["git", "rev-parse", "--show-toplevel"], capture_output=True, text=True, check=True
).stdout.strip()


def ours(lines):
    out = subprocess.run(
        ["cargo", "run", "-q", "-p", "skyfront-geometry", "--example", "project_points"],
        input="\n".join(lines) + "\n",
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    ).stdout
    return [tuple(map(float, row.split())) for row in out.strip().splitlines()]


def main():
    # The local frame.
    lines, reference = [], []
    for _ in range(200):
        lon0, lat0 = random.uniform(-180, 180), random.uniform(-80, 80)
        tm = Transformer.from_crs(
            "EPSG:4326",
            CRS.from_proj4(f"+proj=tmerc +lat_0={lat0!r} +lon_0={lon0!r} +k_0=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m"),
            always_xy=True,
        )
        for _ in range(50):
            lon, lat = lon0 + random.uniform(-1, 1), max(-89.0, min(89.0, lat0 + random.uniform(-1, 1)))
            lines.append(f"tm {lon0!r} {lat0!r} {lon!r} {lat!r}")
            reference.append((tm.transform(lon, lat), (lon, lat)))
    got = ours(lines)
    forward = max(math.hypot(g[0] - r[0][0], g[1] - r[0][1]) for g, r in zip(got, reference))
    trip = max(max(abs(g[2] - r[1][0]), abs(g[3] - r[1][1])) for g, r in zip(got, reference))
    print(f"local frame: {len(got)} points, max forward difference {forward:.3e} m, "
          f"max round trip {trip:.3e} deg")

    # UTM and Web Mercator.
    lines, reference = [], []
    for _ in range(2000):
        zone = random.randint(1, 60)
        south = random.random() < 0.5
        code = (32700 if south else 32600) + zone
        lon = -180 + 6 * (zone - 1) + 3 + random.uniform(-3, 3)
        lat = random.uniform(-80, 0) if south else random.uniform(0, 84)
        lines.append(f"crs {code} {lon!r} {lat!r}")
        reference.append(Transformer.from_crs("EPSG:4326", f"EPSG:{code}", always_xy=True).transform(lon, lat))
    web = Transformer.from_crs("EPSG:4326", "EPSG:3857", always_xy=True)
    for _ in range(500):
        lon, lat = random.uniform(-180, 180), random.uniform(-85, 85)
        lines.append(f"crs 3857 {lon!r} {lat!r}")
        reference.append(web.transform(lon, lat))
    got = ours(lines)
    utm = max(math.hypot(g[0] - r[0], g[1] - r[1]) for g, r in zip(got[:2000], reference[:2000]))
    wm = max(math.hypot(g[0] - r[0], g[1] - r[1]) for g, r in zip(got[2000:], reference[2000:]))
    print(f"utm: 2000 points, max difference {utm:.3e} m; web mercator: 500 points, max {wm:.3e} m")

    # The frame's length error over a 100 km x 100 km box, against geodesics.
    geod = Geod(ellps="WGS84")
    worst = 0.0
    for lon0, lat0 in [(8.5, 46.5), (-84.25, 36.59), (150.0, -33.9), (20.0, 69.0), (0.0, 0.0)]:
        tm = Transformer.from_crs(
            CRS.from_proj4(f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k_0=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m"),
            "EPSG:4326",
            always_xy=True,
        )
        box = [(x, y) for x in (-50e3, 0.0, 50e3) for y in (-50e3, 0.0, 50e3)]
        for i, a in enumerate(box):
            for b in box[i + 1:]:
                ga, gb = tm.transform(*a), tm.transform(*b)
                s = geod.inv(ga[0], ga[1], gb[0], gb[1])[2]
                worst = max(worst, abs(math.dist(a, b) / s - 1))
    print(f"frame length error over 100 km x 100 km: max {worst:.3e} (relative)")


if __name__ == "__main__":
    main()
