"""The UAV model from Python: Scenario, evaluate (= `skyfront eval`), plan (= `skyfront plan`)."""

import _thread
import json
import math
import pathlib
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

import skyfront
from conftest import python_ticks_during

KEYS = ["E_f1", "sigma_f1", "E_f2", "sigma_f2", "E_f3", "sigma_f3"]
RUN = dict(population=30, generations=11, seed=7)


@pytest.fixture(scope="module")
def paper():
    return skyfront.Scenario.paper()


@pytest.fixture(scope="module")
def small(paper):
    """The paper's scenario with 5 nodes: a plan of 30 x 10 takes a fraction of a second."""
    return skyfront.Scenario.from_toml(paper.to_toml().replace("nodes = 15", "nodes = 5"))


@pytest.fixture(scope="module")
def small_plan(small):
    return skyfront.plan(small, **RUN)


def write_small(small, tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(small.to_toml())
    return path


def cli_plan_args(path, out, **run):
    args = ["plan", "--scenario", path, "--out", out]
    for key, value in run.items():
        args += [f"--{key}", value]
    return args


def test_the_paper_scenario_has_its_sizes_and_bounds(paper):
    assert (paper.name, paper.unit, paper.crs, paper.nodes) == ("paper", "kilometre", None, 15)
    assert (paper.n_var, paper.n_obj, paper.n_ieq_constr, paper.n_eq_constr) == (45, 6, 6, 0)
    assert paper.objective_keys == KEYS
    assert paper.constraint_names[0] == "max_length" and len(paper.constraint_names) == 6
    assert paper.start == (0.0, 0.0, 0.5) and paper.target == (100.0, 100.0, 0.5)
    assert paper.xl.shape == paper.xu.shape == (45,) and np.all(paper.xl < paper.xu)


def test_a_scenario_reads_back_from_its_toml_and_json_text_and_files(paper, tmp_path):
    assert skyfront.Scenario.from_toml(paper.to_toml()).to_json() == paper.to_json()
    assert skyfront.Scenario.from_json(paper.to_json()).to_toml() == paper.to_toml()
    (tmp_path / "s.toml").write_text(paper.to_toml())
    (tmp_path / "s.json").write_text(paper.to_json())
    for name in ["s.toml", "s.json"]:
        assert skyfront.Scenario.load(tmp_path / name).to_json() == paper.to_json()
    edited = skyfront.Scenario.from_toml('name = "edited"\nnodes = 30\n[uav]\nmax_length = 250.0')
    assert (edited.name, edited.nodes, edited.n_var) == ("edited", 30, 90)
    assert json.loads(edited.to_json())["uav"]["max_length"] == 250.0


def test_the_straight_line_is_evaluated_against_hand_computed_values(paper):
    # Start to target in one segment: length 100 sqrt(2) km, and g of the maximum length is
    # that length minus L_max (the paper's Table 2 value in the scenario).
    report = paper.evaluate(waypoints=[paper.start, paper.target])
    length = 100.0 * math.sqrt(2.0)
    assert report["length"] == pytest.approx(length, rel=1e-15)
    max_length = json.loads(paper.to_json())["uav"]["max_length"]
    (entry,) = [c for c in report["constraints"] if c["name"] == "max_length"]
    assert entry["value"] == pytest.approx(length - max_length, rel=1e-14)
    assert entry["violation"] == 0.0
    assert sorted(report) == ["constraints", "feasible", "length", "objectives"]
    assert sorted(report["objectives"]) == sorted(KEYS)
    # A trajectory is feasible exactly when no constraint entry is violated.
    assert report["feasible"] == all(c["violation"] == 0.0 for c in report["constraints"])


def test_decision_vectors_and_waypoints_describe_the_same_trajectory(small, small_plan):
    x = small_plan.X[3]
    waypoints = small.waypoints_of(x)
    assert waypoints.shape == (small.nodes + 2, 3)
    np.testing.assert_array_equal(waypoints, small_plan.waypoints[3])
    np.testing.assert_array_equal(small.decision_of(waypoints), x)
    assert small.evaluate(x) == small.evaluate(waypoints=waypoints)


def test_the_front_arrays_are_those_the_model_gives(small, small_plan):
    r = small_plan
    n = len(r)
    assert n > 0 and r.X.shape == (n, small.n_var) and r.F.shape == (n, 6)
    assert r.G.shape == (n, small.n_ieq_constr) and np.all(r.G <= 0)
    assert r.waypoints.shape == (n, small.nodes + 2, 3)
    assert r.objective_keys == KEYS and r.constraint_names == small.constraint_names
    for k in range(n):
        report = small.evaluate(r.X[k])
        assert report["feasible"]
        assert [report["objectives"][key] for key in KEYS] == list(r.F[k])
    out = {}
    small._evaluate(r.X, out)
    np.testing.assert_array_equal(out["F"], r.F)  # the E-sigma set is the default one
    np.testing.assert_array_equal(out["G"], r.G)
    assert (r.algorithm, r.population, r.generations, r.seed) == ("bb-cmopso", 30, 11, 7)
    assert r.evaluations == 30 * 11
    assert [c["generation"] for c in r.convergence] == list(range(1, 12))  # 1: the initial one
    assert all(c["front_size"] >= 0 for c in r.convergence)
    assert r.convergence[-1]["evaluations"] == r.evaluations
    labels = [c["label"] for c in r.choices]
    assert labels == ["7a", "7b", "7c", "8a", "8b", "8c"]  # the paper's six
    assert all(c["index"] is None or 0 <= c["index"] < n for c in r.choices)


def test_the_same_seed_gives_the_same_front_at_any_thread_count(small, small_plan):
    for threads in [1, 2]:
        again = skyfront.plan(small, threads=threads, **RUN)
        assert again.threads == threads
        for name in ["X", "F", "G", "waypoints"]:
            np.testing.assert_array_equal(getattr(again, name), getattr(small_plan, name))
    other = skyfront.plan(small, population=30, generations=11, seed=8)
    assert not np.array_equal(other.F, small_plan.F)


@pytest.mark.parametrize(
    "algorithm, choices, flags",
    [
        ("bb-cmopso", None, []),
        ("nsga2", [{"rule": "knee", "label": "knee"}], ["--knee"]),
    ],
)
def test_plan_writes_the_folder_of_the_cli(small, tmp_path, cli, algorithm, choices, flags):
    path = write_small(small, tmp_path)
    cli(*cli_plan_args(path, tmp_path / "cli", algorithm=algorithm, **RUN), *flags)
    r = skyfront.plan(skyfront.Scenario.load(path), algorithm, choices=choices, **RUN)
    names = r.write(tmp_path / "py")
    listing = sorted(p.name for p in (tmp_path / "cli").iterdir())
    # Both folders also hold the manifest of the files skyfront wrote (the staged output folder).
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == listing
    assert sorted([*names, ".skyfront-output"]) == listing
    for name in listing:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert list(r.files()) == names
    assert r.files()["front.csv"] == (tmp_path / "cli" / "front.csv").read_bytes()
    # The CLI's front.csv holds the front's objectives and waypoints, shortest round-trip.
    header = (tmp_path / "cli" / "front.csv").read_text().splitlines()[0].split(",")
    csv = np.loadtxt(tmp_path / "cli" / "front.csv", delimiter=",", skiprows=1, ndmin=2)
    np.testing.assert_array_equal(csv[:, 0], np.arange(len(r)))
    np.testing.assert_array_equal(csv[:, 1:7], r.F)
    first = header.index("x0")
    np.testing.assert_array_equal(csv[:, first:], r.waypoints.reshape(len(r), -1))
    if choices:
        assert [c["label"] for c in r.choices] == ["knee"]


def test_evaluate_equals_the_cli_report(small, small_plan, tmp_path, cli):
    path = write_small(small, tmp_path)
    small_plan.write(tmp_path / "out")
    for k in [0, len(small_plan) - 1]:
        from_front = json.loads(
            cli("eval", "--scenario", path, "--trajectory", tmp_path / "out" / "front.csv",
                "--index", k)
        )
        trajectory = tmp_path / f"t{k}.csv"
        rows = ["x,y,h"] + [",".join(repr(float(v)) for v in p) for p in small_plan.waypoints[k]]
        trajectory.write_text("\n".join(rows) + "\n")
        from_points = json.loads(cli("eval", "--scenario", path, "--trajectory", trajectory))
        assert small.evaluate(small_plan.X[k]) == from_front
        assert small.evaluate(waypoints=small_plan.waypoints[k]) == from_points == from_front
    # An infeasible trajectory too: the straight line of the paper's scenario.
    line = tmp_path / "line.csv"
    line.write_text("x,y,h\n0,0,0.5\n100,100,0.5\n")
    paper = tmp_path / "paper.toml"
    paper.write_text(skyfront.Scenario.paper().to_toml())
    report = json.loads(cli("eval", "--scenario", paper, "--trajectory", line))
    assert not report["feasible"]
    assert skyfront.Scenario.load(paper).evaluate(waypoints=[[0, 0, 0.5], [100, 100, 0.5]]) == report


def test_minimize_runs_the_scenario_in_rust_as_ask_and_tell_with_its_evaluate(small):
    r = skyfront.minimize(small, "nsga2", population=20, generations=4, seed=2)
    opt = skyfront.Optimizer("nsga2", problem=small, population=20, generations=4, seed=2)
    while (X := opt.ask()) is not None:
        out = {}
        small._evaluate(X, out)
        opt.tell(out["F"], out["G"])
    told = opt.result()
    for name in ["X", "F", "G", "CV"]:
        np.testing.assert_array_equal(getattr(r, name), getattr(told, name), err_msg=name)
    assert r.F.shape[1] == 6 and r.G.shape[1] == 6 and r.H.shape[1] == 0


def test_bad_scenarios_and_trajectories_are_value_errors(paper, small, tmp_path):
    with pytest.raises(ValueError, match="nodez"):
        skyfront.Scenario.from_toml("nodez = 3")
    with pytest.raises(ValueError, match="nodes"):
        skyfront.Scenario.from_toml("nodes = 0")
    with pytest.raises(OSError, match="missing.toml"):
        skyfront.Scenario.load(tmp_path / "missing.toml")
    (tmp_path / "s.yaml").write_text("")
    with pytest.raises(ValueError, match="s.yaml"):
        skyfront.Scenario.load(tmp_path / "s.yaml")
    with pytest.raises(ValueError, match="one trajectory"):
        paper.evaluate()
    with pytest.raises(ValueError, match="one trajectory"):
        paper.evaluate(np.zeros(45), waypoints=[paper.start, paper.target])
    with pytest.raises(ValueError, match="decision"):
        paper.evaluate(np.zeros(44))
    with pytest.raises(ValueError, match="decision"):
        paper.evaluate(0.0)
    with pytest.raises(ValueError, match="waypoints"):
        paper.evaluate(waypoints=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="target|end"):
        paper.evaluate(waypoints=[paper.start, (50.0, 50.0, 1.0)])
    with pytest.raises(ValueError, match="finite"):
        paper.evaluate(waypoints=[paper.start, (np.nan, 1.0, 1.0), paper.target])
    with pytest.raises(ValueError, match="waypoints"):
        paper.decision_of([paper.start, paper.target])


def test_bad_plan_settings_are_value_errors_before_the_run(small, tmp_path):
    with pytest.raises(ValueError, match="population"):
        skyfront.plan(small, population=0)
    with pytest.raises(ValueError, match="threads"):
        skyfront.plan(small, threads=0)
    with pytest.raises(ValueError, match="threads: 1000000 exceeds"):
        skyfront.plan(small, threads=10**6)
    with pytest.raises(ValueError, match="algorithm"):
        skyfront.plan(small, "pso")
    with pytest.raises(ValueError, match="population"):
        skyfront.plan(small, population=10**9)
    with pytest.raises(ValueError, match="choices"):
        skyfront.plan(small, choices=[{"rule": "knee"}])
    with pytest.raises(ValueError, match="choices"):
        skyfront.plan(small, choices=[{"rule": "knee", "label": "a"}] * 2)
    with pytest.raises(ValueError, match="generations: must be at least 1"):
        skyfront.plan(small, generations=-1)
    with pytest.raises(ValueError, match="generations or iterations"):
        skyfront.plan(small, generations=3, iterations=2)
    with pytest.raises(ValueError, match="time"):
        skyfront.plan(small, time="soon")
    r = skyfront.plan(small, population=10, generations=3, seed=1)
    (tmp_path / "file").write_text("")
    with pytest.raises(OSError, match="file"):
        r.write(tmp_path / "file")


def test_iterations_is_the_deprecated_spelling_of_generations_and_other_rules_stop(small, small_plan):
    with pytest.warns(DeprecationWarning, match="generations"):
        old = skyfront.plan(small, population=30, iterations=10, seed=7)
    np.testing.assert_array_equal(old.F, small_plan.F)
    assert old.generations == 11
    with pytest.warns(DeprecationWarning):
        assert old.iterations == 10
    # An evaluation budget, and a time limit with it (whichever comes first; the budget here).
    r = skyfront.plan(small, population=10, evaluations=45, time="01:00:00", seed=1)
    assert r.evaluations == 45 and r.generations == 5
    r = skyfront.plan(small, population=10, generations=2, time=3600.0, seed=1)
    assert r.generations == 2
    # BB-CMOPSO's reserve sets may be smaller than the swarm.
    r = skyfront.plan(small, population=20, reserve=8, generations=3, seed=1)
    assert len(r) <= 8


def test_the_gil_is_released_while_plan_runs(small):
    run = lambda: skyfront.plan(small, population=60, generations=61, seed=1, threads=1)
    assert python_ticks_during(run) > 1000


JACKSBORO = (pathlib.Path(__file__).resolve().parents[2]
             / "crates" / "mission" / "tests" / "fixtures" / "jacksboro.toml")


def test_a_georeferenced_scenario_plans_and_evaluates_as_the_cli(tmp_path, cli):
    # Longitude/latitude over a real DEM: waypoints are in the scenario's coordinates, decision
    # vectors in the planning frame, and the files include the WGS84 GeoJSON and missions.
    scenario = skyfront.Scenario.load(JACKSBORO)
    assert scenario.crs == "EPSG:4326" and scenario.start == (-84.37, 36.47, 1.4)
    run = dict(population=20, generations=6, seed=3)
    cli(*cli_plan_args(JACKSBORO, tmp_path / "cli", **run))
    r = skyfront.plan(scenario, **run)
    names = r.write(tmp_path / "py")
    assert "trajectories.geojson" in names and any(n.startswith("mission_") for n in names)
    for name in names:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    np.testing.assert_allclose(r.waypoints[:, 0, :], [scenario.start] * len(r), rtol=0, atol=1e-9)
    k = len(r) - 1
    report = json.loads(cli("eval", "--scenario", JACKSBORO, "--trajectory",
                            tmp_path / "cli" / "front.csv", "--index", k))
    assert scenario.evaluate(waypoints=r.waypoints[k]) == report
    # Through the projection and back: the planned objectives to rounding (not bit for bit).
    np.testing.assert_allclose([report["objectives"][key] for key in KEYS], r.F[k], rtol=1e-12)
    np.testing.assert_allclose(scenario.decision_of(r.waypoints[k]), r.X[k], rtol=0, atol=1e-9)


def test_the_plan_example_runs():
    example = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "plan_scenario.py"
    done = subprocess.run([sys.executable, str(example)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "Pareto trajectories" in done.stdout and "all satisfied" in done.stdout


def test_choices_pick_the_rows_their_rules_describe(small, small_plan):
    bound = float(np.median(small_plan.F[:, 0]))
    r = skyfront.plan(small, choices=[
        {"rule": "weighted", "label": "fuel", "weights": [1, 0, 0, 0, 0, 0]},
        {"rule": "bounded", "label": "safe", "minimise": "E_f3",
         "bounds": [{"objective": "E_f1", "maximum": bound}]},
        {"rule": "bounded", "label": "none", "minimise": "E_f3",
         "bounds": [{"objective": "E_f1", "maximum": -1.0}]},
    ], **RUN)
    np.testing.assert_array_equal(r.F, small_plan.F)  # the rules do not change the run
    fuel, safe, none = r.choices
    assert fuel["label"] == "fuel" and fuel["index"] == int(np.argmin(r.F[:, 0]))
    assert fuel["fitness"] == 0.0  # the least E_f1 normalises to 0
    within = np.flatnonzero(r.F[:, 0] <= bound)
    assert safe["index"] == int(within[np.argmin(r.F[within, 4])])
    assert none["index"] is None


@pytest.mark.parametrize("run", ["plan", "minimize"])
def test_ctrl_c_stops_a_run_in_rust(small, run):
    # Runs of minutes, interrupted as Ctrl-C does (SIGINT's handler on the main thread).
    long = {
        "plan": lambda: skyfront.plan(small, population=30, generations=10**6, seed=1, threads=1),
        "minimize": lambda: skyfront.minimize("dtlz2", "nsga2", population=100,
                                              generations=10**7, seed=1),
    }[run]
    # Python's own SIGINT handler, whatever the process inherited: a process started in the
    # background by a non-interactive shell inherits SIGINT ignored, Python then installs no
    # handler, and `interrupt_main` does nothing (the run went on for minutes in such a CI run).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            long()
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # The next run is unaffected: the same front as before.
    again = skyfront.plan(small, **RUN)
    np.testing.assert_array_equal(again.F, skyfront.plan(small, **RUN).F)


def test_plan_choices_name_a_nan_weight_where_it_is(small):
    # Converted value by value: the NaN is named by its place, not as a JSON parse error.
    weights = [float("nan"), 0, 0, 0, 0, 0]
    with pytest.raises(ValueError, match=r'choices\[0\]\["weights"\]\[0\]: NaN is not finite'):
        skyfront.plan(small, choices=[{"rule": "weighted", "label": "w", "weights": weights}], **RUN)


def test_plan_choices_take_numpy_weights(small):
    rule = {"rule": "weighted", "label": "w", "weights": [1.0] * 6}
    as_list = skyfront.plan(small, choices=[rule], **RUN)
    as_array = skyfront.plan(small, choices=[dict(rule, weights=np.ones(6))], **RUN)
    assert as_array.choices == as_list.choices
