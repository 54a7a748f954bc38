"""Every batch of a run evaluated on a Dask LocalCluster (two worker processes on loopback)
gives the front of the single-process run with the same seed."""

import numpy as np
import pytest

import skyfront

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    )
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def evaluate_on_cluster(client, problem, X, chunks):
    """Splits X into row blocks, evaluates them on the workers, stacks the values in order."""
    futures = client.map(problem.evaluate, np.array_split(X, chunks), pure=False)
    values = client.gather(futures)
    return np.vstack([f for f, _ in values]), np.vstack([g for _, g in values])


@pytest.mark.parametrize("algorithm", ["bb-cmopso", "nsga2"])
def test_front_equals_the_single_process_run(client, algorithm):
    problem = skyfront.Problem("osy")
    opt = skyfront.Optimizer(algorithm, problem="osy", population=40, generations=25, seed=21)
    workers = set()
    while (X := opt.ask()) is not None:
        F, G = evaluate_on_cluster(client, problem, X, chunks=4)
        opt.tell(F, G)
    for who in client.run(lambda dask_worker: dask_worker.address).values():
        workers.add(who)
    assert len(workers) == 2
    assert opt.finished()
    distributed_result = opt.result()
    single = skyfront.minimize("osy", algorithm, population=40, generations=25, seed=21)
    for name in ["X", "F", "G", "CV"]:
        np.testing.assert_array_equal(getattr(distributed_result, name), getattr(single, name))
    assert distributed_result.evaluations == single.evaluations == 1000


def test_tasks_ran_on_both_workers(client):
    problem = skyfront.Problem("bnh")
    X = np.random.default_rng(0).uniform([0, 0], [5, 3], size=(64, 2))
    futures = client.map(problem.evaluate, np.array_split(X, 16), pure=False)
    client.gather(futures)
    where = client.who_has(futures)
    assert len({w for ws in where.values() for w in ws}) == 2
    F, G = evaluate_on_cluster(client, problem, X, chunks=16)
    F1, G1 = problem.evaluate(X)
    np.testing.assert_array_equal(F, F1)
    np.testing.assert_array_equal(G, G1)
