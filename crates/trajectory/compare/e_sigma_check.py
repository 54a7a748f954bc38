#!/usr/bin/env python3
"""Independent cross-check of the E-sigma model of skyfront-trajectory (not run in CI).

Re-implements f1 (fuel), f2 (concealment) and f3 (threat degree) directly from
docs/model.md with numpy, computes E f and sigma f by scipy.integrate.quad over the belief
level alpha of the inverse distribution of each criterion (Theorem 1:
Psi^-1(alpha) = sum_j A_j g_j(Phi_j^-1(alpha)), every coefficient A_j >= 0), and compares
them with `skyfront eval` on the same scenario, terrain and trajectories.

Usage (from the repository root):

    cargo build -p skyfront-cli
    cargo run -p skyfront-trajectory --example export_terrain -- /tmp/paper_terrain.asc
    python3 crates/trajectory/compare/e_sigma_check.py \
        --skyfront target/debug/skyfront --terrain /tmp/paper_terrain.asc

The scenario is `skyfront scenario paper` (read back with tomllib); the terrain enters only
through h_avg, the mean of the exported grid (computed here with numpy). Needs numpy and
scipy (`pip install numpy scipy`).
"""

import argparse
import json
import math
import pathlib
import subprocess
import sys
import tempfile
import tomllib

import numpy as np
from scipy.integrate import quad

SQRT3_OVER_PI = math.sqrt(3.0) / math.pi


# --- Uncertainty distributions (Liu): inverse Phi^-1(alpha) and Phi(0) ---------------------

def inverse(dist, alpha):
    """Phi^-1(alpha) of a scenario distribution table."""
    kind = dist["type"]
    if kind == "linear":  # L(a, b)
        return (1.0 - alpha) * dist["a"] + alpha * dist["b"]
    if kind == "normal":  # N(e, sigma): e + sigma sqrt(3)/pi ln(alpha / (1 - alpha))
        return dist["e"] + dist["sigma"] * SQRT3_OVER_PI * math.log(alpha / (1.0 - alpha))
    if kind == "exponential":  # E(lambda): -ln(1 - alpha) / lambda
        return -math.log1p(-alpha) / dist["lambda"]
    if kind == "lognormal":
        return math.exp(dist["e"] + dist["sigma"] * SQRT3_OVER_PI * math.log(alpha / (1.0 - alpha)))
    raise ValueError(f"distribution {kind} not handled by this check")


def level_of_zero(dist):
    """The belief level alpha with Phi^-1(alpha) = 0 (a kink of max(x, 0)), or None."""
    kind = dist["type"]
    if kind == "linear" and dist["a"] < 0.0 < dist["b"]:
        return -dist["a"] / (dist["b"] - dist["a"])
    if kind == "normal":
        return 1.0 / (1.0 + math.exp(dist["e"] / (dist["sigma"] * SQRT3_OVER_PI)))
    return None


def moments(terms):
    """E and sigma of f = sum_j A_j g_j(xi_j) with all xi_j at the same level (Theorem 1).

    terms: list of (A_j, distribution, g_j)."""
    def psi(alpha):
        return sum(a * g(inverse(d, alpha)) for a, d, g in terms)

    breaks = sorted({b for _, d, _ in terms if (b := level_of_zero(d)) is not None and 0 < b < 1})
    options = dict(limit=1000, epsabs=0.0, epsrel=1e-12)
    if breaks:
        options["points"] = breaks
    e, _ = quad(psi, 0.0, 1.0, **options)
    v, _ = quad(lambda a: (psi(a) - e) ** 2, 0.0, 1.0, **options)
    return e, math.sqrt(max(v, 0.0))


# --- The model of docs/model.md ------------------------------------------------------------

def identity(x):
    return x


def clamped(x):
    return max(x, 0.0)


def clamped4(x):
    return max(x, 0.0) ** 4


def e_sigma(scenario, h_avg, path):
    """The six E-sigma objectives of a trajectory (array of points, start to target)."""
    p = np.asarray(path, dtype=float)
    steps = np.diff(p, axis=0)
    length = float(np.sum(np.linalg.norm(steps, axis=1)))
    altitude_sum = float(np.sum(0.5 * (p[:-1, 2] + p[1:, 2])))

    readings = scenario["readings"]
    floor = readings["distance_floor"]
    linear = clamped if readings["radius"] == "clamped" else identity
    radar_g = clamped4 if readings["radar_term"] == "ratio-fourth-power" else linear
    cloud_divisor = 2.0 if readings["cloud_term"] == "half-side" else 1.0

    # Inner equipartition points P_{i,k} = (k P_{i-1} + (n - k) P_i) / n, k = 1..n-1.
    n = scenario["sampling"]["threat_points_per_segment"] + 1
    k = np.arange(1, n)[None, :, None]
    points = (k * p[:-1, None, :] + (n - k) * p[1:, None, :]) / n  # (segments, n-1, 3)

    def coefficient(kk, distances, weight):
        d = np.maximum(distances, floor)
        return kk * float(np.sum(np.mean(weight(d), axis=1)))

    threats = scenario["threats"]
    f3 = []
    for t in threats.get("thunderstorms", []):
        cx, cy = t["centre"]
        d = np.hypot(points[..., 0] - cx, points[..., 1] - cy)
        f3.append((coefficient(t["k"], d, lambda d: 1.0 / d), t["radius"], linear))
    for t in threats.get("clouds", []):
        c = np.asarray(t["centre"])
        d = np.max(np.abs(points - c), axis=2)
        f3.append((coefficient(t["k"], d, lambda d: 1.0 / (cloud_divisor * d)), t["side"], linear))
    for t in threats.get("radars", []):
        c = np.asarray(t["centre"])
        d = np.linalg.norm(points - c, axis=2)
        f3.append((coefficient(t["k"], d, lambda d: d ** -4.0), t["radius"], radar_g))

    fuel, concealment = scenario["fuel"], scenario["concealment"]
    f1 = [(length, fuel["per_length"], identity), (1.0, fuel["extra"], identity)]
    f2 = [(altitude_sum, concealment["per_altitude"], identity),
          (h_avg, concealment["per_mean_height"], identity)]
    out = {}
    for name, terms in (("f1", f1), ("f2", f2), ("f3", f3)):
        out[f"E_{name}"], out[f"sigma_{name}"] = moments(terms)
    out["length"] = length
    return out


def read_asc_mean(path):
    """h_avg: the mean of an ESRI ASCII grid (no no-data cells expected)."""
    with open(path) as f:
        header = {}
        for _ in range(6):
            position = f.tell()
            line = f.readline().split()
            if line and line[0].lower() in ("ncols", "nrows", "xllcorner", "yllcorner",
                                            "xllcenter", "yllcenter", "cellsize", "dx", "dy",
                                            "nodata_value"):
                header[line[0].lower()] = float(line[1])
            else:
                f.seek(position)
                break
        values = np.loadtxt(f)
    if "nodata_value" in header:
        raise ValueError("no-data cells are not handled by this check")
    assert values.shape == (int(header["nrows"]), int(header["ncols"]))
    return float(np.mean(values))


# --- Trajectories ----------------------------------------------------------------------------

def trajectories(scenario):
    start = np.asarray(scenario["start"], dtype=float)
    target = np.asarray(scenario["target"], dtype=float)
    nodes = scenario["nodes"]
    t = np.linspace(0.0, 1.0, nodes + 2)
    line = start + t[:, None] * (target - start)
    # 1. The straight line with every intermediate node lifted to 3 km.
    lifted = line.copy()
    lifted[1:-1, 2] = 3.0
    # 2. A detour: 20 km sideways at the middle (sin^2 profile), altitude 2 to 3.5 km.
    direction = (target - start)[:2] / np.linalg.norm((target - start)[:2])
    normal = np.array([-direction[1], direction[0]])
    detour = line.copy()
    detour[:, :2] += 20.0 * np.sin(np.pi * t)[:, None] ** 2 * normal
    detour[1:-1, 2] = 2.0 + 1.5 * np.sin(np.pi * t[1:-1])
    # 3. A low path that passes near every kind of threat (cloud I, radar II, storm II).
    wander = line.copy()
    wander[1:-1, 2] = 1.2
    wander[5, :] = [46.0, 50.0, 6.0]    # beside cloud I's centre (46.04, 53.06, 6.36)
    wander[9, :] = [80.0, 45.0, 7.0]    # near radar II (83.06, 45.41, 8.46)
    wander[12, :] = [70.0, 75.0, 3.0]   # near thunderstorm II's axis (69.85, 76.07)
    return {"straight_lifted": lifted, "detour": detour, "near_threats": wander}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--skyfront", default="skyfront", help="the skyfront binary")
    parser.add_argument("--terrain", required=True, help="the scenario's terrain as .asc")
    args = parser.parse_args()

    toml_text = subprocess.run([args.skyfront, "scenario", "paper"], check=True,
                               capture_output=True, text=True).stdout
    scenario = tomllib.loads(toml_text)
    h_avg = read_asc_mean(args.terrain)
    print(f"h_avg (numpy mean of {args.terrain}) = {h_avg!r}")
    keys = ["E_f1", "sigma_f1", "E_f2", "sigma_f2", "E_f3", "sigma_f3"]
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        scenario_path = pathlib.Path(tmp) / "paper.toml"
        scenario_path.write_text(toml_text)
        for name, path in trajectories(scenario).items():
            csv = pathlib.Path(tmp) / f"{name}.csv"
            csv.write_text("x,y,h\n" + "".join(f"{float(x)!r},{float(y)!r},{float(h)!r}\n" for x, y, h in path))
            rust = json.loads(subprocess.run(
                [args.skyfront, "eval", "--scenario", str(scenario_path), "--trajectory", str(csv)],
                check=True, capture_output=True, text=True).stdout)
            ours = e_sigma(scenario, h_avg, path)
            print(f"\n{name}: feasible (Rust) = {rust['feasible']}")
            print(f"  {'':9} {'python (quad)':>22} {'skyfront eval':>22} {'rel. diff':>10}")
            for key in keys + ["length"]:
                r = rust["length"] if key == "length" else rust["objectives"][key]
                p = ours[key]
                rel = abs(p - r) / abs(p)
                worst = max(worst, rel)
                print(f"  {key:9} {p:22.15g} {r:22.15g} {rel:10.2e}")
    print(f"\nlargest relative difference: {worst:.2e}")
    return 0 if worst < 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main())
