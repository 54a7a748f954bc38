"""Expensive evaluations farmed out to Dask workers with ask/tell.

The optimiser runs here (it is cheap); each batch it asks for is split into blocks that Dask
evaluates on its workers with ``client.map``, and the values are told back in the order asked.
Every random draw happens in ``ask``, so the front is bit for bit the single-process front of
the same seed, however many workers evaluate and in whatever order they finish.

    pip install ./python "dask[distributed]"
    python examples/python/dask_ask_tell.py            # a LocalCluster of 2 processes
    python examples/python/dask_ask_tell.py tcp://scheduler:8786   # an existing cluster

``slow_osy`` stands for a simulator: OSY (Osyczka and Kundu) in NumPy with a delay per row.
Defined in ``__main__``, it is pickled by value, so the workers need no copy of this file.
"""

import sys
import time

import numpy as np
from dask.distributed import Client, LocalCluster

import skyfront


def slow_osy(X, delay=0.002):
    """OSY's objectives and constraints (``g <= 0``) for the rows of ``X``, slowly."""
    time.sleep(delay * len(X))
    x1, x2, x3, x4, x5, x6 = X.T
    F = np.column_stack([
        -(25 * (x1 - 2) ** 2 + (x2 - 2) ** 2 + (x3 - 1) ** 2 + (x4 - 4) ** 2 + (x5 - 1) ** 2),
        x1**2 + x2**2 + x3**2 + x4**2 + x5**2 + x6**2,
    ])
    G = np.column_stack([
        2 - x1 - x2,
        x1 + x2 - 6,
        x2 - x1 - 2,
        x1 - 3 * x2 - 2,
        (x3 - 3) ** 2 + x4 - 4,
        4 - (x5 - 3) ** 2 - x6,
    ])
    return F, G


class Osy:
    """The problem's shape, pymoo style (``_evaluate`` is used by the single-process check)."""

    n_var, n_obj, n_ieq_constr = 6, 2, 6
    xl = np.array([0, 0, 1, 0, 1, 0], dtype=float)
    xu = np.array([10, 10, 5, 6, 5, 10], dtype=float)

    def _evaluate(self, X, out, *args, **kwargs):
        out["F"], out["G"] = slow_osy(X, delay=0.0)


def main():
    address = sys.argv[1] if len(sys.argv) > 1 else None
    cluster = None
    if address is None:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                               dashboard_address=None)
        address = cluster
    settings = dict(population=100, generations=60, seed=1)
    with Client(address) as client:
        workers = len(client.scheduler_info()["workers"])
        optimizer = skyfront.Optimizer("bb-cmopso", problem=Osy(), **settings)
        start = time.perf_counter()
        while (X := optimizer.ask()) is not None:
            blocks = np.array_split(X, 4 * workers)
            values = client.gather(client.map(slow_osy, blocks, pure=False))
            optimizer.tell(np.vstack([f for f, _ in values]), np.vstack([g for _, g in values]))
        result = optimizer.result()
        seconds = time.perf_counter() - start
    if cluster is not None:
        cluster.close()
    single = skyfront.minimize(Osy(), "bb-cmopso", **settings)
    same = np.array_equal(result.F, single.F) and np.array_equal(result.X, single.X)
    print(f"{result.X.shape[0]} Pareto solutions after {result.evaluations} evaluations "
          f"on {workers} workers in {seconds:.1f} s; same front as one process: {same}")
    if not same:
        sys.exit(1)


if __name__ == "__main__":
    main()
