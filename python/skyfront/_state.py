"""What a run shows its observers and returns: ``Population`` (a set of solutions as arrays)
and ``State`` (a read-only view of a run after one generation). Plain Python objects, built
by the native module, so they pickle and copy like any other."""

import types

__all__ = ["Population", "State"]

_FIELDS = {"X": "X", "F": "F", "G": "G", "H": "H", "CV": "CV", "feas": "feas", "feasible": "feas"}


class Population:
    """Solutions as float64 arrays, one row each: ``X`` ``(n, n_var)``, ``F`` ``(n, n_obj)``,
    ``G`` ``(n, n_ieq_constr)``, ``H`` ``(n, n_eq_constr)``, ``CV`` ``(n,)`` (total
    violation) and ``feas`` ``(n,)`` (``CV == 0``). ``get("F")`` and ``get("X", "F")`` as
    pymoo's ``Population.get``."""

    __slots__ = ("X", "F", "G", "H", "CV", "feas")

    def __init__(self, X, F, G, H, CV):
        self.X, self.F, self.G, self.H, self.CV = X, F, G, H, CV
        self.feas = CV <= 0.0

    def get(self, *names):
        """The arrays called ``names`` (``"X"``, ``"F"``, ``"G"``, ``"H"``, ``"CV"``,
        ``"feas"``): one array for one name, else a tuple."""
        if not names:
            raise TypeError("get: give at least one name")
        values = []
        for name in names:
            if name not in _FIELDS:
                raise KeyError(f"get: unknown field {name!r}, expected one of {sorted(_FIELDS)}")
            values.append(getattr(self, _FIELDS[name]))
        return values[0] if len(values) == 1 else tuple(values)

    def __len__(self):
        return self.X.shape[0]

    def __getstate__(self):
        return (self.X, self.F, self.G, self.H, self.CV)

    def __setstate__(self, state):
        self.__init__(*state)

    def __repr__(self):
        return f"Population(n={len(self)}, n_var={self.X.shape[1]}, n_obj={self.F.shape[1]})"


class State:
    """A run after one generation, as a callback and ``save_history`` (``result.history``)
    see it (a copy: changing it changes nothing in the run).

    ``n_gen`` (generations completed, the initial population being 1), ``n_eval``
    (evaluations), ``elapsed`` (seconds), ``algorithm``, ``pop`` (the current population:
    NSGA-II's parents, BB-CMOPSO's swarm), ``opt`` and ``front`` (the feasible non-dominated
    set found so far; empty while nothing is feasible), ``n_front``, ``n_feasible``
    (feasible members of ``pop``), ``cv_min`` (smallest total violation in ``pop``), ``delta``
    (the tolerance rule's last movement of the front, ``None`` without the rule or before its
    first measurement), ``sets`` (the optimiser's own sets: BB-CMOPSO's
    ``feasible_reserve``, ``infeasible_reserve`` and ``personal_bests`` as ``Population``,
    NSGA-II's ``rank`` and ``crowding`` of ``pop``) and ``evaluator.n_eval`` (pymoo's
    spelling)."""

    __slots__ = (
        "n_gen", "n_eval", "elapsed", "algorithm", "pop", "opt", "n_front", "n_feasible",
        "cv_min", "delta", "sets",
    )

    def __init__(self, n_gen, n_eval, elapsed, algorithm, pop, opt, n_front, n_feasible,
                 cv_min, delta, sets):
        self.n_gen, self.n_eval, self.elapsed, self.algorithm = n_gen, n_eval, elapsed, algorithm
        self.pop, self.opt, self.n_front, self.n_feasible = pop, opt, n_front, n_feasible
        self.cv_min, self.delta, self.sets = cv_min, delta, sets

    @property
    def front(self):
        """The feasible non-dominated set found so far (``opt``)."""
        return self.opt

    @property
    def evaluator(self):
        """pymoo's ``algorithm.evaluator``: ``n_eval`` only."""
        return types.SimpleNamespace(n_eval=self.n_eval)

    def __getstate__(self):
        return tuple(getattr(self, name) for name in State.__slots__)

    def __setstate__(self, state):
        self.__init__(*state)

    def __repr__(self):
        return (f"State(n_gen={self.n_gen}, n_eval={self.n_eval}, n_front={self.n_front}, "
                f"cv_min={self.cv_min})")
