"""Shared helpers of the skyfront Python tests."""

import os
import pathlib
import subprocess
import sys
import threading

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


def find_cli():
    """The `skyfront` binary: $SKYFRONT_CLI, else the workspace's target directory."""
    if "SKYFRONT_CLI" in os.environ:
        return pathlib.Path(os.environ["SKYFRONT_CLI"])
    root = pathlib.Path(__file__).resolve().parents[2]
    for profile in ["release", "debug"]:
        path = root / "target" / profile / "skyfront"
        if path.exists():
            return path
    return None


@pytest.fixture
def cli():
    """Runs the `skyfront` binary with the given arguments and returns its stdout; skips
    the test when there is none (fails instead with SKYFRONT_REQUIRE_CLI=1, as in CI)."""
    binary = find_cli()
    if binary is None:
        if os.environ.get("SKYFRONT_REQUIRE_CLI"):
            pytest.fail("SKYFRONT_REQUIRE_CLI is set but no skyfront binary was found")
        pytest.skip("no skyfront binary (build it with cargo build -p skyfront-cli)")

    def run(*args):
        done = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


def python_ticks_during(run):
    """How many times a Python thread counted while ``run()`` ran: thousands when ``run``
    releases the GIL, next to none when it holds it."""
    ticks = [0]
    done = threading.Event()

    def spin():
        while not done.is_set():
            ticks[0] += 1

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    thread = threading.Thread(target=spin)
    thread.start()
    try:
        before = ticks[0]
        run()
        return ticks[0] - before
    finally:
        done.set()
        thread.join()
        sys.setswitchinterval(old)
