"""Equality constraints from Python problems: pymoo's ``n_eq_constr`` and ``out["H"]``."""

import numpy as np
import pytest

import skyfront
from conftest import hypervolume_2d

ALGORITHMS = ["bb-cmopso", "nsga2"]


class OnTheCurve:
    """Minimise (x1, 1 - sqrt(x1) + x2^2) on [0, 1]^2 subject to h = x2 - 1/2 = 0. Without
    the constraint x2 = 0 would be optimal; with it the Pareto front is the curve
    f2 = 5/4 - sqrt(f1), f1 in [0, 1], whose hypervolume against (1.1, 1.35) is
    int_0^1 (0.1 + sqrt(f)) df + 0.1 * 1.1 = 0.1 + 2/3 + 0.11."""

    n_var = 2
    n_obj = 2
    n_ieq_constr = 0
    n_eq_constr = 1
    xl = np.zeros(2)
    xu = np.ones(2)

    def _evaluate(self, X, out, *args, **kwargs):
        out["F"] = np.column_stack([X[:, 0], 1.0 - np.sqrt(X[:, 0]) + X[:, 1] ** 2])
        out["H"] = (X[:, 1] - 0.5)[:, None]


class OnTheCurveAsInequality(OnTheCurve):
    """The same problem with h written as the inequality |h| - delta <= 0, whose violation
    max(0, |h| - delta) is the one skyfront-moo gives the equality."""

    n_ieq_constr = 1
    n_eq_constr = 0

    def _evaluate(self, X, out, *args, **kwargs):
        super()._evaluate(X, out)
        out["G"] = np.abs(out.pop("H")) - 1e-4


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_the_front_is_the_constrained_one(algorithm):
    r = skyfront.minimize(OnTheCurve(), algorithm, population=60, generations=100, seed=4)
    n = len(r.X)
    assert r.feasible and r.G.shape == (n, 0) and r.H.shape == (n, 1) and n >= 20
    np.testing.assert_array_equal(r.H[:, 0], r.X[:, 1] - 0.5)
    assert np.all(np.abs(r.H) <= 1e-4) and np.all(r.CV == 0)
    # On the known front f2 = 5/4 - sqrt(f1), up to |x2^2 - 1/4| <= 1.0001e-4 (|h| <= 1e-4).
    np.testing.assert_allclose(r.F[:, 1], 1.25 - np.sqrt(r.F[:, 0]), rtol=0, atol=1.01e-4)
    assert r.F[:, 0].min() < 0.01 and r.F[:, 0].max() > 0.99
    exact = 0.1 + 2.0 / 3.0 + 0.11
    assert 0.93 * exact < hypervolume_2d(r.F, np.array([1.1, 1.35])) <= exact


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_an_equality_is_the_inequality_of_its_violation(algorithm):
    kwargs = dict(population=40, generations=40, seed=5)
    eq = skyfront.minimize(OnTheCurve(), algorithm, **kwargs)
    ieq = skyfront.minimize(OnTheCurveAsInequality(), algorithm, **kwargs)
    for name in ["X", "F", "CV"]:
        np.testing.assert_array_equal(getattr(eq, name), getattr(ieq, name), err_msg=name)


def test_ask_and_tell_with_H_equals_minimize():
    problem = OnTheCurve()
    kwargs = dict(population=30, generations=20, seed=6)
    opt = skyfront.Optimizer("bb-cmopso", problem=problem, **kwargs)
    assert (opt.n_ieq_constr, opt.n_eq_constr) == (0, 1)
    while (X := opt.ask()) is not None:
        out = {}
        problem._evaluate(X, out)
        opt.tell(out["F"], H=out["H"])
    told, run = opt.result(), skyfront.minimize(problem, **kwargs)
    for name in ["X", "F", "H", "CV"]:
        np.testing.assert_array_equal(getattr(told, name), getattr(run, name), err_msg=name)


def test_the_tolerance_is_the_problems_equality_tolerance():
    loose = OnTheCurve()
    loose.equality_tolerance = 0.05
    r = skyfront.minimize(loose, population=40, generations=5, seed=1)
    h = np.abs(r.X[:, 1] - 0.5)
    assert r.feasible and np.all(h <= 0.05) and h.max() > 1e-4  # within 0.05, not 1e-4
    loose.equality_tolerance = -1.0
    with pytest.raises(ValueError, match="equality_tolerance"):
        skyfront.minimize(loose)
    loose.equality_tolerance = "tight"
    with pytest.raises(ValueError, match="equality_tolerance"):
        skyfront.minimize(loose)


def test_a_missing_or_misshapen_H_is_a_value_error():
    class NoH(OnTheCurve):
        def _evaluate(self, X, out, *args, **kwargs):
            super()._evaluate(X, out)
            del out["H"]

    with pytest.raises(ValueError, match=r'out\["H"\]: required.*1 equality'):
        skyfront.minimize(NoH(), generations=2)

    class WideH(OnTheCurve):
        def _evaluate(self, X, out, *args, **kwargs):
            super()._evaluate(X, out)
            out["H"] = np.zeros((len(X), 2))

    with pytest.raises(ValueError, match=r'out\["H"\]: expected shape \(\d+, 1\)'):
        skyfront.minimize(WideH(), generations=2)

    opt = skyfront.Optimizer(problem=OnTheCurve(), population=10, generations=2)
    X = opt.ask()
    with pytest.raises(ValueError, match="H: required"):
        opt.tell(X)
    with pytest.raises(ValueError, match=r"H: expected shape \(10, 1\)"):
        opt.tell(X, H=np.zeros((9, 1)))
    with pytest.raises(ValueError, match="NaN|finite"):
        opt.tell(X, H=np.full((10, 1), np.nan))
    opt.tell(X, H=np.zeros(10))  # a 1-D H is one column; the batch stayed pending
    assert opt.ask() is not None
