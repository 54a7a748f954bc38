"""minimize and Optimizer on built-in and pymoo-shaped problems: same seed, same front."""

import numpy as np
import pytest

import skyfront
from conftest import NumpyBnh, hypervolume_2d, python_ticks_during

ALGORITHMS = ["bb-cmopso", "nsga2"]


def drive(optimizer, evaluate):
    """Runs an Optimizer to the end, evaluating each batch with ``evaluate(X) -> (F, G)``."""
    batches = 0
    while (X := optimizer.ask()) is not None:
        F, G = evaluate(X)
        optimizer.tell(F, G)
        batches += 1
    assert optimizer.finished()
    return optimizer.result(), batches


def assert_same_front(a, b):
    for name in ["X", "F", "G", "CV"]:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.evaluations, a.generations, a.feasible) == (b.evaluations, b.generations, b.feasible)


def test_problem_names_are_the_rust_ones():
    names = skyfront.problem_names()
    assert "bnh" in names and "osy" in names and "zdt1" in names


def test_builtin_problem_is_pymoo_shaped():
    p = skyfront.Problem("osy")
    assert (p.n_var, p.n_obj, p.n_ieq_constr, p.n_eq_constr) == (6, 2, 6, 0)
    np.testing.assert_array_equal(p.xl, [0, 0, 1, 0, 1, 0])
    np.testing.assert_array_equal(p.xu, [10, 10, 5, 6, 5, 10])
    out = {}
    p._evaluate(np.array([[5.0, 1.0, 2.0, 0.0, 5.0, 0.0]]), out)
    # OSY at a hand-computed point: f1 = -(25*9 + 1 + 1 + 16 + 16) = -259, f2 = 25+1+4+0+25+0.
    np.testing.assert_allclose(out["F"], [[-259.0, 55.0]])
    assert out["G"].shape == (1, 6)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_minimize_returns_the_front_as_arrays(algorithm):
    r = skyfront.minimize("bnh", algorithm, population=40, generations=30, seed=3)
    assert r.algorithm == algorithm and r.feasible
    assert r.evaluations == 40 * 30 and r.generations == 30
    assert r.stop_reason == "generations"
    n = r.X.shape[0]
    assert n > 5 and r.X.shape == (n, 2) and r.F.shape == (n, 2) and r.G.shape == (n, 2)
    assert np.all(r.G <= 0) and np.all(r.CV == 0)
    # Non-dominated among themselves.
    for i in range(n):
        dominated = np.all(r.F <= r.F[i], axis=1) & np.any(r.F < r.F[i], axis=1)
        assert not dominated.any()


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_evaluation_budget(algorithm):
    r = skyfront.minimize("srn", algorithm, population=30, evaluations=1000, seed=2)
    assert r.evaluations == 1000 and r.stop_reason == "evaluations"


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_ask_tell_equals_minimize(algorithm):
    whole = skyfront.minimize("osy", algorithm, population=50, generations=40, seed=11)
    problem = skyfront.Problem("osy")
    opt = skyfront.Optimizer(algorithm, problem="osy", population=50, generations=40, seed=11)
    result, batches = drive(opt, problem.evaluate)
    assert batches == 40
    assert_same_front(whole, result)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_python_problem_gives_the_rust_front(algorithm, numpy_bnh):
    rust = skyfront.minimize("bnh", algorithm, population=60, generations=50, seed=5)
    python = skyfront.minimize(numpy_bnh, algorithm, population=60, generations=50, seed=5)
    assert numpy_bnh.calls == 50  # one vectorised call per generation
    assert_same_front(rust, python)
    opt = skyfront.Optimizer(algorithm, problem=NumpyBnh(), population=60, generations=50, seed=5)
    result, _ = drive(opt, skyfront.Problem("bnh").evaluate)
    assert_same_front(rust, result)


def test_different_seeds_differ():
    a = skyfront.minimize("bnh", "nsga2", population=20, generations=10, seed=1)
    b = skyfront.minimize("bnh", "nsga2", population=20, generations=10, seed=2)
    assert a.F.shape != b.F.shape or not np.array_equal(a.F, b.F)


def test_asking_twice_gives_the_same_batch():
    opt = skyfront.Optimizer("bb-cmopso", problem="bnh", population=10, generations=3)
    first = opt.ask()
    np.testing.assert_array_equal(first, opt.ask())
    assert first.shape == (10, 2)
    assert not opt.finished()


def test_reserve_changes_bb_cmopso():
    a = skyfront.minimize("bnh", population=50, generations=60, seed=4, reserve=20)
    b = skyfront.minimize("bnh", population=50, generations=60, seed=4)
    assert a.X.shape[0] <= 20 < b.X.shape[0]


def test_pymoo_problem_works_unchanged():
    pymoo_problems = pytest.importorskip("pymoo.problems")
    problem = pymoo_problems.get_problem("bnh")
    r = skyfront.minimize(problem, "bb-cmopso", population=100, generations=100, seed=1)
    assert r.feasible and r.X.shape[1] == 2
    assert np.all(r.X >= problem.xl) and np.all(r.X <= problem.xu)
    # pymoo's BNH scales its constraints, so the run differs from the built-in one bit for
    # bit, but the fronts cover the same region.
    builtin = skyfront.minimize("bnh", "bb-cmopso", population=100, generations=100, seed=1)
    ref = np.array([140.0, 50.0])
    assert hypervolume_2d(r.F, ref) == pytest.approx(hypervolume_2d(builtin.F, ref), rel=0.01)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_same_front_as_the_cli(algorithm, tmp_path, cli):
    out = tmp_path / "front.csv"
    cli("optimize", "--problem", "osy", "--algorithm", algorithm, "--population", 60,
        "--generations", 50, "--seed", 9, "--output", out)
    csv = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    r = skyfront.minimize("osy", algorithm, population=60, generations=50, seed=9)
    # The CLI writes shortest round-trip decimals: equal bits.
    np.testing.assert_array_equal(csv[:, :2], r.F)
    np.testing.assert_array_equal(csv[:, 2:], r.X)


def test_gil_is_released_for_builtin_problems():
    run = lambda: skyfront.minimize("dtlz2", "nsga2", population=100, generations=300, seed=1)
    assert python_ticks_during(run) > 1000


def test_reference_kernels_give_the_same_front():
    """BB-CMOPSO's reference kernels (the paper's rules as written) and the fast ones give the
    same front for a seed, bit for bit; an unknown name is a ValueError."""
    fronts = [
        skyfront.minimize("osy", population=40, reserve=60, evaluations=1_200, seed=3, kernels=k)
        for k in ("fast", "reference")
    ]
    assert fronts[0].F.shape[0] > 0
    assert fronts[0].F.tobytes() == fronts[1].F.tobytes()
    assert fronts[0].X.tobytes() == fronts[1].X.tobytes()
    with pytest.raises(ValueError, match="kernels"):
        skyfront.minimize("bnh", evaluations=200, kernels="slow")
