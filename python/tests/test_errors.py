"""Bad input gives a Python exception with the Rust message, never a crash."""

import re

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


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"kernels": None}, "kernels: expected 'fast' or 'reference', got None"),
        ({"kernels": 3}, "kernels: expected 'fast' or 'reference', got int"),
        ({"save_history": 1}, "save_history: expected a bool, got int"),
        ({"verbose": "yes"}, "verbose: expected a bool, got str"),
        ({"vectorized": None}, "vectorized: expected a bool, got None"),
        ({"overwrite_checkpoint": 0}, "overwrite_checkpoint: expected a bool, got int"),
    ],
)
def test_a_wrong_flag_or_kernels_type_names_the_argument(kwargs, message):
    with pytest.raises(TypeError, match=f"^{re.escape(message)}$"):
        skyfront.minimize("bnh", population=10, generations=2, **kwargs)
    if "vectorized" in kwargs or "kernels" in kwargs:
        with pytest.raises(TypeError, match=f"^{re.escape(message)}$"):
            skyfront.Optimizer(problem="bnh", **kwargs)


def test_numpy_bools_are_bools():
    r = skyfront.minimize("bnh", population=10, generations=2, save_history=np.True_)
    assert len(r.history) == 2


def test_problem_of_a_non_name_is_a_type_error_naming_it():
    with pytest.raises(TypeError, match="name: expected a built-in problem name"):
        skyfront.Problem(None)


@pytest.mark.parametrize("problem, shown", [(3, "int"), (None, "None")])
def test_a_problem_of_no_known_kind_says_what_a_problem_is(problem, shown):
    with pytest.raises(TypeError, match=f"problem: expected a built-in problem name.*got {shown}$"):
        skyfront.minimize(problem)


def test_bounds_of_none_are_named():
    class NoneBounds:
        n_var, n_obj, n_ieq_constr = 2, 2, 0
        xl, xu = None, np.ones(2)

        def _evaluate(self, X, out):
            out["F"] = X

    with pytest.raises(TypeError, match="problem.xl: expected a number or a sequence of numbers, got None"):
        skyfront.minimize(NoneBounds(), population=10, generations=2)


def test_result_before_any_generation_says_to_ask_first():
    opt = skyfront.Optimizer("nsga2", problem="bnh", generations=3)
    with pytest.raises(ValueError, match=r"no generation yet: call ask\(\)"):
        opt.result()


def test_the_optimizer_signature_shows_the_seed_default():
    import inspect

    params = inspect.signature(skyfront.Optimizer).parameters
    assert params["seed"].default == 1
    assert params["kernels"].default == "fast"
    assert params["vectorized"].default is False


def test_verbose_prints_no_negative_zero(capsys):
    skyfront.minimize("zdt1", population=10, generations=2, verbose=True)
    out = capsys.readouterr().out
    assert "-0.000000E0" not in out
    assert " 0 |" in out


@pytest.mark.parametrize(
    "text",
    [
        "Distribution.normal(0.0, 1.0)",
        "Distribution.linear(-1.5, 2.25)",
        "Distribution.zigzag(1.0, 2.0, 4.0)",
        "Distribution.lognormal(1.0, 0.5)",
        "Distribution.exponential(0.27)",
        "Distribution.empirical([(1.0, 0.1), (2.0, 0.5), (3.0, 0.9)])",
        "Distribution.constant(2.0)",
    ],
)
def test_a_distribution_repr_is_its_constructor_call(text):
    from skyfront import Distribution

    d = eval(text)
    assert repr(d) == text
    assert eval(repr(d)) == d


def test_a_path_of_the_wrong_type_names_the_argument(tmp_path):
    expected = "expected a path (str, bytes or os.PathLike), got int"
    for kwargs in [{"checkpoint": 3}, {"resume": 3}]:
        (name,) = kwargs
        with pytest.raises(TypeError, match=f"^{name}: {re.escape(expected)}$"):
            skyfront.minimize("bnh", population=10, generations=2, **kwargs)
    paper = skyfront.Scenario.paper()
    small = skyfront.Scenario.from_toml(paper.to_toml().replace("nodes = 15", "nodes = 5"))
    for kwargs in [{"checkpoint": 3}, {"resume": 3}]:
        (name,) = kwargs
        with pytest.raises(TypeError, match=f"^{name}: {re.escape(expected)}$"):
            skyfront.plan(small, population=10, generations=2, **kwargs)
    with pytest.raises(TypeError, match=f"^path: {re.escape(expected)}$"):
        skyfront.Scenario.load(3)
    result = skyfront.plan(small, population=10, generations=2)
    with pytest.raises(TypeError, match=f"^dir: {re.escape(expected)}$"):
        result.write(3)
    # Paths of every accepted kind still work.
    assert result.write(str(tmp_path / "a")) == result.write(tmp_path / "b")
