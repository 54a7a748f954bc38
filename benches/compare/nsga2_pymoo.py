"""pymoo side of the NSGA-II comparison (never run in CI).

Runs pymoo's NSGA-II (population 100, 250 generations = 25,000 evaluations, pymoo's
defaults: SBX eta 15 p 0.9, PM eta 20) on BNH and OSY for seeds 1..30, and computes the IGD of
each final front (res.F, pymoo's feasible non-dominated set) against the dense exact front
written by our example:

    cargo run --release -p skyfront-moo --example nsga2_compare -- benches/compare/out
    python3 benches/compare/nsga2_pymoo.py benches/compare/out

Writes <dir>/<problem>_pymoo.csv (seed, igd, milliseconds, front_size) and prints a summary
next to ours (<dir>/<problem>_skyfront.csv).
"""

import sys
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.igd import IGD
from pymoo.optimize import minimize
from pymoo.problems import get_problem


def summary(values):
    v = np.asarray(values, dtype=float)
    return v.mean(), v.std(ddof=1), np.median(v)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "benches/compare/out"
    seeds = range(1, 31)
    for name in ["bnh", "osy"]:
        reference = np.loadtxt(f"{out}/{name}_front.csv", delimiter=",", skiprows=1)
        indicator = IGD(reference)
        problem = get_problem(name)
        rows = []
        for seed in seeds:
            start = time.perf_counter()
            res = minimize(problem, NSGA2(pop_size=100), ("n_gen", 250), seed=seed, verbose=False)
            milliseconds = (time.perf_counter() - start) * 1e3
            assert res.algorithm.evaluator.n_eval == 25_000
            rows.append((seed, indicator(res.F), milliseconds, len(res.F)))
        with open(f"{out}/{name}_pymoo.csv", "w") as f:
            f.write("seed,igd,milliseconds,front_size\n")
            for r in rows:
                f.write(f"{r[0]},{r[1]!r},{r[2]:.3f},{r[3]}\n")
        ours = np.loadtxt(f"{out}/{name}_skyfront.csv", delimiter=",", skiprows=1)
        for label, igd, ms in [
            ("pymoo", [r[1] for r in rows], [r[2] for r in rows]),
            ("skyfront", ours[:, 1], ours[:, 2]),
        ]:
            m, s, med = summary(igd)
            print(
                f"{name} {label:9s} IGD mean {m:.4f} sd {s:.4f} median {med:.4f}; "
                f"time median {np.median(ms):.1f} ms"
            )
        better = int(np.sum(ours[:, 1] <= np.array([r[1] for r in rows])))
        print(f"{name}: skyfront IGD <= pymoo IGD in {better}/30 paired seeds")


if __name__ == "__main__":
    main()
