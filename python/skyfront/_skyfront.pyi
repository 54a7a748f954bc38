"""Typed stubs of the native module ``skyfront._skyfront`` (re-exported by ``skyfront``)."""

import os
from typing import Any, Callable, Literal, Mapping, Optional, Protocol, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

Algorithm = Literal["bb-cmopso", "nsga2"]
FloatArray = npt.NDArray[np.float64]

class PymooLikeProblem(Protocol):
    """What a problem object needs: pymoo ``Problem``'s attributes and vectorised
    ``_evaluate``, which fills ``out["F"]`` (``(n, n_obj)``), when ``n_ieq_constr > 0``
    ``out["G"]`` (``(n, n_ieq_constr)``, feasible when ``<= 0``) and when ``n_eq_constr > 0``
    ``out["H"]`` (``(n, n_eq_constr)``, feasible when ``|h| <= equality_tolerance``).
    ``n_eq_constr`` (default 0) and ``equality_tolerance`` (default ``1e-4``) are optional."""

    n_var: int
    n_obj: int
    n_ieq_constr: int
    xl: Union[float, npt.ArrayLike]
    xu: Union[float, npt.ArrayLike]
    def _evaluate(self, X: FloatArray, out: dict[str, Any], *args: Any, **kwargs: Any) -> None: ...

ProblemLike = Union[str, "NativeProblem", PymooLikeProblem]

def problem_names() -> list[str]:
    """The names of the built-in test problems (``bnh``, ``osy``, ``zdt1``, ...)."""

class NativeProblem:
    """The base of the problems evaluated in Rust (``Problem``, ``Scenario``): pymoo
    ``Problem``'s attributes and vectorised ``_evaluate``; ``minimize`` and ``Optimizer`` run
    them entirely in Rust with the GIL released."""

    @property
    def n_var(self) -> int: ...
    @property
    def n_obj(self) -> int: ...
    @property
    def n_ieq_constr(self) -> int: ...
    @property
    def n_eq_constr(self) -> int: ...
    @property
    def xl(self) -> FloatArray: ...
    @property
    def xu(self) -> FloatArray: ...
    def _evaluate(self, X: npt.ArrayLike, out: dict[str, Any], *args: Any, **kwargs: Any) -> None:
        """pymoo's vectorised evaluation: sets ``out["F"]`` and ``out["G"]``."""

class Problem(NativeProblem):
    """A built-in test problem, shaped like a pymoo ``Problem`` and picklable; evaluated in
    Rust with the GIL released."""

    def __init__(self, name: str) -> None:
        """The built-in problem ``name``; ``ValueError`` for an unknown name."""
    @property
    def name(self) -> str: ...
    def evaluate(self, X: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``(F, G)`` of the rows of ``X`` (``(n, n_var)``)."""

class Population:
    """Solutions as float64 arrays, one row each (``skyfront._state.Population``, a plain
    Python object): ``get("F")``, ``get("X", "F")`` as pymoo's ``Population.get``."""

    X: FloatArray
    """Decision vectors, ``(n, n_var)``."""
    F: FloatArray
    """Objectives, ``(n, n_obj)``."""
    G: FloatArray
    """Inequality constraint values, ``(n, n_ieq_constr)``."""
    H: FloatArray
    """Equality constraint values, ``(n, n_eq_constr)``."""
    CV: FloatArray
    """Total constraint violation, ``(n,)``."""
    feas: npt.NDArray[np.bool_]
    """``CV <= 0``, ``(n,)``."""
    def get(self, *names: str) -> Any: ...
    def __len__(self) -> int: ...

class State:
    """A run after one generation (a copy), as ``callback`` and ``save_history`` see it."""

    n_gen: int
    """Generations completed (the initial population is 1)."""
    n_eval: int
    """Evaluations used."""
    elapsed: float
    algorithm: str
    pop: Population
    """The current population (NSGA-II's parents, BB-CMOPSO's swarm)."""
    opt: Population
    """The feasible non-dominated set found so far (empty while nothing is feasible)."""
    n_front: int
    n_feasible: int
    """Feasible members of ``pop``."""
    cv_min: Optional[float]
    """Smallest total violation in ``pop``."""
    delta: Optional[float]
    """The tolerance rule's last movement of the front (``None`` without the rule)."""
    sets: dict[str, Any]
    """BB-CMOPSO: ``feasible_reserve``, ``infeasible_reserve``, ``personal_bests``
    (``Population``); NSGA-II: ``rank``, ``crowding`` (arrays over ``pop``)."""
    @property
    def front(self) -> Population: ...
    @property
    def evaluator(self) -> Any:
        """pymoo's ``algorithm.evaluator``: ``n_eval``."""

AlgorithmLike = Union[Algorithm, str]
"""An optimiser's name, case and punctuation ignored: "nsga2", "NSGA2", "nsga-ii", "bb-cmopso",
"BB-CMOPSO"."""

Seconds = Union[float, str]
"""A wall time: seconds, or "hh:mm:ss" ("mm:ss", "ss")."""

ToleranceRule = Union[bool, float, Mapping[str, float]]
"""``True`` (pymoo's default: tol 0.005, period 50, skip 5), a ``tol``, or a dict with any of
``tol``, ``period``, ``skip`` (docs/python.md states the rule)."""

Callback = Callable[[State], Any]

class OptimizeResult:
    """The front of a run (feasible non-dominated set, or the least-violating solutions when
    nothing was feasible), the final population and the run's counters."""

    X: FloatArray
    """Decision vectors of the front, ``(n, n_var)``."""
    F: FloatArray
    """Objectives, ``(n, n_obj)``."""
    G: FloatArray
    """Inequality constraint values, ``(n, n_ieq_constr)``."""
    H: FloatArray
    """Equality constraint values, ``(n, n_eq_constr)``."""
    CV: FloatArray
    """Total constraint violation of each solution, ``(n,)``."""
    opt: Population
    """The front as a ``Population`` (pymoo's ``res.opt``)."""
    pop: Population
    """The final population (pymoo's ``res.pop``)."""
    @property
    def pop_X(self) -> FloatArray: ...
    @property
    def pop_F(self) -> FloatArray: ...
    @property
    def pop_G(self) -> FloatArray: ...
    feasible: bool
    """Whether the front is feasible."""
    @property
    def success(self) -> bool:
        """pymoo-style: whether a feasible solution was found (``feasible``)."""
    algorithm: str
    evaluations: int
    """Evaluations used, the initial population included."""
    generations: int
    """Generations completed, the initial population being the first."""
    stop_reason: Literal[
        "generations", "evaluations", "wall_time", "tolerance", "observer", "optimizer", "caller"
    ]
    message: str
    """A sentence saying why the run stopped."""
    elapsed: float
    """Wall time of the run in seconds."""
    @property
    def exec_time(self) -> float:
        """pymoo's name of ``elapsed``."""
    seed: Optional[int]
    """The seed (drawn for ``seed=None``); ``None`` for a run resumed from a checkpoint."""
    history: Optional[list[State]]
    """One ``State`` per generation with ``save_history=True``."""

def minimize(
    problem: Union[ProblemLike, Callable[..., Any]],
    algorithm: Optional[AlgorithmLike] = None,
    *,
    population: Optional[int] = None,
    reserve: Optional[int] = None,
    generations: Optional[int] = None,
    evaluations: Optional[int] = None,
    time: Optional[Seconds] = None,
    tolerance: Optional[ToleranceRule] = None,
    termination: Optional[Union[tuple[str, Any], list[tuple[str, Any]]]] = None,
    seed: Optional[int] = 1,
    kernels: Literal["fast", "reference"] = "fast",
    options: Optional[Mapping[str, Any]] = None,
    X0: Optional[npt.ArrayLike] = None,
    callback: Optional[Callback] = None,
    save_history: bool = False,
    verbose: bool = False,
    checkpoint: Optional[Union[str, os.PathLike[str]]] = None,
    checkpoint_every: Optional[int] = None,
    overwrite_checkpoint: bool = False,
    resume: Optional[Union[str, os.PathLike[str]]] = None,
    xl: Optional[npt.ArrayLike] = None,
    xu: Optional[npt.ArrayLike] = None,
    n_var: Optional[int] = None,
    vectorized: bool = False,
) -> OptimizeResult:
    """Runs BB-CMOPSO (default; the paper's Table 1 parameters) or NSGA-II on ``problem``.

    ``problem``: a built-in name, a ``skyfront.Problem`` or ``skyfront.Scenario`` (run in
    Rust, the GIL released), a pymoo ``Problem`` (called once per generation with the whole
    batch), a pymoo ``ElementwiseProblem`` (called once per row: slower), or a callable
    ``f(x) -> F | (F, G) | (F, G, H)`` with its box ``xl``, ``xu`` (once per row, or once
    per batch with ``vectorized=True``; called once more at the box's centre to learn the
    sizes). ``population``: population or swarm size (default 100). ``reserve``:
    BB-CMOPSO's reserve set capacity (default 500).

    Termination: any of ``generations``, ``evaluations``, ``time`` (seconds or
    ``"hh:mm:ss"``), ``tolerance`` and pymoo's ``termination=("n_gen", 40)`` tuples; the
    first reached stops the run; 250 generations when none is given.

    ``seed``: the Xoshiro256++ seed (default 1; ``None`` draws one, reported in
    ``result.seed``); the same seed gives the same front as the Rust API and ``skyfront
    optimize``. ``options``: any field of the Rust parameter struct
    (``skyfront.default_options(algorithm)`` lists them). ``X0``: the initial population's
    first rows. ``callback(state)`` after every generation (returning ``False`` stops the
    run); ``save_history``: ``result.history``; ``verbose``: a line per generation.
    ``checkpoint``: a file written every ``checkpoint_every`` generations (default 1) and at
    the end, and when the run is interrupted (``KeyboardInterrupt``: its last completed
    generation); an existing file is replaced only when it is a checkpoint of the same
    algorithm and problem, or with ``overwrite_checkpoint=True`` (never a link, a folder, a
    FIFO or a device: ``OSError`` before the run). ``resume``: go on with the run such a file
    holds (its settings and budget; ``FileNotFoundError`` for a missing file). ``population`` and ``reserve``: at most 1,000,000
    (``skyfront optimize``'s limits).

    Raises ``ValueError`` (``TypeError`` for a wrong type) naming the bad argument, and
    whatever the problem or the callback raises.
    """

def default_options(algorithm: AlgorithmLike) -> dict[str, Any]:
    """The parameters of ``algorithm`` with their defaults: the keys ``options`` takes."""

class Optimizer:
    """The run of ``minimize`` driven by ask and tell: ``ask()`` the next batch, evaluate it
    anywhere, ``tell(F, G)`` its values in the order asked. Same seed, same front as
    ``minimize``, however the batches are evaluated. Pickles at any point, and the copy goes
    on to the same bits (in another process too)."""

    def __init__(
        self,
        algorithm: Optional[AlgorithmLike] = None,
        *,
        problem: Union[ProblemLike, Callable[..., Any]],
        population: Optional[int] = None,
        reserve: Optional[int] = None,
        generations: Optional[int] = None,
        evaluations: Optional[int] = None,
        time: Optional[Seconds] = None,
        tolerance: Optional[ToleranceRule] = None,
        termination: Optional[Union[tuple[str, Any], list[tuple[str, Any]]]] = None,
        seed: Optional[int] = 1,
        kernels: Literal["fast", "reference"] = "fast",
        options: Optional[Mapping[str, Any]] = None,
        X0: Optional[npt.ArrayLike] = None,
        xl: Optional[npt.ArrayLike] = None,
        xu: Optional[npt.ArrayLike] = None,
        n_var: Optional[int] = None,
        vectorized: bool = False,
    ) -> None: ...
    @property
    def seed(self) -> int: ...
    @property
    def n_var(self) -> int: ...
    @property
    def n_obj(self) -> int: ...
    @property
    def n_ieq_constr(self) -> int: ...
    @property
    def n_eq_constr(self) -> int: ...
    def ask(self) -> Optional[FloatArray]:
        """The next batch ``(n, n_var)`` (the same again until told); ``None`` once finished."""
    def tell(
        self,
        F: npt.ArrayLike,
        G: Optional[npt.ArrayLike] = None,
        H: Optional[npt.ArrayLike] = None,
    ) -> None:
        """The values of the asked batch; ``G`` is required when ``n_ieq_constr > 0``, ``H``
        when ``n_eq_constr > 0``. A ``ValueError`` (wrong shape, NaN) leaves the batch
        pending."""
    def finished(self) -> bool:
        """Whether the run has finished."""
    def result(self) -> OptimizeResult:
        """The result so far (the final one once finished)."""

class Distribution:
    """An uncertainty distribution (Liu's uncertainty theory) of one family; a bad parameter
    is a ``ValueError``."""

    @staticmethod
    def linear(a: float, b: float) -> "Distribution": ...
    @staticmethod
    def zigzag(a: float, b: float, c: float) -> "Distribution": ...
    @staticmethod
    def normal(e: float, sigma: float) -> "Distribution": ...
    @staticmethod
    def lognormal(e: float, sigma: float) -> "Distribution": ...
    @staticmethod
    def exponential(lam: float) -> "Distribution": ...
    @staticmethod
    def empirical(points: Sequence[tuple[float, float]]) -> "Distribution": ...
    @staticmethod
    def constant(value: float) -> "Distribution": ...
    @property
    def family(self) -> str: ...
    def cdf(self, x: float) -> float:
        """``Phi(x) = M{xi <= x}``; ``ValueError`` for a NaN ``x`` (also the chances)."""
    def inverse(self, alpha: float) -> float:
        """``Phi^-1(alpha)``, ``0 < alpha < 1``."""
    def expected_value(self) -> float: ...
    def variance(self) -> float:
        """``V[xi]``; ``ValueError`` when it overflows a float."""
    def std_dev(self) -> float: ...
    def chance_at_most(self, x: float) -> float: ...
    def chance_less_than(self, x: float) -> float: ...
    def chance_at_least(self, x: float) -> float: ...

class ConstraintEntry(TypedDict):
    name: str
    """The constraint family (``max_length``, ``min_altitude``, ...)."""
    segment: int
    value: float
    """``g``, ``<= 0`` when the constraint holds."""
    violation: float
    """``max(0, g)``."""

class EvalReport(TypedDict):
    """``skyfront eval``'s JSON as a dict."""

    objectives: dict[str, float]
    """The six E-sigma values by key (``E_f1``, ``sigma_f1``, ...)."""
    constraints: list[ConstraintEntry]
    feasible: bool
    length: float

class Choice(TypedDict):
    label: str
    rule: str
    """The rule in words."""
    index: Optional[int]
    """Row of the chosen trajectory; ``None`` when none fits the rule."""
    fitness: Optional[float]
    """Normalised weighted fitness (weighted rules)."""

class ConvergenceRecord(TypedDict):
    generation: int
    """1 for the initial population."""
    evaluations: int
    front_size: int
    """The feasible non-dominated trajectories found so far."""
    hypervolume: Optional[float]

class Scenario(NativeProblem):
    """A UAV trajectory scenario (``docs/scenario.md``) with its problem built (validated,
    terrain loaded). As a pymoo-shaped problem: ``n_var = 3 N`` (the nodes' ``x, y, h`` in
    the planning frame), ``n_obj`` the objective set, ``n_ieq_constr`` one aggregated value
    per constraint family; ``minimize`` runs it in Rust."""

    @staticmethod
    def paper() -> "Scenario":
        """The paper's scenario (what ``skyfront plan`` solves by default)."""
    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> "Scenario":
        """A ``.toml`` or ``.json`` scenario file; ``OSError`` if unreadable, ``ValueError``
        naming the field for a bad scenario."""
    @staticmethod
    def from_toml(text: str) -> "Scenario": ...
    @staticmethod
    def from_json(text: str) -> "Scenario": ...
    def to_toml(self) -> str: ...
    def to_json(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def unit(self) -> Literal["kilometre", "metre", "foot"]: ...
    @property
    def crs(self) -> Optional[str]: ...
    @property
    def nodes(self) -> int:
        """``N``: a trajectory has ``N + 2`` waypoints."""
    @property
    def start(self) -> tuple[float, float, float]: ...
    @property
    def target(self) -> tuple[float, float, float]: ...
    @property
    def objective_keys(self) -> list[str]:
        """Keys of the columns of ``F`` in ``_evaluate`` (the objective set)."""
    @property
    def constraint_names(self) -> list[str]:
        """Names of the columns of ``G`` (constraint families)."""
    def evaluate(
        self,
        decision: Optional[npt.ArrayLike] = None,
        *,
        waypoints: Optional[npt.ArrayLike] = None,
    ) -> EvalReport:
        """``skyfront eval``'s report of one trajectory, given by its decision vector
        (``n_var``, planning frame) or its waypoints (``(n, 3)``, start to target, scenario
        coordinates); one of the two."""
    def waypoints_of(self, decision: npt.ArrayLike) -> FloatArray:
        """The ``(N + 2, 3)`` waypoints (scenario coordinates) of a decision vector."""
    def decision_of(self, waypoints: npt.ArrayLike) -> FloatArray:
        """The decision vector of ``N + 2`` waypoints (scenario coordinates)."""

class PlanResult:
    """The result of ``plan``: the feasible Pareto front as arrays (row ``k`` is the row
    ``index = k`` of ``front.csv``), the choices, the settings and counters."""

    @property
    def X(self) -> FloatArray:
        """Decision vectors, ``(n, n_var)``."""
    @property
    def F(self) -> FloatArray:
        """The six E-sigma objectives, ``(n, 6)``, columns ``objective_keys``."""
    @property
    def G(self) -> FloatArray:
        """Aggregated constraint values (all ``<= 0``), columns ``constraint_names``."""
    @property
    def waypoints(self) -> FloatArray:
        """``(n, N + 2, 3)``, in the scenario's coordinates."""
    @property
    def objective_keys(self) -> list[str]: ...
    @property
    def constraint_names(self) -> list[str]: ...
    @property
    def choices(self) -> list[Choice]: ...
    @property
    def convergence(self) -> list[ConvergenceRecord]:
        """One record per generation, generation 1 being the initial population."""
    @property
    def scenario_name(self) -> str: ...
    @property
    def algorithm(self) -> Algorithm: ...
    @property
    def population(self) -> int: ...
    @property
    def generations(self) -> int:
        """Generations the run completed (the initial population is generation 1)."""
    @property
    def iterations(self) -> int:
        """Deprecated (``DeprecationWarning``): ``generations - 1``."""
    @property
    def seed(self) -> int: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def elapsed(self) -> float:
        """Seconds of optimisation, initial population included."""
    def write(self, dir: Union[str, os.PathLike[str]]) -> list[str]:
        """Writes the output folder of ``skyfront plan`` atomically; returns the file names.

        A folder holding files skyfront did not write, or one of the scenario's inputs (its
        DEM, the DEM's ``.prj``, its zone file), is refused."""
    def files(self) -> dict[str, bytes]:
        """The files of ``write``, in memory."""
    def __len__(self) -> int: ...

def plan(
    scenario: Scenario,
    algorithm: Optional[Algorithm] = None,
    *,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    evaluations: Optional[int] = None,
    time: Union[float, str, None] = None,
    seed: Optional[int] = 1,
    threads: Optional[int] = None,
    choices: Optional[Sequence[Mapping[str, Any]]] = None,
    reserve: Optional[int] = None,
    iterations: Optional[int] = None,
    checkpoint: Optional[Union[str, os.PathLike[str]]] = None,
    checkpoint_every: Optional[int] = None,
    overwrite_checkpoint: bool = False,
    resume: Optional[Union[str, os.PathLike[str]]] = None,
) -> PlanResult:
    """Plans ``scenario`` as ``skyfront plan`` does (same seed, same files, whatever
    ``threads``), the GIL released. Stopping rules, the first that holds stopping the run:
    ``generations`` (the initial population is generation 1; 501 when none is given),
    ``evaluations``, ``time`` (seconds, or ``"hh:mm:ss"``); ``iterations=T`` is the
    deprecated spelling of ``generations=T + 1`` (``DeprecationWarning``). ``reserve``:
    BB-CMOPSO's reserve capacity (default: the population). ``choices``: decision rules as
    ``[[plan.choices]]`` tables, e.g. ``{"rule": "knee", "label": "knee"}``; default the
    scenario's, else the paper's six. ``seed``: 1 by default, ``None`` draws one. Every
    count is checked by name with the command line's limits (``population`` and ``reserve``
    1 to 1,000,000). ``algorithm`` is ``"bb-cmopso"`` and ``population`` 500 unless given
    (or, resuming, the checkpoint's). ``checkpoint``: the run written to this file every
    ``checkpoint_every`` generations (default 50), after the last, and when Ctrl-C stops it
    (then ``KeyboardInterrupt`` is raised); an existing file is replaced only when it is a
    checkpoint of this plan, or with ``overwrite_checkpoint=True``. ``resume``: a checkpoint of
    ``plan`` or ``skyfront plan --checkpoint`` to continue with the settings it records (give
    the same ``scenario``; other settings must agree, except ``threads``, ``choices``,
    ``checkpoint`` and ``checkpoint_every``); the result is the uninterrupted run's, bit for
    bit. ``ValueError`` (``TypeError`` for a wrong type) for bad settings,
    ``RuntimeError`` if nothing feasible, ``FileNotFoundError`` for a missing ``resume``."""


def _restore(kind: str, state: object) -> object:
    """Rebuilds an object pickled by its ``__reduce__`` (``Scenario``, ``Distribution``,
    ``OptimizeResult``, ``PlanResult``, ``Optimizer``): what ``pickle.loads`` calls."""
