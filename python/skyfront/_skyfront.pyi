"""Typed stubs of the native module ``skyfront._skyfront`` (re-exported by ``skyfront``)."""

from typing import Any, Literal, Optional, Protocol, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

Algorithm = Literal["bb-cmopso", "nsga2"]
FloatArray = npt.NDArray[np.float64]

class PymooLikeProblem(Protocol):
    """What a problem object needs: pymoo ``Problem``'s attributes and vectorised
    ``_evaluate``, which fills ``out["F"]`` (``(n, n_obj)``) and, when ``n_ieq_constr > 0``,
    ``out["G"]`` (``(n, n_ieq_constr)``, feasible when ``<= 0``)."""

    n_var: int
    n_obj: int
    n_ieq_constr: int
    xl: Union[float, npt.ArrayLike]
    xu: Union[float, npt.ArrayLike]
    def _evaluate(self, X: FloatArray, out: dict[str, Any], *args: Any, **kwargs: Any) -> None: ...

ProblemLike = Union[str, "Problem", PymooLikeProblem]

def problem_names() -> list[str]:
    """The names of the built-in test problems (``bnh``, ``osy``, ``zdt1``, ...)."""

class Problem:
    """A built-in test problem, shaped like a pymoo ``Problem`` and picklable; evaluated in
    Rust with the GIL released."""

    def __init__(self, name: str) -> None:
        """The built-in problem ``name``; ``ValueError`` for an unknown name."""
    @property
    def name(self) -> str: ...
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
    def evaluate(self, X: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``(F, G)`` of the rows of ``X`` (``(n, n_var)``)."""
    def _evaluate(self, X: npt.ArrayLike, out: dict[str, Any], *args: Any, **kwargs: Any) -> None:
        """pymoo's vectorised evaluation: sets ``out["F"]`` and ``out["G"]``."""

class OptimizeResult:
    """The front of a run (feasible non-dominated set, or the least-violating solutions when
    nothing was feasible) and the run's counters."""

    X: FloatArray
    """Decision vectors, ``(n, n_var)``."""
    F: FloatArray
    """Objectives, ``(n, n_obj)``."""
    G: FloatArray
    """Inequality constraint values, ``(n, n_ieq_constr)``."""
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
) -> OptimizeResult:
    """Runs BB-CMOPSO (the paper's Table 1 parameters) or NSGA-II on ``problem``.

    ``problem``: a built-in name, a ``skyfront.Problem``, or a pymoo-shaped object (called
    once per generation with the whole batch). ``population``: population or swarm size.
    ``reserve``: BB-CMOPSO's reserve set capacity (default 500). One budget: ``evaluations``
    or ``generations`` (default 250 generations, the initial population being the first).
    The same seed gives the same front as the Rust API and ``skyfront optimize``.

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
    ) -> None: ...
    @property
    def n_var(self) -> int: ...
    @property
    def n_obj(self) -> int: ...
    @property
    def n_ieq_constr(self) -> int: ...
    def ask(self) -> Optional[FloatArray]:
        """The next batch ``(n, n_var)`` (the same again until told); ``None`` once finished."""
    def tell(self, F: npt.ArrayLike, G: Optional[npt.ArrayLike] = None) -> None:
        """The values of the asked batch; ``G`` is required when ``n_ieq_constr > 0``. A
        ``ValueError`` (wrong shape, NaN) leaves the batch pending."""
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
