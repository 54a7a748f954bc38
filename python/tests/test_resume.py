"""Optimizer pickles mid-run and resumes to the same bits; minimize's checkpoint= and resume=;
both across processes."""

import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import skyfront

ALGORITHMS = ["bb-cmopso", "nsga2"]
ARRAYS = ["X", "F", "G", "CV", "pop_X", "pop_F", "pop_G"]


def assert_same(a, b):
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.evaluations, a.generations, a.stop_reason) == (
        b.evaluations, b.generations, b.stop_reason)


def drive(opt, evaluate, batches=None):
    done = 0
    while (batches is None or done < batches) and (X := opt.ask()) is not None:
        opt.tell(*evaluate(X))
        done += 1
    return opt


def in_subprocess(code, tmp_path):
    """Runs ``code`` in a fresh interpreter (with the tests' folder importable)."""
    script = tmp_path / "child.py"
    script.write_text(textwrap.dedent(code))
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          cwd=str(tmp_path))
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_optimizer_pickles_mid_run_and_between_ask_and_tell(algorithm):
    problem = skyfront.Problem("osy")
    kwargs = dict(problem="osy", population=20, generations=12, seed=8)
    whole = drive(skyfront.Optimizer(algorithm, **kwargs), problem.evaluate).result()

    fresh = pickle.loads(pickle.dumps(skyfront.Optimizer(algorithm, **kwargs)))
    assert_same(whole, drive(fresh, problem.evaluate).result())

    opt = drive(skyfront.Optimizer(algorithm, **kwargs), problem.evaluate, batches=5)
    copy = pickle.loads(pickle.dumps(opt))
    assert_same(whole, drive(copy, problem.evaluate).result())

    # Between ask and tell: the copy asks the same pending batch again.
    opt = drive(skyfront.Optimizer(algorithm, **kwargs), problem.evaluate, batches=3)
    X = opt.ask()
    copy = pickle.loads(pickle.dumps(opt))
    np.testing.assert_array_equal(copy.ask(), X)
    assert_same(whole, drive(copy, problem.evaluate).result())


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_optimizer_resumes_in_another_process(algorithm, tmp_path):
    problem = skyfront.Problem("bnh")
    kwargs = dict(problem="bnh", population=16, generations=10, seed=3,
                  tolerance={"tol": 1e-9, "period": 50})
    whole = drive(skyfront.Optimizer(algorithm, **kwargs), problem.evaluate).result()
    opt = drive(skyfront.Optimizer(algorithm, **kwargs), problem.evaluate, batches=4)
    (tmp_path / "opt.pickle").write_bytes(pickle.dumps(opt))
    in_subprocess("""
        import pickle, numpy as np, skyfront
        opt = pickle.loads(open("opt.pickle", "rb").read())
        problem = skyfront.Problem("bnh")
        while (X := opt.ask()) is not None:
            opt.tell(*problem.evaluate(X))
        r = opt.result()
        np.savez("out.npz", **{n: getattr(r, n) for n in %r},
                 counters=np.array([r.evaluations, r.generations]))
    """ % ARRAYS, tmp_path)
    out = np.load(tmp_path / "out.npz")
    for name in ARRAYS:
        np.testing.assert_array_equal(out[name], getattr(whole, name), err_msg=name)
    assert list(out["counters"]) == [whole.evaluations, whole.generations]


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_minimize_checkpoint_and_resume_across_processes(algorithm, tmp_path):
    kwargs = dict(population=16, generations=12, seed=6)
    whole = skyfront.minimize("osy", algorithm, **kwargs)
    path = tmp_path / "run.ckpt"
    # A first process stops after 5 generations (its callback breaks), checkpointing each.
    in_subprocess(f"""
        import skyfront
        r = skyfront.minimize("osy", {algorithm!r}, population=16, generations=12, seed=6,
                              checkpoint="run.ckpt", callback=lambda s: s.n_gen < 5)
        assert r.generations == 5, r.generations
    """, tmp_path)
    assert path.exists()
    resumed = skyfront.minimize("osy", resume=path)
    assert resumed.seed is None
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(resumed, name), getattr(whole, name), err_msg=name)
    assert (resumed.evaluations, resumed.generations) == (whole.evaluations, whole.generations)


def test_resume_refuses_new_settings_and_another_problem(tmp_path):
    path = tmp_path / "run.ckpt"
    skyfront.minimize("bnh", "nsga2", population=10, generations=3, checkpoint=path)
    with pytest.raises(ValueError, match="generations"):
        skyfront.minimize("bnh", resume=path, generations=10)
    with pytest.raises(ValueError, match="algorithm"):
        skyfront.minimize("bnh", "bb-cmopso", resume=path)
    with pytest.raises(ValueError, match="resume"):
        skyfront.minimize("osy", resume=path)
    r = skyfront.minimize("bnh", "NSGA2", resume=path)
    assert r.generations == 3


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_a_callback_interrupt_writes_a_final_checkpoint_that_resumes_to_the_same_bits(
    algorithm, tmp_path
):
    """KeyboardInterrupt after generation 7 with checkpoint_every far off: the file holds
    generation 7, and resuming it gives the uninterrupted run."""
    run = dict(population=20, generations=25, seed=5)
    full = skyfront.minimize("osy", algorithm, **run)
    path = tmp_path / "int.ck"

    def interrupt(state):
        if state.n_gen == 7:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        skyfront.minimize("osy", algorithm, checkpoint=str(path), checkpoint_every=10**6,
                          callback=interrupt, **run)
    assert path.exists()
    seen = []
    resumed = skyfront.minimize("osy", resume=str(path), callback=lambda s: seen.append(s.n_gen))
    assert seen[0] == 8
    assert_same(resumed, full)


def test_an_interrupt_in_a_python_evaluation_checkpoints_the_last_generation(tmp_path, numpy_bnh):
    """KeyboardInterrupt raised by the problem during generation 9's evaluation: the file holds
    generation 8 (kept in memory), and resuming it gives the uninterrupted run."""
    run = dict(population=20, generations=20, seed=3)
    bnh = numpy_bnh
    full = skyfront.minimize(bnh, **run)

    class Interrupted(type(bnh)):
        def _evaluate(self, X, out, *args, **kwargs):
            super()._evaluate(X, out)
            if self.calls == 9:
                raise KeyboardInterrupt

    path = tmp_path / "py.ck"
    with pytest.raises(KeyboardInterrupt):
        skyfront.minimize(Interrupted(), checkpoint=str(path), checkpoint_every=10**6, **run)
    seen = []
    resumed = skyfront.minimize(bnh, resume=str(path), callback=lambda s: seen.append(s.n_gen))
    assert seen[0] == 9
    assert_same(resumed, full)


def test_ctrl_c_on_a_rust_problem_writes_a_final_checkpoint(tmp_path):
    """A real interrupt (SIGINT's default handler) during a long NSGA-II run on a built-in
    problem: the run stops after its current generation k, checkpointed; the resumed run's
    next generation is generation k + 1 of the uninterrupted run, bit for bit (NSGA-II's
    generations do not depend on the budget)."""
    import _thread
    import signal
    import threading

    run = dict(algorithm="nsga2", population=40, seed=2)
    path = tmp_path / "sig.ck"
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            skyfront.minimize("bnh", generations=10**7, checkpoint=str(path),
                              checkpoint_every=10**6, **run)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    seen = []

    def stop(state):
        seen.append(state.n_gen)
        return False

    resumed = skyfront.minimize("bnh", resume=str(path), callback=stop)
    assert seen[0] > 1
    full = skyfront.minimize("bnh", generations=seen[0], **run)
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(resumed, name), getattr(full, name), err_msg=name)
    assert (resumed.evaluations, resumed.generations) == (full.evaluations, full.generations)


def test_a_missing_checkpoint_to_resume_is_a_file_not_found_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="resume"):
        skyfront.minimize("bnh", resume=str(tmp_path / "missing.ck"))
    with pytest.raises(OSError, match="resume"):
        skyfront.minimize("bnh", resume=str(tmp_path))


SMALL_PLAN = dict(population=12, generations=3000, seed=7)


def small_scenario():
    paper = skyfront.Scenario.paper()
    return skyfront.Scenario.from_toml(paper.to_toml().replace("nodes = 15", "nodes = 5"))


def test_ctrl_c_checkpoints_a_plan_that_resumes_to_the_uninterrupted_result(tmp_path, cli):
    """plan(checkpoint=): a real interrupt writes the checkpoint of the generation the run
    stopped after and raises KeyboardInterrupt; plan(resume=) continues it to the result of
    the uninterrupted run, bit for bit, and `skyfront plan --resume` of the same file writes
    the same files."""
    import _thread
    import signal
    import threading

    small = small_scenario()
    path = tmp_path / "plan.ck"
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, _thread.interrupt_main)
    interrupted = False
    try:
        timer.start()
        try:
            skyfront.plan(small, checkpoint=path, checkpoint_every=10**6, **SMALL_PLAN)
        except KeyboardInterrupt:
            interrupted = True
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    if not interrupted:
        pytest.skip("the plan ended before the interrupt")
    assert path.exists()
    full = skyfront.plan(small, **SMALL_PLAN)
    resumed = skyfront.plan(small, resume=path)
    for name in ["X", "F", "G", "waypoints"]:
        np.testing.assert_array_equal(getattr(resumed, name), getattr(full, name), err_msg=name)
    assert (resumed.generations, resumed.evaluations, resumed.seed) == (
        full.generations, full.evaluations, full.seed)
    full.write(tmp_path / "py")
    cli("plan", "--resume", path, "--out", tmp_path / "cli")
    names = sorted(p.name for p in (tmp_path / "py").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "cli").iterdir())
    for name in names:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_plan_checkpoint_and_resume_refuse_what_does_not_fit(tmp_path):
    small = small_scenario()
    run = dict(population=12, generations=4, seed=7)
    path = tmp_path / "plan.ck"
    done = skyfront.plan(small, checkpoint=path, **run)
    assert path.exists()
    # The finished run's checkpoint resumes to the same result with no setting given.
    again = skyfront.plan(small, resume=path)
    np.testing.assert_array_equal(again.F, done.F)
    # A setting that disagrees with the checkpoint is named.
    with pytest.raises(ValueError, match="population"):
        skyfront.plan(small, resume=path, population=13)
    with pytest.raises(ValueError, match="seed"):
        skyfront.plan(small, resume=path, seed=8)
    with pytest.raises(FileNotFoundError, match="resume"):
        skyfront.plan(small, resume=tmp_path / "missing.ck")
    with pytest.raises(ValueError, match="checkpoint_every: needs checkpoint="):
        skyfront.plan(small, checkpoint_every=5, **run)
    # A file that is not a checkpoint of this plan is not replaced without overwrite_checkpoint.
    notes = tmp_path / "notes.txt"
    notes.write_text("mine")
    with pytest.raises((ValueError, OSError), match="notes.txt"):
        skyfront.plan(small, checkpoint=notes, **run)
    assert notes.read_text() == "mine"
    skyfront.plan(small, checkpoint=notes, overwrite_checkpoint=True, **run)
    assert notes.read_bytes() != b"mine"
