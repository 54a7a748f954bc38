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


def test_budgets_combine_and_the_first_reached_stops():
    r = skyfront.minimize("bnh", population=20, evaluations=100, generations=10)
    assert (r.evaluations, r.generations, r.stop_reason) == (100, 5, "evaluations")
    r = skyfront.minimize("bnh", population=20, evaluations=1000, generations=10)
    assert (r.evaluations, r.generations, r.stop_reason) == (200, 10, "generations")


@pytest.mark.parametrize("kwargs", [{"population": 0}, {"generations": 0}, {"reserve": 0}])
def test_invalid_parameters(kwargs):
    with pytest.raises(ValueError):
        skyfront.minimize("bnh", **kwargs)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"population": -5}, "population"),
        ({"population": 1}, "population"),
        ({"generations": -1}, "generations"),
        ({"evaluations": 0}, "evaluations"),
        ({"reserve": -3}, "reserve"),
        ({"seed": -1}, "seed"),
        ({"time": -2}, "time"),
        ({"time": "1:xx"}, "time"),
        ({"tolerance": -0.1}, "tolerance"),
        ({"tolerance": {"period": 0}}, "tolerance"),
        ({"tolerance": {"eps": 1}}, "tolerance"),
        ({"termination": ("n_iter", 3)}, "termination"),
        ({"kernels": "quick"}, "kernels"),
        ({"options": {"crossover": {"eta": 3}}}, "options"),
        ({"options": {"mutation_chi": -1.0}}, "mutation_chi"),
        ({"options": {"swarm_size": 10}}, "population="),
        ({"X0": np.full((2, 2), 99.0)}, "X0"),
        ({"X0": np.zeros((2, 3))}, "X0"),
        ({"algorithm": "cma-es"}, "algorithm"),
        ({"checkpoint_every": 2}, "checkpoint_every"),
        ({"xl": 0.0}, "xl"),
        ({"time": 1.0}, "horizon"),
    ],
)
def test_every_bad_argument_names_itself(kwargs, name):
    with pytest.raises(ValueError, match=name):
        skyfront.minimize("bnh", **kwargs)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"population": 2.5}, "population"),
        ({"population": True}, "population"),
        ({"seed": "one"}, "seed"),
        ({"time": [1]}, "time"),
        ({"callback": 3}, "callback"),
        ({"options": [1, 2]}, "options"),
    ],
)
def test_a_wrong_type_is_a_type_error_naming_the_argument(kwargs, name):
    with pytest.raises(TypeError, match=name):
        skyfront.minimize("bnh", **kwargs)


def test_nsga2_options_are_checked():
    with pytest.raises(ValueError, match="crossover"):
        skyfront.minimize("bnh", "nsga2", options={"crossover": {"probability": 2.0}})
    with pytest.raises(ValueError, match="kernels"):
        skyfront.minimize("bnh", "nsga2", kernels="reference")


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
