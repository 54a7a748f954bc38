"""Bad input gives a Python exception with the Rust message, never a crash."""

import numpy as np
import pytest

import skyfront
from conftest import NumpyBnh


def test_unknown_algorithm():
    with pytest.raises(ValueError, match="unknown optimiser"):
        skyfront.minimize("bnh", "cmaes")


def test_unknown_problem_lists_the_names():
    with pytest.raises(ValueError, match="osy"):
        skyfront.minimize("no-such-problem")


def test_reserve_is_for_bb_cmopso_only():
    with pytest.raises(ValueError, match="reserve"):
        skyfront.minimize("bnh", "nsga2", reserve=50)


def test_one_budget_only():
    with pytest.raises(ValueError, match="evaluations, generations"):
        skyfront.minimize("bnh", evaluations=100, generations=10)


@pytest.mark.parametrize("kwargs", [{"population": 0}, {"generations": 0}, {"reserve": 0}])
def test_invalid_parameters(kwargs):
    with pytest.raises(ValueError):
        skyfront.minimize("bnh", **kwargs)


def test_negative_population_is_an_overflow_error():
    with pytest.raises(OverflowError):
        skyfront.minimize("bnh", population=-1)


def test_missing_attribute_names_it():
    class NoBounds:
        n_var, n_obj, n_ieq_constr = 2, 2, 0

        def _evaluate(self, X, out):
            out["F"] = X

    with pytest.raises(AttributeError, match="xl"):
        skyfront.minimize(NoBounds())

    class NoObj:
        n_var = 2

    with pytest.raises(ValueError, match="n_obj"):
        skyfront.minimize(NoObj())


def test_inverted_bounds():
    p = NumpyBnh()
    p.xl, p.xu = np.array([1.0, 0.0]), np.array([0.0, 3.0])
    with pytest.raises(ValueError, match="bound"):
        skyfront.minimize(p)


def test_equality_constraints_need_out_h():
    p = NumpyBnh()
    p.n_eq_constr = 1
    with pytest.raises(ValueError, match=r'out\["H"\]'):
        skyfront.minimize(p)


def test_an_exception_in_evaluate_propagates():
    class Failing(NumpyBnh):
        def _evaluate(self, X, out, *args, **kwargs):
            raise KeyError("simulator crashed")

    with pytest.raises(KeyError, match="simulator crashed"):
        skyfront.minimize(Failing(), generations=3)


def test_f_not_set():
    class Silent(NumpyBnh):
        def _evaluate(self, X, out, *args, **kwargs):
            pass

    with pytest.raises(ValueError, match='out\\["F"\\]'):
        skyfront.minimize(Silent(), generations=3)


def test_wrong_shape_of_f():
    class Transposed(NumpyBnh):
        def _evaluate(self, X, out, *args, **kwargs):
            super()._evaluate(X, out)
            out["F"] = out["F"].T

    with pytest.raises(ValueError, match="expected shape"):
        skyfront.minimize(Transposed(), generations=3)


def test_nan_objective():
    class Nan(NumpyBnh):
        def _evaluate(self, X, out, *args, **kwargs):
            super()._evaluate(X, out)
            out["F"][0, 1] = np.nan

    with pytest.raises(ValueError, match="NaN|nan|non-finite|finite"):
        skyfront.minimize(Nan(), generations=3)


def test_tell_before_ask():
    opt = skyfront.Optimizer("nsga2", problem="bnh", generations=3)
    with pytest.raises(ValueError, match="ask"):
        opt.tell(np.zeros((100, 2)), np.zeros((100, 2)))


def test_tell_wrong_shape_keeps_the_batch_pending():
    opt = skyfront.Optimizer("nsga2", problem="bnh", population=10, generations=3)
    X = opt.ask()
    with pytest.raises(ValueError, match="F: expected shape \\(10, 2\\)"):
        opt.tell(np.zeros((9, 2)), np.zeros((10, 2)))
    with pytest.raises(ValueError, match="G: required"):
        opt.tell(np.zeros((10, 2)))
    F, G = skyfront.Problem("bnh").evaluate(X)
    opt.tell(F, G)
    assert opt.ask().shape == (10, 2)


def test_result_before_any_tell():
    opt = skyfront.Optimizer("nsga2", problem="bnh", generations=3)
    with pytest.raises(ValueError):
        opt.result()


def test_problem_evaluate_checks_the_width():
    with pytest.raises(ValueError, match="expected shape"):
        skyfront.Problem("bnh").evaluate(np.zeros((4, 3)))
