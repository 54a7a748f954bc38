"""skyfront: constrained multi-objective optimisation (BB-CMOPSO, NSGA-II) and UAV trajectory
planning under uncertainty, in Rust.

``minimize`` runs an optimiser on a built-in test problem (by name, evaluated in Rust with the
GIL released), a ``Scenario``, or any object shaped like a pymoo ``Problem`` (``n_var``,
``n_obj``, ``n_ieq_constr``, ``n_eq_constr``, ``xl``, ``xu`` and a vectorised
``_evaluate(X, out)``). ``Optimizer`` is the same run driven by ask and tell, for evaluations
done elsewhere (a Dask cluster, a simulator). The same seed gives the same front as the Rust
API and ``skyfront optimize``.

``Scenario`` is a UAV planning scenario (a TOML or JSON file, or the paper's): ``evaluate``
gives ``skyfront eval``'s report of one trajectory, ``plan`` solves it as ``skyfront plan``
does and returns the front as arrays (``PlanResult``, whose ``write`` gives the same output
folder). ``Distribution`` gives the uncertainty distributions of Liu's theory.
"""

from ._state import Population, State
from ._skyfront import (
    Distribution,
    OptimizeResult,
    NativeProblem,
    Optimizer,
    PlanResult,
    Problem,
    Scenario,
    __version__,
    _restore,
    default_options,
    minimize,
    plan,
    problem_names,
)

__all__ = [
    "Distribution",
    "OptimizeResult",
    "NativeProblem",
    "Optimizer",
    "PlanResult",
    "Problem",
    "Scenario",
    "Population",
    "State",
    "__version__",
    "default_options",
    "minimize",
    "plan",
    "problem_names",
]
