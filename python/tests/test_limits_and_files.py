"""Limits of the command line, checkpoint targets, NaN arguments: each a typed error naming
the argument (never an abort, a NaN result or a lost file)."""

import os

import numpy as np
import pytest

import skyfront


@pytest.mark.parametrize("algorithm", [None, "nsga2"])
def test_a_population_past_the_cli_limit_is_a_value_error(algorithm):
    with pytest.raises(ValueError, match="population: 1000000000000 exceeds the limit of 1000000"):
        skyfront.minimize("bnh", algorithm, population=10**12, generations=2)
    with pytest.raises(ValueError, match="population: .* exceeds the limit"):
        skyfront.Optimizer(algorithm, problem="bnh", population=10**12).ask()


def test_reserve_generations_evaluations_past_their_limits():
    with pytest.raises(ValueError, match="reserve: .* exceeds the limit of 1000000"):
        skyfront.minimize("bnh", reserve=10**12, generations=2)
    with pytest.raises(ValueError, match="generations: .* exceeds the limit"):
        skyfront.minimize("bnh", generations=10**9)
    with pytest.raises(ValueError, match="evaluations: .* exceeds the limit"):
        skyfront.minimize("bnh", evaluations=10**11)


def test_plan_checks_its_counts_by_name():
    sc = skyfront.Scenario.paper()
    for kwargs, kind, name in [
        ({"reserve": 10**12}, ValueError, "reserve"),
        ({"reserve": 0}, ValueError, "reserve"),
        ({"population": -5}, ValueError, "population"),
        ({"population": 10**12}, ValueError, "population"),
        ({"population": True}, TypeError, "population"),
        ({"threads": "2"}, TypeError, "threads"),
        ({"time": True}, TypeError, "time"),
    ]:
        with pytest.raises(kind, match=name):
            skyfront.plan(sc, **kwargs)


def test_a_none_count_in_a_termination_or_tolerance_is_an_error():
    with pytest.raises(TypeError, match="n_gen"):
        skyfront.minimize("bnh", termination=("n_gen", None))
    with pytest.raises(TypeError, match="period"):
        skyfront.minimize("bnh", tolerance={"period": None})
    with pytest.raises(TypeError, match="tolerance"):
        skyfront.minimize("bnh", tolerance={1: 2})


def test_kernels_ignore_case():
    a = skyfront.minimize("bnh", population=10, generations=3, kernels="REFERENCE")
    b = skyfront.minimize("bnh", population=10, generations=3, kernels="reference")
    assert np.array_equal(a.F, b.F)


def test_a_checkpoint_replaces_only_a_checkpoint_of_the_run(tmp_path):
    data = tmp_path / "data.txt"
    data.write_text("precious")
    with pytest.raises(OSError, match="checkpoint: .*not a skyfront-moo checkpoint"):
        skyfront.minimize("bnh", population=10, generations=2, checkpoint=data)
    assert data.read_text() == "precious"
    # A folder is refused before the run (not after the first periodic write).
    calls = []
    with pytest.raises(OSError, match="checkpoint: .*not a regular file"):
        skyfront.minimize(
            "bnh", population=10, generations=5, checkpoint=tmp_path, callback=calls.append
        )
    assert calls == []
    link = tmp_path / "link.ck"
    os.symlink(data, link)
    with pytest.raises(OSError, match="symbolic link"):
        skyfront.minimize(
            "bnh", population=10, generations=2, checkpoint=link, overwrite_checkpoint=True
        )
    assert os.path.islink(link) and data.read_text() == "precious"
    with pytest.raises(OSError, match="does not exist"):
        skyfront.minimize("bnh", population=10, generations=2, checkpoint=tmp_path / "no" / "x")
    # A checkpoint of this run is replaced; of another problem or algorithm, refused.
    ck = tmp_path / "run.ck"
    skyfront.minimize("bnh", population=10, generations=2, checkpoint=ck)
    skyfront.minimize("bnh", population=10, generations=3, checkpoint=ck)
    with pytest.raises(OSError, match="problem"):
        skyfront.minimize("osy", population=10, generations=2, checkpoint=ck)
    with pytest.raises(OSError, match="nsga2"):
        skyfront.minimize("bnh", "nsga2", population=10, generations=2, checkpoint=ck)
    # overwrite_checkpoint=True replaces a regular file.
    skyfront.minimize(
        "bnh", population=10, generations=2, checkpoint=data, overwrite_checkpoint=True
    )
    assert data.read_bytes().startswith(b"skyfront-moo-checkpoint")


def test_bounds_wider_than_the_largest_float_are_refused():
    def f(x):
        return [float(np.nan_to_num(x[0])), 1.0]

    with pytest.raises(ValueError, match="wider than the largest float"):
        skyfront.minimize(
            f, "nsga2", xl=[-1e308] * 2, xu=[1e308] * 2, population=10, generations=5
        )
    r = skyfront.minimize(
        f, "nsga2", xl=[-1e307] * 2, xu=[1e307] * 2, population=10, generations=5
    )
    assert np.isfinite(r.X).all()


@pytest.mark.parametrize(
    "d",
    [
        skyfront.Distribution.zigzag(1, 2, 4),
        skyfront.Distribution.normal(0, 1),
        skyfront.Distribution.linear(1, 2),
        skyfront.Distribution.constant(2),
    ],
)
def test_a_nan_point_is_a_value_error(d):
    for method in [d.cdf, d.chance_at_most, d.chance_less_than, d.chance_at_least]:
        with pytest.raises(ValueError, match="NaN"):
            method(float("nan"))


def test_an_overflowing_variance_is_a_value_error():
    with pytest.raises(ValueError, match="variance"):
        skyfront.Distribution.normal(0, 1e308).variance()


def test_waypoints_of_and_decision_of_refuse_nan():
    sc = skyfront.Scenario.paper()
    with pytest.raises(ValueError, match="decision"):
        sc.waypoints_of(np.full(sc.n_var, np.nan))
    points = sc.waypoints_of((np.asarray(sc.xl) + np.asarray(sc.xu)) / 2)
    points[1, 0] = np.nan
    with pytest.raises(ValueError, match="waypoints"):
        sc.decision_of(points)


def test_a_numpy_false_from_the_callback_stops_the_run():
    r = skyfront.minimize(
        "bnh", population=10, generations=50, callback=lambda s: np.False_
    )
    assert r.generations == 1


def test_the_signature_shows_the_defaults():
    import inspect

    params = inspect.signature(skyfront.minimize).parameters
    assert params["seed"].default == 1
    assert params["overwrite_checkpoint"].default is False
    assert inspect.signature(skyfront.plan).parameters["population"].default == 500
