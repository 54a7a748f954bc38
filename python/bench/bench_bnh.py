"""BNH, 100 x 250 (25,000 evaluations): skyfront from Python against the Rust run and pymoo.

Not part of CI (timings are not asserted). Build a release wheel first:

    pip install ./python pymoo          # or: cd python && maturin develop --release
    python python/bench/bench_bnh.py [--cli target/release/skyfront] [--repeat 7]

Prints, for each case, the median wall time over the repeats:
- skyfront.minimize("bnh") against the run's own in-process time (``result.elapsed``, the
  figure ``skyfront optimize`` prints as "wall time") and, with ``--cli``, the CLI's;
- skyfront.minimize on pymoo's BNH (evaluated in Python, one vectorised call per
  generation) against pymoo's NSGA-II on the same problem and budget.
"""

import argparse
import re
import statistics
import subprocess
import tempfile
import time

import skyfront


def median_time(function, repeat):
    times, value = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", help="path of a release `skyfront` binary")
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    budget = dict(population=100, generations=250, seed=1)

    for algorithm in ["nsga2", "bb-cmopso"]:
        wall, _ = median_time(lambda: skyfront.minimize("bnh", algorithm, **budget), args.repeat)
        inner = statistics.median(
            skyfront.minimize("bnh", algorithm, **budget).elapsed for _ in range(args.repeat)
        )
        line = (f"{algorithm:9} bnh built-in: python {wall * 1e3:7.2f} ms, "
                f"rust in-process {inner * 1e3:7.2f} ms, ratio {wall / inner:.2f}")
        if args.cli:
            cli_times = []
            with tempfile.TemporaryDirectory() as tmp:
                for _ in range(args.repeat):
                    out = subprocess.run(
                        [args.cli, "optimize", "--problem", "bnh", "--algorithm", algorithm,
                         "--population", "100", "--generations", "250", "--seed", "1",
                         "--output", f"{tmp}/f.csv"],
                        check=True, capture_output=True, text=True).stdout
                    cli_times.append(float(re.search(r"wall time: ([0-9.]+) ms", out)[1]))
            cli = statistics.median(cli_times) / 1e3
            line += f", CLI in-process {cli * 1e3:7.2f} ms, ratio {wall / cli:.2f}"
        print(line)

    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize as pymoo_minimize
    from pymoo.problems import get_problem

    problem = get_problem("bnh")
    ours, result = median_time(
        lambda: skyfront.minimize(problem, "nsga2", **budget), args.repeat)
    theirs, res = median_time(
        lambda: pymoo_minimize(problem, NSGA2(pop_size=100), ("n_gen", 250), seed=1,
                               verbose=False),
        max(1, args.repeat // 3))
    print(f"pymoo bnh (python evaluation): skyfront nsga2 {ours * 1e3:8.2f} ms "
          f"({result.evaluations} evaluations), pymoo NSGA2 {theirs * 1e3:8.2f} ms "
          f"({res.algorithm.evaluator.n_eval} evaluations), speed-up {theirs / ours:.1f}x")


if __name__ == "__main__":
    main()
