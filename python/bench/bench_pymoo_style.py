"""NSGA-II on BNH, 100 x 250 (25,000 evaluations), skyfront and pymoo side by side in one
process, the way a pymoo user writes it: pymoo's vectorised ``get_problem("bnh")``, an
``ElementwiseProblem`` BNH, the built-in ``"bnh"``, and a callback recording the front.

Not part of CI (timings are not asserted). Build a release wheel first:

    pip install ./python pymoo          # or: cd python && maturin develop --release
    python python/bench/bench_pymoo_style.py [--repeat 3]

Prints, per case, the median wall time over the repeats, the ratio to pymoo's time on the
same problem, and the hypervolume of the front against (140, 55) (with pymoo's G scaling the
feasible set is the same, so the hypervolumes compare).
"""

import argparse
import statistics
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.callback import Callback
from pymoo.core.problem import ElementwiseProblem
from pymoo.optimize import minimize as pymoo_minimize
from pymoo.problems import get_problem

import skyfront

REFERENCE = (140.0, 55.0)


def hypervolume_2d(F, reference=REFERENCE):
    F = np.asarray(F)
    F = F[np.all(F < reference, axis=1)]
    F = F[np.argsort(F[:, 0], kind="stable")]
    volume, best = 0.0, reference[1]
    for f1, f2 in F:
        if f2 < best:
            volume += (reference[0] - f1) * (best - f2)
            best = f2
    return volume


class ElementwiseBnh(ElementwiseProblem):
    def __init__(self):
        super().__init__(n_var=2, n_obj=2, n_ieq_constr=2, xl=np.array([0.0, 0.0]),
                         xu=np.array([5.0, 3.0]))

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = [4 * x[0] ** 2 + 4 * x[1] ** 2, (x[0] - 5) ** 2 + (x[1] - 5) ** 2]
        out["G"] = [((x[0] - 5) ** 2 + x[1] ** 2 - 25) / 25,
                    (7.7 - (x[0] - 8) ** 2 - (x[1] + 3) ** 2) / 7.7]


class RecordFront(Callback):
    def __init__(self):
        super().__init__()
        self.data["fronts"] = []

    def notify(self, algorithm):
        self.data["fronts"].append(algorithm.opt.get("F"))


def median_time(function, repeat):
    times, value = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    vectorised, elementwise = get_problem("bnh"), ElementwiseBnh()

    def pymoo(problem, callback=None):
        extra = {} if callback is None else {"callback": callback}
        return lambda: pymoo_minimize(problem, NSGA2(pop_size=100), ("n_gen", 250), seed=1,
                                      verbose=False, **extra)

    def sky(problem, callback=None):
        return lambda: skyfront.minimize(problem, "NSGA2", population=100, generations=250,
                                         seed=1, callback=callback)

    cases = [
        ("pymoo, get_problem('bnh') (vectorised)", "v", pymoo(vectorised)),
        ("skyfront, get_problem('bnh') (vectorised)", "v", sky(vectorised)),
        ("skyfront, 'bnh' (built-in, in Rust)", "v", sky("bnh")),
        ("pymoo, ElementwiseProblem BNH", "e", pymoo(elementwise)),
        ("skyfront, ElementwiseProblem BNH", "e", sky(elementwise)),
        ("pymoo, get_problem('bnh') + RecordFront callback", "c", pymoo(vectorised, RecordFront())),
        ("skyfront, get_problem('bnh') + RecordFront callback", "c", sky(vectorised, RecordFront())),
    ]
    baseline = {}
    print(f"NSGA-II, BNH, population 100, 250 generations, median of {args.repeat}")
    print(f"{'case':<55} {'time [s]':>9} {'pymoo / this':>13} {'HV':>9}")
    for name, group, function in cases:
        seconds, result = median_time(function, args.repeat)
        baseline.setdefault(group, seconds)
        print(f"{name:<55} {seconds:>9.4f} {baseline[group] / seconds:>12.1f}x "
              f"{hypervolume_2d(result.F):>9.1f}")


if __name__ == "__main__":
    main()
