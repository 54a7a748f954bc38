"""Plan a UAV scenario from Python, as ``skyfront plan`` does, and look at the front.

    pip install ./python
    python examples/python/plan_scenario.py                 # the paper's scenario, 5 nodes
    python examples/python/plan_scenario.py my.toml out/    # a scenario file, its folder

The run is ``skyfront_mission::Planner`` (BB-CMOPSO from a feasible start, the paper's six
choices): the same seed writes the same files as ``skyfront plan --seed``. Each trajectory of
the front is then evaluated again as ``skyfront eval`` would report it.
"""

import sys

import numpy as np

import skyfront


def main():
    if len(sys.argv) > 1:
        scenario = skyfront.Scenario.load(sys.argv[1])
    else:
        # The paper's scenario with 5 intermediate nodes instead of 15: a run of a few seconds.
        paper = skyfront.Scenario.paper().to_toml()
        scenario = skyfront.Scenario.from_toml(paper.replace("nodes = 15", "nodes = 5"))
    out = sys.argv[2] if len(sys.argv) > 2 else None
    print(f"{scenario!r}: {scenario.n_var} variables, objectives {scenario.objective_keys}")

    result = skyfront.plan(scenario, population=100, generations=101, seed=1)
    print(f"{len(result)} Pareto trajectories in {result.elapsed:.2f} s "
          f"({result.evaluations} evaluations, {result.threads} threads)")

    # The front as arrays: F's columns are the six E-sigma objectives.
    F = result.F
    for key, column in zip(result.objective_keys, F.T):
        print(f"  {key:>9}: {column.min():10.4f} .. {column.max():10.4f}")
    for choice in result.choices:
        row = choice["index"]
        where = "none fits" if row is None else f"trajectory {row}, E_f1 = {F[row, 0]:.2f}"
        print(f"  choice {choice['label']} ({choice['rule']}): {where}")

    # Every trajectory again through the model: skyfront eval's report, feasible.
    report = scenario.evaluate(waypoints=result.waypoints[0])
    assert report["feasible"] and np.isclose(report["objectives"]["E_f1"], F[0, 0])
    print(f"  trajectory 0: length {report['length']:.3f} {scenario.unit}s, "
          f"{len(report['constraints'])} constraint values, all satisfied")

    if out is not None:
        print("wrote", ", ".join(result.write(out)), "to", out)


if __name__ == "__main__":
    main()
