"""Shared helpers of the skyfront Python tests."""

import numpy as np
import pytest


class NumpyBnh:
    """BNH written in NumPy with the operations of the Rust problem in the same order (so the
    values are the same bits): a pymoo-shaped problem that is not pymoo."""

    n_var = 2
    n_obj = 2
    n_ieq_constr = 2
    xl = np.array([0.0, 0.0])
    xu = np.array([5.0, 3.0])

    def __init__(self):
        self.calls = 0

    def _evaluate(self, X, out, *args, **kwargs):
        self.calls += 1
        x1, x2 = X[:, 0], X[:, 1]
        out["F"] = np.column_stack(
            [4.0 * x1 * x1 + 4.0 * x2 * x2, (x1 - 5.0) ** 2 + (x2 - 5.0) ** 2]
        )
        out["G"] = np.column_stack(
            [(x1 - 5.0) ** 2 + x2 * x2 - 25.0, 7.7 - (x1 - 8.0) ** 2 - (x2 + 3.0) ** 2]
        )


def hypervolume_2d(F, reference):
    """Hypervolume of a two-objective set (minimisation) against ``reference``."""
    F = np.asarray(F)
    F = F[np.all(F < reference, axis=1)]
    F = F[np.argsort(F[:, 0], kind="stable")]
    volume, best = 0.0, reference[1]
    for f1, f2 in F:
        if f2 < best:
            volume += (reference[0] - f1) * (best - f2)
            best = f2
    return volume


@pytest.fixture
def numpy_bnh():
    return NumpyBnh()
