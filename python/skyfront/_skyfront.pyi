"""Typed stubs of the native module ``skyfront._skyfront`` (re-exported by ``skyfront``)."""

import os
from typing import Any, Literal, Mapping, Optional, Protocol, Sequence, TypedDict, Union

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

class OptimizeResult:
    """The front of a run (feasible non-dominated set, or the least-violating solutions when
    nothing was feasible) and the run's counters."""

    X: FloatArray
    """Decision vectors, ``(n, n_var)``."""
    F: FloatArray
    """Objectives, ``(n, n_obj)``."""
    G: FloatArray
    """Inequality constraint values, ``(n, n_ieq_constr)``."""
    H: FloatArray
    """Equality constraint values, ``(n, n_eq_constr)``."""
    CV: FloatArray
    """Total constraint violation of each solution, ``(n,)``."""
    feasible: bool
    """Whether the front is feasible."""
    algorithm: str
    evaluations: int
    """Evaluations used, the initial population included."""
    generations: int
    """Generations completed, the initial population being the first."""
    stop_reason: Literal["generations", "evaluations", "wall_time", "observer", "optimizer", "caller"]
    elapsed: float
    """Wall time of the run in seconds."""

def minimize(
    problem: ProblemLike,
    algorithm: Algorithm = "bb-cmopso",
    *,
    population: int = 100,
    reserve: Optional[int] = None,
    evaluations: Optional[int] = None,
    generations: Optional[int] = None,
    seed: int = 1,
    kernels: Literal["fast", "reference"] = "fast",
) -> OptimizeResult:
    """Runs BB-CMOPSO (the paper's Table 1 parameters) or NSGA-II on ``problem``.

    ``problem``: a built-in name, a ``skyfront.Problem`` or ``skyfront.Scenario`` (run in
    Rust), or a pymoo-shaped object (called once per generation with the whole batch;
    inequality and equality constraints). ``population``: population or swarm size.
    ``reserve``: BB-CMOPSO's reserve set capacity (default 500). One budget: ``evaluations``
    or ``generations`` (default 250 generations, the initial population being the first).
    The same seed gives the same front as the Rust API and ``skyfront optimize``.
    ``kernels``: BB-CMOPSO's leader choice and reserve updates, ``"fast"`` (default) or
    ``"reference"`` (the paper's rules as written, slower, the same front bit for bit).

    Raises ``ValueError`` for bad arguments or values (the Rust message), and whatever the
    problem's ``_evaluate`` raises.
    """

class Optimizer:
    """The run of ``minimize`` driven by ask and tell: ``ask()`` the next batch, evaluate it
    anywhere, ``tell(F, G)`` its values in the order asked. Same seed, same front as
    ``minimize``, however the batches are evaluated."""

    def __init__(
        self,
        algorithm: Algorithm = "bb-cmopso",
        *,
        problem: ProblemLike,
        population: int = 100,
        reserve: Optional[int] = None,
        evaluations: Optional[int] = None,
        generations: Optional[int] = None,
        seed: int = 1,
        kernels: Literal["fast", "reference"] = "fast",
    ) -> None: ...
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
        """``Phi(x) = M{xi <= x}``."""
    def inverse(self, alpha: float) -> float:
        """``Phi^-1(alpha)``, ``0 < alpha < 1``."""
    def expected_value(self) -> float: ...
    def variance(self) -> float: ...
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
        """Writes the output folder of ``skyfront plan`` atomically; returns the file names."""
    def files(self) -> dict[str, bytes]:
        """The files of ``write``, in memory."""
    def __len__(self) -> int: ...

def plan(
    scenario: Scenario,
    algorithm: Algorithm = "bb-cmopso",
    *,
    population: int = 500,
    generations: Optional[int] = None,
    evaluations: Optional[int] = None,
    time: Union[float, str, None] = None,
    seed: int = 1,
    threads: Optional[int] = None,
    choices: Optional[Sequence[Mapping[str, Any]]] = None,
    reserve: Optional[int] = None,
    iterations: Optional[int] = None,
) -> PlanResult:
    """Plans ``scenario`` as ``skyfront plan`` does (same seed, same files, whatever
    ``threads``), the GIL released. Stopping rules, the first that holds stopping the run:
    ``generations`` (the initial population is generation 1; 501 when none is given),
    ``evaluations``, ``time`` (seconds, or ``"hh:mm:ss"``); ``iterations=T`` is the
    deprecated spelling of ``generations=T + 1`` (``DeprecationWarning``). ``reserve``:
    BB-CMOPSO's reserve capacity (default: the population). ``choices``: decision rules as
    ``[[plan.choices]]`` tables, e.g. ``{"rule": "knee", "label": "knee"}``; default the
    scenario's, else the paper's six. ``ValueError`` for bad settings, ``RuntimeError`` if
    nothing feasible."""


def _restore(kind: str, state: object) -> object:
    """Rebuilds an object pickled by its ``__reduce__`` (``Scenario``, ``Distribution``,
    ``OptimizeResult``, ``PlanResult``): what ``pickle.loads`` calls."""
