"""Issue 26, items 13 and 14: every object a Dask worker receives or returns pickles (the
values bit for bit), and ``Optimizer.finished()`` is true as soon as nothing is left to ask."""

import pathlib
import pickle
import shutil

import numpy as np
import pytest

import skyfront

REPO = pathlib.Path(__file__).resolve().parents[2]

SMALL = dict(population=20, generations=6, seed=3)


@pytest.fixture(scope="module")
def small():
    paper = skyfront.Scenario.paper()
    return skyfront.Scenario.from_toml(paper.to_toml().replace("nodes = 15", "nodes = 4"))


def round_trip(value):
    return pickle.loads(pickle.dumps(value))


def test_a_scenario_pickles_to_the_same_problem(small):
    back = round_trip(small)
    assert isinstance(back, skyfront.Scenario)
    assert back.to_json() == small.to_json()
    X = np.random.default_rng(1).uniform(small.xl, small.xu, size=(8, small.n_var))
    out, again = {}, {}
    small._evaluate(X, out)
    back._evaluate(X, again)
    for key in ["F", "G"]:
        np.testing.assert_array_equal(out[key], again[key])
    assert back.evaluate(X[0]) == small.evaluate(X[0])


def test_a_scenario_with_a_relative_dem_path_pickles_from_another_folder(tmp_path, monkeypatch):
    # The Jacksboro scenario beside its DEM, the DEM named by a relative path.
    folder = tmp_path / "place"
    folder.mkdir()
    dem = REPO / "crates" / "geometry" / "tests" / "fixtures"
    for name in ["jacksboro_dem.asc", "jacksboro_dem.prj"]:
        shutil.copy(dem / name, folder / name)
    text = (REPO / "crates" / "mission" / "tests" / "fixtures" / "jacksboro.toml").read_text()
    text = text.replace("../../../geometry/tests/fixtures/jacksboro_dem.asc", "jacksboro_dem.asc")
    assert 'path = "jacksboro_dem.asc"' in text
    (folder / "jacksboro.toml").write_text(text)
    scenario = skyfront.Scenario.load(folder / "jacksboro.toml")
    data = pickle.dumps(scenario)
    monkeypatch.chdir(tmp_path)
    back = pickle.loads(data)
    assert back.to_json() == scenario.to_json()
    np.testing.assert_array_equal(back.xl, scenario.xl)


def test_a_distribution_pickles_bit_for_bit():
    for d in [
        skyfront.Distribution.normal(0.1 + 0.2, 1.0 / 3.0),
        skyfront.Distribution.linear(-1.5, 2.25),
        skyfront.Distribution.zigzag(1.0, 2.0, 4.0),
        skyfront.Distribution.lognormal(1.0, 0.5),
        skyfront.Distribution.exponential(0.7),
        skyfront.Distribution.empirical([(1.0, 0.1), (2.0, 0.5), (3.0, 0.9)]),
        skyfront.Distribution.constant(2.0),
    ]:
        back = round_trip(d)
        assert back == d and back.family == d.family
        assert back.expected_value() == d.expected_value()
        assert back.variance() == d.variance()


def test_an_optimize_result_pickles():
    r = skyfront.minimize("bnh", "nsga2", population=20, generations=5, seed=2)
    back = round_trip(r)
    for name in ["X", "F", "G", "H", "CV"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(r, name))
    for name in ["feasible", "algorithm", "evaluations", "generations", "stop_reason", "elapsed"]:
        assert getattr(back, name) == getattr(r, name)


def test_a_plan_result_pickles_to_the_same_files(small):
    r = skyfront.plan(small, **SMALL)
    back = round_trip(r)
    for name in ["X", "F", "G", "waypoints"]:
        np.testing.assert_array_equal(getattr(back, name), getattr(r, name))
    assert back.choices == r.choices and back.convergence == r.convergence
    assert (back.threads, back.elapsed, back.evaluations) == (r.threads, r.elapsed, r.evaluations)
    files, again = r.files(), back.files()
    assert list(files) == list(again)
    for name in files:
        assert files[name] == again[name], name


def test_a_dask_local_cluster_round_trip(small):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        d = skyfront.Distribution.normal(1.0, 0.5)
        assert client.submit(lambda x: x, d).result() == d
        scenario = client.submit(lambda s: s, small).result()
        assert scenario.to_json() == small.to_json()
        remote = client.submit(skyfront.plan, small, **SMALL).result()
        local = skyfront.plan(small, **SMALL)
        np.testing.assert_array_equal(remote.F, local.F)
        assert remote.files()["front.csv"] == local.files()["front.csv"]
        result = client.submit(skyfront.minimize, "bnh", "nsga2", population=20, generations=5,
                               seed=2).result()
        np.testing.assert_array_equal(
            result.F, skyfront.minimize("bnh", "nsga2", population=20, generations=5, seed=2).F
        )


@pytest.mark.parametrize("algorithm", ["nsga2", "bb-cmopso"])
def test_finished_is_true_after_the_last_tell_of_the_budget(algorithm):
    opt = skyfront.Optimizer(algorithm, problem="bnh", population=50, evaluations=5000, seed=1)
    problem = skyfront.Problem("bnh")
    tells = 0
    while not opt.finished():
        X = opt.ask()
        assert X is not None, f"ask() returned None after {tells} tells"
        assert not opt.finished()
        opt.tell(*problem.evaluate(X))
        tells += 1
    assert tells == 100
    assert opt.ask() is None and opt.finished()
    assert opt.result().stop_reason == "evaluations"
