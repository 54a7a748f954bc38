"""pymoo's NSGA-II tutorial problem ("Getting Started", part II: an ElementwiseProblem with two
constraints), with a callback that records the front, ``seed=None`` and a time termination,
run on skyfront: only the import and the ``minimize`` call differ from the pymoo script.

    python examples/python/pymoo_tutorial.py            # skyfront
    python examples/python/pymoo_tutorial.py --pymoo    # the same script on pymoo
    python examples/python/pymoo_tutorial.py --time 00:00:01

Needs pymoo (for ``ElementwiseProblem`` and ``Callback``, which skyfront takes as they are).
pymoo's tutorial also sets ``n_offsprings=10`` and ``eliminate_duplicates=True``: skyfront's
NSGA-II makes ``population`` offspring per generation (Deb 2002) and redraws a child
identical to a parent (``options={"duplicates": "redraw"}``, its default).
"""

import argparse

import numpy as np
from pymoo.core.callback import Callback
from pymoo.core.problem import ElementwiseProblem


class MyProblem(ElementwiseProblem):
    def __init__(self):
        super().__init__(n_var=2, n_obj=2, n_ieq_constr=2, xl=np.array([-2, -2]),
                         xu=np.array([2, 2]))

    def _evaluate(self, x, out, *args, **kwargs):
        f1 = 100 * (x[0] ** 2 + x[1] ** 2)
        f2 = (x[0] - 1) ** 2 + x[1] ** 2
        g1 = 2 * (x[0] - 0.1) * (x[0] - 0.9) / 0.18
        g2 = -20 * (x[0] - 0.4) * (x[0] - 0.6) / 4.8
        out["F"] = [f1, f2]
        out["G"] = [g1, g2]


class RecordFront(Callback):
    """Records the front (pymoo's ``algorithm.opt``) after every generation."""

    def __init__(self):
        super().__init__()
        self.data["fronts"] = []

    def notify(self, algorithm):
        self.data["fronts"].append(algorithm.opt.get("F"))


def run_pymoo(problem, callback, time):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.optimize import minimize

    algorithm = NSGA2(pop_size=40, crossover=SBX(prob=0.9, eta=15), mutation=PM(eta=20),
                      eliminate_duplicates=True)
    return minimize(problem, algorithm, ("time", time), callback=callback, seed=None,
                    verbose=False)


def run_skyfront(problem, callback, time):
    import skyfront

    return skyfront.minimize(problem, "NSGA2", population=40, time=time, callback=callback,
                             seed=None, verbose=False,
                             options={"crossover": {"probability": 0.9, "distribution_index": 15},
                                      "mutation": {"distribution_index": 20}})


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--pymoo", action="store_true", help="run the script on pymoo")
    parser.add_argument("--time", default="00:00:05", help="the time termination")
    args = parser.parse_args()

    problem = MyProblem()
    callback = RecordFront()
    res = (run_pymoo if args.pymoo else run_skyfront)(problem, callback, args.time)

    X, F = res.X, res.F
    fronts = callback.data["fronts"]
    print(f"generations recorded: {len(fronts)}")
    print(f"front: {len(F)} solutions, f1 in [{F[:, 0].min():.4g}, {F[:, 0].max():.4g}], "
          f"f2 in [{F[:, 1].min():.4g}, {F[:, 1].max():.4g}]")
    print(f"exec_time: {res.exec_time:.3f} s")
    print(f"X shape: {X.shape}")


if __name__ == "__main__":
    main()
