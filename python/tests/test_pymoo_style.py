"""What a pymoo user reaches for: callbacks, history, verbose, termination, the final
population, parameters, ElementwiseProblem and callables, seed=None."""

import numpy as np
import pytest

import skyfront
from conftest import NumpyBnh

ALGORITHMS = ["bb-cmopso", "nsga2"]


def same_front(a, b):
    for name in ["X", "F", "G", "CV", "pop_X", "pop_F", "pop_G"]:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.evaluations, a.generations) == (b.evaluations, b.generations)


def bnh(x):
    """BNH of one row, with the Rust problem's operations: ``(F, G)``."""
    x1, x2 = x[0], x[1]
    f = [4.0 * x1 * x1 + 4.0 * x2 * x2, (x1 - 5.0) ** 2 + (x2 - 5.0) ** 2]
    g = [(x1 - 5.0) ** 2 + x2 * x2 - 25.0, 7.7 - (x1 - 8.0) ** 2 - (x2 + 3.0) ** 2]
    return f, g


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_callback_sees_every_generation_and_history_records_it(algorithm):
    seen = []

    def callback(state):
        seen.append((state.n_gen, state.n_eval, len(state.opt), state.pop.X.shape))
        assert state.front is state.opt and state.evaluator.n_eval == state.n_eval

    r = skyfront.minimize("bnh", algorithm, population=20, generations=6, seed=2,
                          callback=callback, save_history=True)
    assert [s[0] for s in seen] == [1, 2, 3, 4, 5, 6]
    assert [s[1] for s in seen] == [20 * g for g in range(1, 7)]
    assert all(s[3] == (20, 2) for s in seen)
    assert len(r.history) == 6 and [h.n_gen for h in r.history] == [1, 2, 3, 4, 5, 6]
    last = r.history[-1]
    # The last state's front and population are the result's.
    np.testing.assert_array_equal(last.opt.F, r.F)
    np.testing.assert_array_equal(last.pop.get("X"), r.pop_X)
    X, F = last.pop.get("X", "F")
    np.testing.assert_array_equal(F, r.pop_F)
    if algorithm == "bb-cmopso":
        assert set(last.sets) == {"feasible_reserve", "infeasible_reserve", "personal_bests"}
        assert len(last.sets["personal_bests"]) == 20
    else:
        assert last.sets["rank"].shape == (20,) and last.sets["crowding"].shape == (20,)
    # Watching changes nothing.
    same_front(r, skyfront.minimize("bnh", algorithm, population=20, generations=6, seed=2))


def test_a_pymoo_callback_object_works():
    callback_module = pytest.importorskip("pymoo.core.callback")

    class Best(callback_module.Callback):
        def __init__(self):
            super().__init__()
            self.data["best"] = []

        def notify(self, algorithm):
            self.data["best"].append(algorithm.pop.get("F").min())

    best = Best()
    skyfront.minimize("bnh", "NSGA2", population=20, generations=5, callback=best)
    assert len(best.data["best"]) == 5


def test_callback_returning_false_stops_and_its_exception_propagates():
    r = skyfront.minimize("bnh", "nsga2", population=20, generations=50,
                          callback=lambda s: s.n_gen < 3)
    assert (r.generations, r.stop_reason) == (3, "observer")

    def boom(state):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        skyfront.minimize("bnh", population=20, generations=5, callback=boom)
    with pytest.raises(KeyError, match="from the callback"):
        skyfront.minimize(NumpyBnh(), population=20, generations=5, callback=boom)


def test_verbose_prints_a_line_per_generation(capsys):
    skyfront.minimize("bnh", "nsga2", population=20, generations=4, verbose=True)
    lines = capsys.readouterr().out.splitlines()
    rows = [line for line in lines if line.strip()[:1].isdigit()]
    assert len(rows) == 4 and "n_gen" in lines[1]
    assert rows[-1].split("|")[1].strip() == "80"


def test_result_has_the_final_population_and_pymoo_names():
    r = skyfront.minimize("osy", "nsga2", population=30, generations=10, seed=4)
    assert r.pop_X.shape == (30, 6) and r.pop_F.shape == (30, 2) and r.pop_G.shape == (30, 6)
    assert len(r.pop) == 30 and r.pop.feas.shape == (30,)
    np.testing.assert_array_equal(r.opt.X, r.X)
    assert r.exec_time == r.elapsed and r.success == r.feasible
    assert r.message.startswith("Stopped: the generation limit") and r.seed == 4


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_time_and_tolerance_terminations(algorithm):
    r = skyfront.minimize("bnh", algorithm, population=20, generations=10**8, time=0.2,
                          options={"horizon": {"iterations": 100}} if algorithm == "bb-cmopso" else None)
    assert r.stop_reason == "wall_time" and r.elapsed >= 0.2
    # Every finite movement is calm: 1 sets the reference, 2 is skipped, 3-5 are calm.
    r = skyfront.minimize("bnh", algorithm, population=20, generations=100,
                          tolerance={"tol": 1e300, "period": 3, "skip": 1})
    assert (r.generations, r.stop_reason) == (5, "tolerance")
    # pymoo's tuples, combined: the first reached stops.
    r = skyfront.minimize("bnh", algorithm, population=20,
                          termination=[("n_gen", 7), ("n_eval", 10**6), ("time", "01:00:00")])
    assert (r.generations, r.stop_reason) == (7, "generations")


def test_time_strings():
    for text in ["00:00:01", "0:01", "1", "1.5"]:
        r = skyfront.minimize("bnh", "nsga2", population=20, generations=2, time=text)
        assert r.generations == 2


def test_tolerance_rule_stops_where_pymoo_termination_would():
    """Replays the fronts of a run through pymoo's own termination object (the objective-space
    part of its default): it must first say 'terminated' at the generation the run stopped."""
    ftol = pytest.importorskip("pymoo.termination.ftol")
    robust = pytest.importorskip("pymoo.termination.robust")
    rule = {"tol": 0.02, "period": 8, "skip": 2}
    r = skyfront.minimize("bnh", "nsga2", population=40, generations=400, seed=7,
                          tolerance=rule, save_history=True)
    assert r.stop_reason == "tolerance" and r.generations < 400

    class Opt:
        def __init__(self, F):
            self.F = F

        def get(self, *names):
            values = {"F": self.F, "feas": np.ones(len(self.F), dtype=bool)}
            return tuple(values[n] for n in names) if len(names) > 1 else values[names[0]]

    class Algorithm:
        pass

    termination = robust.RobustTermination(
        ftol.MultiObjectiveSpaceTermination(rule["tol"], only_feas=True, n_skip=rule["skip"]),
        period=rule["period"],
    )
    stopped = None
    for state in r.history:
        algorithm = Algorithm()
        algorithm.opt = Opt(state.opt.F)
        termination.update(algorithm)
        if termination.has_terminated():
            stopped = state.n_gen
            break
    assert stopped == r.generations


@pytest.mark.parametrize("name, canonical", [
    ("NSGA2", "nsga2"), ("nsga-ii", "nsga2"), ("NSGA-II", "nsga2"),
    ("BB-CMOPSO", "bb-cmopso"), ("bbcmopso", "bb-cmopso"), ("BB_CMOPSO", "bb-cmopso"),
])
def test_algorithm_names_ignore_case_and_punctuation(name, canonical):
    a = skyfront.minimize("srn", name, population=20, generations=4, seed=3)
    b = skyfront.minimize("srn", canonical, population=20, generations=4, seed=3)
    assert a.algorithm == canonical
    same_front(a, b)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_options_reach_every_field(algorithm):
    defaults = skyfront.default_options(algorithm)
    base = skyfront.minimize("osy", algorithm, population=20, generations=10, seed=5)
    # The defaults given explicitly change nothing (the population keys are set by population=).
    given = {k: v for k, v in defaults.items() if k not in ("population_size", "swarm_size", "kernels")}
    same_front(base, skyfront.minimize("osy", algorithm, population=20, generations=10, seed=5,
                                       options=given))
    if algorithm == "nsga2":
        assert set(defaults["crossover"]) == {"probability", "distribution_index",
                                              "variable_probability", "swap_probability"}
        changed = {"crossover": {"distribution_index": 2.0, "probability": 1.0},
                   "mutation": {"distribution_index": 5.0,
                                "variable_probability": {"fixed": 0.5}}}
    else:
        assert {"mutation_chi", "infeasible_leader_start", "angle_space", "horizon",
                "initial_swarm", "gaussian_probability"} <= set(defaults)
        changed = {"mutation_chi": 1.0, "angle_space": "normalised",
                   "initial_swarm": {"feasible": {"max_samples": 400}}}
    other = skyfront.minimize("osy", algorithm, population=20, generations=10, seed=5,
                              options=changed)
    assert not np.array_equal(base.pop_X, other.pop_X)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_x0_seeds_the_initial_population(algorithm):
    X0 = np.array([[1.0, 1.0], [2.5, 0.5], [4.0, 2.0]])
    r = skyfront.minimize("bnh", algorithm, population=10, generations=1, X0=X0,
                          save_history=True)
    pop = r.history[0].pop.X
    if algorithm == "nsga2":
        # NSGA-II's survival writes its population in the sort's lexicographic order of the
        # objectives, not in the order asked: look the seeded points up by value.
        for x in X0:
            assert (pop == x).all(axis=1).any(), x
    else:
        np.testing.assert_array_equal(pop[:3], X0)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_elementwise_problem_and_callables_give_the_rust_front(algorithm):
    core = pytest.importorskip("pymoo.core.problem")

    class ElementwiseBnh(core.ElementwiseProblem):
        def __init__(self):
            super().__init__(n_var=2, n_obj=2, n_ieq_constr=2, xl=np.array([0.0, 0.0]),
                             xu=np.array([5.0, 3.0]))

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"], out["G"] = bnh(x)

    budget = dict(population=20, generations=8, seed=9)
    rust = skyfront.minimize("bnh", algorithm, **budget)
    same_front(rust, skyfront.minimize(ElementwiseBnh(), algorithm, **budget))
    same_front(rust, skyfront.minimize(bnh, algorithm, xl=[0, 0], xu=[5, 3], **budget))

    def vectorised(X):
        F, G = bnh(X.T)
        return np.column_stack(F), np.column_stack(G)

    same_front(rust, skyfront.minimize(vectorised, algorithm, xl=[0, 0], xu=[5, 3],
                                       vectorized=True, **budget))


def test_callable_problem_errors_name_themselves():
    with pytest.raises(ValueError, match="xl, xu"):
        skyfront.minimize(bnh)
    with pytest.raises(ValueError, match="n_var"):
        skyfront.minimize(bnh, xl=0.0, xu=1.0)
    with pytest.raises(ZeroDivisionError):
        skyfront.minimize(lambda x: 1 / 0, xl=[0, 0], xu=[1, 1])


def test_seed_none_draws_a_seed_and_reports_it():
    a = skyfront.minimize("bnh", "nsga2", population=20, generations=5, seed=None)
    assert isinstance(a.seed, int)
    same_front(a, skyfront.minimize("bnh", "nsga2", population=20, generations=5, seed=a.seed))
    opt = skyfront.Optimizer("nsga2", problem="bnh", population=20, generations=5, seed=None)
    assert isinstance(opt.seed, int)


def test_osy_through_pymoo_gives_pymoos_constraints():
    """The built-in "osy" keeps Deb's raw constraints; pymoo divides them by (2, 6, 2, 2, 4,
    4). A run on pymoo's problem reports pymoo's G (docs/python.md)."""
    problems = pytest.importorskip("pymoo.problems")
    osy = problems.get_problem("osy")
    r = skyfront.minimize(osy, "nsga2", population=40, generations=20, seed=1)
    G = osy.evaluate(r.X, return_values_of=["G"])
    np.testing.assert_array_equal(r.G, G)
    _, G_builtin = skyfront.Problem("osy").evaluate(r.X)
    np.testing.assert_allclose(G_builtin / np.array([2, 6, 2, 2, 4, 4]), G, rtol=1e-12,
                               atol=1e-12)
    bnh_pymoo = problems.get_problem("bnh")
    X = r.pop_X[:5, :2] * 0.3
    _, G_bnh = skyfront.Problem("bnh").evaluate(X)
    np.testing.assert_allclose(G_bnh / np.array([25.0, 7.7]),
                               bnh_pymoo.evaluate(X, return_values_of=["G"]), rtol=1e-12,
                               atol=1e-12)


def test_the_pymoo_tutorial_example_runs_on_skyfront():
    """examples/python/pymoo_tutorial.py: pymoo's NSGA-II tutorial (ElementwiseProblem, a
    Callback recording the front, seed=None, a time termination) with only the import and
    the call changed."""
    pytest.importorskip("pymoo")
    import pathlib
    import subprocess
    import sys

    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "pymoo_tutorial.py"
    done = subprocess.run([sys.executable, str(script), "--time", "0.3"], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = dict(line.split(":", 1) for line in done.stdout.splitlines())
    assert int(lines["generations recorded"]) >= 1
    assert lines["X shape"].strip().endswith(", 2)")
    assert float(lines["exec_time"].split()[0]) >= 0.3
